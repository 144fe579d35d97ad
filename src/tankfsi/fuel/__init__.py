"""Fuel: axisymmetric incompressible Navier-Stokes in ALE form (Eq. (14)), Q1-Q1, solved by
the paper's C-fractional step (Eqs. (21)-(31), Appendix (A1)-(A10))."""

from .boundary import BoundaryCondition, tank_conditions
from .solver import (FuelSolver, FuelState, MeshUpdate, Prediction, StaticMesh, StepReport,
                     uniform_body_force)
from .timestep import (TIME_STEP_RULES, TimeStepContext, divergence_time, min_edge_length,
                       time_step)
from .wall_motion import (NodeSetMotion, RigidTank, VelocityField, WallMotion, oscillating_wall,
                          piston_bottom, wall_acceleration)

__all__ = ["BoundaryCondition", "tank_conditions", "FuelSolver", "FuelState", "MeshUpdate",
           "Prediction", "StaticMesh", "StepReport", "uniform_body_force", "TIME_STEP_RULES",
           "TimeStepContext", "divergence_time", "min_edge_length", "time_step", "NodeSetMotion", "RigidTank",
           "VelocityField", "WallMotion", "oscillating_wall", "piston_bottom",
           "wall_acceleration"]
