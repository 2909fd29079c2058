"""Time integration of a scene (include/magswim/stepper.h) and its checkpoints."""

import collections
import ctypes
import enum
import os

import numpy as np

from ._arrays import output, ptr
from ._handle import Handle
from ._library import (c_char_p, c_double, c_double_p, c_int, c_size_t, c_uint64, c_void_p,
                       declare)
from ._params import Params
from .errors import MagswimError, Status, check
from .fluid import Fluid
from .swimmer import Swimmer


class Method(enum.IntEnum):
    """Time integration method (ms_method)."""
    IMPLICIT = 0  #: BDF2 + modified Newton (default)
    EXPLICIT = 1  #: the paper's explicit second-order scheme


class StepperParams(Params):
    """ms_stepper_params: method, dt, t0, length_tol, penalty_scale,
    magnetic_cross_coupling, newton_tol, newton_max_iter, tol."""
    _fields_ = [("method", c_int), ("dt", c_double), ("t0", c_double),
                ("length_tol", c_double), ("penalty_scale", c_double),
                ("magnetic_cross_coupling", c_int), ("newton_tol", c_double),
                ("newton_max_iter", c_int), ("tol", c_double)]
    _enums = {"method": Method}


class _Evaluation(ctypes.Structure):
    _fields_ = [(n, c_double_p) for n in ("force", "torque", "moment", "vel", "rot",
                                          "stresslet")]


class _Profile(ctypes.Structure):
    _fields_ = [(n, c_double) for n in ("magnetics", "links", "mobility", "jacobian",
                                        "linear_algebra", "checks", "total")]


#: ms_stepper_evaluate's outputs, arrays (n, 3) (stresslet (n, 3, 3)).
Evaluation = collections.namedtuple("Evaluation",
                                    "force torque moment vel rot stresslet")

#: ms_progress_fn: ms_status (*)(double t, double t_end, uint64_t steps, void *user)
PROGRESS_FN = ctypes.CFUNCTYPE(c_int, c_double, c_double, c_uint64, c_void_p)

_P = ctypes.POINTER
StepperParams._default = declare("ms_stepper_params_default", c_int, _P(StepperParams))
StepperParams._check = declare("ms_stepper_params_check", c_int, _P(StepperParams), c_char_p,
                               c_size_t)
_create_ex = declare("ms_stepper_create_ex", c_int, _P(StepperParams), _P(c_void_p),
                     c_size_t, c_void_p, c_void_p, _P(c_void_p), c_char_p, c_size_t)
_destroy = declare("ms_stepper_destroy", None, c_void_p)
_step = declare("ms_stepper_step", c_int, c_void_p)
_advance = declare("ms_stepper_advance", c_int, c_void_p, c_double)
_set_progress = declare("ms_stepper_set_progress", c_int, c_void_p, PROGRESS_FN, c_void_p)
_counters = {name: declare("ms_stepper_" + name, c_uint64, c_void_p)
             for name in ("steps", "rhs_evals", "jacobian_builds", "rejected_steps")}
_time = declare("ms_stepper_time", c_double, c_void_p)
_dt = declare("ms_stepper_dt", c_double, c_void_p)
_max_length_error = declare("ms_stepper_max_length_error", c_double, c_void_p)
_link_extremes = declare("ms_stepper_link_extremes", c_int, c_void_p, c_double_p, c_double_p)
_n_particles = declare("ms_stepper_n_particles", c_size_t, c_void_p)
_last_error = declare("ms_stepper_last_error", c_char_p, c_void_p)
_last_velocities = declare("ms_stepper_last_velocities", c_int, c_void_p, c_double_p,
                           c_double_p, c_size_t)
_evaluate = declare("ms_stepper_evaluate", c_int, c_void_p, _P(_Evaluation), c_size_t)
_get_profile = declare("ms_stepper_get_profile", c_int, c_void_p, _P(_Profile))
_stiffness = declare("ms_stepper_stiffness", c_int, c_void_p, c_double_p, c_double_p)
_state_size = declare("ms_stepper_state_size", c_size_t, c_void_p)
_save = declare("ms_stepper_save", c_int, c_void_p, c_void_p, c_size_t)
_restore = declare("ms_stepper_restore", c_int, c_void_p, c_void_p, c_size_t)
_checkpoint_write = declare("ms_stepper_checkpoint_write", c_int, c_void_p, c_char_p)
_checkpoint_read = declare("ms_stepper_checkpoint_read", c_int, c_void_p, c_char_p)


