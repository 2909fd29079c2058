"""OpenBLAS's thread count, for the library's dense solves."""

import ctypes

from ._library import lib


def blas_threads(n):
    """Sets the number of threads OpenBLAS uses in this process (the
    library's and NumPy's, when NumPy runs on the same OpenBLAS), as
    OPENBLAS_NUM_THREADS does before start-up. Returns False when the loaded
    BLAS is not OpenBLAS (nothing changed)."""
    try:
        fn = lib.openblas_set_num_threads
    except AttributeError:
        return False
    fn.restype = None
    fn.argtypes = [ctypes.c_int]
    fn(int(n))
    return True
