"""Shared pieces of the fuel tests: small meshes, prescribed mesh motions, runners."""

from __future__ import annotations

import numpy as np

from tankfsi.fuel import FuelSolver, MeshUpdate
from tankfsi.geometry import TankGeometry
from tankfsi.mesh.axisymmetric import fuel_mesh


def cylinder_mesh(radius, height, element_size, grading=1.0, baffles=()):
    geo = TankGeometry(radius, height, height, tuple(baffles))
    return geo, fuel_mesh(geo, element_size, grading)


class LagrangianMotion:
    """(S1) only: every node moves with v* (Eq. (33)); no smoothing."""

    def step(self, points, v_star, dt):
        return MeshUpdate(points + dt * v_star, v_star.copy())


class PrescribedMotion:
    """x(X, t) = X + d(X, t) for a given displacement field; v_hat = (x^{n+1} - x^n) / dt."""

    def __init__(self, reference, displacement, t0=0.0):
        self.X, self.d, self.t = reference.copy(), displacement, t0

    def step(self, points, v_star, dt):
        self.t += dt
        new = self.X + self.d(self.X, self.t)
        return MeshUpdate(new, (new - points) / dt)


def l2_norm(solver: FuelSolver, values_at_quadrature: np.ndarray) -> float:
    """sqrt(int |f|^2 dV) of a field given at the quadrature points of the current mesh."""
    from tankfsi.fuel.elements import cell_geometry

    geom = cell_geometry(solver.state.points, solver.mesh.cells, solver.mesh.space)
    f2 = (values_at_quadrature ** 2).reshape(*geom.weight.shape, -1).sum(axis=-1)
    return float(np.sqrt((f2 * geom.weight).sum()))


def at_quadrature(solver: FuelSolver, nodal: np.ndarray):
    """(quadrature points, nodal field interpolated there) on the current mesh."""
    phi = solver.mesh.space.reference_cell().phi
    cells = solver.mesh.cells
    xq = np.einsum("qa,cad->cqd", phi, solver.state.points[cells])
    fq = np.einsum("qa,cad->cqd", phi, nodal[cells])
    return xq, fq
