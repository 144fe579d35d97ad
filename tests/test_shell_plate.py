"""Clamped circular plate: linear deflection, stresses and frequency; large deflection against an
exact von Karman solution computed here; mesh convergence of the nonlinear deflection."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_bvp

from shell_problems import RHO, clamped_plate, rigidity, uniform_pressure
from tankfsi.shells import natural_modes, shell_stresses, solve_static

A, T = 0.2, 0.0025  # the paper's bottom plate: radius 0.2 m, thickness 2.5 mm


def centre_deflection(structure, q, follower=False, increments=5):
    result = solve_static(structure, uniform_pressure(structure, q, follower), increments)
    return -result.u[1], result  # node 0 is the centre; q pushes it down


def test_linear_plate_deflection_and_surface_stresses():
    """Reference: w0 = q a^4/(64 D); edge surface stress 3 q a^2/(4 t^2); centre surface stress
    3 (1 + nu) q a^2/(8 t^2) (Timoshenko & Woinowsky-Krieger; validation-references.md).
    Tolerance 0.5% with 200 elements (Mindlin shear adds 0.08% to w0 at t/a = 1/80)."""
    nu, q = 0.33, 1.0e4
    s = clamped_plate(A, T, 200, nu, linear=True)
    w0, result = centre_deflection(s, q)
    assert w0 == pytest.approx(q * A**4 / (64 * rigidity(T, nu)), rel=5e-3)
    sigma = shell_stresses(s, result.u).element_nodal_meridional
    edge, centre = sigma["inner"][-1, 1], sigma["inner"][0, 0]
    assert edge == pytest.approx(3 * q * A**2 / (4 * T**2), rel=5e-3)  # tension on top at edge
    assert centre == pytest.approx(-3 * (1 + nu) * q * A**2 / (8 * T**2), rel=5e-3)
    assert sigma["outer"][-1, 1] == pytest.approx(-edge, rel=1e-9)  # pure bending


def test_clamped_plate_first_frequency():
    """Reference: f1 = 10.2158/(2 pi a^2) sqrt(D/(rho t)) = 158.6 Hz for the paper's bottom plate
    (Leissa, validation-references.md). Tolerance 0.5% (100 elements)."""
    nu = 0.33
    s = clamped_plate(A, T, 100, nu)
    f1 = natural_modes(s, 3).frequencies[0]
    exact = 10.2158 / (2 * np.pi * A**2) * np.sqrt(rigidity(T, nu) / (RHO * T))
    assert exact == pytest.approx(158.6, abs=0.05)
    assert f1 == pytest.approx(exact, rel=5e-3)


def von_karman_centre_deflection(Q: float, nu: float, steps: int = 4) -> float:
    """Exact w0/t of the clamped, radially immovable axisymmetric von Karman plate under
    uniform pressure, Q = q a^4/(D t). On x = r/a, with psi = (a/t) dw/dr, v = (a/t^2) u_r,
    W = w/t:
        psi'' + psi'/x - psi/x^2 = 12 n_r psi + Q x/2,   n_r = v' + psi^2/2 + nu v/x,
        v'' + v'/x - v/x^2 + psi psi' + (1 - nu) psi^2/(2x) = 0,   W' = psi,
    psi = v = 0 at x = 0 and x = 1, W(1) = 0. First-order form with chi = (x psi)'/x and
    eta = (x v)'/x, whose 1/x terms are passed to solve_bvp as its singular term S (so the
    axis x = 0 is handled exactly); load continuation in `steps` increments of Q."""
    S = np.diag([-1.0, 0.0, -1.0, 0.0, 0.0])

    def over_x(value, limit_at_axis, x):
        return np.where(x > 0, value / np.where(x > 0, x, 1.0), limit_at_axis)

    def rhs(q):
        def f(x, y):
            psi, chi, v, eta, W = y
            psi_x, v_x = over_x(psi, 0.5 * chi, x), over_x(v, 0.5 * eta, x)
            n_r = eta - (1 - nu) * v_x + 0.5 * psi**2
            return np.vstack([chi, 12 * n_r * psi + q * x / 2, eta,
                              -psi * (chi - psi_x) - (1 - nu) * psi * psi_x / 2, psi])
        return f

    def bc(ya, yb):
        return np.array([ya[0], ya[2], yb[0], yb[2], yb[4]])

    x, y = np.linspace(0.0, 1.0, 101), np.zeros((5, 101))
    for q in np.linspace(Q / steps, Q, steps):
        sol = solve_bvp(rhs(q), bc, x, y, S=S, tol=1e-8, max_nodes=100000)
        assert sol.status == 0, sol.message
        x, y = sol.x, sol.y
    return float(sol.y[4, 0])


def test_von_karman_reference_values():
    """The BVP reproduces the linear limit Q/64 at small Q (1e-4 rel) and the tabulated derived
    values of validation-references.md at nu = 0.3: 0.2422 (Q = 16), 1.0007 (Q = 100) (1e-4)."""
    assert von_karman_centre_deflection(0.01, 0.3) == pytest.approx(0.01 / 64, rel=1e-4)
    assert von_karman_centre_deflection(16, 0.3) == pytest.approx(0.2422, abs=1e-4)
    assert von_karman_centre_deflection(100, 0.3) == pytest.approx(1.0007, abs=1e-4)


def test_large_deflection_clamped_immovable_plate():
    """Reference: exact von Karman BVP above at Q = q a^4/(D t) = 100, nu = 0.3 (w0/t = 1.0007);
    the one-term cubic is NOT used. Tolerance 1% (100 elements, dead pressure as in von Karman).
    """
    nu, Q = 0.3, 100.0
    s = clamped_plate(A, T, 100, nu)
    w0, _ = centre_deflection(s, Q * rigidity(T, nu) * T / A**4)
    exact = von_karman_centre_deflection(Q, nu)
    assert w0 / T == pytest.approx(exact, rel=1e-2)
    linear = Q / 64
    assert w0 / T < 0.7 * linear  # membrane stiffening is really there


def test_nonlinear_centre_deflection_mesh_convergence():
    """Observed order of the nonlinear centre deflection (Q = 100, nu = 0.3) from Richardson
    on 12/24/48/96 elements: expected 2 (linear elements); accepted in [1.8, 2.2]. The
    extrapolated value agrees with the von Karman BVP within 1% (shear and exact kinematics
    differ from von Karman by ~0.1%)."""
    nu, Q = 0.3, 100.0
    q = Q * rigidity(T, nu) * T / A**4
    w = np.array([centre_deflection(clamped_plate(A, T, n, nu), q)[0] for n in (12, 24, 48, 96)])
    orders = np.log2(np.abs(np.diff(w)[:-1] / np.diff(w)[1:]))
    print(f"\nnonlinear plate w0/t on 12/24/48/96 elements: {w / T}; observed orders {orders}")
    assert np.all((orders > 1.8) & (orders < 2.2))
    extrapolated = w[-1] + (w[-1] - w[-2]) / 3
    assert extrapolated / T == pytest.approx(von_karman_centre_deflection(Q, nu), rel=1e-2)
