"""JSON scene files (docs/scene-format.md), read into binding objects: the same format and
rules as the `lightgraph` command line, for Python pipelines and lightgraph.farm."""
from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence

from .errors import InvalidArgumentError
from .params import REGISTRY
from .scene import Camera, Light, Scene, Volume

SECTIONS = {"volume", "shading", "lights", "camera", "render", "multiple_scattering", "output", "description"}


@dataclass
class SceneFile:
    """What a scene file describes, built."""
    scene: Scene
    camera: Camera
    width: int
    height: int
    render: Dict[str, Any]
    multiple_scattering: bool
    graph: Dict[str, Any] = field(default_factory=dict)
    bake: Dict[str, Any] = field(default_factory=dict)
    cache: Optional[Path] = None
    rebake: bool = False
    exr: Optional[Path] = None
    preview: Optional[Path] = None
    image: Dict[str, Any] = field(default_factory=dict)


def _strip_comments(text: str) -> str:
    """JSON with // and /* */ comments (outside strings) -> JSON."""
    pattern = re.compile(r'"(?:\\.|[^"\\])*"|//[^\n]*|/\*.*?\*/', re.S)
    return pattern.sub(lambda m: m.group(0) if m.group(0).startswith('"') else " " * len(m.group(0)), text)


def _apply_override(data: Dict[str, Any], override: str) -> None:
    key, sep, raw = override.partition("=")
    if not sep or not key:
        raise InvalidArgumentError(f"--set {override!r}: expected KEY=VALUE")
    try:
        value = json.loads(raw)
    except json.JSONDecodeError:
        value = raw
    node: Any = data
    parts = key.split(".")
    for part in parts[:-1]:
        if isinstance(node, list):
            node = node[int(part)]
        else:
            node = node.setdefault(part, {})
    if isinstance(node, list):
        node[int(parts[-1])] = value
    else:
        node[parts[-1]] = value


def _params(where: str, section: Dict[str, Any], scopes: Sequence[str], structural: Sequence[str]) -> Dict[str, Any]:
    out = {}
    for key, value in section.items():
        if key in structural:
            continue
        if not any(key in REGISTRY[s] for s in scopes):
            raise InvalidArgumentError(f"{where}.{key}: '{key}' is not a {'/'.join(scopes)} parameter")
        info = next(REGISTRY[s][key] for s in scopes if key in REGISTRY[s])
        if info.type == "float3" and isinstance(value, (int, float)):
            value = (value, value, value)
        out[key] = value
    return out


def load(path: "str | Path", overrides: Sequence[str] = ()) -> SceneFile:
    """Reads and builds a scene file; `overrides` are "KEY=VALUE" strings as for --set."""
    path = Path(path)
    try:
        data = json.loads(_strip_comments(path.read_text()))
    except json.JSONDecodeError as error:
        raise InvalidArgumentError(f"{path}:{error.lineno}:{error.colno}: parse error: {error.msg}") from None
    if not isinstance(data, dict):
        raise InvalidArgumentError(f"{path}: the scene must be a JSON object")
    for override in overrides:
        _apply_override(data, override)
    unknown = set(data) - SECTIONS
    if unknown:
        raise InvalidArgumentError(f"{path}: unknown section(s) {', '.join(sorted(unknown))}")
    base = path.parent

    def rel(p: str) -> Path:
        q = Path(p)
        return q if q.is_absolute() else base / q

    volume_section = data.get("volume")
    if not isinstance(volume_section, dict):
        raise InvalidArgumentError(f"{path}: the 'volume' section is required")
    if "file" in volume_section:
        volume = Volume.open(rel(volume_section["file"]),
                             **_params(f"{path}: volume", volume_section, ["volume"], ["file"]))
    elif "procedural" in volume_section:
        volume = Volume.procedural(volume_section["procedural"],
                                   **_params(f"{path}: volume", volume_section, ["procedural"], ["procedural"]))
    else:
        raise InvalidArgumentError(f"{path}: volume needs 'file' or 'procedural'")

    lights: List[Light] = []
    for index, section in enumerate(data.get("lights", [])):
        params = _params(f"{path}: lights.{index}", section, ["light"], ["type"])
        if params.get("map"):
            params["map"] = str(rel(params["map"]))
        lights.append(Light(section.get("type", ""), **params))
    scene = Scene(volume, lights, **_params(f"{path}: shading", data.get("shading", {}), ["shading"], []))
    camera = Camera(**_params(f"{path}: camera", data.get("camera", {}), ["camera"], []))
    render = dict(data.get("render", {}))
    width, height = int(render.pop("width", 960)), int(render.pop("height", 540))
    render = _params(f"{path}: render", render, ["render"], [])
    ms = data.get("multiple_scattering")
    output = data.get("output", {})
    result = SceneFile(scene, camera, width, height, render, multiple_scattering=bool(ms) and ms.get("enabled", True),
                       image=_params(f"{path}: output", output, ["image"], ["exr", "preview"]))
    if ms:
        result.graph = _params(f"{path}: multiple_scattering.graph", ms.get("graph", {}), ["graph"], [])
        result.bake = _params(f"{path}: multiple_scattering.bake", ms.get("bake", {}), ["msg"], [])
        result.cache = rel(ms["cache"]) if ms.get("cache") else None
        result.rebake = bool(ms.get("rebake", False))
    result.exr = rel(output["exr"]) if output.get("exr") else None
    result.preview = rel(output["preview"]) if output.get("preview") else None
    return result
