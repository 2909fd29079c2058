"""The applied magnetic field H(t) (include/magswim/field.h)."""

import ctypes
import enum

import numpy as np

from ._arrays import ptr
from ._handle import Handle
from ._library import c_double, c_double_p, c_int, c_void_p, declare
from ._params import Params
from .errors import MagswimError, Status, check


class FieldKind(enum.IntEnum):
    """Time dependence of the field (ms_field_kind)."""
    PLANAR = 0    #: H = -H0 (1, h0 cos(omega t + phase), 0), eq. (23)
    ROTATING = 1  #: H = -H0 (1, h0 cos(omega t + phase), h0 sin(omega t + phase)), eq. (26)
    CALLBACK = 2  #: H(t) from a Python function


#: ms_field_fn: ms_status (*)(double t, double H[3], void *user)
FIELD_FN = ctypes.CFUNCTYPE(c_int, c_double, c_double_p, c_void_p)


class FieldParams(Params):
    """ms_field_params: kind, H0, h0, omega, phase, mu0 (units of the caller).
    The callback is given to Field() itself."""
    _fields_ = [("kind", c_int), ("H0", c_double), ("h0", c_double), ("omega", c_double),
                ("phase", c_double), ("mu0", c_double), ("callback", FIELD_FN),
                ("user", c_void_p)]
    _enums = {"kind": FieldKind}
    _hidden = ("callback", "user")


FieldParams._default = declare("ms_field_params_default", c_int, ctypes.POINTER(FieldParams))
FieldParams._check = declare("ms_field_params_check", c_int, ctypes.POINTER(FieldParams),
                             ctypes.c_char_p, ctypes.c_size_t)
_create = declare("ms_field_create", c_int, ctypes.POINTER(FieldParams),
                  ctypes.POINTER(c_void_p))
_destroy = declare("ms_field_destroy", None, c_void_p)
_eval = declare("ms_field_eval", c_int, c_void_p, c_double, c_double_p)
_get_params = declare("ms_field_get_params", c_int, c_void_p, ctypes.POINTER(FieldParams))
_period = declare("ms_field_period", c_double, c_void_p)


class Field(Handle):
    """A field: `Field(params=None, callback=None, **changes)`.

    params: FieldParams (copied; default the library's), with `changes`
    applied. callback: a Python function `H = callback(t)` returning three
    numbers; the field is then of kind CALLBACK (omega still sets the period).
    An exception raised by the callback stops the C call that evaluated the
    field with MS_ERR_CALLBACK; the MagswimError raised then has the
    callback's exception as its __cause__ (a KeyboardInterrupt is raised as
    itself, once the library has returned).
    """

    def __init__(self, params=None, callback=None, **changes):
        p = (params.copy() if params is not None else FieldParams()).update(**changes)
        self._callback = callback
        self._pending = None
        self._fn = None
        if callback is not None:
            p.kind = FieldKind.CALLBACK
            self._fn = FIELD_FN(self._trampoline)
            p._set_hidden("callback", self._fn)
        elif p.kind == FieldKind.CALLBACK:
            raise ValueError("kind 'callback' needs callback=function")
        h = c_void_p()
        check(_create(ctypes.byref(p), ctypes.byref(h)), p.check)
        self._h = h

    def _trampoline(self, t, H, user):
        # Runs inside a C call: nothing may propagate out of it.
        try:
            x, y, z = (float(v) for v in self._callback(t))
            H[0], H[1], H[2] = x, y, z
            return Status.OK
        except BaseException as e:  # noqa: B902 (KeyboardInterrupt included)
            if self._pending is None:
                self._pending = e
            return Status.ERR_CALLBACK

    def raise_pending(self, status, message):
        """After a failed C call: re-raises the callback's exception, if any,
        as the cause of a MagswimError (KeyboardInterrupt as itself)."""
        e, self._pending = self._pending, None
        if e is None:
            return
        if isinstance(e, KeyboardInterrupt):
            raise e
        raise MagswimError(status, message or f"the field callback raised {e!r}") from e

    @property
    def period(self):
        """2 pi / omega."""
        return _period(self._h)

    def __call__(self, t):
        """H(t) as an array of 3."""
        H = np.empty(3)
        st = _eval(self._h, float(t), ptr(H))
        if st != 0:
            self.raise_pending(st, "")
            check(st, f"H({t!r})")
        return H

    eval = __call__

    def __repr__(self):
        return f"Field({self.params!r})"


Field._destroy = staticmethod(_destroy)
Field._params_type, Field._get_params = FieldParams, staticmethod(_get_params)
