"""Render farms on Dask: tiles of a frame, the iterations of a bake and the frames of a sequence
spread over a `distributed.Client`'s workers (SSH, SLURM, Kubernetes or local clusters alike).

    from distributed import Client
    import lightgraph as lg, lightgraph.farm as farm
    client = Client("tcp://scheduler:8786")
    msg = farm.bake(client, scene, iterations=500)            # = lg.Msg.bake(lg.Graph(scene, iterations=500))
    frame = farm.render_frame(client, scene, camera, 3840, 2160, msg=msg, samples=4)

Results are bit-identical to a single-machine run: tiles are deterministic whatever the tiling,
and a bake split into pieces (graph parameter first_iteration) and merged with
Msg.from_vertices equals the whole bake. Scenes, cameras and MSGs travel by pickling (a volume
as its file path — which must be on storage every worker sees — or its procedural parameters or
dense arrays; an MSG as its .vdb bytes) and are sent once per worker. Dask reruns the tasks of a
worker that dies, so a frame completes when a worker is lost. Progress is reported per finished
task: progress(stage, fraction) with stages "tiles", "bake" and "frames".
"""
from __future__ import annotations

import hashlib
import json
import os
import pickle
import threading
import weakref
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .errors import InvalidArgumentError
from .multiple import Graph, Msg
from .render import CHANNELS, allocate, render_tile
from .scene import Camera, Scene

Progress = Optional[Callable[[str, float], Any]]


def tiles(width: int, height: int, tile_size: int) -> List[Tuple[int, int, int, int]]:
    """(x0, y0, tile width, tile height) covering a width x height frame, row by row."""
    if tile_size <= 0:
        raise InvalidArgumentError(f"tile_size {tile_size} must be positive")
    return [(x, y, min(tile_size, width - x), min(tile_size, height - y))
            for y in range(0, height, tile_size) for x in range(0, width, tile_size)]


# --- On the workers -----------------------------------------------------------------------

_CONTEXT = None


def _context():
    """This worker process's context, with as many library threads as Dask gives the worker
    (so a cluster's thread budget is what Dask says, not every core per worker)."""
    global _CONTEXT
    if _CONTEXT is None:
        from .context import Context

        try:
            from distributed import get_worker

            threads = int(get_worker().state.nthreads)
        except (ImportError, ValueError, AttributeError):
            threads = 0
        _CONTEXT = Context(threads=threads)
    return _CONTEXT


# A frame's light caches are built once, on the client, and every worker reads them from their
# file's bytes instead of building its own: reading a sun and a sky's caches is ~50x faster than
# building them (bench/light_cache_file.py), and the caches are bit for bit the built ones.
_CACHES_LOCK = threading.Lock()
_CACHES_READ: "weakref.WeakSet[Scene]" = weakref.WeakSet()  # this worker's scenes that have them
_CACHES_READ_COUNT = 0


def _light_cache_bytes(scene: Scene, params: Dict[str, Any]) -> Optional[bytes]:
    """The light caches a render of `scene` with these render parameters reads, as their file's
    bytes; None when it reads none (no lights, shadow_cache off, legacy quadrature)."""
    if not scene.lights or params.get("shadow_cache", "on") == "off" or params.get("quadrature") == "legacy":
        return None
    return scene.light_caches_to_bytes(**params)


def _read_light_caches_once(scene: Scene, caches: Optional[bytes]) -> None:
    """Gives this worker's copy of `scene` the client's light caches before its first tile (one
    thread reads them; the worker's other tasks wait and then render with them)."""
    if caches is None:
        return
    with _CACHES_LOCK:
        if scene in _CACHES_READ:
            return
        scene.read_light_caches_from_bytes(caches, context=_context())
        _CACHES_READ.add(scene)
        global _CACHES_READ_COUNT
        _CACHES_READ_COUNT += 1


def _render_tile_task(scene: Scene, camera: Camera, msg: Optional[Msg], caches: Optional[bytes], width: int,
                      height: int, tile: Tuple[int, int, int, int], aovs: Tuple[str, ...], params: Dict[str, Any],
                      fault: Optional[str] = None) -> Tuple[Tuple[int, int, int, int], Dict[str, np.ndarray]]:
    if fault is not None:
        _inject_fault(fault)
    _read_light_caches_once(scene, caches)
    x0, y0, tw, th = tile
    out = allocate(tw, th, aovs)
    render_tile(scene, camera, width, height, x0, y0, out, msg=msg, context=_context(), **params)
    return tile, out


