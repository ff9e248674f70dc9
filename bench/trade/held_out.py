"""Multiple-scattering accuracy on the study scenes and on held-out scenes against Mitsuba 3.

For each scene: a Mitsuba reference (full, and single scattering only: max_depth 2; cached in
bench/out/trade/cache), our render at λ = 25 with the physical defaults, and the figures the
issue's targets are stated in: the MS energy ratio, the MS relative RMSE inside the volume
(alpha > 0.01) and the full image's, all with the reference's own noise removed; plus what the
bake says of itself (lg_msg_quality). Scenes:

  study     cloud, plume, fire (bench/trade/scenes.py) and thick (the demo cloud at density
            scale 32, albedo 0.99: the fourth study scene)
  held-out  cloud7 (another procedural cloud, one sun, σ_s 12, σ_a 1), plume_sun (plume, another
            sun, σ_s 10, σ_a 1), fire_sun (fire smoke, σ_s 15, σ_a 1), thick999 (albedo 0.999),
            cloud_point (a third procedural cloud under one point light), plume_sky (the plume
            under a constant sky alone)
            (on request, added later) cloud7_tinted (chromatic σ), plume_thin (σ_s 2.5, σ_a 0.5, sun
            and sky), cloud_dark (64³, albedo 0.5), fire_two_lights (a sun and a point light),
            cloud_close (a close, wide view), cloud64 / cloud256 (the study's cloud generated at
            64³ / 256³ instead of 128³: the same medium on coarser or finer voxels)
  phase     (on request) cloud_g85: the study's cloud at anisotropy 0.85; cloud_back: its sun moved
            behind it; cloud_back_g85: that at anisotropy 0.85; cloud7_g6: cloud7 at 0.6;
            plume_sun_2lobe: plume_sun with lobes 0.8 / -0.3 (weight 0.2); held out:
            cloud_point_g9, plume_sky_g8, fire_two_lights_g7, cloud_close_g85 (those scenes at
            g = 0.9 / 0.8 / 0.7 / 0.85), fire_g7_sun / fire_g7_point (fire_two_lights_g7 under
            each of its lights alone); held out later: thick_g8, cloud_dark_g85, plume_thin_g9,
            fire_sun_g8 (those scenes at g = 0.8 / 0.85 / 0.9 / 0.8)

    .venv/bin/python bench/trade/held_out.py [--scenes cloud thick ...] [--set name=value ...] [--seeds N]

With --seeds N each scene is baked and rendered with seeds 0..N-1 (from --first-seed) (graph and bake) and the row
gives the means; "±MS err" is the seeds' standard deviation of the MS error. One seed of an
anisotropic scene moves its MS error by up to ±0.06: compare builds over four seeds or more.
"""
from __future__ import annotations

import argparse
import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Dict, List

import numpy as np

import lightgraph as lg
import scenes


def cloud7(ctx):
    volume = lg.Volume.procedural("cloud", resolution=128, seed=7, context=ctx)
    lights = [lg.DistantLight(direction=(-0.3, -0.8, 0.5), intensity=5.0, context=ctx)]
    scene = lg.Scene(volume, lights, scattering=(12.0,) * 3, absorption=(1.0,) * 3, context=ctx)
    return scene, lg.Camera(position=(2.5, 0.8, 3.8), look_at=(0.0, 0.0, 0.0), fov=40, context=ctx)


def plume_sun(ctx):
    volume = lg.Volume.open(scenes.DATA / "plume_f050.vdb", context=ctx)
    lights = [lg.DistantLight(direction=(0.8, 0.3, -0.5), intensity=5.0, context=ctx)]
    scene = lg.Scene(volume, lights, scattering=(10.0,) * 3, absorption=(1.0,) * 3, context=ctx)
    return scene, lg.Camera(position=(1.0, -3.3, 1.5), look_at=(1.0, 1.0, 1.4), up=(0, 0, 1), fov=45, context=ctx)


def fire_sun(ctx):
    volume = lg.Volume.open(scenes.DATA / "fire_f040.vdb", emission_grid="flame", context=ctx)
    lights = [lg.DistantLight(direction=(-0.6, 0.5, -0.6), intensity=5.0, context=ctx)]
    scene = lg.Scene(volume, lights, scattering=(15.0,) * 3, absorption=(1.0,) * 3, emission_scale=0.0, context=ctx)
    return scene, lg.Camera(position=(1.0, -3.6, 1.5), look_at=(1.0, 1.0, 1.4), up=(0, 0, 1), fov=45, context=ctx)


