"""numpy arrays handed to the library without copies."""
from typing import Any

import numpy as np

from ._ffi import ffi


def float_pointer(array: np.ndarray) -> Any:
    """A float* to the first element of a (possibly strided) float32 array, without a copy; the
    caller keeps `array` alive for as long as the pointer is used (cffi's from_buffer would
    refuse strided views)."""
    assert array.dtype == np.float32
    return ffi.cast("float*", array.ctypes.data)