def _inject_fault(marker: str) -> None:
    """Test hook: the first task to find `marker` removes it and kills its worker process."""
    try:
        os.remove(marker)
    except FileNotFoundError:
        return
    os._exit(17)


_GRAPHS: "OrderedDict[str, Graph]" = OrderedDict()  # per worker process: graphs kept for re-bakes
_GRAPHS_LOCK = threading.Lock()
_GRAPHS_KEPT = 4


def _graph_key(scene: Scene, params: Dict[str, Any]) -> str:
    """What a graph depends on: the volume, the extinction-related shading and graph parameters
    (never the lights)."""
    shading = {k: v for k, v in scene.shading.items()
               if k in ("density_scale", "density_max", "shadow_density_scale", "absorption", "scattering")}
    blob = pickle.dumps((scene.volume.source, sorted(shading.items()), sorted(params.items())))
    return hashlib.sha256(blob).hexdigest()


def _bake_piece_task(scene: Scene, first: int, count: int, graph_params: Dict[str, Any],
                     msg_params: Dict[str, Any]) -> List[Tuple[np.ndarray, np.ndarray]]:
    params = {**graph_params, "first_iteration": first, "iterations": count}
    key = _graph_key(scene, params)
    with _GRAPHS_LOCK:
        graph = _GRAPHS.get(key)
        if graph is not None:
            _GRAPHS.move_to_end(key)
    if graph is None:
        graph = Graph(scene, context=_context(), **params)
        with _GRAPHS_LOCK:
            _GRAPHS[key] = graph
            while len(_GRAPHS) > _GRAPHS_KEPT:
                _GRAPHS.popitem(last=False)
    # The kept graph belongs to the volume this process opened first: bake over that same volume.
    lit = scene if graph.scene.volume is scene.volume else Scene(graph.scene.volume, scene.lights, **scene.shading)
    # Only the vertices leave this task: the probes that calibrate the grid are traced once, by
    # the merge on the client (Msg.from_vertices), not by every piece.
    msg = Msg.bake(graph, lit, context=_context(), **{**msg_params, "calibration": "off"})
    return [msg.iteration_vertices(i) for i in range(count)]


def graphs_kept() -> int:
    """Graphs this process keeps for re-bakes (run on a worker with client.run)."""
    return len(_GRAPHS)


def light_caches_read() -> int:
    """Light caches this process has read from the client instead of building them (run on a
    worker with client.run)."""
    return _CACHES_READ_COUNT


def forget_graphs() -> None:
    """Drops the graphs this process keeps (client.run(forget_graphs) on every worker)."""
    with _GRAPHS_LOCK:
        _GRAPHS.clear()


# --- On the client ------------------------------------------------------------------------

def _report(progress: Progress, stage: str, done: int, total: int) -> None:
    if progress is not None:
        progress(stage, done / total if total else 1.0)


def render_frame(client, scene: Scene, camera: Camera, width: int, height: int, *, msg: Optional[Msg] = None,
                 aovs: Sequence[str] = ("beauty",), tile_size: int = 64, progress: Progress = None,
                 _fault: Optional[str] = None, **params: Any) -> Dict[str, np.ndarray]:
    """Renders a frame as tiles on the cluster and assembles it: AOV name -> (height, width,
    channels) float32, bit-identical to lightgraph.render. Parameters of scope "render"."""
    from distributed import as_completed

    aovs = tuple(aovs)
    frame = allocate(width, height, aovs)
    shared = client.scatter([scene, camera, msg, _light_cache_bytes(scene, params)], broadcast=True, hash=False)
    futures = [client.submit(_render_tile_task, *shared, width, height, tile, aovs, params, _fault, pure=False,
                             retries=2)
               for tile in tiles(width, height, tile_size)]
    for done, future in enumerate(as_completed(futures), start=1):
        (x0, y0, tw, th), out = future.result()
        for name in aovs:
            frame[name][y0:y0 + th, x0:x0 + tw] = out[name]
        _report(progress, "tiles", done, len(futures))
    return frame


