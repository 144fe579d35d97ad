"""Cylinders: membrane response to internal pressure, edge shear of a semi-infinite cylinder,
ring breathing frequency."""

from __future__ import annotations

import numpy as np
import pytest

from shell_problems import E, RHO, cylinder, rigidity
from tankfsi.shells import PressureLoad, ShellLoad, natural_modes, shell_stresses, solve_static
from tankfsi.shells.structure import THETA, U_R, U_Z


def test_long_cylinder_internal_pressure():
    """Reference: open-ended cylinder, sigma_theta = p R/t, w = p R^2/(E t) (membrane theory,
    validation-references.md). One end fixed axially only. Tolerance 1e-6 (linear model: the
    membrane state is reproduced exactly by the element)."""
    R, L, t, nu, p = 0.2, 1.0, 0.0025, 0.33, 1.0e5
    s = cylinder(R, L, t, 20, nu, fixed={0: (U_Z,)})
    # the director of a wall running up in z points to the axis: the fuel side is '+'
    load = ShellLoad(PressureLoad.on_shell_nodes(s.mesh, {"wall": 0}, follower=False),
                     np.full(len(s.mesh.points), p))
    u = solve_static(s, load, 1).u
    assert u[U_R::3] == pytest.approx(p * R**2 / (E * t), rel=1e-6)
    hoop = shell_stresses(s, u).hoop
    for surface in ("inner", "mid", "outer"):
        assert hoop[surface] == pytest.approx(p * R / t, rel=1e-6)


def test_semi_infinite_cylinder_edge_shear():
    """Reference: w(0) = Q0/(2 beta^3 D), beta^4 = 3(1 - nu^2)/(R^2 t^2) (Timoshenko, thin
    shells; validation-references.md). R = 1 m, t = 1 mm (Mindlin shear adds ~0.05%), length
    20/beta, graded mesh (0.5 mm at the loaded edge). Tolerance 0.5%."""
    R, t, nu, Q0 = 1.0, 0.001, 0.3, 100.0
    beta = (3 * (1 - nu**2) / (R * t) ** 2) ** 0.25
    n = 300
    s = cylinder(R, 20 / beta, t, n, nu, fixed={n: (U_Z,)}, grading=20.0)
    f = np.zeros(s.n_dofs)
    f[U_R] = Q0 * 2 * np.pi * R  # outward edge shear Q0 per unit circumference at z = 0
    u = solve_static(s, _NodalLoad(f), 1).u
    assert u[U_R] == pytest.approx(Q0 / (2 * beta**3 * rigidity(t, nu)), rel=5e-3)


class _NodalLoad:
    """A dead nodal force vector in the ShellLoad interface (edge loads of this test)."""

    def __init__(self, f):
        self.f = f

    def scaled(self, factor):
        return _NodalLoad(factor * self.f)

    def force(self, structure, u):
        return self.f

    def stiffness_data(self, structure, u):
        return None


def test_ring_breathing_frequency():
    """Reference: omega = sqrt(E/(rho (1 - nu^2)))/R for the axisymmetric breathing of a long
    cylinder (validation-references.md): a segment of an infinitely long cylinder, so u_z = 0
    and theta = 0 everywhere (plane strain, symmetry). Tolerance 1e-6: uniform radial motion is
    an exact mode of the discrete model (consistent mass exact, hoop strain exact)."""
    R, t, nu = 0.2, 0.0025, 0.33
    n = 4
    s = cylinder(R, 0.05, t, n, nu, fixed={k: (U_Z, THETA) for k in range(n + 1)},
                 linear=False)
    f1 = natural_modes(s, 2).frequencies[0]
    assert 2 * np.pi * f1 == pytest.approx(np.sqrt(E / (RHO * (1 - nu**2))) / R, rel=1e-6)
