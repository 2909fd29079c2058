"""NumPy arrays to and from the C library's double buffers."""

import numpy as np

from ._library import c_double_p


def as_input(values, size, name):
    """values as a C-contiguous float64 array of `size` values (no copy when
    it is one already), for a buffer the library reads."""
    a = np.ascontiguousarray(values, dtype=np.float64)
    if a.size != size:
        raise ValueError(f"{name}: {a.size} values given, {size} expected")
    return a


def optional_input(values, size, name):
    """as_input(), or None for None (a NULL pointer)."""
    return None if values is None else as_input(values, size, name)


def output(out, shape, name):
    """A float64 array of `shape` for the library to write: `out` when it is
    one (C-contiguous, float64, the same number of values), else a new one."""
    size = int(np.prod(shape))
    if out is None:
        return np.empty(shape, dtype=np.float64)
    if not isinstance(out, np.ndarray) or out.dtype != np.float64 or \
            not out.flags.c_contiguous or not out.flags.writeable or out.size != size:
        raise ValueError(f"{name}: out must be a writeable C-contiguous float64 array "
                         f"of {size} values")
    return out


def ptr(a):
    """The array's data as double *, or NULL for None."""
    return None if a is None else a.ctypes.data_as(c_double_p)