def split(iterations: int, pieces: int) -> List[Tuple[int, int]]:
    """(first iteration, count) of `pieces` near-equal consecutive pieces of `iterations`."""
    pieces = max(1, min(pieces, iterations))
    base, extra = divmod(iterations, pieces)
    out, first = [], 0
    for p in range(pieces):
        count = base + (1 if p < extra else 0)
        out.append((first, count))
        first += count
    return out


def bake(client, scene: Scene, *, iterations: int, pieces: Optional[int] = None,
         graph: Optional[Dict[str, Any]] = None, msg: Optional[Dict[str, Any]] = None,
         progress: Progress = None) -> Msg:
    """Bakes `iterations` LightGraph iterations split into `pieces` (default: one per worker
    thread) on the cluster and rasterises them here into one MSG, bit-identical to
    Msg.bake(Graph(scene, iterations=iterations, **graph), **msg). Workers keep their pieces'
    graphs, so baking the same volume again with other lights skips create-graph when a piece
    lands on the worker that built it."""
    from distributed import as_completed

    graph_params, msg_params = dict(graph or {}), dict(msg or {})
    if "iterations" in graph_params or "first_iteration" in graph_params:
        raise InvalidArgumentError("give the iteration count as `iterations`, not in the graph parameters")
    if pieces is None:
        pieces = max(1, sum(client.nthreads().values()))
    plan = split(iterations, pieces)
    workers = sorted(client.nthreads())
    shared = client.scatter(scene, broadcast=True, hash=False)
    futures = {}
    for index, (first, count) in enumerate(plan):
        # The same piece goes to the same worker every bake (when it lives), so its graph is reused.
        target = [workers[index % len(workers)]] if workers else None
        future = client.submit(_bake_piece_task, shared, first, count, graph_params, msg_params, pure=False,
                               workers=target, allow_other_workers=True, retries=2)
        futures[future] = index
    results: List[Any] = [None] * len(plan)
    for done, future in enumerate(as_completed(list(futures)), start=1):
        results[futures[future]] = future.result()
        _report(progress, "bake", done, len(plan))
    ordered = [vertices for piece in results for vertices in piece]
    return Msg.from_vertices(scene, ordered, **msg_params)


@dataclass
class Frame:
    """One frame of a sequence: its scene, camera, size and where to write it."""
    scene: Scene
    camera: Camera
    width: int
    height: int
    output: Optional[str] = None  # an .exr path (written on the client), or None
    render: Dict[str, Any] = field(default_factory=dict)


def _msg_key(scene: Scene, iterations: int, graph: Dict[str, Any], msg: Dict[str, Any]) -> str:
    blob = pickle.dumps((scene.volume.source, sorted(scene.shading.items()),
                         [(l.type, sorted(l.params.items())) for l in scene.lights], iterations,
                         sorted(graph.items()), sorted(msg.items())))
    return hashlib.sha256(blob).hexdigest()[:16]


def render_sequence(client, frames: Sequence[Frame], *, cache_dir: os.PathLike, iterations: int = 25,
                    graph: Optional[Dict[str, Any]] = None, msg: Optional[Dict[str, Any]] = None,
                    aovs: Sequence[str] = ("beauty", "single", "multiple"), tile_size: int = 64,
                    progress: Progress = None) -> Tuple[List[Dict[str, np.ndarray]], Dict[str, int]]:
    """Renders frames on the cluster with multiple scattering. Frames whose volume, shading and
    lights are the same share one MSG, baked once and cached as a .vdb in `cache_dir` (reused by
    later runs too); frames whose lights alone change get new bakes over the kept graphs.
    Returns the frames' images and {"baked": n, "cached": n} counts."""
    from .render import write_image

    cache = Path(cache_dir)
    cache.mkdir(parents=True, exist_ok=True)
    graph_params, msg_params = dict(graph or {}), dict(msg or {})
    counts = {"baked": 0, "cached": 0}
    msgs: Dict[str, Msg] = {}
    images = []
    for index, frame in enumerate(frames):
        key = _msg_key(frame.scene, iterations, graph_params, msg_params)
        if key not in msgs:
            path = cache / f"ms_{key}.vdb"
            if path.is_file():
                msgs[key] = Msg.read(frame.scene, path)
                counts["cached"] += 1
            else:
                msgs[key] = bake(client, frame.scene, iterations=iterations, graph=graph_params, msg=msg_params)
                msgs[key].write(path)
                counts["baked"] += 1
        else:
            counts["cached"] += 1
        image = render_frame(client, frame.scene, frame.camera, frame.width, frame.height, msg=msgs[key], aovs=aovs,
                             tile_size=tile_size, **frame.render)
        if frame.output:
            write_image(frame.output, image)
        images.append(image)
        _report(progress, "frames", index + 1, len(frames))
    return images, counts


