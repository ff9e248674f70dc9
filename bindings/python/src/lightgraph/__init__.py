"""Python binding of liblightgraph: render smoke, clouds, fire and snow (OpenVDB volumes) with
single scattering and LightGraph multiple scattering, through the library's public C ABI.

    import lightgraph as lg
    volume = lg.Volume.procedural("cloud", resolution=64)
    scene = lg.Scene(volume, [lg.DistantLight(direction=(0, -1, 0), intensity=3)])
    camera = lg.Camera(position=(0, 0, 4), look_at=(0, 0, 0), fov=40)
    msg = lg.Msg.bake(lg.Graph(scene, iterations=25))
    images = lg.render(scene, camera, 320, 180, aovs=("beauty", "multiple"), msg=msg)
    lg.write_image("cloud.exr", images)

Keyword parameters are the library's parameter registry (`lightgraph.parameters(scope)`).
"""
from ._ffi import lib as _lib, ffi as _ffi
from .context import Context, LogCallback, ProgressCallback
from .errors import (CancelledError, ClosedError, FormatError, InternalError, InvalidArgumentError,
                     LightGraphError, LightGraphIOError, NotFoundError, OutOfMemoryError, UnsupportedError)
from .multiple import Graph, IterationStats, Msg
from .params import ParamInfo, parameters
from .progress import TqdmProgress
from .render import AOVS, allocate, check_image_path, render, render_tile, write_image
from .scene import (Camera, DistantLight, EnvironmentLight, GridInfo, Light, PointLight, Scene, Volume,
                    inspect_vdb)

__version__ = _ffi.string(_lib.lg_version_string()).decode()
#: The library version as (major, minor, patch), read from the loaded liblightgraph.
version_info = (_lib.lg_version() // 10000, _lib.lg_version() // 100 % 100, _lib.lg_version() % 100)

__all__ = [
    "AOVS", "Camera", "CancelledError", "ClosedError", "Context", "DistantLight", "EnvironmentLight",
    "FormatError", "Graph", "GridInfo", "InternalError", "InvalidArgumentError", "IterationStats", "Light",
    "LightGraphError", "LightGraphIOError", "LogCallback", "Msg", "NotFoundError", "OutOfMemoryError",
    "ParamInfo", "PointLight", "ProgressCallback", "Scene", "TqdmProgress", "UnsupportedError", "Volume",
    "allocate", "check_image_path", "inspect_vdb", "parameters", "render", "render_tile", "version_info", "write_image",
]
