"""Hagen-Poiseuille flow in a pipe (axisymmetric), driven by a pressure drop dP over length L.

Reference (validation-references.md): v_z(r) = (G / 4 mu) (R^2 - r^2), G = dP / L,
Q = pi G R^4 / (8 mu). Tolerance (issue 4): profile and pressure drop within 1% on a modest mesh
(12 x 36 cells; the Q1 error at the axis node is O((h/R)^2): 1.05% with 8 cells): max |v_z - exact| / v_max < 1%, and the pressure drop that the computed flow rate
needs, 8 mu Q L / (pi R^4), within 1% of the imposed one.
"""

import numpy as np

from fuel_helpers import cylinder_mesh
from tankfsi.case import Fuel
from tankfsi.fuel import BoundaryCondition, FuelSolver, RigidTank, uniform_body_force

R, L, DP = 0.1, 0.3, 100.0  # m, m, Pa
FUEL = Fuel(density=815.0, viscosity=8.15, fill_height=L)  # nu = 0.01 m^2/s


def test_hagen_poiseuille_profile_and_pressure_drop():
    h = R / 12
    geo, mesh = cylinder_mesh(R, L, h)
    conditions = {
        "axis": BoundaryCondition("slip"),
        "wall": BoundaryCondition("no_slip"),
        "bottom": BoundaryCondition("normal_flow", "dirichlet", lambda t, x: np.full(len(x), DP)),
        "free_surface": BoundaryCondition("normal_flow", "dirichlet",
                                          lambda t, x: np.zeros(len(x))),
    }
    solver = FuelSolver(mesh, FUEL, conditions, RigidTank(mesh),
                        uniform_body_force(lambda t: np.zeros(2)))
    nu = FUEL.viscosity / FUEL.density
    dt = 0.5 * h**2 / (24 * nu)  # viscous limit of the adaptive rule (D26)
    for _ in range(int(1.6 * R**2 / nu / dt)):  # slowest mode: exp(-5.78 nu t / R^2) = 1e-4
        solver.step(dt)
    G, mu = DP / L, FUEL.viscosity
    r = solver.state.points[:, 0]
    exact = G / (4 * mu) * (R**2 - r**2)
    v_max = G * R**2 / (4 * mu)
    assert np.abs(solver.state.v[:, 1] - exact).max() / v_max < 0.01
    assert np.abs(solver.state.v[:, 0]).max() / v_max < 0.01
    outlet = mesh.facets_of("free_surface")
    Q = outlet_flow_rate(solver.state.points, solver.state.v, outlet)
    dp_needed = 8 * mu * Q * L / (np.pi * R**4)
    assert abs(dp_needed / DP - 1) < 0.01


def outlet_flow_rate(points, v, facets):
    """int v_z 2 pi r dr over the outlet facets (2-point Gauss, exact for the Q1 trace)."""
    g = 0.5 * np.array([1 - 1 / np.sqrt(3), 1 + 1 / np.sqrt(3)])
    a, b = facets[:, 0], facets[:, 1]
    q = 0.0
    for s in g:
        r = (1 - s) * points[a, 0] + s * points[b, 0]
        vz = (1 - s) * v[a, 1] + s * v[b, 1]
        q += 0.5 * np.sum(2 * np.pi * r * vz * np.abs(points[b, 0] - points[a, 0]))
    return q
