"""Multiple scattering: graphs (create-graph), MSGs (bake-MSG), the emission lookup, the cache."""
from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ._ffi import ffi, lib
from ._buffers import float_pointer
from ._handle import Handle
from .context import Context, resolve
from .errors import InvalidArgumentError, check
from .params import lg_params
from .scene import PathLike, Scene

QUANTITIES = {"raw": lib.LG_MSG_RAW, "radiance": lib.LG_MSG_RADIANCE, "emission": lib.LG_MSG_EMISSION}


@dataclass(frozen=True)
class IterationStats:
    points: int
    edges: int
    components: int
    spacing: float


class Graph(Handle):
    """The random graphs of a scene's volume with their least-occluded paths (no light).
    Parameters of scope "graph": iterations, points, seed, scatter_density_scale, ..."""

    def __init__(self, scene: Scene, *, context: Optional[Context] = None, **params: Any):
        ctx = resolve(context)
        out = ffi.new("lg_graph**")
        with lg_params("graph", params) as p:
            ctx.call(lib.lg_graph_create, ctx.cdata, scene.cdata, p, out)
        super().__init__(out[0], lib.lg_graph_release)
        self.scene = scene

    @property
    def iterations(self) -> int:
        out = ffi.new("size_t*")
        check(lib.lg_graph_iteration_count(self.cdata, out))
        return int(out[0])

    def stats(self, iteration: int) -> IterationStats:
        points, edges, components = (ffi.new("uint64_t*") for _ in range(3))
        spacing = ffi.new("double*")
        check(lib.lg_graph_iteration_stats(self.cdata, iteration, points, edges, components, spacing))
        return IterationStats(int(points[0]), int(edges[0]), int(components[0]), spacing[0])

    def stage_seconds(self, stage: str) -> float:
        """CPU seconds of "points", "edges" or "paths", summed over iterations."""
        out = ffi.new("double*")
        check(lib.lg_graph_stage_seconds(self.cdata, stage.encode(), out))
        return out[0]

    @property
    def retained_bytes(self) -> int:
        out = ffi.new("uint64_t*")
        check(lib.lg_graph_retained_bytes(self.cdata, out))
        return int(out[0])

    def write_ply(self, path: PathLike, iteration: int = 0, msg: Optional["Msg"] = None) -> None:
        """Writes one iteration as ASCII PLY (with `msg`, each vertex's light too)."""
        check(lib.lg_graph_write_ply(self.cdata, msg.cdata if msg is not None else ffi.NULL, iteration,
                                     os.fsencode(path)))


def _points(positions: Any) -> np.ndarray:
    """An (N, 3) float32 view of the caller's points when its layout allows (rows may be strided)."""
    points = np.asarray(positions)
    if points.ndim == 1 and points.shape == (3,):
        points = points.reshape(1, 3)
    if points.ndim != 2 or points.shape[1] != 3:
        raise InvalidArgumentError(f"positions must have shape (N, 3), got {points.shape}")
    if points.dtype != np.float32 or points.strides[1] != 4 or points.strides[0] % 4 or points.strides[0] < 12:
        points = np.ascontiguousarray(points, dtype=np.float32)
    return points



def _msg_from_bytes(scene: Scene, data: bytes) -> "Msg":
    return Msg.from_bytes(scene, data)


