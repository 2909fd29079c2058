"""Far-field multipole analysis (include/magswim/farfield.h).

Tensors are (3, 3) arrays, G[i, j] = G_ij; particle arrays (n, 3) and
stresslets (n, 3, 3), as the stepper's evaluate() returns them.
"""

import ctypes
import enum

import numpy as np

from ._arrays import as_input, optional_input, ptr
from ._library import c_double, c_double_p, c_int, c_size_t, declare
from .errors import check

_P = ctypes.POINTER
_dipole = declare("ms_farfield_dipole", c_int, c_double_p, c_double_p, c_double_p)
_total = declare("ms_farfield_total", c_int, c_size_t, c_double_p, c_double_p, c_double_p,
                 c_double_p, c_double_p, c_double_p, c_double_p)
_split = declare("ms_farfield_split", c_int, c_double_p, c_double_p, c_double_p, c_double_p)
_torque = declare("ms_farfield_torque", c_int, c_double_p, c_double_p)
_flow = declare("ms_farfield_flow", c_int, c_double_p, c_double_p, c_double, c_double_p,
                c_double_p)
_pair = {name: declare("ms_farfield_" + name, c_int, c_double_p, c_double, c_double,
                       c_double_p)
         for name in ("repulsion", "precession", "consecutive")}


def _tensor(G, name):
    return as_input(G, 9, name)


def dipole(torque, stresslet=None):
    """The FCM dipole G = S + A(tau) of one particle (after eq. 15)."""
    G = np.empty((3, 3))
    check(_dipole(ptr(optional_input(stresslet, 9, "stresslet")),
                  ptr(as_input(torque, 3, "torque")), ptr(G)))
    return G


def total(positions, forces, yref, torques=None, stresslets=None):
    """(G^T, total force): the effective force dipole (A1) of n particles
    about yref, and the sum of their forces."""
    pos = np.ascontiguousarray(positions, dtype=np.float64)
    n = pos.size // 3
    if n == 0 or pos.size % 3:
        raise ValueError(f"positions: {pos.size} values, not 3 per particle")
    GT = np.empty((3, 3))
    ftot = np.empty(3)
    check(_total(n, ptr(pos), ptr(as_input(forces, 3 * n, "forces")),
                 ptr(optional_input(torques, 3 * n, "torques")),
                 ptr(optional_input(stresslets, 9 * n, "stresslets")),
                 ptr(as_input(yref, 3, "yref")), ptr(GT), ptr(ftot)))
    return GT, ftot


def split(G):
    """(G^S, G^A, trace): the stresslet (A2), the antisymmetric part (A3), G_kk."""
    GS, GA, tr = np.empty((3, 3)), np.empty((3, 3)), c_double()
    check(_split(ptr(_tensor(G, "G")), ptr(GS), ptr(GA), ctypes.byref(tr)))
    return GS, GA, tr.value


def torque(G):
    """The torque T_k = eps_kij G_ij a dipole carries."""
    T = np.empty(3)
    check(_torque(ptr(_tensor(G, "G")), ptr(T)))
    return T


def flow(GS, GA, eta, x):
    """The leading far flow (A4) at x (relative to Y_ref) in a fluid of viscosity eta."""
    v = np.empty(3)
    check(_flow(ptr(_tensor(GS, "GS")), ptr(_tensor(GA, "GA")), float(eta),
                ptr(as_input(x, 3, "x")), ptr(v)),
          "eta must be > 0, x != 0 and every value finite")
    return v


def _pair_velocity(name, G, eta, h):
    v = c_double()
    check(_pair[name](ptr(_tensor(G, "G")), float(eta), float(h), ctypes.byref(v)),
          "eta and the separation must be finite and > 0")
    return v.value


def repulsion(GS, eta, h):
    """Side-by-side repulsion velocity, eqs. (27)-(28), at separation h along z."""
    return _pair_velocity("repulsion", GS, eta, h)


def precession(GA, eta, h):
    """Side-by-side precession velocity in a rotating field, eq. (29)."""
    return _pair_velocity("precession", GA, eta, h)


def consecutive(GS, eta, d):
    """Consecutive swimmers' relative velocity, eq. (30), at separation d along x."""
    return _pair_velocity("consecutive", GS, eta, d)


class MeanMode(enum.IntEnum):
    """How samples enter a Mean (ms_farfield_mean_mode)."""
    EMPTY = 0
    WEIGHTED = 1
    TRAPEZOID = 2


class Mean(ctypes.Structure):
    """A running compensated mean of 3 x 3 tensors (ms_farfield_mean), for
    period averages: add(X, w) with weights, or add_trapezoid(t, X) with
    times; get() returns (mean, total weight). Plain data: copy() forks it."""
    _fields_ = [("sum", c_double * 9), ("sum_comp", c_double * 9), ("weight", c_double),
                ("weight_comp", c_double), ("t_last", c_double), ("x_last", c_double * 9),
                ("count", c_size_t), ("mode", c_int)]

    def reset(self):
        """Empties the mean."""
        check(_mean_reset(ctypes.byref(self)))

    def add(self, X, w):
        """Adds the sample X with weight w >= 0."""
        check(_mean_add(ctypes.byref(self), ptr(_tensor(X, "X")), float(w)),
              lambda: self._refusal("weighted", "w must be finite and >= 0"))

    def add_trapezoid(self, t, X):
        """Adds the sample X at time t (after the previous sample's time)."""
        check(_mean_add_trapezoid(ctypes.byref(self), float(t), ptr(_tensor(X, "X"))),
              lambda: self._refusal("trapezoid", f"t = {t!r} must come after "
                                                 f"t_last = {self.t_last!r}"))

    def get(self):
        """(mean as (3, 3), total weight); MS_ERR_STATE while the weight is zero."""
        M, w = np.empty((3, 3)), c_double()
        check(_mean_get(ctypes.byref(self), ptr(M), ctypes.byref(w)),
              "no weight yet" if self.weight == 0 else "")
        return M, w.value

    def copy(self):
        """An independent copy (the mean so far)."""
        c = Mean()
        ctypes.memmove(ctypes.byref(c), ctypes.byref(self), ctypes.sizeof(self))
        return c

    def _refusal(self, mode, otherwise):
        if self.mode not in (MeanMode.EMPTY, MeanMode[mode.upper()]):
            return f"this mean takes samples in the {MeanMode(self.mode).name.lower()} mode"
        return otherwise


_mean_reset = declare("ms_farfield_mean_reset", c_int, _P(Mean))
_mean_add = declare("ms_farfield_mean_add", c_int, _P(Mean), c_double_p, c_double)
_mean_add_trapezoid = declare("ms_farfield_mean_add_trapezoid", c_int, _P(Mean), c_double,
                              c_double_p)
_mean_get = declare("ms_farfield_mean_get", c_int, _P(Mean), c_double_p, c_double_p)
