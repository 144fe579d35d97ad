"""Isoparametric bilinear elements (Eq. (29)): reference element, Gauss rule, and the per-step
geometry of every cell (basis gradients and integration weights at the quadrature points).

Velocity and pressure share the Q1 basis (equal order: Phi and Psi of Eq. (29) hold the same N
functions). Axisymmetric meshes live in the (r, z) meridian plane and integrate with
dV = 2 pi r dr dz; the hoop terms of the divergence and of the strain use N_a / r at the
quadrature points (always r > 0 there, also in cells touching the axis). The kernels loop over
`dim` and the element's node count, so hexahedra (dim = 3) only need their reference element.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class ReferenceElement:
    """Shape functions N_a and their reference gradients at the Gauss points."""

    phi: np.ndarray  # (n_quad, n_nodes)
    dphi: np.ndarray  # (n_quad, n_nodes, dim) d N_a / d xi_j
    weights: np.ndarray  # (n_quad,) Gauss weights on [-1, 1]^dim


def gauss_legendre_2() -> tuple[np.ndarray, np.ndarray]:
    """Two-point Gauss rule on [-1, 1] (exact for cubics)."""
    g = 1.0 / math.sqrt(3.0)
    return np.array([-g, g]), np.array([1.0, 1.0])


def quad4() -> ReferenceElement:
    """Bilinear quadrilateral, nodes counter-clockwise from (-1, -1); 2 x 2 Gauss points."""
    corners = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    x, w = gauss_legendre_2()
    xi = np.array([[a, b] for b in x for a in x])
    wq = np.array([wa * wb for wb in w for wa in w])
    s = 1.0 + xi[:, None, :] * corners[None, :, :]  # (nq, 4, 2): 1 + xi_j xi_a,j
    phi = 0.25 * s[..., 0] * s[..., 1]
    dphi = 0.25 * np.stack([corners[None, :, 0] * s[..., 1], s[..., 0] * corners[None, :, 1]], -1)
    return ReferenceElement(phi, dphi, wq)


@dataclass
class CellGeometry:
    """Per-step geometry at the quadrature points: grad N_a, the weight of dV, the position."""

    grad: np.ndarray  # (n_cells, n_quad, n_nodes, dim)
    weight: np.ndarray  # (n_cells, n_quad): Gauss weight x det J (x 2 pi r if axisymmetric)
    points: np.ndarray  # (n_cells, n_quad, dim): position of the quadrature point
    phi: np.ndarray  # (n_quad, n_nodes)
    axisymmetric: bool
    min_det: float  # smallest det J over all quadrature points (<= 0: an inverted cell)

    @property
    def radius(self) -> np.ndarray:
        return self.points[..., 0]


def cell_geometry(points: np.ndarray, cells: np.ndarray, ref: ReferenceElement,
                  axisymmetric: bool) -> CellGeometry:
    """Geometry of bilinear quads in the (r, z) or (x, y) plane (hexahedra: 3D model)."""
    if points.shape[1] != 2 or cells.shape[1] != 4:
        raise NotImplementedError("cell geometry of hexahedra arrives with the 3D model")
    grad, weight, xq, min_det = _quad_geometry(points, cells, ref.dphi, ref.phi, ref.weights,
                                               axisymmetric)
    return CellGeometry(grad, weight, xq, ref.phi, axisymmetric, min_det)


@njit(cache=True, fastmath=True)
def _quad_geometry(points, cells, dphi_ref, phi, gauss_w, axisymmetric):
    """J = sum_a x_a (x) grad_xi N_a, grad N_a = J^-T grad_xi N_a, dV = w_q det J (2 pi r)."""
    nc = cells.shape[0]
    nq = dphi_ref.shape[0]
    grad = np.empty((nc, nq, 4, 2))
    weight = np.empty((nc, nq))
    xq = np.empty((nc, nq, 2))
    min_det = np.inf
    for c in range(nc):
        for q in range(nq):
            j00 = j01 = j10 = j11 = 0.0
            r = z = 0.0
            for a in range(4):
                x, y = points[cells[c, a], 0], points[cells[c, a], 1]
                r += phi[q, a] * x
                z += phi[q, a] * y
                j00 += x * dphi_ref[q, a, 0]
                j01 += x * dphi_ref[q, a, 1]
                j10 += y * dphi_ref[q, a, 0]
                j11 += y * dphi_ref[q, a, 1]
            det = j00 * j11 - j01 * j10
            min_det = min(min_det, det)
            for a in range(4):
                gx, gy = dphi_ref[q, a, 0], dphi_ref[q, a, 1]
                grad[c, q, a, 0] = (j11 * gx - j10 * gy) / det
                grad[c, q, a, 1] = (-j01 * gx + j00 * gy) / det
            xq[c, q, 0], xq[c, q, 1] = r, z
            weight[c, q] = gauss_w[q] * det * (TWO_PI * r if axisymmetric else 1.0)
    return grad, weight, xq, min_det
