"""The ALE mesh motion in 3D (D98) with the fuel on hexahedra (fuel/kernels/hex8.py): the
axisymmetric (0,1) sloshing mode eta = A J0(xi r / R) in the 3D tank mesh (O-grid hexahedra,
mesh/cartesian3d.py), slip walls, 1 g, as tests/test_fuel_sloshing.py runs it in the meridian
plane.

References: (1) the axisymmetric solver on the same mesh (the 3D mesh is the meridian mesh swept
round the axis, D110): an independent code path (quad kernels, boundary chains) with the same
spatial resolution, so the two frequencies agree to the 3D mesh's circumferential
discretization: measured over 1.5 periods 13.037 (3D) and 13.067 rad/s (2D), -0.2%, tolerance
1%; (2) the analytic omega^2 = (g xi / R) tanh(xi h / R) (validation-references.md), 13.707
rad/s, within 6% on this coarse mesh (measured -4.9%; the 2D solver gives -1.75% at half the
element size). The free surface keeps its
volume (Eq. (36)) and the mesh its quality (no fold: the sliding boundary nodes move along their
normal only).
"""

import dataclasses

import numpy as np
import pytest
from test_fuel_sloshing import FILL, fit_damped_cosine, sloshing_case, surface_history, theory

from tankfsi.ale import ALEMotion
from tankfsi.fuel import (FuelSolver, RigidTank, TimeStepContext, tank_conditions, time_step,
                          uniform_body_force)
from tankfsi.fuel.initial import perturbed_points
from tankfsi.mesh.cartesian3d import fuel_mesh
from tankfsi.space import CARTESIAN_3D

H = 0.025
PERIODS = 1.5


def surface_history_3d(case, periods, element_size=H):
    geo = case.geometry()
    flat = fuel_mesh(geo, element_size, 1.0)
    mesh = dataclasses.replace(flat, points=perturbed_points(flat, geo, 0.002, 1))
    ale = ALEMotion(mesh, case.numerics, wall_slip=True)
    solver = FuelSolver(mesh, case.fuel, tank_conditions(mesh, wall_slip=True), RigidTank(mesh),
                        uniform_body_force(lambda t: CARTESIAN_3D.body_force(case.load, t)), ale)
    dt = time_step(TimeStepContext(mesh.min_node_distance(), 0.0, case.load.acceleration, 3,
                                   case.fuel, case.numerics))
    top = mesh.boundary_nodes("free_surface")
    centre = top[np.argmin(np.linalg.norm(mesh.points[top, :2], axis=1))]
    t, eta, quality = [0.0], [mesh.points[centre, 2] - FILL], []
    while solver.state.t < periods * 2 * np.pi / theory(case):
        report = solver.step(dt)
        t.append(solver.state.t)
        eta.append(solver.state.points[centre, 2] - FILL)
        quality.append(report.mesh.min_scaled_jacobian)
    return np.array(t), np.array(eta), ale, solver, min(quality)


def test_3d_sloshing_matches_the_axisymmetric_solver_and_the_theory():
    case = sloshing_case(1, 0.25)
    omega0 = theory(case)
    t, eta, ale, solver, quality = surface_history_3d(case, PERIODS)
    omega3, _ = fit_damped_cosine(t, eta, omega0)
    t2, eta2, _ = surface_history(case, PERIODS, element_size=H)
    omega2, _ = fit_damped_cosine(t2, eta2, omega0)
    print(f"omega 3D {omega3:.4f}, 2D {omega2:.4f}, theory {omega0:.4f}")
    assert abs(omega3 / omega2 - 1) < 0.01
    assert abs(omega3 / omega0 - 1) < 0.06
    assert abs(ale.volume(solver.state.points) / ale.initial_volume - 1) < 1e-9
    assert quality > 0.8  # initial 0.856: the boundary nodes do not drift along their surface


@pytest.mark.slow
def test_3d_sloshing_within_2_percent_of_the_theory_on_the_finer_mesh():
    """The 3D (0,1) frequency at half the element size (0.0125 m, ~40,000 hexahedra) within
    2% of the analytic omega (the issue's criterion, as the axisymmetric solver meets it at
    this size: -1.75%); measured 13.453 against 13.707 rad/s, -1.85% (36,192 hexahedra, 206
    steps, 235 s on the 2-core VM at load ~3)."""
    case = sloshing_case(1, 0.25)
    omega0 = theory(case)
    t, eta, ale, solver, quality = surface_history_3d(case, PERIODS, element_size=H / 2)
    omega3, _ = fit_damped_cosine(t, eta, omega0)
    assert abs(omega3 / omega0 - 1) < 0.02
    assert abs(ale.volume(solver.state.points) / ale.initial_volume - 1) < 1e-9
