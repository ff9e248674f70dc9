"""Render-farm scaling on this machine: the same frame (procedural cloud, 128^3, λ = 25, 480×270,
4 spp) rendered and baked locally and through lightgraph.farm on a LocalCluster of 1 and 2
single-threaded worker processes (each worker's library context gets the worker's one thread).
Farm bakes are cold (workers' kept graphs dropped first); the re-bake row reuses them. Reports seconds and ratios measured in one run; every farm
result is checked bit-identical to the local one.

    .venv/bin/python bench/farm.py [--repeats 3]
"""
from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

import lightgraph as lg
from lightgraph import farm


def scene():
    volume = lg.Volume.procedural("cloud", resolution=128)
    lights = [lg.DistantLight(direction=(0.6, -0.55, -0.45), color=(1.0, 0.9, 0.78), intensity=7.0),
              lg.EnvironmentLight(color=(0.35, 0.5, 0.8), intensity=0.35)]
    return (lg.Scene(volume, lights, density_scale=8.0),
            lg.Camera(position=(0.0, 0.35, 4.6), look_at=(0.0, 0.0, 0.0), fov=40))


def timed(function, repeats):
    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def main() -> None:
    from distributed import Client, LocalCluster

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--iterations", type=int, default=25)
    args = parser.parse_args()
    s, c = scene()
    W, H, spp = 480, 270, 4
    rows = []
    for threads in (1, 2):
        ctx = lg.Context(threads=threads)
        bake_s, msg = timed(lambda: lg.Msg.bake(lg.Graph(s, iterations=args.iterations, context=ctx), context=ctx),
                            args.repeats)
        render_s, local = timed(lambda: lg.render(s, c, W, H, msg=msg, samples=spp, context=ctx), args.repeats)
        rows.append((f"local, {threads} thread{'s' if threads > 1 else ''}", bake_s, render_s))
        if threads == 1:
            reference_msg, reference = msg, local
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                          dashboard_address=None, silence_logs=40) as cluster, Client(cluster) as client:
            def cold_bake():
                client.run(farm.forget_graphs)
                return farm.bake(client, s, iterations=args.iterations, pieces=2 * workers)

            bake_s, msg = timed(cold_bake, args.repeats)
            rebake_s, _ = timed(lambda: farm.bake(client, s, iterations=args.iterations, pieces=2 * workers),
                                args.repeats)
            render_s, image = timed(lambda: farm.render_frame(client, s, c, W, H, msg=reference_msg, samples=spp,
                                                              tile_size=64), args.repeats)
            points = np.random.default_rng(0).uniform(-1, 1, (5000, 3)).astype(np.float32)
            assert msg.sample(points).tobytes() == reference_msg.sample(points).tobytes(), "split bake differs"
            assert image["beauty"].tobytes() == reference["beauty"].tobytes(), "tiled frame differs"
            rows.append((f"farm, {workers} worker{'s' if workers > 1 else ''}", bake_s, render_s))
            rows.append((f"farm, {workers} worker{'s' if workers > 1 else ''}, re-bake over kept graphs", rebake_s,
                         math.nan))
    base_bake, base_render = rows[0][1], rows[0][2]
    print(f"| path | bake (create-graph + bake-MSG) s | render s | bake vs local 1 thread | render vs local 1 thread |")
    print("| --- | ---: | ---: | ---: | ---: |")
    for name, bake_s, render_s in rows:
        render_cell = "–" if math.isnan(render_s) else f"{render_s:.2f}"
        ratio_cell = "–" if math.isnan(render_s) else f"{base_render / render_s:.2f}×"
        print(f"| {name} | {bake_s:.2f} | {render_cell} | {base_bake / bake_s:.2f}× | {ratio_cell} |")


if __name__ == "__main__":
    main()
