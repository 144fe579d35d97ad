"""Manufactured solution of the 3D Navier-Stokes equations (14) on trilinear hexahedra, on a
fixed mesh and on a mesh moved by a prescribed smooth interior motion (the ALE convective
velocity and the geometric conservation on hexahedra; issue 11).

Exact solution in the cylinder r <= 1/2, 0 <= z <= 1 (the 3D tank's O-grid mesh; rho = 1,
nu = 0.02), divergence-free as v = T (psi_y, -psi_x + phi_z, -phi_y) with
psi = sin(pi x) sin(pi y) cos(pi z) / pi, phi = cos(pi x) sin(pi y) sin(pi z) / (2 pi):
    v = T (sin(pi x) cos(pi y) cos(pi z), -cos(pi x) sin(pi y) cos(pi z) / 2,
           -cos(pi x) cos(pi y) sin(pi z) / 2),
    p / rho = T cos(pi x) sin(pi y / 2) cos(pi z / 2),      T(t) = 1 + sin(2 pi t) / 2.
Velocity and pressure are prescribed on the bottom, the wall and the top (Dirichlet).
Reference: the exact field. Tolerance (issue 11): observed L2 order of the velocity error
>= 1.8 over three meshes (h = 1/4, 1/8, 1/16 by default; 1/6, 1/12, 1/24 slow; dt = T / ceil(T / h^2) <= h^2, inside the
viscous limit of D26, h^2 / (36 nu) = 1.4 h^2). Every velocity component is a product of sines and cosines, so its
Laplacian is -3 pi^2 times itself and its gradient is exact below.
"""

import numpy as np
import pytest

from fuel_helpers import PrescribedMotion, at_quadrature, l2_norm
from tankfsi.case import Fuel
from tankfsi.fuel import BoundaryCondition, FuelSolver, FuelState, VelocityField
from tankfsi.geometry import TankGeometry
from tankfsi.mesh.cartesian3d import fuel_mesh

NU = 0.02
FUEL = Fuel(density=1.0, viscosity=NU, fill_height=1.0)
PI = np.pi
T_END = 0.125
# v_i = A_i f(pi x) g(pi y) h(pi z): (amplitude, (x, y, z) factors) with s = sin, c = cos
TERMS = ((1.0, "scc"), (-0.5, "csc"), (-0.5, "ccs"))
TRIG = {"s": (np.sin, np.cos, 1.0), "c": (np.cos, np.sin, -1.0)}  # f, f' / pi = sign * g


def amplitude(t):
    return 1 + 0.5 * np.sin(2 * PI * t), PI * np.cos(2 * PI * t)  # T, T'


def _shape(x):
    """(3,) velocity shape and its (3, 3) gradient d v_i / d x_j, per point."""
    v = np.empty(x.shape[:-1] + (3,))
    grad = np.empty(x.shape[:-1] + (3, 3))
    for i, (a, kinds) in enumerate(TERMS):
        vals = [TRIG[k][0](PI * x[..., j]) for j, k in enumerate(kinds)]
        ders = [TRIG[k][2] * PI * TRIG[k][1](PI * x[..., j]) for j, k in enumerate(kinds)]
        v[..., i] = a * vals[0] * vals[1] * vals[2]
        for j in range(3):
            factors = [ders[m] if m == j else vals[m] for m in range(3)]
            grad[..., i, j] = a * factors[0] * factors[1] * factors[2]
    return v, grad


def velocity(t, x):
    return amplitude(t)[0] * _shape(x)[0]


def pressure(t, x):
    return amplitude(t)[0] * np.cos(PI * x[..., 0]) * np.sin(PI * x[..., 1] / 2) * np.cos(
        PI * x[..., 2] / 2)


def source(t, x):
    """f = dv/dt + (v . grad) v + grad p / rho - nu Laplacian(v)."""
    T, dT = amplitude(t)
    V, G = _shape(x)
    c, s = np.cos, np.sin
    px, py, pz = PI * x[..., 0], PI * x[..., 1], PI * x[..., 2]
    grad_p = np.stack([-PI * s(px) * s(py / 2) * c(pz / 2),
                       PI / 2 * c(px) * c(py / 2) * c(pz / 2),
                       -PI / 2 * c(px) * s(py / 2) * s(pz / 2)], axis=-1)
    convection = np.einsum("...ij,...j->...i", G, V)
    return dT * V + T**2 * convection + T * grad_p + NU * T * 3 * PI**2 * V


