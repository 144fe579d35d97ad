"""Isoparametric reference elements (Eq. (29)): shape functions N_a, their reference gradients
and a Gauss rule, for fuel cells (quad4, hex8) and boundary facets (line2, quad4 facets).

Velocity and pressure share the basis (equal order Q1: Phi and Psi of Eq. (29) hold the same N).
`edges` lists the node pairs joined by an edge of the reference cell; `node_pairs` every pair of
nodes of one cell (edges and diagonals), over which the Eq. (37) length is taken.
"""

from __future__ import annotations

import functools
import itertools
import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ReferenceElement:
    """Shape functions N_a and their reference gradients at the Gauss points."""

    phi: np.ndarray  # (n_quad, n_nodes)
    dphi: np.ndarray  # (n_quad, n_nodes, dim) d N_a / d xi_j
    weights: np.ndarray  # (n_quad,) Gauss weights on [-1, 1]^dim
    corners: np.ndarray  # (n_nodes, dim) reference co-ordinates of the nodes
    edges: np.ndarray  # (n_edges, 2) local node pairs joined by an edge

    @property
    def n_nodes(self) -> int:
        return self.phi.shape[1]

    @property
    def node_pairs(self) -> np.ndarray:
        """Every pair of local nodes (edges and diagonals)."""
        return np.array(list(itertools.combinations(range(self.n_nodes), 2)))


def gauss_legendre_2() -> tuple[np.ndarray, np.ndarray]:
    """Two-point Gauss rule on [-1, 1] (exact for cubics)."""
    g = 1.0 / math.sqrt(3.0)
    return np.array([-g, g]), np.array([1.0, 1.0])


def tensor_lagrange(corners: np.ndarray, edges: np.ndarray, points: int = 2) -> ReferenceElement:
    """Multilinear element with nodes at `corners` (+-1 co-ordinates) and a points^dim Gauss
    rule (2: the solver's; more for transfers between meshes); quadrature points ordered with
    the first co-ordinate fastest."""
    dim = corners.shape[1]
    x, w = gauss_legendre_2() if points == 2 else np.polynomial.legendre.leggauss(points)
    xi = np.array([p[::-1] for p in itertools.product(x, repeat=dim)])
    wq = np.array([math.prod(p) for p in itertools.product(w, repeat=dim)])
    s = 1.0 + xi[:, None, :] * corners[None, :, :]  # (nq, n, dim): 1 + xi_j xi_a,j
    phi = s.prod(axis=-1) / 2**dim
    dphi = np.stack([corners[None, :, j] * np.delete(s, j, axis=-1).prod(axis=-1) / 2**dim
                     for j in range(dim)], axis=-1)
    for array in (phi, dphi, wq, corners, edges):  # shared by every caller (cached below)
        array.flags.writeable = False
    return ReferenceElement(phi, dphi, wq, corners, edges)


@functools.cache  # built once: cell geometry and facet quadrature ask for it every step
def line2() -> ReferenceElement:
    """Two-node line (boundary facet of the meridian plane), 2 Gauss points."""
    return tensor_lagrange(np.array([[-1.0], [1.0]]), np.array([[0, 1]]))


@functools.cache
def quad4(points: int = 2) -> ReferenceElement:
    """Bilinear quadrilateral, nodes counter-clockwise from (-1, -1); points x points Gauss
    points (2 by default)."""
    corners = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    return tensor_lagrange(corners, np.array([[0, 1], [1, 2], [2, 3], [3, 0]]), points)


@functools.cache
def hex8() -> ReferenceElement:
    """Trilinear hexahedron, gmsh/VTK node order (bottom face counter-clockwise from
    (-1, -1, -1), then the top face); 2 x 2 x 2 Gauss points."""
    bottom = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    corners = np.vstack([np.column_stack([bottom, -np.ones(4)]),
                         np.column_stack([bottom, np.ones(4)])])
    ring = [[0, 1], [1, 2], [2, 3], [3, 0]]
    edges = ring + [[a + 4, b + 4] for a, b in ring] + [[a, a + 4] for a in range(4)]
    return tensor_lagrange(corners, np.array(edges))