def cloud_point(ctx):
    """Another procedural cloud (seed 11) lit by one point light just off its upper right flank,
    σ_s 12, σ_a 1: a light at finite distance, its 1/d² falloff across the cloud."""
    volume = lg.Volume.procedural("cloud", resolution=128, seed=11, context=ctx)
    lights = [lg.PointLight(position=(1.4, 0.9, 0.5), intensity=12.0, context=ctx)]
    scene = lg.Scene(volume, lights, scattering=(12.0,) * 3, absorption=(1.0,) * 3, context=ctx)
    return scene, lg.Camera(position=(-1.0, 0.4, 4.4), look_at=(0.0, 0.0, 0.0), fov=40, context=ctx)


def cloud7_tinted(ctx):
    """cloud7 with a chromatic medium: σ_s (12, 9, 6), σ_a (1, 1.5, 2.5) — extinction and albedo
    differ per channel (13 / 10.5 / 8.5; 0.92 / 0.86 / 0.71)."""
    scene, camera = cloud7(ctx)
    return lg.Scene(scene.volume, scene.lights, context=ctx,
                    **{**scene.shading, "scattering": (12.0, 9.0, 6.0), "absorption": (1.0, 1.5, 2.5)}), camera


def plume_sky(ctx):
    """The plume under a constant sky alone (no sun), σ_s 10, σ_a 1: light from every direction."""
    volume = lg.Volume.open(scenes.DATA / "plume_f050.vdb", context=ctx)
    lights = [lg.EnvironmentLight(color=(0.8, 0.9, 1.0), intensity=1.0, samples=2, context=ctx)]
    scene = lg.Scene(volume, lights, scattering=(10.0,) * 3, absorption=(1.0,) * 3, context=ctx)
    return scene, lg.Camera(position=(1.0, -3.3, 1.5), look_at=(1.0, 1.0, 1.4), up=(0, 0, 1), fov=45, context=ctx)


def plume_thin(ctx):
    """The plume made thin: σ_s 2.5, σ_a 0.5 (a quarter of plume_sun's optical depth), another sun and
    a sky: multiple scattering a small share of the light."""
    volume = lg.Volume.open(scenes.DATA / "plume_f050.vdb", context=ctx)
    lights = [lg.DistantLight(direction=(-0.4, 0.6, -0.7), intensity=6.0, context=ctx),
              lg.EnvironmentLight(color=(0.3, 0.4, 0.55), intensity=0.3, samples=2, context=ctx)]
    scene = lg.Scene(volume, lights, scattering=(2.5,) * 3, absorption=(0.5,) * 3, context=ctx)
    return scene, lg.Camera(position=(1.0, -3.3, 1.5), look_at=(1.0, 1.0, 1.4), up=(0, 0, 1), fov=45, context=ctx)


def cloud_dark(ctx):
    """A fourth procedural cloud (seed 13) on a coarse 64³ grid, albedo 0.5 (σ_s 6, σ_a 6), lit from
    below the camera's side: a dark, grainy medium where light dies within a few bounces."""
    volume = lg.Volume.procedural("cloud", resolution=64, seed=13, context=ctx)
    lights = [lg.DistantLight(direction=(0.2, 0.9, 0.4), intensity=8.0, context=ctx)]
    scene = lg.Scene(volume, lights, scattering=(6.0,) * 3, absorption=(6.0,) * 3, context=ctx)
    return scene, lg.Camera(position=(3.6, 1.2, -2.4), look_at=(0.0, 0.0, 0.0), fov=40, context=ctx)


def fire_two_lights(ctx):
    """The fire's smoke (σ_s 12, σ_a 2) under a sun and a point light beside it at once."""
    volume = lg.Volume.open(scenes.DATA / "fire_f040.vdb", emission_grid="flame", context=ctx)
    lights = [lg.DistantLight(direction=(0.3, -0.8, -0.5), intensity=3.0, context=ctx),
              lg.PointLight(position=(2.6, 0.3, 1.6), color=(1.0, 0.7, 0.4), intensity=10.0, context=ctx)]
    scene = lg.Scene(volume, lights, scattering=(12.0,) * 3, absorption=(2.0,) * 3, emission_scale=0.0, context=ctx)
    return scene, lg.Camera(position=(1.0, -3.6, 1.5), look_at=(1.0, 1.0, 1.4), up=(0, 0, 1), fov=45, context=ctx)


