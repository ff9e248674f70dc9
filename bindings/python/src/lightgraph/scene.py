"""Volumes, lights, scenes and cameras: immutable once made, shareable by any number of threads."""
from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, List, Optional, Sequence, Tuple, Union

import numpy as np

from ._ffi import ffi, lib
from ._buffers import float_pointer
from ._handle import Handle
from .context import Context, resolve
from .errors import InvalidArgumentError, check
from .params import lg_params

PathLike = Union[str, "os.PathLike[str]"]
Vec3 = Tuple[float, float, float]


def _bounds(function: Any, handle: Any) -> Tuple[Vec3, Vec3]:
    lo, hi = ffi.new("double[3]"), ffi.new("double[3]")
    check(function(handle, lo, hi))
    return (lo[0], lo[1], lo[2]), (hi[0], hi[1], hi[2])


def _dense(array: Any, what: str) -> np.ndarray:
    """A float32 array indexed [x, y, z], laid out x-fastest (Fortran order) as the C API reads
    it; a view when the caller's array already is, else one copy."""
    data = np.asarray(array)
    if data.ndim != 3:
        raise InvalidArgumentError(f"{what} must be a 3-D array indexed [x, y, z], got shape {data.shape}")
    return np.asfortranarray(data, dtype=np.float32)


class Volume(Handle):
    """A density volume (with an optional emission grid). Make one with Volume.open,
    Volume.from_dense or Volume.procedural."""

    def __init__(self, pointer: Any):
        super().__init__(pointer, lib.lg_volume_release)

    @classmethod
    def open(cls, path: PathLike, *, context: Optional[Context] = None, **params: Any) -> "Volume":
        """Opens an OpenVDB file. Parameters (scope "volume"): density_grid, emission_grid."""
        ctx = resolve(context)
        out = ffi.new("lg_volume**")
        with lg_params("volume", params) as p:
            ctx.call(lib.lg_volume_open, ctx.cdata, os.fsencode(path), p, out)
        volume = cls(out[0])
        volume.source = ("open", os.fspath(path), dict(params))
        return volume

    @classmethod
    def from_dense(cls, density: Any, voxel_size: float, origin: Sequence[float] = (0.0, 0.0, 0.0), *,
                   emission: Any = None, context: Optional[Context] = None) -> "Volume":
        """A volume from a dense array indexed density[x, y, z]; voxel (i, j, k) is centred at
        origin + voxel_size * (i, j, k). `emission` (same shape) drives the temperature ramp.
        Values are copied; zeros are background; NaN or infinite values are refused."""
        ctx = resolve(context)
        grid = _dense(density, "density")
        nx, ny, nz = grid.shape
        glow = None
        if emission is not None:
            glow = _dense(emission, "emission")
            if glow.shape != grid.shape:
                raise InvalidArgumentError(f"emission has shape {glow.shape}, density {grid.shape}")
        out = ffi.new("lg_volume**")
        origin3 = ffi.new("double[3]", [float(v) for v in origin])
        glow_p = float_pointer(glow) if glow is not None else ffi.NULL
        ctx.call(lib.lg_volume_create_dense, ctx.cdata, float_pointer(grid), glow_p,
                 nx, ny, nz, float(voxel_size), origin3, out)
        volume = cls(out[0])
        volume.source = ("dense", grid, float(voxel_size), tuple(float(v) for v in origin), glow)
        return volume

    @classmethod
    def procedural(cls, kind: str = "cloud", *, context: Optional[Context] = None, **params: Any) -> "Volume":
        """A built-in procedural volume ("cloud"). Parameters (scope "procedural"): resolution, seed."""
        ctx = resolve(context)
        out = ffi.new("lg_volume**")
        with lg_params("procedural", params) as p:
            ctx.call(lib.lg_volume_create_procedural, ctx.cdata, kind.encode(), p, out)
        volume = cls(out[0])
        volume.source = ("procedural", kind, dict(params))
        return volume

    def __reduce__(self):
        """Pickles as how it was made (a file path, procedural parameters or the dense arrays), so
        that worker processes (lightgraph.farm) rebuild it; files must be on shared storage."""
        return (_rebuild_volume, (self.source,))

    def write(self, path: PathLike) -> None:
        """Writes the grids to an OpenVDB file that Volume.open reads back."""
        check(lib.lg_volume_write(self.cdata, os.fsencode(path)))

    @property
    def bounds(self) -> Tuple[Vec3, Vec3]:
        """World-space (min, max) of the active density voxel centres."""
        return _bounds(lib.lg_volume_bounds, self.cdata)

    @property
    def voxel_size(self) -> float:
        out = ffi.new("double*")
        check(lib.lg_volume_voxel_size(self.cdata, out))
        return out[0]

    @property
    def active_voxels(self) -> int:
        out = ffi.new("uint64_t*")
        check(lib.lg_volume_active_voxels(self.cdata, out))
        return int(out[0])

    def index_box(self) -> Tuple[Tuple[int, int, int], Tuple[int, int, int], np.ndarray]:
        """(index_min, dims, index_to_world): the box of the active density voxels on the grid's
        index lattice and the 4x4 affine map from index space (voxel centres at integers) to world."""
        lo, dims, matrix = ffi.new("int32_t[3]"), ffi.new("int32_t[3]"), ffi.new("double[16]")
        check(lib.lg_volume_index_box(self.cdata, lo, dims, matrix))
        return (lo[0], lo[1], lo[2]), (dims[0], dims[1], dims[2]), np.array(list(matrix)).reshape(4, 4)

    def to_dense(self, grid: str = "density", index_min: Optional[Sequence[int]] = None,
                 dims: Optional[Sequence[int]] = None) -> np.ndarray:
        """Raw values of "density" or "emission" (at the density voxel centres) over an index box
        (default: the active density box) as an array indexed [x, y, z]."""
        box_min, box_dims, _ = self.index_box()
        lo = tuple(index_min) if index_min is not None else box_min
        size = tuple(dims) if dims is not None else box_dims
        if len(lo) != 3 or len(size) != 3:
            raise InvalidArgumentError("index_min and dims take three integers")
        if min(size) <= 0:
            raise InvalidArgumentError(f"dims {size} must be positive (an empty volume has no box)")
        out = np.empty(size, dtype=np.float32, order="F")  # x fastest, as the library writes
        check(lib.lg_volume_copy_dense(self.cdata, grid.encode(), ffi.new("int32_t[3]", lo),
                                       ffi.new("int32_t[3]", size), float_pointer(out), out.size))
        return out

    @property
    def has_emission(self) -> bool:
        out = ffi.new("int32_t*")
        check(lib.lg_volume_has_emission(self.cdata, out))
        return bool(out[0])