def smooth_motion(X, t, eps=0.05):
    """Interior motion vanishing on the boundary (the domain stays the cylinder)."""
    r2 = X[:, 0] ** 2 + X[:, 1] ** 2
    bump = eps * 4 * (0.25 - r2) * np.sin(PI * X[:, 2]) * np.sin(2 * PI * t)
    return np.column_stack([bump, -bump, bump])


def velocity_error(h: float, moving: bool) -> float:
    mesh = fuel_mesh(TankGeometry(0.5, 1.0, 1.0, ()), h, 1.0)
    exact = BoundaryCondition("no_slip", "dirichlet", pressure)
    conditions = {"bottom": exact, "wall": exact, "free_surface": exact}
    motion = PrescribedMotion(mesh.points, smooth_motion) if moving else None
    walls = VelocityField(velocity, lambda: mesh.points)  # the boundary does not move
    solver = FuelSolver(mesh, FUEL, conditions, walls, source, motion)
    steps = int(np.ceil(T_END / h**2))
    dt = T_END / steps
    x0 = mesh.points
    solver.state = FuelState(0.0, x0.copy(), velocity(0.0, x0), velocity(-dt, x0),
                             pressure(0.0, x0))
    for _ in range(steps):
        solver.step(dt)
    assert solver.state.t == pytest.approx(T_END)
    xq, vq = at_quadrature(solver, solver.state.v)
    return l2_norm(solver, vq - velocity(T_END, xq)) / l2_norm(solver, velocity(T_END, xq))


def test_source_is_the_residual_of_the_exact_solution():
    """The hand-derived source against central differences of the exact fields (1e-6)."""
    x = np.array([[0.11, -0.23, 0.37], [0.3, 0.1, 0.8]])
    t, e = 0.07, 1e-5
    dvdt = (velocity(t + e, x) - velocity(t - e, x)) / (2 * e)
    J = np.stack([(velocity(t, x + e * np.eye(3)[j]) - velocity(t, x - e * np.eye(3)[j]))
                  / (2 * e) for j in range(3)], axis=-1)
    gp = np.stack([(pressure(t, x + e * np.eye(3)[j]) - pressure(t, x - e * np.eye(3)[j]))
                   / (2 * e) for j in range(3)], axis=-1)
    lap = sum((velocity(t, x + e * np.eye(3)[j]) - 2 * velocity(t, x)
               + velocity(t, x - e * np.eye(3)[j])) / e**2 for j in range(3))
    div = np.trace(J, axis1=-2, axis2=-1)
    expected = dvdt + np.einsum("...ij,...j->...i", J, velocity(t, x)) + gp - NU * lap
    assert np.abs(div).max() < 1e-8
    assert source(t, x) == pytest.approx(expected, rel=1e-5, abs=1e-5)


@pytest.mark.parametrize("hs", [
    [1 / 4, 1 / 8, 1 / 16],
    pytest.param([1 / 6, 1 / 12, 1 / 24], marks=pytest.mark.slow),  # ~5 min
], ids=["coarse", "fine"])
@pytest.mark.parametrize("moving", [False, True], ids=["fixed_mesh", "moving_mesh"])
def test_manufactured_solution_velocity_order_3d(moving, hs):
    """Measured (relative L2 errors, orders): coarse meshes 0.138 / 0.0380 / 0.0102 (1.86,
    1.89) fixed, 0.140 / 0.0393 / 0.0105 (1.84, 1.90) moving; fine meshes 0.0714 / 0.0183 / 0.00466 (1.96,
    1.98) fixed, 0.0735 / 0.0189 / 0.00479 (1.96, 1.98) moving."""
    errors = [velocity_error(h, moving) for h in hs]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    print("relative L2 velocity errors", errors, "orders", orders)
    assert orders.min() >= 1.8
