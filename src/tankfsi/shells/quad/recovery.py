"""Recovery of Gauss-point values to the nodes of a quadrilateral shell, per part (D108).

Superconvergent patch recovery (Zienkiewicz & Zhu, IJNME 33, 1992): at every node of a part,
a linear polynomial p(xi_1, xi_2) = a + b xi_1 + c xi_2 in the node's tangent plane (xi along
two unit tangents orthogonal to the node's director) is fitted by least squares to the values
at the centres of the part's elements at that node (its patch; the centre value is the mean of
the 2 x 2 Gauss values); the nodal value is p at the node (the patch mean where fewer than
three elements meet). A node on the part's boundary (an edge used by one element of the part: a
clamped rim, a junction, a hole edge) takes the mean of the polynomials of the interior nodes
it shares an element with, evaluated at its own position, so that its value is extrapolated
across two element rows (second order) instead of from the one row of elements it touches.
This is what the axisymmetric recovery does along a meridian (midpoint values extrapolated
linearly from the last two elements, D17): inside a MITC4 element the curvature across the
element is constant in the direction of the derivative (the rotations are bilinear), so a
per-element bilinear extrapolation from the Gauss points gives the rim element's own mid
value at a clamped edge and converges at first order only, and so does a fit to the Gauss
points themselves (two equal values across the element flatten the fitted slope by 3/4); the
element centre is the point where the MITC4 curvature is superconvergent (measured, D108).

`patch_operator` is the same recovery as a sparse matrix from the element-centre values to the
corner slots (it is linear in the values, its weights depend on the reference mesh only): built
once, it recovers only the slots a history row needs (`stress.StressSampler`, D137).

`element_extrapolation` is the per-element alternative (bilinear from the Gauss points to the
corners, averaged over the part's elements at a node), kept for comparison.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp

from .kinematics import GP_N

_S3 = math.sqrt(3.0)
# value at corner a = sum_g EXTRAPOLATION[a, g] * value at Gauss point g
EXTRAPOLATION = 0.25 * (1 + np.outer([-_S3, _S3, _S3, -_S3], [-1, 1, 1, -1])) \
    * (1 + np.outer([-_S3, -_S3, _S3, _S3], [-1, -1, 1, 1]))
EDGES = ((0, 1), (1, 2), (2, 3), (3, 0))


def part_average(elements: np.ndarray, element_part: np.ndarray,
                 corner_values: np.ndarray) -> np.ndarray:
    """(n_e, 4, ...) corner values averaged over the elements of the same part at each node."""
    parts, index = np.unique(element_part, return_inverse=True)
    key = (elements * len(parts) + index[:, None]).ravel()
    _, slot = np.unique(key, return_inverse=True)
    flat = corner_values.reshape(key.size, -1)
    total = np.zeros((slot.max() + 1, flat.shape[1]))
    np.add.at(total, slot, flat)
    count = np.bincount(slot)
    return (total / count[:, None])[slot].reshape(corner_values.shape)


def element_extrapolation(elements: np.ndarray, element_part: np.ndarray,
                          gauss: np.ndarray) -> np.ndarray:
    """(n_e, 4, C) corner values: bilinear extrapolation of the (n_e, 4, C) Gauss values,
    averaged per part at each node."""
    corners = np.einsum("ag,egc->eac", EXTRAPOLATION, gauss)
    return part_average(elements, element_part, corners)


def _tangents(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit tangents orthogonal to each unit normal."""
    axis = np.eye(3)[np.argmin(np.abs(normals), axis=1)]
    t1 = np.cross(normals, axis)
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    return t1, np.cross(normals, t1)


def patch_recovery(points: np.ndarray, elements: np.ndarray, element_part: np.ndarray,
                   directors: np.ndarray, gauss: np.ndarray) -> np.ndarray:
    """(n_e, 4, C) nodal values per part by patch recovery (module docstring) of the
    (n_e, 4, C) Gauss values; directors (n_e, 4, 3) as `QuadShellStructure.directors`."""
    out = np.zeros_like(gauss)
    centres = np.einsum("ga,eai->ei", GP_N, points[elements]) / 4.0  # = the mean of the
    means = gauss.mean(axis=1)  # Gauss values: the element-centre value of a bilinear field
    for tag in np.unique(element_part):
        part = np.flatnonzero(element_part == tag)
        out[part] = _part_recovery(points, elements[part], directors[part], centres[part],
                                   means[part])
    return out


def patch_operator(points: np.ndarray, elements: np.ndarray, element_part: np.ndarray,
                   directors: np.ndarray) -> sp.csr_matrix:
    """`patch_recovery` as a matrix R (4 n_e x n_e): the recovered value of corner a of element
    e (row 4 e + a) is R @ (the element-centre means of the Gauss values), with the weights of
    `patch_recovery` (the least-squares fits and the boundary extrapolation are linear in the
    values)."""
    n = len(elements)
    centres = np.einsum("ga,eai->ei", GP_N, points[elements]) / 4.0
    slot = np.arange(4 * n).reshape(n, 4)
    blocks = []
    for tag in np.unique(element_part):
        part = np.flatnonzero(element_part == tag)
        R = _part_operator(points, elements[part], directors[part], centres[part]).tocoo()
        blocks.append((slot[part].ravel()[R.row], part[R.col], R.data))
    rows, cols, values = (np.concatenate(b) for b in zip(*blocks))
    return sp.csr_matrix((values, (rows, cols)), shape=(4 * n, n))


