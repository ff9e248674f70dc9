"""The scenes of the speed-accuracy study (those of examples/scenes, emission off: Mitsuba's
heterogeneous medium has no volume emission), and the path-traced references, cached on disk."""
from __future__ import annotations

import json
import math
import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Dict, Tuple

import numpy as np

import lightgraph as lg
from lightgraph import mitsuba as lgmi

ROOT = Path(__file__).resolve().parents[2]
DATA = Path(os.environ.get("LG_TEST_DATA", ROOT.parent / "shared" / "data"))
# Where make bench-trade caches its Mitsuba references (outside git), shared by the bench scripts.
CACHE = ROOT / "bench" / "out" / "trade" / "cache"


@dataclass
class Study:
    name: str
    size: Tuple[int, int]
    build: Callable[[lg.Context], Tuple[lg.Scene, lg.Camera]]
    # Reference spp: Mitsuba's delta tracking takes steps of the global majorant, so the dense
    # Mantaflow volumes cost it 4-8x more per sample than the cloud; their references are smaller.
    reference_spp: int = 2048


def cloud(ctx):
    volume = lg.Volume.procedural("cloud", resolution=128, context=ctx)
    lights = [lg.DistantLight(direction=(0.6, -0.55, -0.45), color=(1.0, 0.9, 0.78), intensity=7.0, context=ctx),
              lg.EnvironmentLight(color=(0.35, 0.5, 0.8), intensity=0.35, samples=2, context=ctx)]
    scene = lg.Scene(volume, lights, density_scale=8.0, context=ctx)
    return scene, lg.Camera(position=(0.0, 0.35, 4.6), look_at=(0.0, 0.0, 0.0), fov=40, context=ctx)


def plume(ctx):
    volume = lg.Volume.open(DATA / "plume_f050.vdb", context=ctx)
    lights = [lg.DistantLight(direction=(-0.7, 0.4, -0.6), color=(1.0, 0.92, 0.8), intensity=6.0, context=ctx),
              lg.EnvironmentLight(color=(0.3, 0.4, 0.55), intensity=0.3, samples=2, context=ctx)]
    scene = lg.Scene(volume, lights, density_scale=20.0, context=ctx)
    return scene, lg.Camera(position=(1.0, -3.3, 1.5), look_at=(1.0, 1.0, 1.4), up=(0, 0, 1), fov=45, context=ctx)


def fire(ctx):
    volume = lg.Volume.open(DATA / "fire_f040.vdb", emission_grid="flame", context=ctx)
    lights = [lg.DistantLight(direction=(0.5, 0.6, -0.6), color=(1.0, 0.92, 0.8), intensity=4.0, context=ctx),
              lg.EnvironmentLight(color=(0.25, 0.3, 0.4), intensity=0.4, samples=2, context=ctx)]
    scene = lg.Scene(volume, lights, density_scale=15.0, emission_scale=0.0, context=ctx)
    return scene, lg.Camera(position=(1.0, -3.6, 1.5), look_at=(1.0, 1.0, 1.4), up=(0, 0, 1), fov=45, context=ctx)


def thick(ctx, albedo: float = 0.99):
    """The demo cloud made thick: density scale 32 (4x), albedo 0.99 at the default extinction."""
    volume = lg.Volume.procedural("cloud", resolution=128, context=ctx)
    lights = [lg.DistantLight(direction=(0.6, -0.55, -0.45), color=(1.0, 0.9, 0.78), intensity=7.0, context=ctx),
              lg.EnvironmentLight(color=(0.35, 0.5, 0.8), intensity=0.35, samples=2, context=ctx)]
    scene = lg.Scene(volume, lights, density_scale=32.0, scattering=(albedo * 1.6,) * 3,
                     absorption=((1 - albedo) * 1.6,) * 3, context=ctx)
    return scene, lg.Camera(position=(0.0, 0.35, 4.6), look_at=(0.0, 0.0, 0.0), fov=40, context=ctx)


def studies(scale: float = 1.0) -> Dict[str, Study]:
    """The study at `scale` × 320×180 (cloud, thick) and 216×288 (plume, fire): 1.5 gives the
    480×270 frames of docs/trade.md. Reference spp per scene: 2048, the thick cloud 1024 (Mitsuba's
    cost per sample grows with the global majorant and the path length: thick ~4x the cloud's).
    HDR-FLIP cannot remove a reference's noise, so these are higher than RMSE alone needs: against
    the plume's former 256-spp reference our b = 0 frame scored FLIP 0.078, against 2048 spp 0.065
    (docs/trade.md)."""
    def size(w, h):
        return max(8, round(w * scale)), max(8, round(h * scale))

    return {"cloud": Study("cloud", size(320, 180), cloud, 2048),
            "plume": Study("plume", size(216, 288), plume, 2048),
            "fire": Study("fire", size(216, 288), fire, 2048),
            "thick": Study("thick", size(320, 180), thick, 1024)}


