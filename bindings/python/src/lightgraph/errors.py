"""Exceptions raised for the library's status codes, each with the message of lg_last_error()."""
from __future__ import annotations

from typing import Dict, Type

from ._ffi import ffi, lib


class LightGraphError(Exception):
    """A call into liblightgraph failed. `status` is the lg_status code, `message` the library's
    message naming what was wrong."""

    status: int = -1

    def __init__(self, message: str, status: int | None = None):
        super().__init__(message)
        self.message = message
        if status is not None:
            self.status = status


class InvalidArgumentError(LightGraphError, ValueError):
    """A NULL pointer, bad parameter name, type or value, or a bad size (LG_ERROR_INVALID_ARGUMENT)."""


class OutOfMemoryError(LightGraphError, MemoryError):
    """An allocation failed (LG_ERROR_OUT_OF_MEMORY)."""


class LightGraphIOError(LightGraphError, OSError):
    """A file could not be opened, read or written (LG_ERROR_IO)."""


class FormatError(LightGraphError):
    """A file is not of the expected format, or is corrupt (LG_ERROR_FORMAT)."""


class NotFoundError(LightGraphError, LookupError):
    """A named grid or entry does not exist (LG_ERROR_NOT_FOUND)."""


class UnsupportedError(LightGraphError):
    """Valid input this version cannot handle (LG_ERROR_UNSUPPORTED)."""


class CancelledError(LightGraphError):
    """The progress callback asked to stop (LG_ERROR_CANCELLED)."""


class InternalError(LightGraphError):
    """A bug in the library (LG_ERROR_INTERNAL): please report it with the message."""


class ClosedError(LightGraphError, ValueError):
    """A handle was used after close()."""


_BY_STATUS: Dict[int, Type[LightGraphError]] = {
    lib.LG_ERROR_INVALID_ARGUMENT: InvalidArgumentError,
    lib.LG_ERROR_OUT_OF_MEMORY: OutOfMemoryError,
    lib.LG_ERROR_IO: LightGraphIOError,
    lib.LG_ERROR_FORMAT: FormatError,
    lib.LG_ERROR_NOT_FOUND: NotFoundError,
    lib.LG_ERROR_UNSUPPORTED: UnsupportedError,
    lib.LG_ERROR_CANCELLED: CancelledError,
    lib.LG_ERROR_INTERNAL: InternalError,
}
for _status, _cls in _BY_STATUS.items():
    _cls.status = _status


def error_for(status: int) -> LightGraphError:
    """The exception for a failed call's status, with the calling thread's last error message.
    Must be called on the thread that made the call, before any other lg_* call."""
    message = ffi.string(lib.lg_last_error()).decode("utf-8", "replace")
    name = ffi.string(lib.lg_status_string(status)).decode()
    cls = _BY_STATUS.get(status, LightGraphError)
    return cls(message or name, status)


def check(status: int) -> None:
    """Raises the exception of `status` unless it is LG_OK."""
    if status != lib.LG_OK:
        raise error_for(status)
