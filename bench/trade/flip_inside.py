"""HDR-FLIP inside the volume (alpha > 0.01) and outside it, for LightGraph at b = 0 and b = 1 and
for Mitsuba, against the cached references of `make bench-trade`: where FLIP's error is ours
(inside: it does not fall with our samples, only with b) and where it is the reference's noise
(the fringe). The figures of docs/trade.md ("HDR-FLIP: the whole image's is fringe-limited, the
volume's is our multiple scattering's bias"): the study scenes at 480×270 / 324×432, λ = 25,
defaults. Columns: the whole image's mean FLIP, the mean over alpha > 0.01 (ours at b = 0, 4 spp
sets the mask), the outside pixels' share of the whole mean, and the whole image's mean with the
exposure range's upper end from the object's median luminance (scenes.flip_object_exposures).

    .venv/bin/python bench/trade/flip_inside.py [cloud plume fire thick]
"""
from __future__ import annotations

import sys
import time

import numpy as np

import lightgraph as lg
from lightgraph import mitsuba as lgmi
import scenes


def main() -> None:
    names = sys.argv[1:] or ["cloud", "plume"]
    cache = scenes.CACHE
    ctx = lg.Context()
    for name in names:
        study = scenes.studies(1.5)[name]
        scene, camera = study.build(ctx)
        w, h = study.size
        reference = scenes.reference(study, scene, camera, study.reference_spp, -1, cache)["mean"]
        msg = lg.Msg.bake(lg.Graph(scene, iterations=25, context=ctx), context=ctx)
        mask = lg.render(scene, camera, w, h, aovs=("beauty",), samples=4, context=ctx)["beauty"][..., 3] > 0.01
        exposures, automatic = scenes.flip_object_exposures(reference, mask)
        print(f"{name} {w}x{h}, reference {study.reference_spp} spp: FLIP whole / inside (alpha > 0.01) / outside's "
              f"share of the whole / whole at the object's exposures ({exposures['startExposure']:+.1f} to "
              f"{exposures['stopExposure']:+.1f} stops; automatic to {automatic['stopExposure']:+.1f})")
        runs = [("LightGraph", b, spp) for b, spp in ((0, 4), (0, 64), (1, 64), (1, 256))]
        runs += [("Mitsuba", None, spp) for spp in (16, 64, 256)]
        for renderer, bounces, spp in runs:
            start = time.perf_counter()
            if renderer == "LightGraph":
                beauty = lg.render(scene, camera, w, h, aovs=("beauty",), msg=msg, samples=spp, ms_bounces=bounces,
                                   context=ctx)["beauty"]
                image, setting = beauty[..., :3], f"b = {bounces}, {spp} spp"
            else:
                image, setting = lgmi.render(scene, camera, w, h, spp=spp, max_depth=-1, seed=7), f"{spp} spp"
            seconds = time.perf_counter() - start
            error, _ = scenes.flip_map(image, reference)
            _, at_object = scenes.flip_map(image, reference, exposures)
            print(f"  {renderer:10s} {setting:16s} {seconds:7.2f} s  {error.mean():.4f} / {error[mask].mean():.4f} / "
                  f"{error[~mask].sum() / error.size:.4f} / {at_object:.4f}", flush=True)


if __name__ == "__main__":
    main()
