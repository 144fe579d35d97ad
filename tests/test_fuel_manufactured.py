"""Manufactured solution of the axisymmetric Navier-Stokes equations (14) with a source term,
on a fixed mesh and on a mesh moved by a prescribed smooth motion (checks the ALE convective
velocity s = v* - v_hat and the geometric conservation of the non-conservative ALE form).

Exact solution (unit cylinder, rho = 1, nu = 0.02), divergence-free by its stream function
psi = T(t) r^2 (1 - r^2 / 2) sin(pi z) / 2, T(t) = 1 + sin(2 pi t) / 2:
    v_r = -T (pi / 2) (r - r^3 / 2) cos(pi z),  v_z = T (1 - r^2) sin(pi z),
    p / rho = T cos(pi r) cos(pi z / 2).
Velocity and pressure are prescribed on bottom, wall and top (Dirichlet), v_r = 0 on the axis.
Reference: the exact field. Tolerance (issue 4): observed L2 order of the velocity error >= 1.8
over 3 refinements (h = 1/8 ... 1/64, dt = h^2 so the time error is O(h^2) too; the viscous
limit of D26 is 2.1 h^2 here).
"""

import numpy as np
import pytest

from fuel_helpers import PrescribedMotion, at_quadrature, cylinder_mesh, l2_norm
from tankfsi.case import Fuel
from tankfsi.fuel import BoundaryCondition, FuelSolver, FuelState, VelocityField

NU = 0.02
FUEL = Fuel(density=1.0, viscosity=NU, fill_height=1.0)
PI = np.pi
T_END = 0.125


def amplitude(t):
    return 1 + 0.5 * np.sin(2 * PI * t), PI * np.cos(2 * PI * t)  # T, T'


def velocity(t, x):
    r, z = x[..., 0], x[..., 1]
    T, _ = amplitude(t)
    return T * np.stack([-(PI / 2) * (r - r**3 / 2) * np.cos(PI * z),
                         (1 - r**2) * np.sin(PI * z)], axis=-1)


def pressure(t, x):
    r, z = x[..., 0], x[..., 1]
    return FUEL.density * amplitude(t)[0] * np.cos(PI * r) * np.cos(PI * z / 2)


def source(t, x):
    """f = dv/dt + (v . grad) v + grad p / rho - nu (vector Laplacian of v)."""
    r, z = x[..., 0], x[..., 1]
    T, dT = amplitude(t)
    C, S = np.cos(PI * z), np.sin(PI * z)
    Vr, Vz = -(PI / 2) * (r - r**3 / 2) * C, (1 - r**2) * S
    dVr_dr, dVr_dz = -(PI / 2) * (1 - 1.5 * r**2) * C, (PI**2 / 2) * (r - r**3 / 2) * S
    dVz_dr, dVz_dz = -2 * r * S, PI * (1 - r**2) * C
    lap_r = 2 * PI * r * C + (PI**3 / 2) * (r - r**3 / 2) * C  # Delta v_r - v_r / r^2
    lap_z = -4 * S - PI**2 * (1 - r**2) * S
    dP_dr = -PI * np.sin(PI * r) * np.cos(PI * z / 2)
    dP_dz = -(PI / 2) * np.cos(PI * r) * np.sin(PI * z / 2)
    fr = dT * Vr + T**2 * (Vr * dVr_dr + Vz * dVr_dz) + T * dP_dr - NU * T * lap_r
    fz = dT * Vz + T**2 * (Vr * dVz_dr + Vz * dVz_dz) + T * dP_dz - NU * T * lap_z
    return np.stack([fr, fz], axis=-1)


def smooth_motion(X, t, eps=0.05):
    """Interior motion vanishing on the boundary (the domain stays the unit cylinder)."""
    bump = eps * np.sin(PI * X[:, 0]) * np.sin(PI * X[:, 1]) * np.sin(2 * PI * t)
    return np.column_stack([bump, bump])


def velocity_error(h: float, moving: bool) -> float:
    _, mesh = cylinder_mesh(1.0, 1.0, h)
    exact_bc = BoundaryCondition("no_slip", "dirichlet", pressure)
    conditions = {"axis": BoundaryCondition("slip"), "bottom": exact_bc, "wall": exact_bc,
                  "free_surface": exact_bc}
    motion = PrescribedMotion(mesh.points, smooth_motion) if moving else None
    walls = VelocityField(velocity, lambda: mesh.points)  # the boundary does not move
    solver = FuelSolver(mesh, FUEL, conditions, walls, source, motion)
    dt = h * h
    x0 = mesh.points
    solver.state = FuelState(0.0, x0.copy(), velocity(0.0, x0), velocity(-dt, x0),
                             pressure(0.0, x0))
    for _ in range(int(round(T_END / dt))):
        solver.step(dt)
    assert solver.state.t == pytest.approx(T_END)
    xq, vq = at_quadrature(solver, solver.state.v)
    return l2_norm(solver, vq - velocity(T_END, xq)) / l2_norm(solver, velocity(T_END, xq))


@pytest.mark.parametrize("moving", [False, True], ids=["fixed_mesh", "moving_mesh"])
def test_manufactured_solution_velocity_order(moving):
    hs = [1 / 8, 1 / 16, 1 / 32, 1 / 64]
    errors = [velocity_error(h, moving) for h in hs]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    print("relative L2 velocity errors", errors, "orders", orders)
    assert orders.min() >= 1.8
    assert errors[-1] < 1e-3
