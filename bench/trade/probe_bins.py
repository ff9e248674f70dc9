"""The bake's probes against what the MSG gives at them, binned by the probes' openness to the
outside (octiles of the mean transmittance over 26 directions that the openness response reads):
where the estimate's misfit sits below the correction's kernel. Per bin, luminance, the probes'
sums over the MSG's:

  fluence     the probes' multiply scattered fluence over the lookup's (LG_MSG_RADIANCE x 4π /
              albedo: the grid, mask and responses the renderer reads; 1 is a perfect fit)
and with an anisotropic phase (the directional term, docs/multiple-scattering.md):
  high F      the higher orders' net flux along the MSG's flux direction over their fluence, and the
              MSG's flux ratio |F/φ| there (measured / MSG)
  low l       light l's low orders: their share of the fluence (measured / MSG) and their flux
              ratio along the MSG's direction (measured / MSG)

Bakes at λ = 25 with the physical defaults and keep_probes on (held_out.py's scenes).

    .venv/bin/python bench/trade/probe_bins.py [--scenes cloud cloud_g85 ...] [--seed 4] [--bins 8]
"""
from __future__ import annotations

import argparse
import math

import numpy as np

import lightgraph as lg
import held_out

LUMINANCE = np.array([0.2126, 0.7152, 0.0722], dtype=np.float64)


def fluence_per_radiance(shading: dict) -> np.ndarray:
    """What turns the MSG's RADIANCE lookup back into fluence: 4π / (albedo x scatter_tint x
    scatter_scale), per channel, from the scene's shading (the parameters' defaults where unset)."""
    value = {name: shading.get(name, info.default) for name, info in lg.parameters("shading").items()}
    scattering, absorption = np.array(value["scattering"]), np.array(value["absorption"])
    albedo = np.array(value["volume_color"]) * scattering / np.maximum(scattering + absorption, 1e-30)
    return 4 * math.pi / np.maximum(albedo * np.array(value["scatter_tint"]) * value["scatter_scale"], 1e-30)


def unit(v: np.ndarray) -> np.ndarray:
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-12)


def bins_of(name: str, ctx, seed: int, count: int) -> None:
    scene, _ = held_out.cases(1.0)[name].build(ctx)
    msg = lg.Msg.bake(lg.Graph(scene, iterations=25, seed=seed, context=ctx), seed=seed, keep_probes="on",
                      context=ctx)
    p = msg.probes()
    openness = p["openness"][:, 0]
    phi = p["fluence"].astype(np.float64) @ LUMINANCE
    lookup = (msg.sample(p["position"], "radiance").astype(np.float64) * fluence_per_radiance(scene.shading)) @ LUMINANCE
    directional = "flux" in p
    edges = np.quantile(openness, np.linspace(0, 1, count + 1))
    print(f"{name} (seed {seed}): {len(phi)} probes; by openness, probes over the MSG (luminance)")
    header = f"  {'openness':>13} {'fluence':>8}"
    if directional:
        lights = p["low_fluence"].shape[1]
        header += f" {'high F':>13}" + "".join(f" {'low ' + str(l) + ' share':>13} {'low ' + str(l) + ' F':>13}"
                                               for l in range(lights))
        low_phi = p["low_fluence"].astype(np.float64)
        high_phi = phi - low_phi.sum(1)
        high_flux = p["flux"] - p["low_flux"].sum(1)
    print(header)
    for b in range(count):
        m = (openness >= edges[b]) & (openness <= edges[b + 1])
        row = f"  {edges[b]:.3f}-{edges[b + 1]:.3f} {phi[m].sum() / max(lookup[m].sum(), 1e-30):8.3f}"
        if directional:
            r = p["lookup_flux"][m].astype(np.float64)
            measured = (high_flux[m] * unit(r)).sum() / max(high_phi[m].sum(), 1e-30)
            model = (np.linalg.norm(r, axis=1) * high_phi[m]).sum() / max(high_phi[m].sum(), 1e-30)
            row += f" {measured:6.3f}/{model:6.3f}"
            for l in range(lights):
                share = (p["lookup_low_share"][m, l] * phi[m]).sum() / max(phi[m].sum(), 1e-30)
                rl = p["lookup_low_flux"][m, l].astype(np.float64)
                flux = (p["low_flux"][m, l] * unit(rl)).sum() / max(low_phi[m, l].sum(), 1e-30)
                model_flux = (np.linalg.norm(rl, axis=1) * low_phi[m, l]).sum() / max(low_phi[m, l].sum(), 1e-30)
                row += f" {low_phi[m, l].sum() / max(phi[m].sum(), 1e-30):6.3f}/{share:6.3f}"
                row += f" {flux:6.3f}/{model_flux:6.3f}"
        print(row)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenes", nargs="+", default=["cloud", "plume", "cloud_g85", "cloud_close_g85"],
                        choices=list(held_out.cases(1.0)))
    parser.add_argument("--seed", type=int, default=4)
    parser.add_argument("--bins", type=int, default=8)
    args = parser.parse_args()
    ctx = lg.Context()
    for name in args.scenes:
        bins_of(name, ctx, args.seed, args.bins)


if __name__ == "__main__":
    main()
