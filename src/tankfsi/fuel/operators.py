"""The discrete operators of the paper's Appendix, Eqs. (A6) and (A9), evaluated on a mesh.

Notation (paper): Phi = Psi = Q1 basis N_a (equal order), s = v* - v_hat^n the convective
velocity (Eq. (13)), g the body force per unit mass, nu = mu / rho_F.

Pressure p is in Pa throughout, so the operators that act on p in the velocity equation carry
1/rho_F (the paper's (A1) writes p/rho_F as p; decision D21). The viscous operator L is the
weak form of the stress divergence of Eq. (6), 2 nu eps(w) : eps(v) with the hoop strain v_r/r
in axisymmetry (decision D22).

Operators applied to a field are computed without forming matrices (one numba pass over the
quadrature points yields every term of Eq. (31)); the Poisson matrix H of Eq. (A9) is assembled
into its fixed CSR pattern, since it is solved. The field kernels are written out for 2D quads
(scalar temporaries, ~3x faster than dim-generic loops); hexahedra get their own kernels with
the 3D model, behind the same functions.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from .elements import CellGeometry


# ----------------------------------------------------------------------------------------------
# F (A6), lumped; H (A9)


def F_lumped(cells: np.ndarray, geom: CellGeometry, n_nodes: int) -> np.ndarray:
    """Row-sum lumped F = int Phi^T Phi dV (A6): one mass per node (decision D20)."""
    return _lumped_mass(cells, geom.phi, geom.weight, np.zeros(n_nodes))


@njit(cache=True)
def _lumped_mass(cells, phi, weight, out):
    nc, nen = cells.shape
    for c in range(nc):
        for q in range(weight.shape[1]):
            for a in range(nen):
                out[cells[c, a]] += phi[q, a] * weight[c, q]
    return out


def H_element_matrices(geom: CellGeometry, density: float) -> np.ndarray:
    """Element matrices of H = int (1/rho_F) grad Psi^T grad Psi dV (A9)."""
    return _laplacian_elements(geom.grad, geom.weight, 1.0 / density)


@njit(cache=True, fastmath=True)
def _laplacian_elements(grad, weight, coefficient):
    nc, nq = weight.shape
    out = np.zeros((nc, 4, 4))
    for c in range(nc):
        for q in range(nq):
            wq = coefficient * weight[c, q]
            for a in range(4):
                ax, ay = grad[c, q, a, 0], grad[c, q, a, 1]
                for b in range(a, 4):
                    out[c, a, b] += wq * (ax * grad[c, q, b, 0] + ay * grad[c, q, b, 1])
        for a in range(4):
            for b in range(a):
                out[c, a, b] = out[c, b, a]
    return out


# ----------------------------------------------------------------------------------------------
# Right-hand side of the pressure equation (A10): G^T v^n, E v^{n+1/2}, b_P


@dataclass
class PressureTerms:
    GT_v: np.ndarray  # G^T v^n = int Psi^T div v^n dV
    E_v: np.ndarray  # E v^{n+1/2} = int grad Psi^T [(s . grad) v*] dV
    b_P: np.ndarray  # int grad Psi^T g dV
    V_v: np.ndarray  # int grad Psi^T nu Delta v* dV, Delta v = -curl curl v (decision D22)


def vorticity(cells, geom: CellGeometry, v: np.ndarray, F: np.ndarray,
              axis_nodes: np.ndarray) -> np.ndarray:
    """Nodal omega_theta = d v_r/dz - d v_z/dr by lumped L2 projection; 0 on the axis."""
    omega = _vorticity_kernel(cells, geom.grad, geom.weight, geom.phi, v, np.zeros(len(v)))
    omega /= F
    omega[axis_nodes] = 0.0
    return omega


@njit(cache=True, fastmath=True)
def _vorticity_kernel(cells, grad, weight, phi, v, out):
    nc, nq = weight.shape
    for c in range(nc):
        for q in range(nq):
            w = 0.0
            for a in range(4):
                node = cells[c, a]
                w += v[node, 0] * grad[c, q, a, 1] - v[node, 1] * grad[c, q, a, 0]
            for a in range(4):
                out[cells[c, a]] += weight[c, q] * phi[q, a] * w
    return out


def pressure_terms(cells, geom: CellGeometry, v_n, v_star, s, g_q, omega=None, viscosity=0.0
                   ) -> PressureTerms:
    """The pieces of Eq. (A10). The viscous term of Eq. (A8), int (mu/rho) grad q . Delta v,
    is evaluated as -nu int grad q . curl(omega e_theta) with the projected vorticity `omega`
    of v* (the paper drops it for low-order elements; it is not small at no-slip walls)."""
    if omega is None:
        omega, viscosity = np.zeros(len(v_n)), 0.0
    out = _pressure_kernel(cells, geom.grad, geom.weight, geom.radius, geom.phi,
                           geom.axisymmetric, v_n, v_star, s, g_q, omega, viscosity,
                           np.zeros((len(v_n), 4)))
    return PressureTerms(out[:, 0], out[:, 1], out[:, 2], out[:, 3])


@njit(cache=True, fastmath=True)
def _pressure_kernel(cells, grad, weight, radius, phi, axisym, v_n, v_star, s, g_q, omega, nu,
                     out):
    """2D (r, z) quads; out[:, 0] = G^T v^n, out[:, 1] = E v*, out[:, 2] = b_P,
    out[:, 3] = int grad Psi . nu Delta v*, nu Delta v = nu (d omega/dz, -d omega/dr - omega/r)."""
    nc, nq = weight.shape
    for c in range(nc):
        for q in range(nq):
            w = weight[c, q]
            div = vr = sr = sz = om = om_r = om_z = 0.0
            d00 = d01 = d10 = d11 = 0.0  # grad v*: d_ij = d v*_i / d x_j
            for a in range(4):
                node, N = cells[c, a], phi[q, a]
                dx, dy = grad[c, q, a, 0], grad[c, q, a, 1]
                div += v_n[node, 0] * dx + v_n[node, 1] * dy
                vr += N * v_n[node, 0]
                sr += N * s[node, 0]
                sz += N * s[node, 1]
                om += N * omega[node]
                om_r += omega[node] * dx
                om_z += omega[node] * dy
                d00 += v_star[node, 0] * dx
                d01 += v_star[node, 0] * dy
                d10 += v_star[node, 1] * dx
                d11 += v_star[node, 1] * dy
            lap_r, lap_z = nu * om_z, -nu * om_r
            if axisym:
                div += vr / radius[c, q]  # hoop term v_r / r of div v^n
                lap_z -= nu * om / radius[c, q]
            conv0, conv1 = sr * d00 + sz * d01, sr * d10 + sz * d11  # (s . grad) v*
            g0, g1 = g_q[c, q, 0], g_q[c, q, 1]
            for a in range(4):
                node = cells[c, a]
                dx, dy = grad[c, q, a, 0], grad[c, q, a, 1]
                out[node, 0] += w * phi[q, a] * div
                out[node, 1] += w * (dx * conv0 + dy * conv1)
                out[node, 2] += w * (dx * g0 + dy * g1)
                out[node, 3] += w * (dx * lap_r + dy * lap_z)
    return out


# ----------------------------------------------------------------------------------------------
# Terms of the velocity equation (31), (A6)-(A7)


@dataclass
class MomentumTerms:
    A_v: np.ndarray  # A v^n = int Phi^T [(s . grad) v^n] dV
    G_p: np.ndarray  # G p / rho_F = int div(Phi)^T p / rho_F dV
    L_v: np.ndarray  # L v^{n+1/2} = int 2 nu eps(Phi) : eps(v*) dV
    Q_v: np.ndarray  # Q v^{n+1/2} = int (s . grad Phi)^T (s . grad) v* dV
    R_p: np.ndarray  # R p / rho_F = int (s . grad Phi)^T grad p / rho_F dV
    S: np.ndarray  # int (s . grad Phi)^T g dV
    b_V: np.ndarray  # int Phi^T g dV


def momentum_terms(cells, geom: CellGeometry, v_n, v_star, s, p, g_q, viscosity: float,
                   density: float) -> MomentumTerms:
    """All terms of Eq. (31) in one pass; viscosity is kinematic (nu = mu / rho_F)."""
    n, dim = v_n.shape
    out = _momentum_kernel(cells, geom.grad, geom.weight, geom.radius, geom.phi,
                           geom.axisymmetric, v_n, v_star, s, p, g_q, viscosity, 1.0 / density,
                           np.zeros((n, dim, 7)))
    return MomentumTerms(*(out[..., k] for k in range(7)))


@njit(cache=True, fastmath=True)
def _momentum_kernel(cells, grad, weight, radius, phi, axisym, v_n, v_star, s, p, g_q, nu,
                     inv_rho, out):
    """2D (r, z) quads. out[node, i, k], k = A v^n, G p, L v*, Q v*, R p, S, b_V."""
    nc, nq = weight.shape
    for c in range(nc):
        for q in range(nq):
            w, r = weight[c, q], radius[c, q]
            pq = sr = sz = vr = gp0 = gp1 = 0.0
            n00 = n01 = n10 = n11 = 0.0  # grad v^n
            d00 = d01 = d10 = d11 = 0.0  # grad v*
            for a in range(4):
                node, N = cells[c, a], phi[q, a]
                dx, dy = grad[c, q, a, 0], grad[c, q, a, 1]
                pq += N * p[node]
                gp0 += p[node] * dx
                gp1 += p[node] * dy
                sr += N * s[node, 0]
                sz += N * s[node, 1]
                vr += N * v_star[node, 0]
                n00 += v_n[node, 0] * dx
                n01 += v_n[node, 0] * dy
                n10 += v_n[node, 1] * dx
                n11 += v_n[node, 1] * dy
                d00 += v_star[node, 0] * dx
                d01 += v_star[node, 0] * dy
                d10 += v_star[node, 1] * dx
                d11 += v_star[node, 1] * dy
            cn0, cn1 = sr * n00 + sz * n01, sr * n10 + sz * n11  # (s . grad) v^n
            cs0, cs1 = sr * d00 + sz * d01, sr * d10 + sz * d11  # (s . grad) v*
            e01 = 0.5 * (d01 + d10)  # eps_rz(v*)
            hoop_strain = vr / r if axisym else 0.0  # eps_theta_theta(v*) = v_r / r
            g0, g1 = g_q[c, q, 0], g_q[c, q, 1]
            for a in range(4):
                node, N = cells[c, a], phi[q, a]
                dx, dy = grad[c, q, a, 0], grad[c, q, a, 1]
                hoop = N / r if axisym else 0.0  # div(N e_r) = dN/dr + N/r
                sg = sr * dx + sz * dy  # s . grad N_a
                out[node, 0, 0] += w * N * cn0
                out[node, 1, 0] += w * N * cn1
                out[node, 0, 1] += w * (dx + hoop) * pq * inv_rho
                out[node, 1, 1] += w * dy * pq * inv_rho
                out[node, 0, 2] += w * 2.0 * nu * (dx * d00 + dy * e01 + hoop * hoop_strain)
                out[node, 1, 2] += w * 2.0 * nu * (dx * e01 + dy * d11)
                out[node, 0, 3] += w * sg * cs0
                out[node, 1, 3] += w * sg * cs1
                out[node, 0, 4] += w * sg * gp0 * inv_rho
                out[node, 1, 4] += w * sg * gp1 * inv_rho
                out[node, 0, 5] += w * sg * g0
                out[node, 1, 5] += w * sg * g1
                out[node, 0, 6] += w * N * g0
                out[node, 1, 6] += w * N * g1
    return out
