"""A fuel solver for a validated case: tank boundary conditions, the frame body force of the
load section (read in the mesh's space), the initial free surface and tau_D (decision D23). The
mesh motion is the caller's (the model passes the ALE motion of `tankfsi.ale.motion_for_case`;
fixed-mesh analyses pass `StaticMesh`)."""

from __future__ import annotations

import dataclasses

from ..case import Case
from ..mesh.core import FuelMesh
from .boundary import tank_conditions
from .initial import perturbed_points
from .solver import FuelSolver, MeshMotion, uniform_body_force
from .timestep import TimeStepContext, divergence_time
from .wall_motion import RigidTank, WallMotion


def initial_mesh(case: Case, mesh: FuelMesh) -> FuelMesh:
    """The mesh with the free surface of `case.initial` (flat when the amplitude is 0)."""
    amplitude = case.initial.surface_amplitude
    if amplitude == 0:
        return mesh
    points = perturbed_points(mesh, case.geometry(), amplitude, case.initial.surface_mode)
    return dataclasses.replace(mesh, points=points)


def time_step_context(case: Case, mesh: FuelMesh, max_speed: float = 0.0) -> TimeStepContext:
    g = float(abs(mesh.space.body_force(case.load, 0.0)).max())
    return TimeStepContext(mesh.min_node_distance(), max_speed, g,
                           mesh.dim, case.fuel, case.numerics)


def _divergence_time(case: Case, mesh: FuelMesh) -> float:
    """tau_D (D23) for the acoustic steps of the 'paper' rule; 0 (the paper's 1/dt) for the
    'adaptive' and 'fixed' rules, whose steps are not far below tau_D. Measured on the coarse
    quick case (dt = 1e-4 s, tau_D = 6e-4 s): removing the divergence over tau_D instead of dt
    changed the bottom pressure at 20 ms by 20% and the peak deflection by 1.6%."""
    if case.numerics.time_step != "paper":
        return 0.0
    return divergence_time(time_step_context(case, mesh))


def solver_for_case(case: Case, mesh: FuelMesh, motion: MeshMotion,
                    wall: WallMotion | None = None, wall_slip: bool | None = None,
                    contact_line: str | None = None) -> FuelSolver:
    """`mesh` must already carry the initial surface (`initial_mesh`); default wall: rigid
    tank; wall_slip and contact_line default to the case's `numerics`."""
    n = case.numerics
    wall_slip = n.wall_slip if wall_slip is None else wall_slip
    return FuelSolver(mesh, case.fuel, tank_conditions(mesh, wall_slip),
                      wall if wall is not None else RigidTank(mesh),
                      uniform_body_force(lambda t: mesh.space.body_force(case.load, t)), motion,
                      divergence_time=_divergence_time(case, mesh),
                      contact_line=contact_line or n.contact_line,
                      pressure_solver=mesh.space.solver_choice("pressure", n.pressure_solver),
                      ordering=mesh.space.solver_choice("ordering", n.lu_ordering))
