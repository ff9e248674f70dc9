"""What the multiple-scattering grid's resolution costs as the volume's resolution changes.

The study's cloud (bench/trade/scenes.py) generated at several resolutions, the same medium per
world unit, is baked with the default grid (grid_factor 0: a third of the probes' correction
radius, lib/msg/bake.cpp msgGridFactor) and with the fixed grid_factor 4 of the original. For
each it prints the grid's voxel (in density voxels and world units), its active voxels, the bake
(best of --repeats, seconds; its rasterisation apart) and a 320x180 render with the grid. The
accuracy of both grids against Mitsuba is `bench/trade/held_out.py --scenes cloud64 cloud cloud256
[--set grid_factor=4]`. Timings are compared within one run; the machine is shared.

Usage: .venv/bin/python bench/grid_resolution.py [--resolutions 64 128 256 512] [--repeats 2]
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import lightgraph as lg

sys.path.insert(0, str(Path(__file__).resolve().parent / "trade"))
import scenes  # noqa: E402


def best_of(repeats: int, run):
    best = None
    for _ in range(repeats):
        start = time.perf_counter()
        result = run()
        seconds = time.perf_counter() - start
        if best is None or seconds < best[0]:
            best = (seconds, result)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resolutions", type=int, nargs="+", default=[64, 128, 256, 512])
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--iterations", type=int, default=25)
    args = parser.parse_args()

    ctx = lg.Context()
    print(f"{'volume':>7} {'grid':>8} {'voxel':>9} {'active':>9} {'bake s':>7} {'raster s':>8} {'render s':>8}")
    for resolution in args.resolutions:
        study, camera = scenes.cloud(ctx)
        volume = lg.Volume.procedural("cloud", resolution=resolution, context=ctx)
        scene = lg.Scene(volume, study.lights, context=ctx, **study.shading)
        graph = lg.Graph(scene, iterations=args.iterations, context=ctx)
        for label, keys in (("auto", {}), ("4", {"grid_factor": 4})):
            seconds, msg = best_of(args.repeats, lambda: lg.Msg.bake(graph, context=ctx, **keys))
            render, _ = best_of(args.repeats, lambda: lg.render(scene, camera, 320, 180, msg=msg,
                                                                 samples=1, context=ctx))
            factor = msg.voxel_size / volume.voxel_size
            print(f"{resolution:>6}³ {label:>8} {factor:>3.0f} {msg.voxel_size:.4f} {msg.active_voxels:>9} "
                  f"{seconds:>7.2f} {msg.stage_seconds('rasterization'):>8.3f} {render:>8.2f}", flush=True)


if __name__ == "__main__":
    main()