class Msg(Handle):
    """A multiple-scattering grid: bake one from a graph (Msg.bake) or read one (Msg.read)."""

    def __init__(self, pointer: Any):
        super().__init__(pointer, lib.lg_msg_release)

    @classmethod
    def bake(cls, graph: Graph, scene: Optional[Scene] = None, *, context: Optional[Context] = None,
             **params: Any) -> "Msg":
        """Lights the graph's vertices by `scene`'s lights (default: the graph's scene), diffuses
        and rasterises. Baking again with new lights reuses the graph. Parameters of scope "msg"."""
        ctx = resolve(context)
        out = ffi.new("lg_msg**")
        with lg_params("msg", params) as p:
            ctx.call(lib.lg_msg_bake, ctx.cdata, graph.cdata, scene.cdata if scene is not None else ffi.NULL,
                     p, out)
        msg = cls(out[0])
        msg.scene = scene if scene is not None else graph.scene
        return msg

    @classmethod
    def from_vertices(cls, scene: Scene, iterations: Sequence[Tuple[np.ndarray, np.ndarray]], *,
                      context: Optional[Context] = None, **params: Any) -> "Msg":
        """Rasterises per-iteration vertex results — (positions (n, 3) float64, diffused (n, 3)
        float32) in global iteration order, as iteration_vertices exports them from the pieces of
        a split bake — into one MSG, bit-identical to baking all the iterations at once."""
        ctx = resolve(context)
        if not iterations:
            raise InvalidArgumentError("from_vertices needs at least one iteration")
        counts = np.array([len(p) for p, _ in iterations], dtype=np.uint64)
        positions = np.ascontiguousarray(np.concatenate([np.asarray(p, np.float64).reshape(-1, 3) for p, _ in iterations]))
        diffused = np.ascontiguousarray(np.concatenate([np.asarray(d, np.float32).reshape(-1, 3) for _, d in iterations]))
        if len(positions) != len(diffused):
            raise InvalidArgumentError(f"{len(positions)} positions but {len(diffused)} values")
        out = ffi.new("lg_msg**")
        with lg_params("msg", params) as p:
            ctx.call(lib.lg_msg_from_vertices, ctx.cdata, scene.cdata, len(counts), ffi.from_buffer("uint64_t[]", counts),
                     ffi.cast("double*", positions.ctypes.data), float_pointer(diffused), p, out)
        msg = cls(out[0])
        msg.scene = scene
        return msg

    def iteration_vertices(self, iteration: int) -> Tuple[np.ndarray, np.ndarray]:
        """(positions (n, 3) float64, diffused light (n, 3) float32) of one iteration."""
        count = ffi.new("size_t*")
        check(lib.lg_msg_iteration_vertices(self.cdata, iteration, count, ffi.NULL, ffi.NULL))
        positions = np.empty((count[0], 3), dtype=np.float64)
        diffused = np.empty((count[0], 3), dtype=np.float32)
        check(lib.lg_msg_iteration_vertices(self.cdata, iteration, count, ffi.cast("double*", positions.ctypes.data),
                                            float_pointer(diffused)))
        return positions, diffused

    def write_with_volume(self, path: PathLike, emission: bool = False) -> None:
        """Writes the "ms" grid together with the volume's density (and emission) grids: one .vdb
        a host such as Cycles loads as a volume whose attribute "ms" is the grid. With
        `emission`, also the grid "ms_emission": the "emission" lookup at the density's active
        voxels, for a host's shader to read as its emission per unit length in one lookup."""
        function = lib.lg_msg_write_with_emission if emission else lib.lg_msg_write_with_volume
        check(function(self.cdata, os.fsencode(path)))

    def to_bytes(self) -> bytes:
        """The MSG as the bytes of its .vdb file (see write)."""
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "ms.vdb")
            self.write(path)
            with open(path, "rb") as f:
                return f.read()

    @classmethod
    def from_bytes(cls, scene: Scene, data: bytes, *, context: Optional[Context] = None) -> "Msg":
        """Reads an MSG from the bytes of its .vdb file."""
        import tempfile

        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "ms.vdb")
            with open(path, "wb") as f:
                f.write(data)
            return cls.read(scene, path, context=context)

    def __reduce__(self):
        """Pickles as its scene and .vdb bytes, for worker processes (lightgraph.farm)."""
        return (_msg_from_bytes, (self.scene, self.to_bytes()))

    @classmethod
    def read(cls, scene: Scene, path: PathLike, *, context: Optional[Context] = None) -> "Msg":
        """Reads an MSG written by write() for a scene over the same volume."""
        ctx = resolve(context)
        out = ffi.new("lg_msg**")
        ctx.call(lib.lg_msg_read, ctx.cdata, scene.cdata, os.fsencode(path), out)
        msg = cls(out[0])
        msg.scene = scene
        return msg

    def write(self, path: PathLike) -> None:
        """Writes a .vdb with a vec3 grid "ms" and LightGraph metadata."""
        check(lib.lg_msg_write(self.cdata, os.fsencode(path)))

    @property
    def voxel_size(self) -> float:
        out = ffi.new("double*")
        check(lib.lg_msg_info(self.cdata, out, ffi.NULL))
        return out[0]

    @property
    def active_voxels(self) -> int:
        out = ffi.new("uint64_t*")
        check(lib.lg_msg_info(self.cdata, ffi.NULL, out))
        return int(out[0])

    def stage_seconds(self, stage: str) -> float:
        """CPU seconds of "lighting", "diffusion" or "rasterization"."""
        out = ffi.new("double*")
        check(lib.lg_msg_stage_seconds(self.cdata, stage.encode(), out))
        return out[0]

    def quality(self, figure: str) -> float:
        """A figure the bake's path-traced probes measured: "estimated_error" (relative RMS error
        of the MS term at the probes), "energy_error", "graph_ratio", "graph_error",
        "ms_to_single", "probes", "skipped" or "seconds" (see lg_msg_quality)."""
        out = ffi.new("double*")
        check(lib.lg_msg_quality(self.cdata, figure.encode(), out))
        return out[0]

    @property
    def density_response(self) -> List[Tuple[float, float]]:
        """The probes' density response g as knots (ln density, factor): RADIANCE and EMISSION
        lookups are the raw grid times g, piecewise linear in ln density, constant beyond the
        knots; [] means g = 1."""
        count = ffi.new("size_t*")
        check(lib.lg_msg_density_response(self.cdata, count, ffi.NULL, ffi.NULL))
        xs, fs = ffi.new("float[]", max(count[0], 1)), ffi.new("float[]", max(count[0], 1))
        check(lib.lg_msg_density_response(self.cdata, count, xs, fs))
        return [(float(xs[i]), float(fs[i])) for i in range(count[0])]

    PROBE_FIELDS = ("position", "fluence", "fluence_variance", "direct", "openness")
    DIRECTIONAL_PROBE_FIELDS = ("flux", "low_fluence", "low_flux", "lookup_flux", "lookup_low_share",
                                "lookup_low_flux")

    def probes(self) -> Dict[str, np.ndarray]:
        """The bake's probes, kept when it was baked with keep_probes="on": a dict of float32
        arrays of one row per probe ("position", "fluence", ... as lg_msg_probes names them; with
        an anisotropic phase also the flux fields, "low_*" of shape (N, lights) or (N, lights, 3)).
        Raises NotFoundError when the MSG kept none."""
        out: Dict[str, np.ndarray] = {}
        for field in self.PROBE_FIELDS + self.DIRECTIONAL_PROBE_FIELDS:
            count, components = ffi.new("size_t*"), ffi.new("size_t*")
            status = lib.lg_msg_probes(self.cdata, field.encode(), count, components, ffi.NULL)
            if status == lib.LG_ERROR_NOT_FOUND and field in self.DIRECTIONAL_PROBE_FIELDS:
                break  # an isotropic bake: no directional fields
            check(status)
            values = np.empty(count[0] * components[0], dtype=np.float32)
            if values.size:
                check(lib.lg_msg_probes(self.cdata, field.encode(), count, components,
                                        float_pointer(values)))
            rows = values.reshape(count[0], components[0])
            if field == "low_flux" or field == "lookup_low_flux":
                rows = rows.reshape(count[0], components[0] // 3, 3)
            out[field] = rows
        return out

    def vertex_energy(self, iteration: int) -> Tuple[Tuple[float, float, float], Tuple[float, float, float]]:
        """(received, diffused) light summed over the vertices of one iteration."""
        received, diffused = ffi.new("double[3]"), ffi.new("double[3]")
        check(lib.lg_msg_vertex_energy(self.cdata, iteration, received, diffused))
        return (received[0], received[1], received[2]), (diffused[0], diffused[1], diffused[2])

    def sample(self, positions: Any, quantity: str = "radiance", out: Optional[np.ndarray] = None) -> np.ndarray:
        """Looks up world points: `positions` (N, 3) -> RGB (N, 3) float32 (written into `out`
        when given, which may have strided rows). Quantities: "raw" (the grid), "radiance" (the
        source radiance our renderer adds), "emission" (the same per unit length, for hosts such
        as Cycles). Thread-safe; the GIL is released during the lookup."""
        if quantity not in QUANTITIES:
            raise InvalidArgumentError(f"unknown quantity '{quantity}' (one of {', '.join(QUANTITIES)})")
        points = _points(positions)
        count = points.shape[0]
        if out is None:
            out = np.empty((count, 3), dtype=np.float32)
        elif (out.dtype != np.float32 or out.shape != (count, 3) or out.strides[1] != 4
              or out.strides[0] % 4 or not out.flags.writeable):
            raise InvalidArgumentError(f"out must be a writeable float32 array of shape ({count}, 3) "
                                       "with contiguous rows")
        if count:
            check(lib.lg_msg_sample_batch(self.cdata, QUANTITIES[quantity], count,
                                          float_pointer(points), points.strides[0] // 4,
                                          float_pointer(out), out.strides[0] // 4))
        return out
