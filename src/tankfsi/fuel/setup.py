"""A fuel solver for a validated case: tank boundary conditions, the frame body force of the
load section, the ALE mesh motion, the initial free surface and tau_D (decision D23)."""

from __future__ import annotations

import dataclasses

from ..case import Case
from ..load import body_force
from ..mesh.core import FuelMesh
from .boundary import tank_conditions
from .initial import perturbed_points
from .solver import FuelSolver, MeshMotion, uniform_body_force
from .timestep import TimeStepContext, divergence_time, min_edge_length
from .wall_motion import RigidTank, WallMotion


def initial_mesh(case: Case, mesh: FuelMesh) -> FuelMesh:
    """The mesh with the free surface of `case.initial` (flat when the amplitude is 0)."""
    amplitude = case.initial.surface_amplitude
    if amplitude == 0:
        return mesh
    points = perturbed_points(mesh, case.geometry(), amplitude, case.initial.surface_mode)
    return dataclasses.replace(mesh, points=points)


def time_step_context(case: Case, mesh: FuelMesh, max_speed: float = 0.0) -> TimeStepContext:
    g = float(abs(body_force(case.load, 0.0)).max())
    return TimeStepContext(min_edge_length(mesh.points, mesh.cells), max_speed, g, mesh.dim,
                           case.fuel, case.numerics)


def solver_for_case(case: Case, mesh: FuelMesh, wall: WallMotion | None = None,
                    motion: MeshMotion | None = None, wall_slip: bool = False) -> FuelSolver:
    """`mesh` must already carry the initial surface (`initial_mesh`); default wall: rigid
    tank; default motion: `tankfsi.ale.ALEMotion` (Section 3.2)."""
    if motion is None:
        from ..ale import ALEMotion

        motion = ALEMotion(mesh, case.numerics, wall_slip=wall_slip)
    return FuelSolver(mesh, case.fuel, tank_conditions(mesh, wall_slip),
                      wall if wall is not None else RigidTank(mesh),
                      uniform_body_force(lambda t: body_force(case.load, t)), motion,
                      divergence_time=divergence_time(time_step_context(case, mesh)))
