"""The fuel's velocity on a new mesh of the same domain (remeshing, D142, issue 13).

- `project_l2`: the L2 (Galerkin) projection onto the new mesh, kept nodes holding their
  values: the transfer the run uses (D128), its energy error second order;
- `interpolate_nodal`: nodes the new mesh keeps (every boundary node) take their own values;
  the other nodes the Q1 (bilinear) interpolant of the old mesh at their position, which is
  exact for fields linear in (r, z) and keeps the discrete divergence of a smooth
  divergence-free field at the old mesh's interpolation error;
- `project_divergence_free`: one projection of the transferred field with the pressure
  operator of Eq. (A9) on the new mesh, H phi = -G^T v (phi = 0 where the pressure is
  prescribed, the free surface), v + F^-1 G phi, then the wall constraints; the same splitting
  the C-fractional step makes every step (Eqs. (30)-(31)), so the field is divergence free
  to that splitting's error.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve
from scipy.spatial import cKDTree

from ..cells.reference import quad4
from ..space import Space
from .boundary import facet_quadrature
from .elements import cell_geometry
from .kernels import kernels_for
from .operators import F_lumped, H_element_matrices, momentum_terms, pressure_terms
from .pressure import PressureSolver
from .sparsity import NodalPattern

CORNERS = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
INSIDE_TOLERANCE = 1e-8  # reference co-ordinates beyond +-1 still taken as inside (round-off)


def interpolate_nodal(old_points, old_cells, values, new_points, kept) -> np.ndarray:
    """Nodal `values` (n_old, ...) of the old quad mesh at the new nodes; `kept[i]` is the old
    node that new node i is (-1: a new node, interpolated in the old cell that holds it)."""
    out = np.empty((len(new_points),) + values.shape[1:])
    own = kept >= 0
    out[own] = values[kept[own]]
    todo = np.flatnonzero(~own)
    if len(todo):
        cell, xi = locate(old_points, old_cells, new_points[todo])
        out[todo] = np.einsum("ka,ka...->k...", bilinear(xi), values[old_cells[cell]])
    return out


def project_l2(old_points, old_cells, values, new_points, new_cells, kept, space: Space,
               points: int = 4) -> np.ndarray:
    """Nodal `values` of the old quad mesh on the new one by the L2 (Galerkin) projection,
    int N_a (v_new - v_old) dV = 0 for every new node a that is not kept, the kept nodes
    holding their own values (D128). The old field is read at a points x points Gauss rule of
    every new cell (`locate`). Its energy error is the square of the projection error, where
    nodal interpolation's is first order in it: at a sharp baffle edge, where the velocity is
    singular, interpolation lost 3.3% of the kinetic energy and this projection 0.6% (the
    one-baffle paper case at 20 ms)."""
    ref = quad4(points)
    kernels = kernels_for(space.cell_type)
    _, weight, xq, _ = kernels.geometry(np.ascontiguousarray(new_points, dtype=float),
                                        np.ascontiguousarray(new_cells, dtype=np.int64),
                                        ref.dphi, ref.phi, ref.weights, space.axisymmetric)
    cell, xi = locate(old_points, old_cells, xq.reshape(-1, 2))
    flat = values.reshape(len(values), -1)
    at_q = np.einsum("ka,kaj->kj", bilinear(xi), flat[old_cells[cell]])
    at_q = at_q.reshape(len(new_cells), len(ref.weights), -1)
    mass = np.einsum("cq,qa,qb->cab", weight, ref.phi, ref.phi)
    rows = np.repeat(new_cells, 4, axis=1).ravel()
    cols = np.tile(new_cells, (1, 4)).ravel()
    n = len(new_points)
    M = sp.csr_matrix((mass.ravel(), (rows, cols)), shape=(n, n))
    b = np.zeros((n, flat.shape[1]))
    np.add.at(b, new_cells.ravel(), np.einsum("cq,qa,cqj->caj", weight, ref.phi,
                                              at_q).reshape(-1, flat.shape[1]))
    own = kept >= 0
    out = np.empty_like(b)
    out[own] = flat[kept[own]]
    free = np.flatnonzero(~own)
    if len(free):
        rhs = b[free] - M[free][:, np.flatnonzero(own)] @ out[own]
        solution = spsolve(M[free][:, free].tocsc(), rhs)
        out[free] = solution.reshape(len(free), -1)
    return out.reshape((n,) + values.shape[1:])


def bilinear(xi: np.ndarray) -> np.ndarray:
    """(k, 4) Q1 shape functions at reference points xi (k, 2)."""
    return 0.25 * (1 + xi[:, None, 0] * CORNERS[:, 0]) * (1 + xi[:, None, 1] * CORNERS[:, 1])


def locate(points, cells, targets, candidates: int = 12) -> tuple[np.ndarray, np.ndarray]:
    """The cell holding each target point and the point's reference co-ordinates in it: the
    nearest cells by centroid, each inverted by Newton (only for the points not yet found);
    the best fit where none holds it to INSIDE_TOLERANCE is refused."""
    tree = cKDTree(points[cells].mean(axis=1))
    _, near = tree.query(targets, k=min(candidates, len(cells)))
    near = near.reshape(len(targets), -1)
    best = np.full(len(targets), np.inf)
    cell = np.zeros(len(targets), dtype=np.int64)
    xi = np.zeros((len(targets), 2))
    for j in range(near.shape[1]):
        todo = np.flatnonzero(best > INSIDE_TOLERANCE)
        if not len(todo):
            break
        guess = inverse_bilinear(points[cells[near[todo, j]]], targets[todo])
        miss = np.nan_to_num(np.abs(guess).max(axis=1) - 1.0, nan=np.inf)
        better = miss < best[todo]
        k = todo[better]
        best[k], cell[k], xi[k] = miss[better], near[k, j], guess[better]
    if (best > INSIDE_TOLERANCE).any():
        worst = int(np.argmax(best))
        raise ValueError(f"point {targets[worst]} lies in no cell of the old mesh")
    return cell, np.clip(xi, -1.0, 1.0)


def inverse_bilinear(X: np.ndarray, target: np.ndarray, iterations: int = 12) -> np.ndarray:
    """Reference co-ordinates (k, 2) of target points (k, 2) in quads X (k, 4, 2), Newton
    (the 2 x 2 Jacobians inverted in closed form)."""
    xi = np.zeros((len(target), 2))
    with np.errstate(all="ignore"):
        for _ in range(iterations):
            N = bilinear(xi)
            dxi = 0.25 * CORNERS[:, 0] * (1 + xi[:, None, 1] * CORNERS[:, 1])
            deta = 0.25 * CORNERS[:, 1] * (1 + xi[:, None, 0] * CORNERS[:, 0])
            r = target - np.einsum("ka,kad->kd", N, X)
            a, c = np.einsum("ka,kad->dk", dxi, X)  # d x / d xi, d z / d xi
            b, d = np.einsum("ka,kad->dk", deta, X)  # d x / d eta, d z / d eta
            det = a * d - b * c
            xi[:, 0] += (d * r[:, 0] - b * r[:, 1]) / det
            xi[:, 1] += (a * r[:, 1] - c * r[:, 0]) / det
    return xi


def project_divergence_free(solver, v: np.ndarray, t: float) -> np.ndarray:
    """One projection of v on the solver's current mesh (module docstring)."""
    return divergence_projector(solver)(v, t)


