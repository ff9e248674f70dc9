"""Where the study scenes' error sits, as images: our b = 0 frame (λ = 25, defaults, 16 spp), our
multiple scattering over the reference's (both blurred by a 1.5-pixel Gaussian, which takes out
most of the reference's noise; alpha > 0.01 only), and HDR-FLIP's error map at the object's
exposures and at FLIP's automatic ones (scenes.flip_object_exposures). Against the cached
references of `make bench-trade`; prints the MS ratio's quantiles and, by band of alpha, the
share of pixels, of the object-exposure FLIP, the median MS ratio and the band's MS energy ratio
(blurred sums). Any of bench/trade/held_out.py's scenes too (at its size, against its cached
references). Writes bench/out/trade/ratio_maps.png (docs/trade.md, "HDR-FLIP and the references").

    .venv/bin/python bench/trade/ratio_maps.py [--seed N] [cloud plume fire thick cloud_g85 ...]
"""
from __future__ import annotations

import argparse

import numpy as np

import held_out
import lightgraph as lg
import scenes


def blur(image: np.ndarray, sigma: float) -> np.ndarray:
    """A separable Gaussian blur of a 2-D image (zero outside it)."""
    radius = int(3 * sigma)
    kernel = np.exp(-0.5 * (np.arange(-radius, radius + 1) / sigma) ** 2)
    kernel /= kernel.sum()
    rows = np.apply_along_axis(lambda v: np.convolve(v, kernel, mode="same"), 0, image)
    return np.apply_along_axis(lambda v: np.convolve(v, kernel, mode="same"), 1, rows)


def main() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("names", nargs="*", default=["cloud", "plume"], metavar="scene")
    parser.add_argument("--seed", type=int, default=0, help="seed of the graph and the bake")
    args = parser.parse_args()
    names = args.names
    studies, cases = scenes.studies(1.5), held_out.cases(1.0)
    cache = scenes.CACHE
    ctx = lg.Context()
    fig, axes = plt.subplots(len(names), 4, figsize=(18, 4 * len(names)), squeeze=False)
    for row, name in enumerate(names):
        if name in studies:
            study = studies[name]
        else:
            case = cases[name]
            study = scenes.Study(case.name, case.size, case.build, case.reference_spp)
        scene, camera = study.build(ctx)
        w, h = study.size
        full = scenes.reference(study, scene, camera, study.reference_spp, -1, cache)["mean"]
        single = scenes.reference(study, scene, camera, study.reference_spp // 2, 2, cache)["mean"]
        msg = lg.Msg.bake(lg.Graph(scene, iterations=25, seed=args.seed, context=ctx), seed=args.seed, context=ctx)
        images = lg.render(scene, camera, w, h, aovs=("beauty", "multiple"), msg=msg, samples=16, context=ctx)
        beauty, alpha = images["beauty"][..., :3], images["beauty"][..., 3]
        mask = alpha > 0.01
        exposures, automatic_parameters = scenes.flip_object_exposures(full, mask)
        at_object, object_mean = scenes.flip_map(beauty, full, exposures)
        automatic, automatic_mean = scenes.flip_map(beauty, full)
        ours, theirs = blur(images["multiple"].mean(-1), 1.5), blur((full - single).mean(-1), 1.5)
        ratio = ours / np.maximum(theirs, 1e-12)
        ratio[~mask] = np.nan
        inside = ratio[mask & np.isfinite(ratio)]
        print(f"{name}: MS ours / reference, quantiles 5 / 25 / 50 / 75 / 95%: "
              + " / ".join(f"{q:.3f}" for q in np.quantile(inside, [0.05, 0.25, 0.5, 0.75, 0.95]))
              + f"; HDR-FLIP at the object's exposures {object_mean:.4f}, automatic {automatic_mean:.4f}")
        for lo, hi in ((0.01, 0.1), (0.1, 0.5), (0.5, 0.9), (0.9, 1.01)):
            band = (alpha > lo) & (alpha <= hi)
            print(f"  alpha ({lo}, {min(hi, 1)}]: {band.mean():.3f} of the pixels, "
                  f"{at_object[band].sum() / at_object.sum():.3f} of the object-exposure FLIP, "
                  f"MS ratio median {np.nanmedian(ratio[band]):.3f}, "
                  f"energy {ours[band].sum() / max(theirs[band].sum(), 1e-30):.3f}")
        tone = np.clip(beauty / (1 + beauty), 0, 1) ** (1 / 2.2)
        panels = [(tone, None, f"{name}: ours, b = 0, 16 spp"),
                  (ratio, dict(cmap="RdBu_r", vmin=0.7, vmax=1.3), "MS ours / reference (blurred 1.5 px)"),
                  (at_object, dict(cmap="magma", vmin=0, vmax=0.3), f"HDR-FLIP, object's exposures: {object_mean:.4f}"),
                  (automatic, dict(cmap="magma", vmin=0, vmax=0.6),
                   f"HDR-FLIP, automatic (to {automatic_parameters['stopExposure']:+.0f} stops): "
                   f"{automatic_mean:.4f}")]
        for ax, (image, style, title) in zip(axes[row], panels):
            shown = ax.imshow(image, **(style or {}))
            ax.set_title(title)
            ax.axis("off")
            if style:
                plt.colorbar(shown, ax=ax, fraction=0.046)
    fig.tight_layout()
    out = scenes.ROOT / "bench" / "out" / "trade" / "ratio_maps.png"
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=80)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
