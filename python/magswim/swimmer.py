"""A magnetic swimmer: N beads and a tethered sphere (include/magswim/swimmer.h)."""

import ctypes

import numpy as np

from ._arrays import as_input, output, ptr
from ._handle import Handle
from ._library import c_char_p, c_double, c_double_p, c_int, c_size_t, c_void_p, declare
from ._params import Params
from .errors import check
from .field import FieldKind, FieldParams


class SwimmerParams(Params):
    """ms_swimmer_params: n_beads, bead_radius, link_length, sphere_radius,
    chi, kappa, twist_modulus (units of the caller)."""
    _fields_ = [("n_beads", c_int), ("bead_radius", c_double), ("link_length", c_double),
                ("sphere_radius", c_double), ("chi", c_double), ("kappa", c_double),
                ("twist_modulus", c_double)]

    def derived(self):
        """(L, K_b): the filament length N(2a + l) - l and the effective
        bending modulus (2a + l) kappa / l."""
        L, K_b = c_double(), c_double()
        check(_derived(ctypes.byref(self), ctypes.byref(L), ctypes.byref(K_b)), self.check)
        return L.value, K_b.value


class Dimensionless(Params):
    """ms_dimensionless: Mn (24), Sp (25), h0, C_over_kappa, R_over_L, n_beads,
    bead_radius, link_length, chi, viscosity, mu0, omega. Defaults: the paper's
    interaction-study swimmer."""
    _fields_ = [("Mn", c_double), ("Sp", c_double), ("h0", c_double),
                ("C_over_kappa", c_double), ("R_over_L", c_double), ("n_beads", c_int),
                ("bead_radius", c_double), ("link_length", c_double), ("chi", c_double),
                ("viscosity", c_double), ("mu0", c_double), ("omega", c_double)]

    def to_params(self, field=None):
        """(SwimmerParams, FieldParams) of this description. field: a
        FieldParams whose kind and phase are kept (default planar), or a
        FieldKind or its name."""
        if field is None or isinstance(field, (str, int)):
            kind = FieldKind.PLANAR if field is None else field
            field = FieldParams(kind=kind)
        else:
            field = field.copy()
        sw = SwimmerParams()
        check(_to_params(ctypes.byref(self), ctypes.byref(sw), ctypes.byref(field)),
              self.check)
        return sw, field

    @classmethod
    def from_params(cls, swimmer, field, viscosity=1.0):
        """The dimensionless numbers of a swimmer in a field and a fluid of
        viscosity eta."""
        d = cls()
        check(_from_params(ctypes.byref(swimmer), ctypes.byref(field), float(viscosity),
                           ctypes.byref(d)),
              lambda: swimmer.check() or field.check() or
              "viscosity must be > 0 and chi in (0, 6)")
        return d


_P = ctypes.POINTER
SwimmerParams._default = declare("ms_swimmer_params_default", c_int, _P(SwimmerParams))
SwimmerParams._check = declare("ms_swimmer_params_check", c_int, _P(SwimmerParams), c_char_p,
                               c_size_t)
Dimensionless._default = declare("ms_dimensionless_default", c_int, _P(Dimensionless))
# the ranges, and the swimmer and field the numbers give, as the conversion checks them
Dimensionless._check = declare("ms_dimensionless_check", c_int, _P(Dimensionless), c_char_p,
                               c_size_t)
_derived = declare("ms_swimmer_params_derived", c_int, _P(SwimmerParams), c_double_p,
                   c_double_p)
_to_params = declare("ms_dimensionless_to_params", c_int, _P(Dimensionless),
                     _P(SwimmerParams), _P(FieldParams))
_from_params = declare("ms_dimensionless_from_params", c_int, _P(SwimmerParams),
                       _P(FieldParams), c_double, _P(Dimensionless))