class Stepper(Handle):
    """`Stepper(swimmers, field, fluid=None, params=None, **changes)`.

    swimmers: a Swimmer or a list of distinct ones; field: a Field; fluid: a
    Fluid made for exactly these particles (default
    `Fluid.for_swimmers(swimmers)` with the library's defaults). The stepper
    keeps references to all of them, so they outlive it. After every step the
    swimmers hold the new state. A failed step raises MagswimError with the
    library's message and leaves the state at the last accepted step.
    """

    def __init__(self, swimmers, field, fluid=None, params=None, **changes):
        if isinstance(swimmers, Swimmer):
            swimmers = [swimmers]
        self.swimmers = list(swimmers)
        self.field = field
        self.fluid = fluid if fluid is not None else Fluid.for_swimmers(self.swimmers)
        p = (params.copy() if params is not None else StepperParams()).update(**changes)
        handles = (c_void_p * len(self.swimmers))(*[s.handle.value for s in self.swimmers])
        h = c_void_p()
        msg = ctypes.create_string_buffer(512)
        check(_create_ex(ctypes.byref(p), handles, len(self.swimmers), field.handle,
                         self.fluid.handle, ctypes.byref(h), msg, len(msg)),
              lambda: msg.value.decode(errors="replace"))
        self._h = h
        self.n_particles = _n_particles(h)
        self._progress = None
        self._progress_error = None

    def _check(self, st):
        if st == 0:
            return
        msg = self.last_error
        if st == Status.ERR_CALLBACK:
            e, self._progress_error = self._progress_error, None
            if e is not None:
                if isinstance(e, KeyboardInterrupt):
                    raise e
                raise MagswimError(st, f"the progress callback raised {e!r}") from e
            self.field.raise_pending(st, msg)
        raise MagswimError(st, msg)

    def step(self):
        """One step (implicit: retried at half the size on failure, down to dt / 4096)."""
        self._check(_step(self._h))

    def advance(self, t_end, progress=None):
        """Steps until the time reaches t_end (landing on it exactly).

        progress: optional `f(t, t_end, steps)` called after every accepted
        step; a False return stops the advance at that step (advance then
        returns False), an exception stops it and is raised as the cause of a
        MagswimError. Returns True when t_end was reached.
        """
        if progress is None:
            self._check(_advance(self._h, float(t_end)))
            return True
        stopped = []

        def tramp(t, te, steps, user):
            # Inside a C call: nothing may propagate out of it.
            try:
                if progress(t, te, steps) is False:
                    stopped.append(True)
                    return Status.ERR_CALLBACK
                return Status.OK
            except BaseException as e:  # noqa: B902
                self._progress_error = e
                return Status.ERR_CALLBACK

        fn = PROGRESS_FN(tramp)
        check(_set_progress(self._h, fn, None))
        try:
            st = _advance(self._h, float(t_end))
        finally:
            _set_progress(self._h, PROGRESS_FN(), None)
        if st == Status.ERR_CALLBACK and stopped:
            return False
        self._check(st)
        return True

    @property
    def time(self):
        """The current time."""
        return _time(self._h)

    @property
    def dt(self):
        """The step in use (adaptive: the next step the controller will try)."""
        return _dt(self._h)

    @property
    def steps(self):
        """Accepted steps since creation."""
        return _counters["steps"](self._h)

    @property
    def rhs_evals(self):
        """Right-hand-side (force) evaluations so far."""
        return _counters["rhs_evals"](self._h)

    @property
    def jacobian_builds(self):
        """Newton matrix factorisations so far."""
        return _counters["jacobian_builds"](self._h)

    @property
    def rejected_steps(self):
        """Implicit attempts retried at half the size."""
        return _counters["rejected_steps"](self._h)

    @property
    def max_length_error(self):
        """The largest relative link length error of the accepted states."""
        return _max_length_error(self._h)

    def link_extremes(self):
        """(largest link rotation, largest tension number) of the accepted states."""
        r, t = c_double(), c_double()
        check(_link_extremes(self._h, ctypes.byref(r), ctypes.byref(t)))
        return r.value, t.value

    @property
    def last_error(self):
        """The message of the last failure ("" if none)."""
        return _last_error(self._h).decode(errors="replace")

    def last_velocities(self):
        """(velocities, rotation rates) of the last step, (n, 3) each."""
        v = np.empty((self.n_particles, 3))
        w = np.empty((self.n_particles, 3))
        self._check(_last_velocities(self._h, ptr(v), ptr(w), v.size))
        return v, w

    def evaluate(self, out=None):
        """Forces (magnetic + elastic), elastic torques, induced moments,
        velocities, rotation rates and stresslets at the current state, from
        a fresh solve: an Evaluation of arrays. out: an Evaluation to fill."""
        n = self.n_particles
        shapes = [(n, 3)] * 5 + [(n, 3, 3)]
        arrays = [output(None if out is None else o, s, name)
                  for o, s, name in zip(out or [None] * 6, shapes, Evaluation._fields)]
        e = _Evaluation(*[a.ctypes.data_as(c_double_p) for a in arrays])
        self._check(_evaluate(self._h, ctypes.byref(e), n))
        return Evaluation(*arrays)

    def profile(self):
        """Seconds of wall time by part since creation: a dict of magnetics,
        links, mobility, jacobian, linear_algebra, checks, total."""
        p = _Profile()
        check(_get_profile(self._h, ctypes.byref(p)))
        return {n: getattr(p, n) for n, _ in _Profile._fields_}

    def stiffness(self):
        """(largest |lambda| of the linearised dynamics, |Im lambda| / |lambda|)."""
        r, i = c_double(), c_double()
        self._check(_stiffness(self._h, ctypes.byref(r), ctypes.byref(i)))
        return r.value, i.value

    def save(self):
        """The complete integrator state as bytes (see restore())."""
        buf = ctypes.create_string_buffer(_state_size(self._h))
        self._check(_save(self._h, buf, len(buf)))
        return buf.raw

    def restore(self, state):
        """Restores a state from save() of a stepper of the same scene; the
        swimmers take the restored positions and axes."""
        data = state if isinstance(state, bytes) else bytes(state)
        self._check(_restore(self._h, data, len(data)))

    def checkpoint_write(self, path):
        """Writes the state to a file atomically."""
        self._check(_checkpoint_write(self._h, os.fsencode(path)))

    def checkpoint_read(self, path):
        """Reads a checkpoint_write() file of the same scene."""
        self._check(_checkpoint_read(self._h, os.fsencode(path)))

    def __repr__(self):
        return (f"Stepper({len(self.swimmers)} swimmer(s), {self.n_particles} particles, "
                f"t = {self.time:g})")



Stepper._destroy = staticmethod(_destroy)
