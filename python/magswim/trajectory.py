"""The trajectory writer (include/magswim/trajectory.h): frames at fixed
output times as extended XYZ (OVITO, ASE) and VTK PolyData with a .pvd time
index (ParaView)."""

import ctypes
import enum
import os

from ._handle import Handle
from ._library import c_char_p, c_double, c_size_t, c_uint64, c_void_p, declare
from ._params import Params
from .errors import Status, check


class Format(enum.IntFlag):
    """The files a writer produces (ms_trajectory_format), combined with |."""
    XYZ = 1  #: extended XYZ, P.xyz
    VTP = 2  #: VTK XML PolyData per frame, P_NNNNNN.vtp, and P.pvd (raw binary arrays)
    VTP_ASCII = 4  #: with VTP: the .vtp arrays as ASCII text


class Fields(enum.IntFlag):
    """Optional per-particle data (ms_trajectory_field), combined with |."""
    MOMENTS = 1     #: induced magnetic moments
    FORCES = 2      #: magnetic, elastic and hydrodynamic forces
    VELOCITIES = 4  #: velocities and rotation rates


class TrajectoryParams(Params):
    """ms_trajectory_params: formats (Format flags), fields (Fields flags),
    interval (time between frames, > 0; no default)."""
    _fields_ = [("formats", ctypes.c_uint), ("fields", ctypes.c_uint), ("interval", c_double)]

    def __setattr__(self, name, value):
        # flags: a Format/Fields value, an int, or names ("xyz|vtp", ["xyz", "vtp"])
        if name in ("formats", "fields"):
            if not isinstance(value, int):
                kind = Format if name == "formats" else Fields
                names = value.split("|") if isinstance(value, str) else value
                flags = kind(0)
                for n in names:
                    flags |= kind[n.strip().upper()]
                value = flags
            value = int(value)
        super().__setattr__(name, value)


_P = ctypes.POINTER
TrajectoryParams._default = declare("ms_trajectory_params_default", ctypes.c_int,
                                    _P(TrajectoryParams))
TrajectoryParams._check = declare("ms_trajectory_params_check", ctypes.c_int,
                                  _P(TrajectoryParams), c_char_p, c_size_t)
_create = declare("ms_trajectory_create", ctypes.c_int, _P(TrajectoryParams), c_void_p,
                  c_char_p, _P(c_void_p), c_char_p, c_size_t)
_destroy = declare("ms_trajectory_destroy", None, c_void_p)
_advance = declare("ms_trajectory_advance", ctypes.c_int, c_void_p, c_double)
_write = declare("ms_trajectory_write", ctypes.c_int, c_void_p)
_frames = declare("ms_trajectory_frames", c_uint64, c_void_p)
_next_time = declare("ms_trajectory_next_time", c_double, c_void_p)
_last_error = declare("ms_trajectory_last_error", c_char_p, c_void_p)


class Trajectory(Handle):
    """`Trajectory(stepper, path, interval, params=None, **changes)`: a writer
    that records `stepper` into files named from the prefix `path`
    (path.xyz, path.pvd, path_000000.vtp, ...), writing the current state as
    its first frame. `advance(t_end)` steps to t_end writing every frame on
    the way; `write()` adds a frame now. Keeps a reference to the stepper.
    """

    def __init__(self, stepper, path, interval=None, params=None, **changes):
        p = (params.copy() if params is not None else TrajectoryParams()).update(**changes)
        if interval is not None:
            p.interval = float(interval)
        self.stepper = stepper
        h = c_void_p()
        msg = ctypes.create_string_buffer(512)
        check(_create(ctypes.byref(p), stepper.handle, os.fsencode(path), ctypes.byref(h), msg,
                      len(msg)),
              lambda: msg.value.decode(errors="replace"))
        self._h = h
        self.path = os.fspath(path)

    @property
    def last_error(self):
        """The message of the last failure ("" if none)."""
        return _last_error(self._h).decode(errors="replace")

    def _check(self, st):
        if st == Status.ERR_CALLBACK:
            # a field callback's exception, if that is what stopped the run
            self.stepper.field.raise_pending(st, self.last_error)
        check(st, lambda: self.last_error)

    def advance(self, t_end):
        """Advances the stepper to t_end, writing the frames due on the way."""
        self._check(_advance(self._h, float(t_end)))

    def write(self):
        """Writes the stepper's current state as a frame now."""
        self._check(_write(self._h))

    @property
    def frames(self):
        """Frames written so far."""
        return _frames(self._h)

    @property
    def next_time(self):
        """Time of the next scheduled frame."""
        return _next_time(self._h)

    def close(self):
        """Closes the files (also done when the object goes away)."""
        self.__del__()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


Trajectory._destroy = staticmethod(_destroy)