def cloud_close(ctx):
    """A fifth procedural cloud (seed 5), σ_s 12, σ_a 1, seen from just outside its surface with a
    wide lens (70°): the cloud fills the frame, its near side large in it."""
    volume = lg.Volume.procedural("cloud", resolution=128, seed=5, context=ctx)
    lights = [lg.DistantLight(direction=(-0.5, -0.7, -0.5), intensity=5.0, context=ctx),
              lg.EnvironmentLight(color=(0.35, 0.5, 0.8), intensity=0.3, samples=2, context=ctx)]
    scene = lg.Scene(volume, lights, scattering=(12.0,) * 3, absorption=(1.0,) * 3, context=ctx)
    return scene, lg.Camera(position=(0.4, 0.3, 1.15), look_at=(0.0, 0.0, 0.0), fov=70, context=ctx)


def cloud_at(resolution: int):
    """The study's cloud with its procedural volume generated at another resolution: the same
    medium per world unit, finer or coarser voxels (how the grid's resolution follows the volume's)."""
    def build(ctx):
        scene, camera = scenes.cloud(ctx)
        volume = lg.Volume.procedural("cloud", resolution=resolution, context=ctx)
        return lg.Scene(volume, scene.lights, context=ctx, **scene.shading), camera
    return build


def cloud_back(ctx, anisotropy: float = 0.0):
    """The study's cloud (volume, density, sky, camera) with its sun moved behind it, travelling
    towards the camera 30° off the view axis: where a forward-scattering phase shows the lining."""
    scene, camera = scenes.cloud(ctx)
    _, sky = scene.lights
    behind = lg.DistantLight(direction=(0.35, -0.38, 0.86), color=(1.0, 0.9, 0.78), intensity=7.0, context=ctx)
    return lg.Scene(scene.volume, [behind, sky], context=ctx, **{**scene.shading, "anisotropy": anisotropy}), camera


def cloud_anisotropic(ctx):
    """The study's cloud as it is (sun from the camera's side), with g = 0.85."""
    scene, camera = scenes.cloud(ctx)
    return lg.Scene(scene.volume, scene.lights, context=ctx, **{**scene.shading, "anisotropy": 0.85}), camera


def cloud7_g6(ctx):
    """cloud7 at anisotropy 0.6."""
    scene, camera = cloud7(ctx)
    return lg.Scene(scene.volume, scene.lights, context=ctx, **{**scene.shading, "anisotropy": 0.6}), camera


def plume_sun_two_lobe(ctx):
    """plume_sun with a two-lobe phase (0.8 forward, -0.3 backward, weight 0.2)."""
    scene, camera = plume_sun(ctx)
    shading = {**scene.shading, "anisotropy": 0.8, "anisotropy_back": -0.3, "anisotropy_back_weight": 0.2}
    return lg.Scene(scene.volume, scene.lights, context=ctx, **shading), camera


def with_phase(build, anisotropy: float):
    """A scene of `build` with a Henyey-Greenstein phase of asymmetry `anisotropy`."""
    def anisotropic(ctx):
        scene, camera = build(ctx)
        return lg.Scene(scene.volume, scene.lights, context=ctx, **{**scene.shading, "anisotropy": anisotropy}), camera
    return anisotropic


def light_alone(build, index: int):
    """A scene of `build` lit by its light `index` alone (to see what each of several lights does)."""
    def alone(ctx):
        scene, camera = build(ctx)
        return lg.Scene(scene.volume, [scene.lights[index]], context=ctx, **scene.shading), camera
    return alone


@dataclass
class Case:
    name: str
    size: tuple
    build: Callable
    reference_spp: int
    held_out: bool


