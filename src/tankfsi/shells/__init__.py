"""Axisymmetric geometrically nonlinear shells (issue 3): element kinematics (`kinematics`),
assembly (`assembly`, `structure`), sections and stresses (`section`, `stress`), loads
(`loads`), Newmark-Newton time integration (`newmark`), static load stepping (`static`),
dry modes (`modes`) and the construction from a case (`build`). See docs/shells.md."""

from .errors import ConvergenceError, ShellError
from .loads import PressureLoad, ShellLoad, body_load
from .modes import Modes, natural_modes
from .newmark import Newmark, Rayleigh, ShellState, run_prescribed
from .newton import NewtonOptions, NewtonReport
from .section import ShellSection
from .static import StaticResult, solve_static, static_equilibrium
from .stress import ShellStresses, shell_stresses
from .structure import ShellStructure, Supports, tank_supports

__all__ = ["ConvergenceError", "ShellError", "PressureLoad", "ShellLoad", "body_load", "Modes",
           "natural_modes", "Newmark", "Rayleigh", "ShellState", "run_prescribed",
           "NewtonOptions", "NewtonReport", "ShellSection", "StaticResult", "solve_static",
           "static_equilibrium", "ShellStresses", "shell_stresses", "ShellStructure", "Supports",
           "tank_supports"]
