"""Rendering tiles and frames into numpy arrays, and writing images."""
from __future__ import annotations

import os
from typing import Any, Dict, Mapping, Optional, Sequence

import numpy as np

from ._ffi import ffi, lib
from .context import Context, resolve
from .errors import InvalidArgumentError
from ._buffers import float_pointer
from .multiple import Msg
from .params import lg_params
from .scene import Camera, PathLike, Scene

#: AOV name -> lg_aov code; their channel counts come from the library.
AOVS: Dict[str, int] = {ffi.string(lib.lg_aov_name(code)).decode(): code for code in range(lib.LG_AOV_COUNT)}
CHANNELS: Dict[str, int] = {name: lib.lg_aov_channels(code) for name, code in AOVS.items()}


def _aov_buffers(images: Mapping[str, np.ndarray], width: int, height: int) -> Any:
    """lg_aov_buffer[] over caller arrays of shape (height, width, >= channels), float32, with
    contiguous channels (rows and pixels may be strided: views into a larger image work)."""
    buffers = ffi.new("lg_aov_buffer[]", len(images))
    for index, (name, array) in enumerate(images.items()):
        if name not in AOVS:
            raise InvalidArgumentError(f"unknown AOV '{name}' (one of {', '.join(AOVS)})")
        channels = CHANNELS[name]
        if (not isinstance(array, np.ndarray) or array.dtype != np.float32 or array.ndim != 3
                or array.shape[0] != height or array.shape[1] != width or array.shape[2] < channels
                or array.strides[2] != 4 or array.strides[1] % 4 or array.strides[0] % 4
                or not array.flags.writeable):
            got = f"{array.dtype} {array.shape}" if isinstance(array, np.ndarray) else type(array).__name__
            raise InvalidArgumentError(f"AOV '{name}' needs a writeable float32 array of shape ({height}, "
                                       f"{width}, {channels}) with contiguous channels, got {got}")
        buffers[index].aov = AOVS[name]
        buffers[index].reserved = 0
        buffers[index].data = float_pointer(array)
        buffers[index].pixel_stride = array.strides[1] // 4
        buffers[index].row_stride = array.strides[0] // 4
    return buffers


def render_tile(scene: Scene, camera: Camera, width: int, height: int, x0: int, y0: int,
                out: Mapping[str, np.ndarray], *, msg: Optional[Msg] = None,
                context: Optional[Context] = None, **params: Any) -> None:
    """Renders the tile at (x0, y0) of a width x height image into `out`: AOV name -> array of
    shape (tile_height, tile_width, channels), written in place (a view into a whole-frame
    array works). Parameters of scope "render". The result is bit-identical for any tiling and
    thread count; the GIL is released while the tile renders, so threads render in parallel."""
    if not out:
        raise InvalidArgumentError("render_tile needs at least one AOV buffer")
    first = next(iter(out.values()))
    tile_height, tile_width = int(first.shape[0]), int(first.shape[1])
    buffers = _aov_buffers(out, tile_width, tile_height)
    ctx = resolve(context)
    with lg_params("render", params) as p:
        ctx.call(lib.lg_render_tile, ctx.cdata, scene.cdata, camera.cdata,
                 msg.cdata if msg is not None else ffi.NULL, p, width, height, x0, y0,
                 tile_width, tile_height, buffers, len(out))


def allocate(width: int, height: int, aovs: Sequence[str] = ("beauty",)) -> Dict[str, np.ndarray]:
    """Zeroed whole-frame arrays for `aovs`."""
    for name in aovs:
        if name not in AOVS:
            raise InvalidArgumentError(f"unknown AOV '{name}' (one of {', '.join(AOVS)})")
    return {name: np.zeros((height, width, CHANNELS[name]), dtype=np.float32) for name in aovs}


def render(scene: Scene, camera: Camera, width: int, height: int, *, aovs: Sequence[str] = ("beauty",),
           msg: Optional[Msg] = None, context: Optional[Context] = None, **params: Any) -> Dict[str, np.ndarray]:
    """Renders a whole frame: AOV name -> (height, width, channels) float32 array (row 0 at the
    top). Parameters of scope "render" (samples, seed, primary_step, ...)."""
    images = allocate(width, height, aovs)
    render_tile(scene, camera, width, height, 0, 0, images, msg=msg, context=context, **params)
    return images


def check_image_path(path: PathLike, *, context: Optional[Context] = None) -> None:
    """Raises what write_image would raise for `path` — no image writer for its extension
    (InvalidArgumentError), its directory missing or not writable (LightGraphIOError) — and
    writes nothing: call it before a long render (lg_image_check_path)."""
    resolve(context).call(lib.lg_image_check_path, os.fsencode(path))


def write_image(path: PathLike, images: Mapping[str, np.ndarray], *, context: Optional[Context] = None,
                **params: Any) -> None:
    """Writes whole-frame AOVs: .exr with every AOV as a layer, tagged with its colour space
    (output_color_space, default the working space); .png/.jpg the beauty AOV through the
    context's OpenColorIO config. Parameters of scope "image" (half, compression,
    output_color_space, display, view, look, exposure)."""
    if not images:
        raise InvalidArgumentError("write_image needs at least one AOV")
    first = next(iter(images.values()))
    height, width = int(first.shape[0]), int(first.shape[1])
    buffers = _aov_buffers(images, width, height)
    ctx = resolve(context)
    with lg_params("image", params) as p:
        ctx.call(lib.lg_image_write, ctx.cdata, os.fsencode(path), width, height, buffers, len(images), p)
