"""The speed-accuracy trade of LightGraph against Mitsuba 3 path tracing, on the procedural cloud,
the Mantaflow plume, the Mantaflow fire (as smoke) and the cloud made thick (docs/trade.md has
the results and how to read them).

For each scene: a high-spp Mitsuba reference (full multiple scattering, and single scattering
only; cached in bench/out/trade/cache, outside git); Mitsuba full multiple scattering over
spp in {1, 4, 16, 64, 256}; ours over iterations λ in {1, 5, 25, 100} and points per kernel
k in {2, 5} at 4 spp, and with b traced bounces (λ 25) over spp. Our time is a whole frame from a
new scene: scene + create-graph + bake + render, the light caches included, wall clock, the same
threads. Metrics: relative RMSE over the image and inside the volume (alpha > 0.01), with the
reference's own noise removed; the ratio of mean energies; HDR-FLIP; single and multiple
scattering separately. Output: docs/trade.png, bench/out/trade/results.json and
bench/out/trade/trade-table.md (the tables of docs/trade.md's "All runs").

    .venv/bin/python bench/trade/trade.py              # defaults: ~11 minutes here with cached references
    .venv/bin/python bench/trade/trade.py --quick      # a smoke run (small images, few settings)
    .venv/bin/python bench/trade/trade.py --defaults-only --set probes=65536 --out /tmp/variant
                                                       # a variant of the defaults against the same references
"""
from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

import lightgraph as lg
from lightgraph import mitsuba as lgmi
import scenes


def flip(test: np.ndarray, reference: np.ndarray, parameters=None) -> float:
    return scenes.flip_map(test, reference, parameters)[1]


def metrics(image, ref, mask):
    return {"error": scenes.error(image, ref), "error_inside": scenes.error(image, ref, mask),
            "energy_ratio": float(image.mean() / ref["mean"].mean())}


def equal_error_time(mitsuba_runs, target_error, measure=lambda r: r["full"]["error"]):
    """Seconds Mitsuba needs for `target_error` by `measure` (log-log interpolation of its runs;
    beyond the last run, error ∝ time^-1/2)."""
    points = sorted((r["seconds"], measure(r)) for r in mitsuba_runs if measure(r) > 0)
    if not points or not target_error > 0:  # an error below the reference's noise reads 0: no time to match
        return math.nan
    for (t0, e0), (t1, e1) in zip(points, points[1:]):
        if e1 <= target_error <= e0 and e0 > e1:
            f = math.log(e0 / target_error) / math.log(e0 / e1)
            return math.exp(math.log(t0) + f * math.log(t1 / t0))
    t_last, e_last = points[-1]
    if target_error < e_last:
        return t_last * (e_last / target_error) ** 2
    return points[0][0]  # our error is above Mitsuba's cheapest run


# Frames shorter than this are timed `--repeat` times and the median run kept: a hiccup of the
# shared machine of ~0.4 s is a quarter of one of our b = 0 frames and nothing to a 256-spp
# path-traced one (on 2026-12-24 the plume's λ = 25, k = 2, b = 0 frame took 1.98 s in one run,
# the same graph and bake with a costlier b = 1 render 1.50 s). Both renderers alike; the
# outputs are deterministic, so only the time differs between the repetitions.
REPEAT_BELOW_SECONDS = 5.0


