"""A LightGraph scene as a Mitsuba 3 scene: the unbiased reference our renderer is measured against.

    from lightgraph import mitsuba as lgmi
    image = lgmi.render(scene, camera, 160, 90, spp=256, max_depth=-1)   # full multiple scattering

The mapping (docs/reference.md has the derivation and what was measured to pin it down):
- medium: `heterogeneous`, σ_t = `scale` × a `gridvolume` of clamp(ρ · density_scale, 0,
  density_max) over the density grid's own index lattice (one voxel of zero padding, so the
  trilinear falloff at the border matches ours), `scale` = absorption + scattering, `albedo` =
  volume_color · scattering / (absorption + scattering), phase `isotropic`, `hg` or a `blendphase`
  of two `hg` (anisotropy, anisotropy_back, anisotropy_back_weight), inside a null-BSDF cube
  spanning the padded cells' edges. `mi.VolumeGrid` takes (Z, Y, X, C) arrays and puts texel i
  at local (i + 0.5)/n: the grid's to_world is index_to_world · translate(min − 1/2) · scale(n).
- lights: distant → `directional` (irradiance), point → `point` (intensity), environment
  without a map → `constant` (radiance); colour × intensity in linear RGB.
- camera: `perspective` with a horizontal field of view, box pixel filter (our uniform jitter).
- integrator: `volpath`; max_depth 2 = single scattering, -1 = all orders; emitters hidden from
  camera rays (our images have no background).
Not representable, and refused: shadow_density_scale ≠ 1 (not physical), emission (Mitsuba's
heterogeneous medium has no volume emission), environment maps (their orientation convention
is not verified here), scatter tint of the single-scattering term (none exists).
Needs the `mitsuba` package (PyPI); uses the `scalar_rgb` variant.
"""
from __future__ import annotations

import math
from typing import Any, Dict, Optional

import numpy as np

from .errors import UnsupportedError
from .params import REGISTRY
from .scene import Camera, Scene

VARIANT = "scalar_rgb"


def _mitsuba():
    import mitsuba as mi

    if mi.variant() != VARIANT:
        mi.set_variant(VARIANT)
    return mi


def _value(scope: str, given: Dict[str, Any], name: str) -> Any:
    return given[name] if name in given else REGISTRY[scope][name].default


def _vec(value: Any) -> np.ndarray:
    return np.array([float(v) for v in value], dtype=np.float64)


def medium_grid(scene: Scene) -> Dict[str, Any]:
    """The scaled density of the scene on its index lattice, padded by one voxel of zeros:
    {"density": (nx, ny, nz) array [x, y, z], "to_world": 4x4 of the grid's unit cube}."""
    shading = scene.shading
    if float(_value("shading", shading, "shadow_density_scale")) != 1.0:
        raise UnsupportedError("shadow_density_scale != 1 is not physical: the path tracer has no equivalent")
    lo, dims, index_to_world = scene.volume.index_box()
    if min(dims) <= 0:
        raise UnsupportedError("the volume is empty")
    padded_min = tuple(v - 1 for v in lo)
    padded_dims = tuple(d + 2 for d in dims)
    raw = scene.volume.to_dense("density", padded_min, padded_dims)
    scale = float(_value("shading", shading, "density_scale"))
    limit = float(_value("shading", shading, "density_max"))
    density = np.clip(raw * scale, 0.0, limit).astype(np.float32)
    # Local [0, 1]^3 of the grid -> index space: index = min - 1/2 + u * n.
    local_to_index = np.diag([*padded_dims, 1.0]).astype(np.float64)
    local_to_index[:3, 3] = np.array(padded_min, dtype=np.float64) - 0.5
    return {"density": density, "to_world": index_to_world @ local_to_index}


def _light(mi, light) -> Dict[str, Any]:
    params = light.params
    rgb = _vec(_value("light", params, "color")) * float(_value("light", params, "intensity"))
    spectrum = {"type": "rgb", "value": rgb.tolist()}
    if light.type == "distant":
        return {"type": "directional", "direction": _vec(_value("light", params, "direction")).tolist(),
                "irradiance": spectrum}
    if light.type == "point":
        return {"type": "point", "position": _vec(_value("light", params, "position")).tolist(),
                "intensity": spectrum}
    if light.type == "environment":
        if _value("light", params, "map"):
            raise UnsupportedError("environment maps are not converted (only constant environments)")
        return {"type": "constant", "radiance": spectrum}
    raise UnsupportedError(f"light type '{light.type}'")