def divergence_projector(solver):
    """The projection of `project_divergence_free` as a function of (v, t), its H assembled and
    factored once for every field projected on the same mesh."""
    mesh, x = solver.mesh, solver.state.points
    geom = cell_geometry(x, mesh.cells, mesh.space)
    g0 = np.zeros_like(geom.points)
    laplace = PressureSolver(NodalPattern.of_cells(mesh.cells, len(x)),
                             solver.pboundary.dirichlet)
    laplace.assemble(H_element_matrices(geom, 1.0))
    F = F_lumped(mesh.cells, geom, len(x))[:, None]
    normals = facet_quadrature(x, mesh.facets, mesh.space).normal

    def project(v: np.ndarray, t: float) -> np.ndarray:
        zero = np.zeros_like(v)
        divergence = pressure_terms(mesh.cells, geom, v, v, zero, g0).GT_v
        phi, _ = laplace.solve(-divergence, np.zeros(len(x)))
        gradient = momentum_terms(mesh.cells, geom, zero, zero, zero, phi, g0, 0.0, 1.0).G_p
        out = v + gradient / F
        solver.constraints.apply(out, solver.wall.velocity(t), normals)
        return out
    return project


def discrete_divergence(solver, v: np.ndarray) -> np.ndarray:
    """G^T v = int Psi div v dV per node on the solver's current mesh (m^3/s)."""
    mesh, x = solver.mesh, solver.state.points
    geom = cell_geometry(x, mesh.cells, mesh.space)
    zero = np.zeros_like(v)
    return pressure_terms(mesh.cells, geom, v, v, zero, np.zeros_like(geom.points)).GT_v