# --- Command line: python -m lightgraph.farm render SCENE.json --dask ADDRESS ----------------

def main(argv: Optional[Sequence[str]] = None) -> int:
    """`lightgraph render SCENE.json --dask ADDRESS` runs this (the C++ command line hands over)."""
    import argparse
    import sys
    import time

    from .errors import LightGraphError
    from .render import check_image_path, write_image
    from .scenefile import load

    parser = argparse.ArgumentParser(prog="lightgraph render --dask", description="Render a scene file on a Dask cluster")
    sub = parser.add_subparsers(dest="command", required=True)
    render = sub.add_parser("render")
    render.add_argument("scene")
    render.add_argument("--dask", required=True, metavar="ADDRESS", help="scheduler address, e.g. tcp://host:8786")
    render.add_argument("-o", "--output", help="EXR with all AOVs (default: the scene's, else SCENE.exr)")
    render.add_argument("--preview", help="colour-managed preview (PNG/JPEG)")
    render.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    render.add_argument("--tile-size", type=int, default=64)
    render.add_argument("-q", "--quiet", action="store_true")
    args = parser.parse_args(argv)

    from distributed import Client

    def progress(stage: str, fraction: float) -> None:
        if not args.quiet:
            print(f"\r{stage:>6} {100 * fraction:5.1f}%", end="\n" if fraction >= 1 else "", file=sys.stderr, flush=True)

    try:
        spec = load(args.scene, args.set)
        exr = Path(args.output) if args.output else (spec.exr or Path(args.scene).with_suffix(".exr"))
        preview = Path(args.preview) if args.preview else spec.preview
        if not args.preview and preview and args.output:  # -o moves the scene's preview beside the EXR
            preview = exr.with_suffix(preview.suffix or ".png")
        for path in (exr, preview):  # before the cluster does any work, as the command line does
            if path:
                check_image_path(path)
        start = time.perf_counter()
        with Client(args.dask) as client:
            msg = None
            if spec.multiple_scattering:
                if spec.cache is not None and spec.cache.is_file() and not spec.rebake:
                    msg = Msg.read(spec.scene, spec.cache)
                else:
                    graph = dict(spec.graph)
                    iterations = int(graph.pop("iterations", 10))
                    msg = bake(client, spec.scene, iterations=iterations, graph=graph, msg=spec.bake, progress=progress)
                    if spec.cache is not None:
                        msg.write(spec.cache)
            images = render_frame(client, spec.scene, spec.camera, spec.width, spec.height, msg=msg,
                                  aovs=("beauty", "single", "multiple", "emission"), tile_size=args.tile_size,
                                  progress=progress, **spec.render)
        write_image(exr, images, **spec.image)
        if preview:
            write_image(preview, {"beauty": images["beauty"]})
        if not args.quiet:
            print(f"wrote {exr} ({spec.width}x{spec.height}) in {time.perf_counter() - start:.2f} s", file=sys.stderr)
        return 0
    except InvalidArgumentError as error:
        print(f"lightgraph: {error}", file=sys.stderr)
        return 2
    except (LightGraphError, OSError) as error:
        print(f"lightgraph: {error}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    # Run the imported module's main, not this __main__ copy's: tasks must reference
    # lightgraph.farm's functions, which workers import, rather than be pickled by value.
    from lightgraph import farm as _farm

    raise SystemExit(_farm.main())
