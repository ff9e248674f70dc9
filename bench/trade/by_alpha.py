"""Where our image departs from the Mitsuba reference, by the pixels' alpha: per band, our single
and multiple scattering over the reference's, and the band's share of the image's HDR-FLIP; and
an oracle — our MS scaled per band by its exact ratio to the reference's — to show how much of
the error a correction by alpha band could remove.

The figures of docs/multiple-scattering.md ("What is left") and docs/trade.md ("HDR-FLIP is
fringe-limited"): the study scenes at 480×270 / 324×432, λ = 25, 4 spp, defaults, against the
cached references of `make bench-trade` (bench/out/trade/cache; rendered here when missing).

    .venv/bin/python bench/trade/by_alpha.py [cloud plume fire thick]
"""
from __future__ import annotations

import sys

import numpy as np

import lightgraph as lg
import scenes

BANDS = [(-1.0, 0.0), (0.0, 0.001), (0.001, 0.01), (0.01, 0.1), (0.1, 0.3), (0.3, 0.6), (0.6, 0.9), (0.9, 1.01)]


def main() -> None:
    names = sys.argv[1:] or ["cloud", "plume"]
    cache = scenes.CACHE
    ctx = lg.Context()
    for name in names:
        study = scenes.studies(1.5)[name]
        scene, camera = study.build(ctx)
        reference = scenes.reference(study, scene, camera, study.reference_spp, -1, cache)
        full = reference["mean"]
        single = scenes.reference(study, scene, camera, study.reference_spp // 2, 2, cache)["mean"]
        w, h = study.size
        msg = lg.Msg.bake(lg.Graph(scene, iterations=25, context=ctx), context=ctx)
        images = lg.render(scene, camera, w, h, aovs=("beauty", "single", "multiple"), msg=msg, samples=4, context=ctx)
        alpha = images["beauty"][..., 3]
        flip_map, flip_mean = scenes.flip_map(images["beauty"][..., :3], full)
        ours_ss, ours_ms = images["single"].mean(-1), images["multiple"].mean(-1)
        ref_full, ref_ss = full.mean(-1), single.mean(-1)
        inside = np.broadcast_to((alpha > 0.01)[..., None], full.shape)
        oracle = images["multiple"].copy()  # per band times the band's exact MS ratio
        rows = []
        for lo, hi in BANDS:
            band = (alpha > lo) & (alpha <= hi)
            if not band.any():
                continue
            ref_ms = ref_full[band].mean() - ref_ss[band].mean()
            if ref_ms > 0 and ours_ms[band].mean() > 0:
                oracle[band] *= ref_ms / ours_ms[band].mean()
            ss = ours_ss[band].mean() / ref_ss[band].mean() if ref_ss[band].mean() > 0 else float("nan")
            ms = ours_ms[band].mean() / ref_ms if ref_ms > 0 else float("nan")
            rows.append(f"  {f'({lo:g}, {hi:g}]':16s} {band.sum():7d} {ss:11.3f} {ms:11.3f} "
                        f"{(ref_full[band] > 0).mean():7.3f} {flip_map[band].mean():6.3f} "
                        f"{flip_map[band].sum() / flip_map.sum():10.3f}")
        corrected = images["single"] + oracle
        oracle_flip = scenes.flip_map(corrected, full)[1]
        print(f"{name} {w}x{h}: HDR-FLIP {flip_mean:.4f}, full error inside "
              f"{scenes.error(images['beauty'][..., :3], reference, inside):.4f}; with the per-band oracle "
              f"{oracle_flip:.4f}, {scenes.error(corrected, reference, inside):.4f}")
        print(f"  {'alpha band':16s} {'pixels':>7s} {'SS ours/ref':>11s} {'MS ours/ref':>11s} "
              f"{'ref lit':>7s} {'FLIP':>6s} {'FLIP share':>10s}")
        print("\n".join(rows), flush=True)


if __name__ == "__main__":
    main()
