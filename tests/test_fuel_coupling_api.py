"""The separable pressure step for the coupling: H, the right-hand side pieces and
Theta = -B a_wall, used with a prescribed-motion partner (a rigid piston bottom of mass m_s
loaded by a force F, slip walls, no gravity, fuel at rest).

References: the pressure of a unit piston acceleration is rho_F H_F at the bottom (linear in
z), so the added mass is the fuel column, m_a = rho_F pi R^2 H_F; the coupled block solve
[H_ff, B_f e; -e^T B_f^T, m_s] [p; a] = [rhs_f; F] gives a = F / (m_s + m_a). Tolerances:
1e-9 relative (both are exact in the Q1 space).
"""

import math

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from tankfsi.case import Fuel
from tankfsi.fuel import FuelSolver, RigidTank, tank_conditions, uniform_body_force
from fuel_helpers import cylinder_mesh

R, HF = 0.2, 0.9
FUEL = Fuel(fill_height=HF)


@pytest.fixture(scope="module")
def prediction():
    _, mesh = cylinder_mesh(R, HF, 0.05)
    solver = FuelSolver(mesh, FUEL, tank_conditions(mesh, wall_slip=True), RigidTank(mesh),
                        uniform_body_force(lambda t: np.zeros(2)))
    pred = solver.predict(1e-5)
    e = np.zeros_like(mesh.points)
    e[mesh.boundary_nodes("bottom"), 1] = 1.0  # unit piston acceleration field
    return mesh, solver, pred, e


def test_theta_enters_the_rhs_linearly(prediction):
    mesh, solver, pred, e = prediction
    B = solver.wall_normal_matrix(pred)
    a = 3.7 * e
    assert np.allclose(solver.pressure_rhs(pred, a),
                       solver.pressure_rhs(pred, 0 * e) - B @ a.ravel(), rtol=0, atol=1e-12)


def test_added_mass_of_the_fuel_column(prediction):
    mesh, solver, pred, e = prediction
    p, _ = solver.solve_pressure(pred, e)
    bottom = mesh.boundary_nodes("bottom")
    assert np.abs(p[bottom] / (FUEL.density * HF) - 1).max() < 1e-9
    B = solver.wall_normal_matrix(pred)
    load = (B.T @ p).reshape(-1, 2)  # int Phi p n dS on the wall nodes
    added_mass = -load[bottom, 1].sum()  # per unit acceleration
    assert added_mass == pytest.approx(FUEL.density * math.pi * R**2 * HF, rel=1e-9)


def test_monolithic_pressure_piston_block_solve(prediction):
    mesh, solver, pred, e = prediction
    ps = solver.pressure_solver
    H = ps.reduced_H
    b0 = ps.reduced_rhs(solver.pressure_rhs(pred, 0 * e), pred.p_dirichlet)
    Be = (solver.wall_normal_matrix(pred) @ e.ravel())[ps.free][:, None]  # Theta = -Be a
    m_s, force = 10.0, 1000.0
    K = sp.bmat([[H, sp.csr_matrix(Be)], [sp.csr_matrix(-Be.T), sp.csr_matrix([[m_s]])]])
    x = spla.spsolve(K.tocsc(), np.concatenate([b0, [force]]))
    m_a = FUEL.density * math.pi * R**2 * HF
    assert x[-1] == pytest.approx(force / (m_s + m_a), rel=1e-9)