def _rebuild_volume(source) -> Volume:
    if source[0] == "open":
        return Volume.open(source[1], **source[2])
    if source[0] == "procedural":
        return Volume.procedural(source[1], **source[2])
    _, grid, voxel_size, origin, glow = source
    return Volume.from_dense(grid, voxel_size, origin, emission=glow)


@dataclass(frozen=True)
class GridInfo:
    """One grid of a VDB file, as inspect_vdb reports it."""
    name: str
    value_type: str
    active_voxels: int
    voxel_size: float
    bounds: Tuple[Vec3, Vec3]
    value_range: Tuple[float, float]


def inspect_vdb(path: PathLike, *, context: Optional[Context] = None) -> List[GridInfo]:
    """The grids of an OpenVDB file, without opening a volume."""
    ctx = resolve(context)
    out = ffi.new("lg_vdb_info**")
    ctx.call(lib.lg_vdb_inspect, ctx.cdata, os.fsencode(path), out)
    info = ffi.gc(out[0], lib.lg_vdb_info_release)
    count = ffi.new("size_t*")
    check(lib.lg_vdb_info_grid_count(info, count))
    name, kind = ffi.new("const char**"), ffi.new("const char**")
    active, voxel, vmin, vmax = ffi.new("uint64_t*"), ffi.new("double*"), ffi.new("double*"), ffi.new("double*")
    lo, hi = ffi.new("double[3]"), ffi.new("double[3]")
    grids = []
    for index in range(count[0]):
        check(lib.lg_vdb_info_grid(info, index, name, kind, active, voxel, lo, hi, vmin, vmax))
        grids.append(GridInfo(ffi.string(name[0]).decode(), ffi.string(kind[0]).decode(), int(active[0]),
                              voxel[0], ((lo[0], lo[1], lo[2]), (hi[0], hi[1], hi[2])), (vmin[0], vmax[0])))
    return grids


