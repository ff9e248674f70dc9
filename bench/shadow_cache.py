"""The fast path (light caches, adaptive camera steps) against the exact one (issue 15): speed,
build cost and single-scattering bias.

For every scene of bench/trade (the study and the held-out ones) it renders the single-scattering
AOV three ways: the defaults (light caches, adaptive steps), twice with independent seeds; the
exact path as `shadow_cache=off primary_step_max=1` with the default shadow_step, once, for its
time; and the exact path converged in its shadow rays (shadow_step 0.5: the default's 3 voxels
make exp(-σ·depth) of a jittered depth estimate a little too bright), twice. It reports
  - the render time of the defaults (caches already built) against the exact path's, as a ratio,
  - the caches' build time and size,
  - the bias of the defaults against the converged exact path: mean ratio - 1, and the relative
    RMSE inside the volume (alpha > 0.05) with both renders' own noise removed
    (E|c - e|^2 = bias^2 + var(c) + var(e); each variance from the two seeds' halves).
Then the demo scene (examples/scenes/cloud.json: 960x540, 4 samples, beauty with MS) render only,
cached / exact. Figures are ratios within one run; the machine is shared.

Usage: .venv/bin/python bench/shadow_cache.py [--scale 1.5] [--samples 4] [--scenes cloud,plume]
       [--set shadow_cache_resolution=128 ...]
"""
from __future__ import annotations

import argparse
import logging
import re
import sys
import time
from pathlib import Path

import numpy as np

import lightgraph as lg

sys.path.insert(0, str(Path(__file__).resolve().parent / "trade"))
import held_out  # noqa: E402
import scenes  # noqa: E402


# The exact path: shadow rays marched at every step, fixed camera steps of primary_step.
EXACT = {"shadow_cache": "off", "primary_step_max": 1.0}


def timed(function):
    start = time.perf_counter()
    out = function()
    return out, time.perf_counter() - start


def halves(scene, camera, size, samples, ctx, **params):
    """Two renders of the single and beauty AOVs with independent seeds, and the seconds of each."""
    w, h = size
    out, seconds = [], []
    for seed in (11, 12):
        image, s = timed(lambda: lg.render(scene, camera, w, h, aovs=("beauty", "single"), context=ctx,
                                           samples=samples, seed=seed, **params))
        out.append(image)
        seconds.append(s)
    return out, seconds


def compare(cached, exact):
    """Bias of the cached single scattering against the exact, net of both renders' noise."""
    c = [x["single"].astype(np.float64) for x in cached]
    e = [x["single"].astype(np.float64) for x in exact]
    cm, em = 0.5 * (c[0] + c[1]), 0.5 * (e[0] + e[1])
    var = 0.25 * (c[0] - c[1]) ** 2 + 0.25 * (e[0] - e[1]) ** 2
    inside = exact[0]["beauty"][..., 3] > 0.05
    net = ((cm - em) ** 2 - var)[inside]
    return {"mean": float(cm.mean() / max(em.mean(), 1e-30) - 1),
            "rmse_inside": float(np.sqrt(max(net.mean(), 0.0)) / max(em[inside].mean(), 1e-30)),
            "noise_inside": float(np.sqrt(var[inside].mean()) / max(em[inside].mean(), 1e-30))}


class BuildLog(logging.Handler):
    """Collects the library's 'light caches: ...' log line."""

    def __init__(self):
        super().__init__()
        self.seconds, self.megabytes = 0.0, 0.0

    def emit(self, record):
        m = re.search(r"light caches: .*?([0-9.]+) MB, built in ([0-9.]+) s", record.getMessage())
        if m:
            self.megabytes, self.seconds = float(m.group(1)), float(m.group(2))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scale", type=float, default=1.5)
    parser.add_argument("--samples", type=int, default=4)
    parser.add_argument("--scenes", default="")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE")
    parser.add_argument("--no-demo", action="store_true")
    parser.add_argument("--demo-only", action="store_true")
    args = parser.parse_args()
    settings = held_out.parse_sets(args.set)

    ctx = lg.Context()
    log = BuildLog()
    logger = logging.getLogger("lightgraph.bench")
    logger.addHandler(log)
    logger.setLevel(logging.INFO)
    ctx.set_log(lambda level, message: logger.info(message), logging.INFO)

    cases = held_out.cases(args.scale)
    names = [] if args.demo_only else [n for n in args.scenes.split(",") if n] or list(cases)
    print(f"{'scene':10} {'size':>8} {'exact s':>8} {'cached s':>8} {'speedup':>8} {'build s':>8} {'MB':>6} "
          f"{'mean':>8} {'rmse in':>8} {'noise':>7}")
    for name in names:
        case = cases[name]
        scene, camera = case.build(ctx)
        w, h = case.size
        _, exact_s = timed(lambda: lg.render(scene, camera, w, h, aovs=("beauty", "single"), context=ctx,
                                             samples=args.samples, seed=11, **EXACT))
        exact, _ = halves(scene, camera, case.size, args.samples, ctx, **EXACT, shadow_step=0.5)
        log.seconds = log.megabytes = 0.0
        cached, cached_s = halves(scene, camera, case.size, args.samples, ctx, **settings)
        r = compare(cached, exact)
        # The first cached render built the caches; the second found them.
        print(f"{name:10} {case.size[0]:>4}x{case.size[1]:<3} {exact_s:8.2f} {cached_s[1]:8.2f} "
              f"{exact_s / cached_s[1]:7.1f}x {log.seconds:8.3f} {log.megabytes:6.1f} "
              f"{100 * r['mean']:+7.2f}% {100 * r['rmse_inside']:7.2f}% {100 * r['noise_inside']:6.2f}%", flush=True)

    if args.no_demo:
        return
    # The demo scene as `lightgraph demo` renders it: 960x540, 4 samples, beauty with MS.
    study = scenes.studies()["cloud"]
    scene, camera = study.build(ctx)
    graph = lg.Graph(scene, iterations=25, context=ctx)
    msg = lg.Msg.bake(graph, context=ctx)
    seconds = {}
    for mode, params in (("off", EXACT), ("on", settings), ("on", settings)):
        _, s = timed(lambda: lg.render(scene, camera, 960, 540, msg=msg, context=ctx, samples=4, **params))
        seconds[mode] = s  # "on" twice: the second finds the caches built
    print(f"demo 960x540 4 spp, render only: exact {seconds['off']:.2f} s, cached {seconds['on']:.2f} s "
          f"({seconds['off'] / seconds['on']:.1f}x); cache build {log.seconds:.3f} s, {log.megabytes:.1f} MB")


if __name__ == "__main__":
    main()
