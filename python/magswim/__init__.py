"""magswim: Python interface to libmagswim, the magnetic microswimmer library.

The C library's objects as classes: Swimmer, Field (also with a Python
callback for H(t)), Fluid, Stepper (with checkpoints); their parameter
structures (SwimmerParams, Dimensionless, FieldParams, FluidParams,
StepperParams) filled with the library's defaults; the far-field analysis
in magswim.farfield; the trajectory writer (Trajectory). Arrays are NumPy float64, one row per particle. A failed
call raises MagswimError carrying the library's status and message.
"""

from . import farfield
from ._library import LIBRARY_ENV, lib, library_path
from .errors import MagswimError, Status, strerror
from .field import Field, FieldKind, FieldParams
from .fluid import Backend, Fluid, FluidParams, Level
from .stepper import Evaluation, Method, Stepper, StepperParams
from .swimmer import Dimensionless, Swimmer, SwimmerParams
from .threads import blas_threads
from .trajectory import Trajectory, TrajectoryParams

#: The version of the loaded C library, "MAJOR.MINOR.PATCH".
__version__ = lib.ms_version_string().decode()

__all__ = ["Backend", "Dimensionless", "Evaluation", "Field", "FieldKind", "FieldParams",
           "Fluid", "FluidParams", "LIBRARY_ENV", "Level", "MagswimError", "Method", "Status",
           "Stepper", "StepperParams", "Swimmer", "SwimmerParams", "Trajectory",
           "TrajectoryParams", "blas_threads", "farfield",
           "library_path", "strerror"]