_create = declare("ms_swimmer_create", c_int, _P(SwimmerParams), _P(c_void_p))
_destroy = declare("ms_swimmer_destroy", None, c_void_p)
_get_params = declare("ms_swimmer_get_params", c_int, c_void_p, _P(SwimmerParams))
_n_particles = declare("ms_swimmer_n_particles", c_size_t, c_void_p)
_place = declare("ms_swimmer_place", c_int, c_void_p, c_double_p, c_double_p)
_get_positions = declare("ms_swimmer_get_positions", c_int, c_void_p, c_double_p, c_size_t)
_set_positions = declare("ms_swimmer_set_positions", c_int, c_void_p, c_double_p, c_size_t)
_get_axes = declare("ms_swimmer_get_axes", c_int, c_void_p, c_double_p, c_size_t)
_set_axes = declare("ms_swimmer_set_axes", c_int, c_void_p, c_double_p, c_size_t)
_sphere_centre = declare("ms_swimmer_sphere_centre", c_int, c_void_p, c_double_p)
_last_error = declare("ms_swimmer_last_error", c_char_p, c_void_p)


class Swimmer(Handle):
    """A swimmer in the straight configuration: `Swimmer(params=None, **changes)`.

    Particles 0..N-1 are the beads, N the tethered sphere. Positions are
    arrays of shape (N + 1, 3), axes (N + 1, 3, 3) with rows t, p, q.
    A stepper that moves the swimmer writes its state back after every step.
    """

    def __init__(self, params=None, **changes):
        p = (params.copy() if params is not None else SwimmerParams()).update(**changes)
        h = c_void_p()
        check(_create(ctypes.byref(p), ctypes.byref(h)), p.check)
        self._h = h
        self.n_particles = _n_particles(h)
        self._params = p

    @property
    def length(self):
        """The filament length L = N(2a + l) - l."""
        return self._params.derived()[0]

    @property
    def radii(self):
        """The N + 1 particle radii: the beads', then the sphere's."""
        r = np.full(self.n_particles, self._params.bead_radius)
        r[-1] = self._params.sphere_radius
        return r

    def place(self, sphere_centre=(0.0, 0.0, 0.0), frame=np.eye(3)):
        """The straight configuration with the sphere at sphere_centre and
        the chain along -e1 of frame (rows e1, e2, e3, orthonormal)."""
        c = as_input(sphere_centre, 3, "sphere_centre")
        f = as_input(frame, 9, "frame")
        check(_place(self._h, ptr(c), ptr(f)), lambda: self.last_error)

    def get_positions(self, out=None):
        """The particle centres, (N + 1, 3); into `out` if given."""
        a = output(out, (self.n_particles, 3), "positions")
        check(_get_positions(self._h, ptr(a), a.size))
        return a

    def set_positions(self, positions):
        """Replaces the centres ((N + 1) x 3 values); refused (MS_ERR_OVERLAP)
        when two particles touch."""
        a = as_input(positions, 3 * self.n_particles, "positions")
        check(_set_positions(self._h, ptr(a), a.size), lambda: self.last_error)

    positions = property(get_positions, set_positions,
                         doc="The particle centres, an (N + 1, 3) array (a copy).")

    def get_axes(self, out=None):
        """The body axes (t, p, q) of every particle, (N + 1, 3, 3); into `out` if given."""
        a = output(out, (self.n_particles, 3, 3), "axes")
        check(_get_axes(self._h, ptr(a), a.size))
        return a

    def set_axes(self, axes):
        """Replaces the axes ((N + 1) x 9 values, each frame orthonormal and
        right-handed to 1e-9)."""
        a = as_input(axes, 9 * self.n_particles, "axes")
        check(_set_axes(self._h, ptr(a), a.size), lambda: self.last_error)

    axes = property(get_axes, set_axes, doc="The body axes, an (N + 1, 3, 3) array (a copy).")

    @property
    def last_error(self):
        """The message of the last failure ("" if none)."""
        return _last_error(self._h).decode(errors="replace")

    @property
    def sphere_centre(self):
        """The centre of the tethered sphere (whose motion defines the speed)."""
        c = np.empty(3)
        check(_sphere_centre(self._h, ptr(c)))
        return c

    def __repr__(self):
        return f"Swimmer({self._params!r})"


Swimmer._destroy = staticmethod(_destroy)
Swimmer._params_type, Swimmer._get_params = SwimmerParams, staticmethod(_get_params)