def timed(frame, repeat):
    """frame() -> (output, seconds), run once, and `repeat` times in all when it took under
    REPEAT_BELOW_SECONDS: the output and seconds of the median run."""
    runs = [frame()]
    if runs[0][1] < REPEAT_BELOW_SECONDS:
        runs += [frame() for _ in range(repeat - 1)]
    runs.sort(key=lambda run: run[1])
    return runs[len(runs) // 2]


def run_scene(ctx, study, args, cache):
    scene, camera = study.build(ctx)
    w, h = study.size
    print(f"== {study.name} {w}x{h}", flush=True)
    ref_spp = args.ref_spp or study.reference_spp
    full = scenes.reference(study, scene, camera, ref_spp, -1, cache)
    single = scenes.reference(study, scene, camera, ref_spp // 2, 2, cache)
    ms_ref = {"mean": full["mean"] - single["mean"], "variance": full["variance"] + single["variance"]}
    alpha = lg.render(scene, camera, w, h, aovs=("beauty",), samples=4, context=ctx)["beauty"][..., 3]
    mask = np.broadcast_to((alpha > 0.01)[..., None], full["mean"].shape)
    # HDR-FLIP twice: with its automatic exposure range, and with that range's upper end from the
    # object's median luminance (scenes.flip_object_exposures: on a black background the automatic
    # one runs to +24 stops).
    exposures, automatic = scenes.flip_object_exposures(full["mean"], alpha > 0.01)

    def flips(image):
        return {"flip": flip(image, full["mean"]), "flip_object": flip(image, full["mean"], exposures)}
    result = {"scene": study.name, "size": [w, h], "ref_spp": ref_spp,
              "reference_seconds": float(full["seconds"]),
              "reference_noise": scenes.noise_floor(full), "reference_noise_inside": scenes.noise_floor(full, mask),
              "ms_fraction": float(ms_ref["mean"].mean() / full["mean"].mean()),
              "flip_exposures": exposures, "flip_automatic_stop": automatic["stopExposure"], "mitsuba": [], "ours": []}

    for spp in args.spp:
        def mitsuba_frame():
            start = time.perf_counter()
            image = lgmi.render(scene, camera, w, h, spp=spp, max_depth=-1, seed=7)
            return image, time.perf_counter() - start
        image, seconds = timed(mitsuba_frame, args.repeat)
        run = {"spp": spp, "seconds": seconds, "full": metrics(image, full, mask),
               "multiple": metrics(image - single["mean"], ms_ref, mask), **flips(image)}
        result["mitsuba"].append(run)
        print(f"  mitsuba spp {spp:4d}: {seconds:7.2f} s  error {run['full']['error']:.4f} "
              f"(inside {run['full']['error_inside']:.4f})  FLIP {run['flip']:.4f} (object exposures "
              f"{run['flip_object']:.4f})", flush=True)

    def ours(iterations, k, bounces, samples):
        # Every run is a whole frame from a new scene: its light caches (built by the first call
        # that needs them) are counted, as in a render of one frame, not reused from an earlier run.
        def frame_stages():
            start = time.perf_counter()
            frame = lg.Scene(scene.volume, scene.lights, context=ctx, **scene.shading)
            graph = lg.Graph(frame, iterations=iterations, context=ctx, **args.graph_settings)
            graph_seconds = time.perf_counter() - start
            start = time.perf_counter()
            msg = lg.Msg.bake(graph, points_per_kernel=k, context=ctx, **args.msg_settings)
            bake_seconds = time.perf_counter() - start
            start = time.perf_counter()
            images = lg.render(frame, camera, w, h, aovs=("beauty", "single", "multiple"), msg=msg,
                               samples=samples, ms_bounces=bounces, context=ctx)
            stages = (graph_seconds, bake_seconds, time.perf_counter() - start)
            return (msg, images, stages), sum(stages)
        (msg, images, stages), seconds = timed(frame_stages, args.repeat)
        graph_seconds, bake_seconds, render_seconds = stages
        beauty = images["beauty"][..., :3]
        run = {"iterations": iterations, "points_per_kernel": k, "ms_bounces": bounces, "samples": samples,
               "seconds": seconds, "graph_seconds": graph_seconds, "bake_seconds": bake_seconds,
               "render_seconds": render_seconds, "full": metrics(beauty, full, mask),
               "single": metrics(images["single"], single, mask),
               "multiple": metrics(images["multiple"], ms_ref, mask), **flips(beauty),
               "estimated_error": msg.quality("estimated_error"), "probe_seconds": msg.quality("seconds")}
        run["equal_error_speedup"] = equal_error_time(result["mitsuba"], run["full"]["error"]) / seconds
        run["equal_error_speedup_inside"] = equal_error_time(
            result["mitsuba"], run["full"]["error_inside"], lambda r: r["full"]["error_inside"]) / seconds
        run["equal_flip_speedup"] = equal_error_time(result["mitsuba"], run["flip"], lambda r: r["flip"]) / seconds
        run["equal_flip_object_speedup"] = equal_error_time(
            result["mitsuba"], run["flip_object"], lambda r: r["flip_object"]) / seconds
        result["ours"].append(run)
        print(f"  ours λ {iterations:4d} k {k} b {bounces} spp {samples:3d}: {seconds:7.2f} s  error "
              f"{run['full']['error']:.4f} (inside {run['full']['error_inside']:.4f}; MS inside "
              f"{run['multiple']['error_inside']:.4f}, MS energy x{run['multiple']['energy_ratio']:.3f})  FLIP "
              f"{run['flip']:.4f}  speedup {run['equal_error_speedup']:.2f} (inside "
              f"{run['equal_error_speedup_inside']:.2f}, FLIP {run['equal_flip_speedup']:.2f}, object exposures "
              f"{run['equal_flip_object_speedup']:.2f})", flush=True)

    for iterations in args.iterations:
        for k in args.kernel_points:
            ours(iterations, k, 0, args.samples)
        if iterations == args.bounce_iterations:
            for bounces, samples in args.bounce_runs:
                ours(iterations, args.kernel_points[0], bounces, samples)
    return result


def plot(results, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(results), figsize=(5 * len(results), 4.2), squeeze=False)
    for ax, result in zip(axes[0], results):
        m = result["mitsuba"]
        ax.loglog([r["seconds"] for r in m], [r["full"]["error"] for r in m], "o-", color="black",
                  label="Mitsuba volpath (spp 1…256)")
        for r in m:
            ax.annotate(str(r["spp"]), (r["seconds"], r["full"]["error"]), fontsize=7, xytext=(3, 3),
                        textcoords="offset points")
        grid_runs = [r for r in result["ours"] if r.get("ms_bounces", 0) == 0]
        for k, marker in zip(sorted({r["points_per_kernel"] for r in grid_runs}), "s^Dv"):
            runs = [r for r in grid_runs if r["points_per_kernel"] == k]
            ax.loglog([r["seconds"] for r in runs], [max(r["full"]["error"], 1e-4) for r in runs], marker + "--",
                      label=f"LightGraph b=0, k={k} (λ {runs[0]['iterations']}…{runs[-1]['iterations']})")
        for b, marker in zip(sorted({r["ms_bounces"] for r in result["ours"] if r.get("ms_bounces", 0) > 0}), "os"):
            runs = sorted((r for r in result["ours"] if r.get("ms_bounces", 0) == b), key=lambda r: r["seconds"])
            ax.loglog([r["seconds"] for r in runs], [max(r["full"]["error"], 1e-4) for r in runs], marker + "-",
                      label=f"LightGraph b={b}, λ {runs[0]['iterations']} (spp {runs[0]['samples']}…{runs[-1]['samples']})")
        ax.axhline(result["reference_noise"], color="grey", lw=0.8, ls=":", label="reference noise (removed)")
        ax.set_title(f"{result['scene']} {result['size'][0]}×{result['size'][1]}")
        ax.set_xlabel("seconds (2 threads)")
        ax.set_ylabel("relative RMSE of the full image")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def exposure_note(result) -> str:
    e = result.get("flip_exposures")
    if not e:
        return ""
    return (f"; HDR-FLIP's object exposures {e['startExposure']:+.1f} to {e['stopExposure']:+.1f} stops, "
            f"its automatic ones to {result.get('flip_automatic_stop', float('nan')):+.1f}")


def table(results, args):
    lines = [f"Generated by `bench/trade/trade.py` ({'quick' if args.quick else 'default'} settings) with "
             f"liblightgraph {lg.__version__}; plot: `docs/trade.png`. Errors are relative RMSE against the "
             "Mitsuba reference with its own noise removed; `inside` is over pixels with alpha > 0.01.", ""]
    for result in results:
        lines += [f"### {result['scene']} ({result['size'][0]}×{result['size'][1]}, reference {result['ref_spp']} spp "
                  f"in {result['reference_seconds']:.0f} s, its noise {result['reference_noise']:.3f}; multiple "
                  f"scattering is {100 * result['ms_fraction']:.0f}% of the energy{exposure_note(result)})", "",
                  "| renderer | setting | seconds | error | inside | energy ratio | FLIP (object exposures) | SS error | MS error (inside) | MS energy ratio | bake's estimate | speedup: RMSE (inside) / FLIP (object exposures) |",
                  "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
        for r in result["mitsuba"]:
            lines.append(f"| Mitsuba | {r['spp']} spp | {r['seconds']:.2f} | {r['full']['error']:.4f} | "
                         f"{r['full']['error_inside']:.4f} | {r['full']['energy_ratio']:.3f} | {r['flip']:.4f} "
                         f"({r.get('flip_object', float('nan')):.4f}) | – | "
                         f"{r['multiple']['error']:.4f} ({r['multiple']['error_inside']:.4f}) | "
                         f"{r['multiple']['energy_ratio']:.3f} | – | – |")
        for r in result["ours"]:
            setting = f"λ={r['iterations']}, k={r['points_per_kernel']}"
            if r.get("ms_bounces", 0):
                setting += f", b={r['ms_bounces']}, {r['samples']} spp"
            lines.append(f"| LightGraph | {setting} | {r['seconds']:.2f} | "
                         f"{r['full']['error']:.4f} | {r['full']['error_inside']:.4f} | {r['full']['energy_ratio']:.3f} | "
                         f"{r['flip']:.4f} ({r.get('flip_object', float('nan')):.4f}) | {r['single']['error']:.4f} | "
                         f"{r['multiple']['error']:.4f} "
                         f"({r['multiple']['error_inside']:.4f}) | {r['multiple']['energy_ratio']:.3f} | "
                         f"{r.get('estimated_error', float('nan')):.3f} | {r['equal_error_speedup']:.2f} "
                         f"({r.get('equal_error_speedup_inside', float('nan')):.2f}) / "
                         f"{r.get('equal_flip_speedup', float('nan')):.2f} "
                         f"({r.get('equal_flip_object_speedup', float('nan')):.2f}) |")
        lines.append("")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="small images and few settings (a smoke test)")
    parser.add_argument("--repeat", type=int, default=3,
                        help=f"time frames under {REPEAT_BELOW_SECONDS:g} s this many times, keep the median")
    parser.add_argument("--scenes", nargs="+", default=["cloud", "plume", "fire", "thick"],
                        help="the study's scenes, or any of bench/trade/held_out.py's (e.g. cloud_g85, an "
                             "anisotropic phase) at the same scale")
    parser.add_argument("--out", type=Path, default=scenes.ROOT / "bench" / "out" / "trade")
    parser.add_argument("--cache", type=Path, default=scenes.CACHE,
                        help="where the Mitsuba references are cached (shared by every --out)")
    parser.add_argument("--docs", type=Path, default=scenes.ROOT / "docs")
    parser.add_argument("--set", nargs="*", default=[], metavar="NAME=VALUE",
                        help="graph or msg parameters for our runs (e.g. probes=65536)")
    parser.add_argument("--defaults-only", action="store_true",
                        help="of our runs only λ = 25, k = 2, b = 0 at 4 spp (comparing --set variants)")
    parser.add_argument("--replot", type=Path, metavar="RESULTS_JSON",
                        help="only redraw the plot and table from a results.json of an earlier run")
    args = parser.parse_args()
    if args.quick:
        args.iterations, args.kernel_points, args.spp, args.ref_spp, scale = [1, 5], [2], [1, 4, 16], 64, 0.25
        args.bounce_iterations, args.bounce_runs = 5, [(1, 4)]
    else:
        args.iterations, args.kernel_points, args.spp, args.ref_spp, scale = (
            [1, 5, 25, 100], [2, 5], [1, 4, 16, 64, 256], None, 1.5)
        # The convergent knob: b traced bounces ending in the MSG, over samples per pixel.
        args.bounce_iterations, args.bounce_runs = 25, [(1, 4), (1, 16), (1, 64), (1, 256), (2, 64)]
    args.samples = 4
    if args.defaults_only:
        args.iterations, args.kernel_points, args.bounce_runs = [25], [2], []
    stem = "trade-quick" if args.quick else "trade"
    # Variants and smoke runs plot beside their results, not over docs/trade.png.
    target = args.out if args.quick or args.set or args.defaults_only else args.docs
    if args.replot:
        results = json.loads(args.replot.read_text())
        plot(results, target / f"{stem}.png")
        (args.out / f"{stem}-table.md").write_text(table(results, args))
        print(f"wrote {target / (stem + '.png')} and {args.out / (stem + '-table.md')}")
        return
    ctx = lg.Context()
    all_studies = scenes.studies(scale)
    import held_out  # its scenes share the study's sizes (320x180 or 216x288 at scale 1)

    settings = held_out.parse_sets(args.set)
    unknown = set(settings) - set(lg.parameters("graph")) - set(lg.parameters("msg"))
    if unknown:
        parser.error(f"not graph or msg parameters: {', '.join(sorted(unknown))}")
    args.graph_settings = {k: v for k, v in settings.items() if k in lg.parameters("graph")}
    args.msg_settings = {k: v for k, v in settings.items() if k in lg.parameters("msg")}

    for name, case in held_out.cases(scale).items():
        all_studies.setdefault(name, scenes.Study(case.name, case.size, case.build, case.reference_spp))
    results = [run_scene(ctx, all_studies[name], args, args.cache) for name in args.scenes]
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "results.json").write_text(json.dumps(results, indent=1))
    plot(results, target / f"{stem}.png")
    (args.out / f"{stem}-table.md").write_text(table(results, args))
    print(f"wrote {target / (stem + '.png')} and {args.out / (stem + '-table.md')}")


if __name__ == "__main__":
    main()