class _Patches:
    """The reference geometry of one part's patches (module docstring)."""

    def __init__(self, points, conn, directors, centres):
        nodes, local = np.unique(conn, return_inverse=True)
        self.local = local = local.reshape(conn.shape)
        self.n_nodes = n_nodes = len(nodes)
        normal = np.zeros((n_nodes, 3))
        normal[local.ravel()] = directors.reshape(-1, 3)
        self.t1, self.t2 = _tangents(normal)
        self.X = X = points[nodes]
        self.scale = math.sqrt(np.linalg.norm(np.cross(X[local[:, 2]] - X[local[:, 0]],
                                                       X[local[:, 3]] - X[local[:, 1]]),
                                              axis=1).mean())
        self.node = node = local.ravel()  # one (node, element) incidence per corner
        self.element = np.repeat(np.arange(len(conn)), 4)
        self.phi = phi = self.basis(node, centres[self.element])  # (n_inc, 3)
        self.A = np.zeros((n_nodes, 3, 3))
        np.add.at(self.A, node, np.einsum("pk,pl->pkl", phi, phi))
        self.elements_at = np.bincount(node, minlength=n_nodes)
        self.fitted = self.elements_at >= 3  # a linear fit needs three element centres
        edges = np.sort(local[:, EDGES].reshape(-1, 2), axis=1)
        unique, count = np.unique(edges, axis=0, return_counts=True)
        boundary = np.zeros(n_nodes, bool)
        boundary[unique[count == 1].ravel()] = True
        # (boundary node, interior node of the same element) pairs, each once
        pairs = np.stack([np.repeat(local, 4, axis=1).ravel(), np.tile(local, (1, 4)).ravel()],
                         1)
        self.pairs = np.unique(pairs[boundary[pairs[:, 0]] & ~boundary[pairs[:, 1]]], axis=0)

    def basis(self, node, x):  # (..., 3) linear basis of `node`'s patch at points x
        d = (x - self.X[node]) / self.scale
        return np.stack([np.ones(d.shape[:-1]), np.einsum("...i,...i->...", d, self.t1[node]),
                         np.einsum("...i,...i->...", d, self.t2[node])], axis=-1)


def _part_recovery(points, conn, directors, centres, means):
    g = _Patches(points, conn, directors, centres)
    node, element, n_nodes, channels = g.node, g.element, g.n_nodes, means.shape[1]
    b = np.zeros((n_nodes, 3, channels))
    np.add.at(b, node, np.einsum("pk,pc->pkc", g.phi, means[element]))
    fitted, elements_at = g.fitted, g.elements_at
    coefficients = np.zeros((n_nodes, 3, channels))
    coefficients[fitted] = np.linalg.solve(g.A[fitted], b[fitted])
    mean = np.zeros((n_nodes, channels))
    np.add.at(mean, node, means[element])
    coefficients[~fitted, 0] = mean[~fitted] / elements_at[~fitted, None]
    value = coefficients[:, 0].copy()
    if len(g.pairs):
        at, source = g.pairs[:, 0], g.pairs[:, 1]
        estimate = np.einsum("pk,pkc->pc", g.basis(source, g.X[at]), coefficients[source])
        total = np.zeros((n_nodes, channels))
        np.add.at(total, at, estimate)
        count = np.bincount(at, minlength=n_nodes)
        has = count > 0
        value[has] = total[has] / count[has, None]
    return value[g.local]


def _part_operator(points, conn, directors, centres) -> sp.csr_matrix:
    """(4 n_part x n_part) `_part_recovery` as a matrix: its corner values from the means."""
    g = _Patches(points, conn, directors, centres)
    node, element, n_nodes = g.node, g.element, g.n_nodes
    # the patch coefficients (a, b, c) of each node from each incident element's mean
    weight = np.zeros((len(node), 3))
    fit = g.fitted[node]
    weight[fit] = np.linalg.solve(g.A[node[fit]], g.phi[fit][..., None])[..., 0]
    weight[~fit, 0] = 1.0 / g.elements_at[node[~fit]]
    C = sp.csr_matrix((weight.ravel(), ((3 * node[:, None] + np.arange(3)).ravel(),
                                        np.repeat(element, 3))), shape=(3 * n_nodes, len(conn)))
    value = C[3 * np.arange(n_nodes)]
    if len(g.pairs):
        at, source = g.pairs[:, 0], g.pairs[:, 1]
        count = np.bincount(at, minlength=n_nodes)
        estimate = g.basis(source, g.X[at]) / count[at, None]
        P = sp.csr_matrix((estimate.ravel(), (np.repeat(at, 3),
                                              (3 * source[:, None] + np.arange(3)).ravel())),
                          shape=(n_nodes, 3 * n_nodes))
        keep = sp.diags((count == 0).astype(float))
        value = keep @ value + P @ C
    return sp.csr_matrix(value)[g.local.ravel()]
