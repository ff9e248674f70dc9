"""Fits the defaults of the multiple-scattering look on the procedural cloud only, against the
Mitsuba reference: for each MS density scale (scatter_density_scale, a graph parameter) and
mask power (scatter_mask_power), the best scatter_scale in closed form (our MS term is linear
in it: s = <m, r> / <m, m>, r = full − single-scattering reference) at the default MSG factor, and
the residual relative RMSE of the multiple-scattering term. Writes bench/out/trade/calibration.json.

    .venv/bin/python bench/trade/calibrate.py [--iterations 50] [--ref-spp 2048]
"""
from __future__ import annotations

import argparse
import itertools
import json
from pathlib import Path

import numpy as np

import lightgraph as lg
import scenes

DENSITY_SCALES = (0.35, 0.7, 1.0, 1.5, 2.5)
MASK_POWERS = (0.0, 0.25, 1.0, 2.0, 4.0)
GRID_FACTORS = (4,)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--iterations", type=int, default=50)
    parser.add_argument("--ref-spp", type=int, default=2048)
    parser.add_argument("--out", type=Path, default=scenes.ROOT / "bench" / "out" / "trade")
    args = parser.parse_args()

    ctx = lg.Context()
    study = scenes.studies()["cloud"]
    scene, camera = study.build(ctx)
    w, h = study.size
    full = scenes.reference(study, scene, camera, args.ref_spp, -1, args.out / "cache")
    single = scenes.reference(study, scene, camera, args.ref_spp // 2, 2, args.out / "cache")
    target = {"mean": full["mean"] - single["mean"], "variance": full["variance"] + single["variance"]}
    results = []
    for density_scale in DENSITY_SCALES:
        graph = lg.Graph(scene, iterations=args.iterations, scatter_density_scale=density_scale, context=ctx)
        for factor, power in itertools.product(GRID_FACTORS, MASK_POWERS):
            if power == MASK_POWERS[0]:
                msg = lg.Msg.bake(graph, grid_factor=factor, context=ctx)
            shaded = lg.Scene(scene.volume, scene.lights, context=ctx,
                              **{**scene.shading, "scatter_mask_power": power, "scatter_scale": 1.0})
            m = lg.render(shaded, camera, w, h, aovs=("multiple",), msg=msg, samples=2, context=ctx)["multiple"]
            r = target["mean"]
            s = float((m * r).sum() / max((m * m).sum(), 1e-30))
            err = scenes.error(s * m, target)
            results.append({"scatter_density_scale": density_scale, "scatter_mask_power": power, "grid_factor": factor,
                            "scatter_scale": s, "ms_error": err,
                            "ms_energy_ratio": float((s * m).mean() / r.mean()),
                            "unscaled_energy_ratio": float(m.mean() / r.mean())})
            print(f"density scale {density_scale:5.2f}  F {factor}  mask power {power:4.2f}  scale {s:6.3f}  "
                  f"MS rel. RMSE {err:.4f}  (unscaled energy x{m.mean() / r.mean():.3f})", flush=True)
    best = min(results, key=lambda r: r["ms_error"])
    print("best:", best)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "calibration.json").write_text(json.dumps(
        {"scene": "cloud", "iterations": args.iterations, "ref_spp": args.ref_spp,
         "reference_noise": scenes.noise_floor(target), "results": results, "best": best}, indent=1))


if __name__ == "__main__":
    main()