def reference(study: Study, scene, camera, spp: int, max_depth: int, cache: Path) -> Dict[str, np.ndarray]:
    """A Mitsuba reference as two independent halves of spp/2 each, cached by its settings:
    {"mean", "variance" (per-pixel variance of the mean), "seconds"}."""
    w, h = study.size
    key = f"{study.name}_{w}x{h}_spp{spp}_depth{max_depth}_{lg.__version__}"
    path = cache / f"{key}.npz"
    if path.is_file():
        data = np.load(path)
        return {k: data[k] for k in data.files}
    halves, start = [], time.perf_counter()
    for seed in (1001, 1002):
        halves.append(lgmi.render(scene, camera, w, h, spp=spp // 2, max_depth=max_depth, seed=seed))
    seconds = time.perf_counter() - start
    mean = 0.5 * (halves[0] + halves[1])
    variance = 0.25 * (halves[0] - halves[1]) ** 2  # unbiased per pixel: var of the mean of two
    cache.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, mean=mean, variance=variance, seconds=np.array(seconds))
    (cache / f"{key}.json").write_text(json.dumps({"spp": spp, "max_depth": max_depth, "seconds": seconds}))
    return {"mean": mean, "variance": variance, "seconds": np.array(seconds)}


def error(image: np.ndarray, ref: Dict[str, np.ndarray], mask: np.ndarray | None = None) -> float:
    """Relative RMSE of `image` against the reference, with the reference's own noise removed
    (E|x - r|^2 = |x - truth|^2 + var(r) for x independent of r)."""
    diff2 = (image - ref["mean"]) ** 2 - ref["variance"]
    mean = ref["mean"]
    if mask is not None:
        diff2, mean = diff2[mask], mean[mask]
    return float(np.sqrt(max(diff2.mean(), 0.0)) / max(mean.mean(), 1e-30))


def flip_map(test: np.ndarray, reference: np.ndarray, parameters: Dict | None = None) -> Tuple[np.ndarray, float]:
    """HDR-FLIP's per-pixel error of `test` against `reference` (applyMagma=False: by default
    flip_evaluator returns the map colour-mapped) and its mean; `parameters` as flip_evaluator's
    (None: its automatic exposure range)."""
    import flip_evaluator

    error, mean, _ = flip_evaluator.evaluate(np.ascontiguousarray(reference, dtype=np.float32),
                                             np.ascontiguousarray(test, dtype=np.float32), "HDR", applyMagma=False,
                                             parameters=parameters or {})
    return np.asarray(error)[..., 0], float(mean)


def flip_object_exposures(reference: np.ndarray, mask: np.ndarray) -> Tuple[Dict, Dict]:
    """HDR-FLIP's exposure range by its own rule with the median luminance taken over the object's
    pixels (`mask`) instead of the whole image's. FLIP compares tone-mapped copies from
    log2(x_max / max Y) to log2(x_max / median Y) stops; with a black background the median is 0
    and the range runs to +24 stops, where the volume is white and only the faint fringe and
    background pixels (the reference's sparse noise there) still differ. Returns those parameters
    and FLIP's automatic ones."""
    import flip_evaluator

    reference = np.ascontiguousarray(reference, dtype=np.float32)
    _, _, automatic = flip_evaluator.evaluate(reference, reference, "HDR", applyMagma=False)
    luminance = reference @ np.array([0.2126, 0.7152, 0.0722], dtype=np.float32)
    x_max = automatic["startExposure"] + math.log2(float(luminance.max()))
    stop = max(x_max - math.log2(max(float(np.median(luminance[mask])), 1e-30)), automatic["startExposure"])
    return ({"startExposure": automatic["startExposure"], "stopExposure": stop,
             "numExposures": max(2, math.ceil(stop - automatic["startExposure"]))}, automatic)


def noise_floor(ref: Dict[str, np.ndarray], mask: np.ndarray | None = None) -> float:
    """The reference's own relative RMSE (what the error above has removed)."""
    var, mean = (ref["variance"], ref["mean"]) if mask is None else (ref["variance"][mask], ref["mean"][mask])
    return float(np.sqrt(var.mean()) / max(mean.mean(), 1e-30))