def cases(scale: float) -> Dict[str, Case]:
    def size(w, h):
        return max(8, round(w * scale)), max(8, round(h * scale))

    study = scenes.studies()
    return {c.name: c for c in [
        Case("cloud", size(320, 180), study["cloud"].build, 1024, False),
        Case("plume", size(216, 288), study["plume"].build, 512, False),
        Case("fire", size(216, 288), study["fire"].build, 512, False),
        Case("thick", size(320, 180), scenes.thick, 1024, False),
        Case("cloud7", size(320, 180), cloud7, 1024, True),
        Case("plume_sun", size(216, 288), plume_sun, 512, True),
        Case("fire_sun", size(216, 288), fire_sun, 512, True),
        Case("thick999", size(320, 180), lambda ctx: scenes.thick(ctx, 0.999), 256, True),
        Case("cloud_point", size(320, 180), cloud_point, 1024, True),
        Case("plume_sky", size(216, 288), plume_sky, 512, True),
        Case("cloud7_tinted", size(320, 180), cloud7_tinted, 1024, True),
        Case("plume_thin", size(216, 288), plume_thin, 512, True),
        Case("cloud_dark", size(320, 180), cloud_dark, 1024, True),
        Case("fire_two_lights", size(216, 288), fire_two_lights, 512, True),
        Case("cloud_close", size(320, 180), cloud_close, 1024, True),
        # The study's cloud at 64^3 and 256^3 (added 2026-12-24 with the grid that follows the probes).
        Case("cloud64", size(320, 180), cloud_at(64), 1024, True),
        Case("cloud256", size(320, 180), cloud_at(256), 1024, True),
        # Anisotropic scattering (not in the default run: --scenes cloud_g85 cloud_back cloud_back_g85).
        Case("cloud_g85", size(320, 180), cloud_anisotropic, 1024, True),
        Case("cloud_back", size(320, 180), cloud_back, 1024, True),
        Case("cloud_back_g85", size(320, 180), lambda ctx: cloud_back(ctx, 0.85), 1024, True),
        Case("cloud7_g6", size(320, 180), cloud7_g6, 1024, True),
        Case("plume_sun_2lobe", size(216, 288), plume_sun_two_lobe, 512, True),
        # Anisotropic scenes never used to choose anything (added 2026-12-18 with the split lookup).
        Case("cloud_point_g9", size(320, 180), with_phase(cloud_point, 0.9), 1024, True),
        Case("plume_sky_g8", size(216, 288), with_phase(plume_sky, 0.8), 512, True),
        Case("fire_two_lights_g7", size(216, 288), with_phase(fire_two_lights, 0.7), 512, True),
        Case("cloud_close_g85", size(320, 180), with_phase(cloud_close, 0.85), 1024, True),
        # Anisotropic scenes added 2026-12-23 before the higher orders' flux kernel was measured on any.
        Case("thick_g8", size(320, 180), with_phase(scenes.thick, 0.8), 1024, True),
        Case("cloud_dark_g85", size(320, 180), with_phase(cloud_dark, 0.85), 1024, True),
        Case("plume_thin_g9", size(216, 288), with_phase(plume_thin, 0.9), 512, True),
        Case("fire_sun_g8", size(216, 288), with_phase(fire_sun, 0.8), 512, True),
        # fire_two_lights_g7 under each of its lights alone (a diagnostic of the two together).
        Case("fire_g7_sun", size(216, 288), light_alone(with_phase(fire_two_lights, 0.7), 0), 512, True),
        Case("fire_g7_point", size(216, 288), light_alone(with_phase(fire_two_lights, 0.7), 1), 512, True),
    ]}


DEFAULT_SCENES = ["cloud", "plume", "fire", "thick", "cloud7", "plume_sun", "fire_sun", "thick999", "cloud_point",
                  "plume_sky"]


def parse_sets(items: List[str]) -> Dict[str, object]:
    out = {}
    for item in items:
        name, value = item.split("=", 1)
        try:
            out[name] = int(value)
        except ValueError:
            try:
                out[name] = float(value)
            except ValueError:
                out[name] = value
    return out


