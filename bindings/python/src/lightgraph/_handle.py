"""Reference-counted library handles owned by Python objects."""
from __future__ import annotations

from typing import Any, Callable

from ._ffi import ffi
from .errors import ClosedError


class Handle:
    """Owns one reference to a library object: released by close(), by leaving a `with` block,
    or when the object is garbage collected. The library objects keep what they were made from
    alive, so closing one never invalidates another."""

    def __init__(self, pointer: Any, release: Callable[[Any], int]):
        self._pointer = ffi.gc(pointer, release)

    @property
    def cdata(self) -> Any:
        """The raw pointer, for calls into the library."""
        if self._pointer is None:
            raise ClosedError(f"{type(self).__name__} is closed")
        return self._pointer

    @property
    def closed(self) -> bool:
        return self._pointer is None

    def close(self) -> None:
        """Releases the reference now (idempotent)."""
        if self._pointer is not None:
            ffi.release(self._pointer)
            self._pointer = None

    def __enter__(self):
        return self

    def __exit__(self, *exc_info: Any) -> None:
        self.close()