class Light(Handle):
    """A light: Light("distant", direction=..., intensity=...), "point" or "environment".
    Parameters (scope "light") depend on the type; see `lightgraph.parameters("light")`."""

    def __init__(self, type: str, *, context: Optional[Context] = None, **params: Any):
        ctx = resolve(context)
        out = ffi.new("lg_light**")
        with lg_params("light", params) as p:
            ctx.call(lib.lg_light_create, ctx.cdata, type.encode(), p, out)
        super().__init__(out[0], lib.lg_light_release)
        self.type = type
        self.params = dict(params)  # as given; what converters (lightgraph.mitsuba) read

    def __reduce__(self):
        return (_rebuild_light, (self.type, self.params))


def _rebuild_light(type: str, params: dict) -> "Light":
    return Light(type, **params)


def DistantLight(**params: Any) -> Light:
    """A distant light: direction (travel), color, intensity (irradiance)."""
    return Light("distant", **params)


def PointLight(**params: Any) -> Light:
    """A point light: position, color, intensity (radiant intensity)."""
    return Light("point", **params)


def EnvironmentLight(**params: Any) -> Light:
    """An environment light: map (lat-long image path, "" for constant), color, intensity, rotation."""
    return Light("environment", **params)


class Scene(Handle):
    """A volume, its lights and its shading (parameters of scope "shading")."""

    def __init__(self, volume: Volume, lights: Sequence[Light] = (), *, context: Optional[Context] = None,
                 **shading: Any):
        ctx = resolve(context)
        out = ffi.new("lg_scene**")
        array = ffi.new("lg_light*[]", [light.cdata for light in lights]) if lights else ffi.NULL
        with lg_params("shading", shading) as p:
            ctx.call(lib.lg_scene_create, ctx.cdata, volume.cdata, array, len(lights), p, out)
        super().__init__(out[0], lib.lg_scene_release)
        self.volume = volume
        self.lights = tuple(lights)
        self.shading = dict(shading)

    def write_light_caches(self, path: "str | os.PathLike", *, context: Optional[Context] = None,
                           **render: Any) -> None:
        """Writes the light caches renders with these render parameters read (building them
        first if no render or bake has), so another process can read them instead of building
        its own: lg_scene_write_light_caches."""
        ctx = resolve(context)
        with lg_params("render", render) as p:
            ctx.call(lib.lg_scene_write_light_caches, ctx.cdata, self.cdata, p, os.fsencode(path))

    def read_light_caches(self, path: "str | os.PathLike", *, context: Optional[Context] = None) -> None:
        """Reads light caches written for this scene (refused, saying what differs, for another
        density grid, other lights or another shadow medium): lg_scene_read_light_caches."""
        ctx = resolve(context)
        ctx.call(lib.lg_scene_read_light_caches, ctx.cdata, self.cdata, os.fsencode(path))

    def light_caches_to_bytes(self, *, context: Optional[Context] = None, **render: Any) -> bytes:
        """The light caches as the bytes of their file (see write_light_caches)."""
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "light_caches.vdb")
            self.write_light_caches(path, context=context, **render)
            with open(path, "rb") as f:
                return f.read()

    def read_light_caches_from_bytes(self, data: bytes, *, context: Optional[Context] = None) -> None:
        """Reads light caches from the bytes of their file (see read_light_caches)."""
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "light_caches.vdb")
            with open(path, "wb") as f:
                f.write(data)
            self.read_light_caches(path, context=context)

    def __reduce__(self):
        return (_rebuild_scene, (self.volume, self.lights, self.shading))


def _rebuild_scene(volume: Volume, lights, shading: dict) -> "Scene":
    return Scene(volume, lights, **shading)


class Camera(Handle):
    """A perspective camera (parameters of scope "camera": position, look_at/up or rotation,
    focal_length/sensor_width or fov)."""

    def __init__(self, *, context: Optional[Context] = None, **params: Any):
        ctx = resolve(context)
        out = ffi.new("lg_camera**")
        with lg_params("camera", params) as p:
            ctx.call(lib.lg_camera_create, ctx.cdata, p, out)
        super().__init__(out[0], lib.lg_camera_release)
        self.params = dict(params)

    def __reduce__(self):
        return (_rebuild_camera, (self.params,))


def _rebuild_camera(params: dict) -> "Camera":
    return Camera(**params)