def evaluate(ctx, case: Case, cache: Path, iterations: int, samples: int, settings: Dict[str, object]) -> dict:
    scene, camera = case.build(ctx)
    study = scenes.Study(case.name, case.size, case.build, case.reference_spp)
    full = scenes.reference(study, scene, camera, case.reference_spp, -1, cache)
    single = scenes.reference(study, scene, camera, case.reference_spp // 2, 2, cache)
    ms_ref = {"mean": full["mean"] - single["mean"], "variance": full["variance"] + single["variance"]}
    w, h = case.size
    graph_keys = {k: v for k, v in settings.items() if k in lg.parameters("graph")}
    msg_keys = {k: v for k, v in settings.items() if k in lg.parameters("msg")}
    shading_keys = {k: v for k, v in settings.items() if k in lg.parameters("shading")}
    render_keys = {k: v for k, v in settings.items() if k in lg.parameters("render") and k != "samples"}
    if shading_keys:
        scene = lg.Scene(scene.volume, scene.lights, context=ctx, **{**scene.shading, **shading_keys})
    start = time.perf_counter()
    graph = lg.Graph(scene, iterations=iterations, context=ctx, **graph_keys)
    graph_seconds = time.perf_counter() - start
    start = time.perf_counter()
    msg = lg.Msg.bake(graph, context=ctx, **msg_keys)
    bake_seconds = time.perf_counter() - start
    start = time.perf_counter()
    images = lg.render(scene, camera, w, h, aovs=("beauty", "single", "multiple"), msg=msg, samples=samples,
                       context=ctx, **render_keys)
    render_seconds = time.perf_counter() - start
    alpha = images["beauty"][..., 3]
    mask = np.broadcast_to((alpha > 0.01)[..., None], full["mean"].shape)
    ms = images["multiple"]
    beauty = images["beauty"][..., :3]
    quality = {f: msg.quality(f) for f in ("probes", "estimated_error", "energy_error", "graph_ratio",
                                           "graph_error", "ms_to_single", "skipped", "seconds")}
    return {"scene": case.name, "held_out": case.held_out, "size": [w, h],
            "ms_fraction": float(ms_ref["mean"].mean() / full["mean"].mean()),
            "ms_energy_ratio": float(ms.mean() / ms_ref["mean"].mean()),
            "ms_error_inside": scenes.error(ms, ms_ref, mask),
            "full_error_inside": scenes.error(beauty, full, mask),
            "ss_energy_ratio": float(images["single"].mean() / single["mean"].mean()),
            "graph_seconds": graph_seconds, "bake_seconds": bake_seconds, "render_seconds": render_seconds,
            "quality": quality, "reference_noise_inside": scenes.noise_floor(full, mask)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenes", nargs="+", default=DEFAULT_SCENES, choices=list(cases(1.0)))
    parser.add_argument("--scale", type=float, default=0.5, help="image size relative to the study's")
    parser.add_argument("--iterations", type=int, default=25)
    parser.add_argument("--samples", type=int, default=4)
    parser.add_argument("--set", nargs="*", default=[], help="graph/msg parameters name=value")
    parser.add_argument("--seeds", type=int, default=1, help="average over seeds 0..N-1 (replaces any --set seed)")
    parser.add_argument("--first-seed", type=int, default=0, help="with --seeds: start at this seed")
    parser.add_argument("--out", type=Path, default=scenes.ROOT / "bench" / "out" / "trade")
    args = parser.parse_args()
    ctx = lg.Context()
    settings = parse_sets(args.set)
    all_cases = cases(args.scale)
    results = []
    print(f"{'scene':10s} {'set':8s} {'MS share':>8s} {'MS energy':>9s} {'MS err in':>9s} {'full err in':>11s} "
          f"{'SS energy':>9s} {'est. err':>8s} {'graph x':>7s} {'graph+bake s':>12s} {'render s':>8s} {'probes s':>8s}"
          + (f" {'±MS err':>7s}" if args.seeds > 1 else ""))
    for name in args.scenes:
        runs = []
        for seed in range(args.seeds):
            seeded = {**settings, "seed": args.first_seed + seed} if args.seeds > 1 else settings
            runs.append(evaluate(ctx, all_cases[name], args.out / "cache", args.iterations, args.samples, seeded))
        results.extend(runs)
        mean = lambda f: float(np.mean([f(r) for r in runs]))  # noqa: E731
        r, q = runs[0], {k: mean(lambda r, k=k: r["quality"][k]) for k in ("estimated_error", "graph_ratio", "seconds")}
        spread = float(np.std([r["ms_error_inside"] for r in runs]))
        print(f"{name:10s} {'held-out' if r['held_out'] else 'study':8s} {r['ms_fraction']:8.2f} "
              f"{mean(lambda r: r['ms_energy_ratio']):9.3f} {mean(lambda r: r['ms_error_inside']):9.3f} "
              f"{mean(lambda r: r['full_error_inside']):11.3f} {mean(lambda r: r['ss_energy_ratio']):9.3f} "
              f"{q['estimated_error']:8.3f} {q['graph_ratio']:7.2f} "
              f"{mean(lambda r: r['graph_seconds'] + r['bake_seconds']):12.2f} {mean(lambda r: r['render_seconds']):8.2f} "
              f"{q['seconds']:8.2f}" + (f" {spread:7.3f}" if args.seeds > 1 else ""), flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "held_out.json").write_text(json.dumps({"settings": settings, "results": results}, indent=1))


if __name__ == "__main__":
    main()
