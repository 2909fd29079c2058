"""Loads libmagswim and declares the C functions the package calls."""

import ctypes
import os

from . import _config

#: Environment variable naming the shared library to load instead of the one
#: the package was configured for.
LIBRARY_ENV = "MAGSWIM_LIBRARY"

c_double_p = ctypes.POINTER(ctypes.c_double)
c_int = ctypes.c_int
c_size_t = ctypes.c_size_t
c_void_p = ctypes.c_void_p
c_char_p = ctypes.c_char_p
c_double = ctypes.c_double
c_uint64 = ctypes.c_uint64


def library_path():
    """The path of the shared library: $MAGSWIM_LIBRARY, else the configured one."""
    return os.environ.get(LIBRARY_ENV) or _config.LIBRARY


def _load():
    path = library_path()
    try:
        lib = ctypes.CDLL(path)
    except OSError as e:
        raise ImportError(
            f"magswim: cannot load the C library {path!r} ({e}); "
            f"set {LIBRARY_ENV} to the path of libmagswim.so") from e
    lib.ms_version_string.restype = c_char_p
    lib.ms_version_string.argtypes = []
    version = lib.ms_version_string().decode()
    # The package's structure layouts are those of one release.
    if version != _config.VERSION:
        raise ImportError(
            f"magswim: {path} is libmagswim {version}, this package is for {_config.VERSION}")
    return lib


lib = _load()


def declare(name, restype, *argtypes):
    """Sets the prototype of the C function `name` and returns it."""
    fn = getattr(lib, name)
    fn.restype = restype
    fn.argtypes = list(argtypes)
    return fn