def _camera(mi, camera: Camera, width: int, height: int, spp: int, seed: int) -> Dict[str, Any]:
    params = camera.params
    eye = _vec(_value("camera", params, "position"))
    if "look_at" in params:
        target, up = _vec(params["look_at"]), _vec(_value("camera", params, "up"))
    else:
        rx, ry, rz = (math.radians(a) for a in _value("camera", params, "rotation"))
        cx, sx, cy, sy, cz, sz = math.cos(rx), math.sin(rx), math.cos(ry), math.sin(ry), math.cos(rz), math.sin(rz)
        rot_x = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
        rot_y = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
        rot_z = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
        rotation = rot_z @ rot_y @ rot_x  # X first, then Y, then Z, as lightgraph's camera
        target, up = eye + rotation @ np.array([0.0, 0.0, -1.0]), rotation @ np.array([0.0, 1.0, 0.0])
    if "fov" in params:
        fov = float(params["fov"])
    else:
        sensor = float(_value("camera", params, "sensor_width"))
        fov = math.degrees(2 * math.atan(sensor / (2 * float(_value("camera", params, "focal_length")))))
    return {
        "type": "perspective",
        "fov": fov,
        "fov_axis": "x",
        "to_world": mi.ScalarTransform4f().look_at(origin=eye.tolist(), target=target.tolist(), up=up.tolist()),
        "film": {"type": "hdrfilm", "width": width, "height": height, "pixel_format": "rgb",
                 "rfilter": {"type": "box"}},
        "sampler": {"type": "independent", "sample_count": spp, "seed": seed},
    }


def scene_dict(scene: Scene, camera: Camera, width: int, height: int, *, spp: int = 64, max_depth: int = -1,
               seed: int = 0) -> Dict[str, Any]:
    """The Mitsuba scene dictionary of a LightGraph scene and camera."""
    mi = _mitsuba()
    shading = scene.shading
    if float(_value("shading", shading, "emission_scale")) > 0 and scene.volume.has_emission:
        raise UnsupportedError("volume emission has no Mitsuba equivalent (render with emission_scale=0)")
    absorption = _vec(_value("shading", shading, "absorption"))
    scattering = _vec(_value("shading", shading, "scattering"))
    extinction = absorption + scattering
    albedo = np.where(extinction > 0, _vec(_value("shading", shading, "volume_color")) * scattering /
                      np.where(extinction > 0, extinction, 1.0), 0.0)
    grid = medium_grid(scene)
    density = np.ascontiguousarray(np.transpose(grid["density"], (2, 1, 0)))  # [x,y,z] -> (Z, Y, X)
    grey = bool(np.all(extinction == extinction[0]))
    if grey:
        sigma_t = mi.VolumeGrid(density[..., None])
        scale = float(extinction[0])
    else:
        sigma_t = mi.VolumeGrid(np.ascontiguousarray(density[..., None] * extinction.astype(np.float32)))
        scale = 1.0
    to_world = mi.ScalarTransform4f(grid["to_world"].tolist())
    medium = {
        "type": "heterogeneous",
        "sigma_t": {"type": "gridvolume", "grid": sigma_t, "to_world": to_world, "filter_type": "trilinear"},
        "albedo": {"type": "constvolume", "value": {"type": "rgb", "value": albedo.tolist()}},
        "scale": scale,
        "phase": _phase(shading),
    }
    cube_to_world = mi.ScalarTransform4f((grid["to_world"] @ np.array(
        [[0.5, 0, 0, 0.5], [0, 0.5, 0, 0.5], [0, 0, 0.5, 0.5], [0, 0, 0, 1]])).tolist())
    result: Dict[str, Any] = {
        "type": "scene",
        "integrator": {"type": "volpath", "max_depth": max_depth, "hide_emitters": True},
        "sensor": _camera(mi, camera, width, height, spp, seed),
        "volume": {"type": "cube", "to_world": cube_to_world, "bsdf": {"type": "null"}, "interior": medium},
    }
    for index, light in enumerate(scene.lights):
        result[f"light_{index}"] = _light(mi, light)
    return result


def _phase(shading: Dict[str, Any]) -> Dict[str, Any]:
    """Our phase as Mitsuba's: `isotropic`, `hg` (the same convention, g > 0 forward), or a
    `blendphase` of two `hg` lobes whose weight is the second lobe's, as anisotropy_back_weight."""
    forward = float(_value("shading", shading, "anisotropy"))
    back = float(_value("shading", shading, "anisotropy_back"))
    weight = float(_value("shading", shading, "anisotropy_back_weight"))
    lobes = [(1 - weight, forward), (weight, back)]
    lobes = [(w, g) for w, g in lobes if w > 0]
    if all(g == 0 for _, g in lobes):
        return {"type": "isotropic"}
    if len(lobes) == 1:
        return {"type": "hg", "g": lobes[0][1]}
    return {"type": "blendphase", "weight": weight, "phase_0": {"type": "hg", "g": forward},
            "phase_1": {"type": "hg", "g": back}}


def render(scene: Scene, camera: Camera, width: int, height: int, *, spp: int = 64, max_depth: int = -1,
           seed: int = 0, threads: Optional[int] = None) -> np.ndarray:
    """Path-traces the scene with Mitsuba: (height, width, 3) float32 linear RGB, row 0 at the top."""
    mi = _mitsuba()
    if threads is not None:
        import drjit as dr

        dr.set_thread_count(threads)
    loaded = mi.load_dict(scene_dict(scene, camera, width, height, spp=spp, max_depth=max_depth, seed=seed))
    return np.array(mi.render(loaded, spp=spp, seed=seed), dtype=np.float32)[..., :3]
