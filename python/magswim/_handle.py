"""The base of the classes that own one C handle."""

import ctypes

from .errors import check


class Handle:
    """Owns the C handle `self._h`, destroyed with the object by the class's
    `_destroy` (a staticmethod). With `_params_type` and `_get_params` set,
    `params` reads the parameters back from the library."""

    _destroy = None
    _params_type = None
    _get_params = None

    def __del__(self):
        h = getattr(self, "_h", None)
        destroy = type(self)._destroy
        if h is not None and h.value and destroy is not None:
            destroy(h)
            self._h = None

    @property
    def handle(self):
        """The C pointer (ctypes c_void_p) this object owns, for other ctypes code."""
        return self._h

    @property
    def params(self):
        """The parameters the object was created with, as the library holds them (a copy)."""
        if self._params_type is None:
            raise AttributeError(f"{type(self).__name__} has no params")
        p = self._params_type()
        check(type(self)._get_params(self._h, ctypes.byref(p)))
        return p
