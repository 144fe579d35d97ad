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
from numba import njit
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


def interpolate_nodal(old_points, old_cells, values, new_points, kept,
                      outside: float = INSIDE_TOLERANCE, hint=None) -> np.ndarray:
    """Nodal `values` (n_old, ...) of the old quad mesh at the new nodes; `kept[i]` is the old
    node that new node i is (-1: a new node, interpolated in the old cell that holds it;
    `outside`, `hint` (an old cell to try first for each new node): see `locate`)."""
    out = np.empty((len(new_points),) + values.shape[1:])
    own = kept >= 0
    out[own] = values[kept[own]]
    todo = np.flatnonzero(~own)
    if len(todo):
        cell, xi = locate(old_points, old_cells, new_points[todo], outside=outside,
                          hint=None if hint is None else hint[todo])
        out[todo] = np.einsum("ka,ka...->k...", bilinear(xi), values[old_cells[cell]])
    return out


def project_l2(old_points, old_cells, values, new_points, new_cells, kept, space: Space,
               points: int = 4, outside: float = INSIDE_TOLERANCE,
               same_cells: bool = False) -> np.ndarray:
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
    hint = np.repeat(np.arange(len(new_cells)), len(ref.weights)) if same_cells else None
    cell, xi = locate(old_points, old_cells, xq.reshape(-1, 2), outside=outside, hint=hint)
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


def locate(points, cells, targets, candidates: int = 12, outside: float = INSIDE_TOLERANCE,
           hint=None) -> tuple[np.ndarray, np.ndarray]:
    """The cell holding each target point and the point's reference co-ordinates in it: the
    nearest cells by centroid, each inverted by Newton (only for the points not yet found);
    the best fit where none holds it to `outside` (reference co-ordinates beyond +-1) is
    refused, a fit within it is taken at the nearest point of that cell (a node on a curved
    boundary just outside the old cells' straight edges, D166). `hint`: a cell per target to
    try first (the same cell of a moved mesh with the old connectivity); the search runs for
    the targets it does not hold."""
    best = np.full(len(targets), np.inf)
    cell = np.zeros(len(targets), dtype=np.int64)
    xi = np.zeros((len(targets), 2))
    if hint is not None:
        cell, xi, best = _walk(np.ascontiguousarray(points, dtype=float),
                               np.ascontiguousarray(cells, dtype=np.int64),
                               face_neighbours(cells), np.ascontiguousarray(targets, dtype=float),
                               np.ascontiguousarray(hint, dtype=np.int64), INSIDE_TOLERANCE,
                               WALK_STEPS)
        search = np.flatnonzero(best > INSIDE_TOLERANCE)
    else:
        search = np.arange(len(targets))
    if not len(search):
        return cell, np.clip(xi, -1.0, 1.0)
    tree = cKDTree(points[cells].mean(axis=1))
    _, near_s = tree.query(targets[search], k=min(candidates, len(cells)))
    near = np.zeros((len(targets), near_s.reshape(len(search), -1).shape[1]), dtype=np.int64)
    near[search] = near_s.reshape(len(search), -1)
    for j in range(near.shape[1]):
        todo = np.flatnonzero(best > INSIDE_TOLERANCE)
        if not len(todo):
            break
        guess = inverse_bilinear(points[cells[near[todo, j]]], targets[todo])
        miss = np.nan_to_num(np.abs(guess).max(axis=1) - 1.0, nan=np.inf)
        better = miss < best[todo]
        k = todo[better]
        best[k], cell[k], xi[k] = miss[better], near[k, j], guess[better]
    if (best > outside).any():
        worst = int(np.argmax(best))
        raise ValueError(f"point {targets[worst]} lies in no cell of the old mesh")
    return cell, np.clip(xi, -1.0, 1.0)


WALK_STEPS = 64  # cells a walk of `locate` crosses before the search takes over


