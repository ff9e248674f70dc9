"""One study scene's frame, timed by stage and repeated: create-graph (λ = 25), bake, and a 4-spp
b = 0 render at the study's 480×270 / 324×432. The scene is built once, so the light caches are
warm after the first repetition (the bake's vertex lighting builds them); quote the later rows.
Compare builds by running it against each in turn (LD_LIBRARY_PATH=other/build overrides the
binding's library) and alternating, on a machine otherwise idle.

    .venv/bin/python bench/trade/frame_time.py plume [--repeat 3]
"""
from __future__ import annotations

import argparse
import time

import lightgraph as lg
import scenes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("scene", choices=list(scenes.studies()))
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    ctx = lg.Context()
    study = scenes.studies(1.5)[args.scene]
    scene, camera = study.build(ctx)
    w, h = study.size
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        graph = lg.Graph(scene, iterations=25, context=ctx)
        t1 = time.perf_counter()
        msg = lg.Msg.bake(graph, context=ctx)
        t2 = time.perf_counter()
        lg.render(scene, camera, w, h, aovs=("beauty",), msg=msg, samples=4, context=ctx)
        t3 = time.perf_counter()
        print(f"{args.scene}: graph {t1 - t0:.3f} s, bake {t2 - t1:.3f} s (probes and fit "
              f"{msg.quality('seconds'):.3f} s), render {t3 - t2:.3f} s, frame {t3 - t0:.3f} s", flush=True)


if __name__ == "__main__":
    main()
