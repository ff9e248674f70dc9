"""Cycles with LightGraph against Cycles with full volume bounces, at equal error, on the
Mantaflow plume scene of plugins/blender/tests (64x36 by default; --scale for larger).

The reference is Cycles with 256 volume bounces at --ref-spp (its default, unbiased volume
sampling). Both sides are rendered in each of Cycles' volume modes: unbiased (null-scattering
tracking, the default) and biased (`volume_biased`: ray marching, at the material's step rate 1
and 4). Cycles' full multiple scattering runs at spp 4…256, Cycles + LightGraph (volume bounces 0,
the baked grid as camera-ray emission) at spp 4…64, its time including the bake. Prints a
markdown table and the equal-error speedup: for each LightGraph setting, the time Cycles' full
bounces need for its error in Cycles' fastest mode there (log-log interpolated between spp, the
lower envelope over modes) over LightGraph's time; the best of those.

    .venv/bin/python bench/blender/equal_error.py [--ref-spp 4096] [--scale 1]
"""
from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "plugins" / "blender"))
sys.path.insert(0, str(ROOT / "plugins" / "blender" / "tests"))

import bpy  # noqa: E402

import lightgraph_blender as addon  # noqa: E402
import scene as scene_setup  # noqa: E402  (the tests' scene: plume, sun, sky, camera)

# Cycles' volume modes: (label, scene.cycles.volume_biased, the material's volume_step_rate).
MODES = [("unbiased", False, 1.0), ("biased", True, 1.0), ("biased, step rate 4", True, 4.0)]


def rel_rmse(a, b, mask):
    return float(np.sqrt(np.mean((a[mask] - b[mask]) ** 2)) / np.mean(b[mask]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ref-spp", type=int, default=4096)
    parser.add_argument("--scale", type=float, default=1.0, help="image size multiplier of 64x36")
    args = parser.parse_args()
    tmp = Path(tempfile.mkdtemp())
    scene_setup.W, scene_setup.H = round(64 * args.scale), round(36 * args.scale)
    addon.register()
    scene, obj = scene_setup.build_scene(tmp)
    reference, ref_seconds = scene_setup.render(scene, tmp, "reference", args.ref_spp, volume_bounces=256, seed=99)
    mask = np.broadcast_to((reference.sum(-1) > 1e-3)[..., None], reference.shape)
    materials = [slot.material for slot in obj.material_slots if slot.material]

    def set_mode(biased, rate):
        scene.cycles.volume_biased = biased
        for material in materials:
            material.cycles.volume_step_rate = rate

    rows, full = [], {}  # full[mode] = [(seconds, error)] by spp
    for label, biased, rate in MODES:
        set_mode(biased, rate)
        full[label] = []
        for spp in (4, 16, 64, 256):
            image, seconds = scene_setup.render(scene, tmp, f"full{spp}", spp, volume_bounces=256, seed=1)
            full[label].append((seconds, rel_rmse(image, reference, mask)))
            rows.append((f"Cycles, 256 volume bounces, {label}", f"{spp} spp", seconds, full[label][-1][1]))
    set_mode(False, 1.0)
    single, single_seconds = scene_setup.render(scene, tmp, "single", 64, volume_bounces=0, seed=1)
    rows.append(("Cycles, single scattering only", "64 spp", single_seconds, rel_rmse(single, reference, mask)))
    bpy.context.view_layer.objects.active = obj
    start = time.perf_counter()
    addon.bake(bpy.context, obj)
    bake_seconds = time.perf_counter() - start
    ours = []  # (seconds, error, setting)
    for label, biased, rate in MODES:
        set_mode(biased, rate)
        for spp in (4, 16, 64):
            image, seconds = scene_setup.render(scene, tmp, f"lg{spp}", spp, seed=1)
            error = rel_rmse(image, reference, mask)
            rows.append((f"Cycles + LightGraph, {label}", f"{spp} spp (+ {bake_seconds:.2f} s bake)",
                         seconds + bake_seconds, error))
            ours.append((seconds + bake_seconds, error, f"{label}, {spp} spp"))

    def time_for(points, target):
        pts = sorted(points)
        for (t0, e0), (t1, e1) in zip(pts, pts[1:]):
            if e1 <= target <= e0 and e0 > e1:
                return math.exp(math.log(t0) + math.log(e0 / target) / math.log(e0 / e1) * math.log(t1 / t0))
        t_last, e_last = pts[-1]
        return t_last * (e_last / target) ** 2 if target < e_last else pts[0][0]

    def cycles_best(target):
        return min((time_for(points, target), label) for label, points in full.items())

    print(f"reference: Cycles 256 volume bounces, {args.ref_spp} spp, {ref_seconds:.1f} s, "
          f"{scene_setup.W}x{scene_setup.H}")
    print("| renderer | setting | seconds | relative RMSE vs reference |")
    print("| --- | --- | ---: | ---: |")
    for name, setting, seconds, error in rows:
        print(f"| {name} | {setting} | {seconds:.2f} | {error:.3f} |")
    speedups = [(cycles_best(error)[0] / seconds, seconds, error, setting) for seconds, error, setting in ours]
    for speedup, seconds, error, setting in sorted(speedups, reverse=True)[:3]:
        t_full, mode = cycles_best(error)
        print(f"equal error {error:.3f}: Cycles full bounces {t_full:.2f} s ({mode}) vs Cycles + LightGraph "
              f"{seconds:.2f} s ({setting}): {speedup:.2f}x")
    addon.unregister()


if __name__ == "__main__":
    main()