def face_neighbours(cells: np.ndarray) -> np.ndarray:
    """(n_cells, 4) the cell across face k (local nodes k, k+1: eta = -1, xi = +1, eta = +1,
    xi = -1 of CORNERS), -1 on the boundary (and across a slit, whose nodes are doubled)."""
    n = len(cells)
    a, b = cells, np.roll(cells, -1, axis=1)
    lo, hi = np.minimum(a, b).ravel(), np.maximum(a, b).ravel()
    owner, face = np.repeat(np.arange(n), 4), np.tile(np.arange(4), n)
    order = np.lexsort((hi, lo))
    same = (lo[order][1:] == lo[order][:-1]) & (hi[order][1:] == hi[order][:-1])
    i, j = order[:-1][same], order[1:][same]
    out = np.full((n, 4), -1, dtype=np.int64)
    out[owner[i], face[i]] = owner[j]
    out[owner[j], face[j]] = owner[i]
    return out


@njit(cache=True)
def _reference(points, cell, tx, ty):
    """Reference co-ordinates of (tx, ty) in one quad, Newton from the centre."""
    x0, y0 = points[cell[0], 0], points[cell[0], 1]
    x1, y1 = points[cell[1], 0], points[cell[1], 1]
    x2, y2 = points[cell[2], 0], points[cell[2], 1]
    x3, y3 = points[cell[3], 0], points[cell[3], 1]
    xi = eta = 0.0
    for _ in range(20):
        n0, n1 = 0.25 * (1 - xi) * (1 - eta), 0.25 * (1 + xi) * (1 - eta)
        n2, n3 = 0.25 * (1 + xi) * (1 + eta), 0.25 * (1 - xi) * (1 + eta)
        rx = tx - (n0 * x0 + n1 * x1 + n2 * x2 + n3 * x3)
        ry = ty - (n0 * y0 + n1 * y1 + n2 * y2 + n3 * y3)
        a = 0.25 * ((1 - eta) * (x1 - x0) + (1 + eta) * (x2 - x3))  # d x / d xi
        c = 0.25 * ((1 - eta) * (y1 - y0) + (1 + eta) * (y2 - y3))
        b = 0.25 * ((1 - xi) * (x3 - x0) + (1 + xi) * (x2 - x1))  # d x / d eta
        d = 0.25 * ((1 - xi) * (y3 - y0) + (1 + xi) * (y2 - y1))
        det = a * d - b * c
        if det == 0.0:
            return np.inf, np.inf
        dxi, deta = (d * rx - b * ry) / det, (a * ry - c * rx) / det
        xi += dxi
        eta += deta
        if abs(dxi) + abs(deta) < 1e-14:
            break
        if abs(xi) > 1e3 or abs(eta) > 1e3:
            return np.inf, np.inf
    return xi, eta


@njit(cache=True)
def _walk(points, cells, neighbours, targets, start, tolerance, max_steps):
    """For each target, from its start cell across the face its reference co-ordinates point
    through until a cell holds it: (cell, xi (k, 2), miss = max|xi| - 1 of the last cell)."""
    n = targets.shape[0]
    cell_out = np.empty(n, dtype=np.int64)
    xi_out = np.empty((n, 2))
    miss_out = np.empty(n)
    for k in range(n):
        c = start[k]
        xi = eta = np.inf
        miss = np.inf
        for _ in range(max_steps):
            xi, eta = _reference(points, cells[c], targets[k, 0], targets[k, 1])
            miss = max(abs(xi), abs(eta)) - 1.0
            if not miss > tolerance:  # inside (or a nan, refused below)
                break
            if abs(xi) >= abs(eta):
                face = 1 if xi > 0 else 3
            else:
                face = 2 if eta > 0 else 0
            if neighbours[c, face] < 0:
                break
            c = neighbours[c, face]
        cell_out[k], xi_out[k, 0], xi_out[k, 1] = c, xi, eta
        miss_out[k] = miss if miss == miss else np.inf
    return cell_out, xi_out, miss_out


def inverse_bilinear(X: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Reference co-ordinates (k, 2) of target points (k, 2) in quads X (k, 4, 2): the Newton
    of `_reference` for each (inf where it fails)."""
    return _inverse_bilinear(np.ascontiguousarray(X, dtype=float),
                             np.ascontiguousarray(target, dtype=float))


@njit(cache=True)
def _inverse_bilinear(X, target):
    corners = np.arange(4)
    xi = np.empty((target.shape[0], 2))
    for k in range(target.shape[0]):
        xi[k, 0], xi[k, 1] = _reference(X[k], corners, target[k, 0], target[k, 1])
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
