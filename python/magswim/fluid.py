"""The force-coupling method fluid solver (include/magswim/fluid.h)."""

import ctypes
import enum

import numpy as np

from ._arrays import as_input, optional_input, output, ptr
from ._handle import Handle
from ._library import c_char_p, c_double, c_double_p, c_int, c_size_t, c_void_p, declare
from ._params import Params
from .errors import check


class Backend(enum.IntEnum):
    """Where the fluid is (ms_fluid_backend)."""
    UNBOUNDED = 0  #: unbounded, at rest at infinity
    PERIODIC = 1   #: triply periodic box
    WALL = 2       #: unbounded above a no-slip wall z = 0 (FORCES, TORQUES)
    PERIODIC_EWALD = 3  #: triply periodic box by the Ewald split (docs/fcm_periodic.md)


class Level(enum.IntEnum):
    """Which FCM multipoles are kept (ms_fcm_level)."""
    FORCES = 1   #: monopoles; self-rotation from the torque
    TORQUES = 2  #: monopoles and rotlets
    FULL = 3     #: monopoles, rotlets and stresslets (16)


class FluidParams(Params):
    """ms_fluid_params: viscosity, backend, level, stresslet_tol,
    stresslet_iter_max, dense_max, box (3), grid_tol, grid (3), support."""
    _fields_ = [("viscosity", c_double), ("backend", c_int), ("level", c_int),
                ("stresslet_tol", c_double), ("stresslet_iter_max", c_int),
                ("dense_max", c_size_t), ("box", c_double * 3), ("grid_tol", c_double),
                ("grid", c_int * 3), ("support", c_int)]
    _enums = {"backend": Backend, "level": Level}


_P = ctypes.POINTER
FluidParams._default = declare("ms_fluid_params_default", c_int, _P(FluidParams))
FluidParams._check = declare("ms_fluid_params_check", c_int, _P(FluidParams), c_char_p,
                             c_size_t)
_create_ex = declare("ms_fluid_create_ex", c_int, _P(FluidParams), c_size_t, c_double_p,
                     _P(c_void_p), c_char_p, c_size_t)
_destroy = declare("ms_fluid_destroy", None, c_void_p)
_n_particles = declare("ms_fluid_n_particles", c_size_t, c_void_p)
_get_params = declare("ms_fluid_get_params", c_int, c_void_p, _P(FluidParams))
_solve = declare("ms_fluid_solve", c_int, c_void_p, c_double_p, c_double_p, c_double_p,
                 c_double_p, c_double_p)
_stresslets = declare("ms_fluid_stresslets", c_int, c_void_p, c_double_p, c_size_t)
_velocity_at = declare("ms_fluid_velocity_at", c_int, c_void_p, c_size_t, c_double_p,
                       c_double_p)
_last_error = declare("ms_fluid_last_error", c_char_p, c_void_p)


class Fluid(Handle):
    """A solver for n particles: `Fluid(radii, params=None, **changes)`.

    `Fluid.for_swimmers(swimmers, ...)` makes the one a stepper of those
    swimmers needs (each swimmer's beads, then its sphere, swimmer after
    swimmer). Arrays are (n, 3) per particle, stresslets (n, 3, 3).
    `params` has the periodic grid and support the library chose.
    """

    def __init__(self, radii, params=None, **changes):
        p = (params.copy() if params is not None else FluidParams()).update(**changes)
        r = np.ascontiguousarray(radii, dtype=np.float64).ravel()
        h = c_void_p()
        msg = ctypes.create_string_buffer(512)
        st = _create_ex(ctypes.byref(p), r.size, ptr(r), ctypes.byref(h), msg, len(msg))
        check(st, lambda: msg.value.decode(errors="replace"))
        self._h = h
        self.n_particles = _n_particles(h)

    @classmethod
    def for_swimmers(cls, swimmers, params=None, **changes):
        """The solver for the particles of a swimmer or a list of swimmers."""
        if not isinstance(swimmers, (list, tuple)):
            swimmers = [swimmers]
        return cls(np.concatenate([s.radii for s in swimmers]), params, **changes)

    @property
    def last_error(self):
        """The message of the last failure ("" if none)."""
        return _last_error(self._h).decode(errors="replace")

    def solve(self, positions, forces, torques=None, out=None):
        """(velocities, rotation rates) of the particles at `positions` under
        `forces` and `torques` (None: none), eqs. (17)-(18); `out` may be a
        pair of (n, 3) float64 arrays to write into."""
        n = self.n_particles
        pos = as_input(positions, 3 * n, "positions")
        f = as_input(forces, 3 * n, "forces")
        t = optional_input(torques, 3 * n, "torques")
        vel = output(None if out is None else out[0], (n, 3), "velocities")
        rot = output(None if out is None else out[1], (n, 3), "rotation rates")
        check(_solve(self._h, ptr(pos), ptr(f), ptr(t), ptr(vel), ptr(rot)),
              lambda: self.last_error)
        return vel, rot

    def stresslets(self, out=None):
        """The stresslets S^n of the last solve, (n, 3, 3) (zero below FULL)."""
        S = output(out, (self.n_particles, 3, 3), "stresslets")
        check(_stresslets(self._h, ptr(S), S.size), lambda: self.last_error)
        return S

    def velocity_at(self, points, out=None):
        """The fluid velocity of the last solve at points ((m, 3); unbounded and
        wall backends, for the wall at z >= 0)."""
        pts = np.ascontiguousarray(points, dtype=np.float64)
        if pts.size % 3:
            raise ValueError(f"points: {pts.size} values, not a multiple of 3")
        m = pts.size // 3
        u = output(out, (m, 3), "velocities")
        check(_velocity_at(self._h, m, ptr(pts), ptr(u)), lambda: self.last_error)
        return u

    def __repr__(self):
        return f"Fluid(n_particles={self.n_particles}, {self.params!r})"


Fluid._destroy = staticmethod(_destroy)
Fluid._params_type, Fluid._get_params = FluidParams, staticmethod(_get_params)
