"""Writes the small Mitsuba 3 references of tests/reference/test_multiple_scattering.py: for each
study scene of bench/trade (cloud, plume, fire, thick) and of the study's cloud at anisotropy 0.85
lit from the camera's side and from behind (cloud_g85, cloud_back_g85) at 64x36 (36x48 for the
portrait ones),
the luminance of the full path-traced image and of its multiple-scattering part (full minus
max_depth 2), each as the mean of two independent halves with the per-pixel standard deviation of
that mean, in float16. A few minutes; run it again when a study scene changes:

    .venv/bin/python tests/reference/make_ms_references.py
"""
import sys
import time
from pathlib import Path

import numpy as np

import lightgraph as lg
from lightgraph import mitsuba as lgmi

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "bench" / "trade"))
import held_out  # noqa: E402  (the study scenes' single definition)

SIZES = {"cloud": (64, 36), "plume": (36, 48), "fire": (36, 48), "thick": (64, 36),
         "cloud_g85": (64, 36), "cloud_back_g85": (64, 36)}
SPP = {"cloud": 4096, "plume": 2048, "fire": 2048, "thick": 2048, "cloud_g85": 4096, "cloud_back_g85": 4096}
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])


def halves(scene, camera, size, spp, max_depth):
    images = [lgmi.render(scene, camera, *size, spp=spp // 2, max_depth=max_depth, seed=seed) @ LUMINANCE
              for seed in (2001, 2002)]
    return 0.5 * (images[0] + images[1]), 0.25 * (images[0] - images[1]) ** 2


def main():
    ctx = lg.Context()
    cases = held_out.cases(1.0)
    for name in sys.argv[1:] or list(SIZES):
        start = time.perf_counter()
        scene, camera = cases[name].build(ctx)
        full, full_var = halves(scene, camera, SIZES[name], SPP[name], -1)
        single, single_var = halves(scene, camera, SIZES[name], SPP[name] // 2, 2)
        np.savez_compressed(HERE / "ms" / f"{name}.npz", full=full.astype(np.float16),
                            full_std=np.sqrt(full_var).astype(np.float16), ms=(full - single).astype(np.float16),
                            ms_std=np.sqrt(full_var + single_var).astype(np.float16), spp=SPP[name])
        print(f"{name}: {time.perf_counter() - start:.0f} s, MS share {(full - single).mean() / full.mean():.2f}")


if __name__ == "__main__":
    main()
