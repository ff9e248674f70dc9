"""The parameter registry, read from the library, and keyword arguments turned into lg_params.

Keyword parameters of every Python call are validated here against the registry entries of the
scope that consumes them, so an unknown name fails before any work with a suggestion; values
and ranges are then checked by the library itself, which owns the rules."""
from __future__ import annotations

import difflib
import os
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, Dict, Iterator, Mapping, Optional, Tuple, Union

from ._ffi import ffi, lib
from .errors import InvalidArgumentError, check

SCOPES = ("volume", "procedural", "shading", "light", "camera", "graph", "msg", "render", "image")
_TYPE_NAMES = {lib.LG_PARAM_INT: "int", lib.LG_PARAM_FLOAT: "float", lib.LG_PARAM_FLOAT3: "float3",
               lib.LG_PARAM_STRING: "string"}


@dataclass(frozen=True)
class ParamInfo:
    """One registry entry."""
    scope: str
    name: str
    type: str  # "int", "float", "float3" or "string"
    default: Union[int, float, Tuple[float, float, float], str]
    min: float
    max: float
    doc: str


def _read_registry() -> Dict[str, Dict[str, ParamInfo]]:
    count = ffi.new("size_t*")
    check(lib.lg_param_count(count))
    scope_p, name_p, doc_p, text_p = (ffi.new("const char**") for _ in range(4))
    type_p = ffi.new("lg_param_type*")
    lo, hi, numbers = ffi.new("double*"), ffi.new("double*"), ffi.new("double[3]")
    registry: Dict[str, Dict[str, ParamInfo]] = {scope: {} for scope in SCOPES}
    for index in range(count[0]):
        check(lib.lg_param_describe(index, scope_p, name_p, type_p, doc_p))
        check(lib.lg_param_bounds(index, lo, hi))
        check(lib.lg_param_default(index, numbers, text_p))
        kind = _TYPE_NAMES[type_p[0]]
        default: Any
        if kind == "int":
            default = int(numbers[0])
        elif kind == "float":
            default = numbers[0]
        elif kind == "float3":
            default = (numbers[0], numbers[1], numbers[2])
        else:
            default = ffi.string(text_p[0]).decode() if text_p[0] != ffi.NULL else ""
        scope = ffi.string(scope_p[0]).decode()
        info = ParamInfo(scope, ffi.string(name_p[0]).decode(), kind, default, lo[0], hi[0],
                         ffi.string(doc_p[0]).decode())
        registry.setdefault(scope, {})[info.name] = info
    return registry


REGISTRY: Dict[str, Dict[str, ParamInfo]] = _read_registry()


def parameters(scope: Optional[str] = None) -> Dict[str, ParamInfo]:
    """The registry entries of `scope` (all scopes, keyed "scope.name", when None)."""
    if scope is None:
        return {f"{s}.{n}": info for s, entries in REGISTRY.items() for n, info in entries.items()}
    if scope not in REGISTRY:
        raise InvalidArgumentError(f"unknown parameter scope '{scope}' (scopes: {', '.join(SCOPES)})")
    return dict(REGISTRY[scope])


def _unknown(scope: str, name: str) -> InvalidArgumentError:
    close = difflib.get_close_matches(name, REGISTRY[scope].keys(), n=1)
    hint = f"; did you mean '{close[0]}'?" if close else ""
    return InvalidArgumentError(f"unknown {scope} parameter '{name}'{hint} "
                                f"(`lightgraph.parameters('{scope}')` lists them)")


def _set(handle: Any, scope: str, name: str, value: Any) -> None:
    info = REGISTRY[scope].get(name)
    if info is None:
        raise _unknown(scope, name)
    key = name.encode()
    try:
        if info.type == "int":
            if isinstance(value, bool) or int(value) != value:
                raise TypeError
            check(lib.lg_params_set_int(handle, key, int(value)))
        elif info.type == "float":
            check(lib.lg_params_set_float(handle, key, float(value)))
        elif info.type == "float3":
            x, y, z = (float(v) for v in value)
            check(lib.lg_params_set_float3(handle, key, x, y, z))
        else:
            if not isinstance(value, (str, os.PathLike)):
                raise TypeError
            check(lib.lg_params_set_string(handle, key, os.fsencode(value)))
    except (TypeError, ValueError) as error:
        if isinstance(error, InvalidArgumentError):
            raise
        raise InvalidArgumentError(f"{scope} parameter '{name}' takes {info.type}, got {value!r}") from None


@contextmanager
def lg_params(scope: str, values: Mapping[str, Any]) -> Iterator[Any]:
    """An lg_params* holding `values` for `scope` (NULL when empty), destroyed on exit."""
    if not values:
        yield ffi.NULL
        return
    out = ffi.new("lg_params**")
    check(lib.lg_params_create(out))
    handle = out[0]
    try:
        for name, value in values.items():
            _set(handle, scope, name, value)
        yield handle
    finally:
        lib.lg_params_destroy(handle)
