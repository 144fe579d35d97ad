"""The four-node MITC4 shell element, total Lagrangian with nodal rotation vectors (D100-D103).

Node DOFs (u_x, u_y, u_z, psi_x, psi_y, psi_z): the displacement and the total rotation vector
of the director, d_a = R(psi_a) D_a (`director`); element DOF order node-major (6 per node,
nodes counter-clockwise in (xi, eta) = (-1,-1), (1,-1), (1,1), (-1,1)). The reference
directors D_a are the nodal normals (averaged over the elements of one part, D101).

Geometry of the deformed shell: x(xi, eta, z) = sum_a N_a (x_a + z d_a), x_a = X_a + u_a.
Green-Lagrange strains to first order in z (covariant components in (xi, eta)):

    eps_ab   = 1/2 (x_,a . x_,b - X_,a . X_,b)                          membrane
    kappa_ab = 1/2 (x_,a . d_,b + x_,b . d_,a - X_,a . D_,b - X_,b . D_,a)  bending
    gamma_a  = x_,a . d - X_,a . D                                      transverse shear

(E = eps + z kappa through the thickness).

They are evaluated as eps_ab = sym(X_,a . u_,b) + u_,a . u_,b / 2, kappa from d - D, gamma =
X_,a . (d - D) + u_,a . d (no difference of nearly equal numbers: Newton reaches a relative
residual of 1e-10 where the difference form stalled at 1e-6 on the slit annular plate).
MITC4 (Dvorkin & Bathe 1984): gamma_xi is sampled at the edge midpoints B = (0, -1) and
D = (0, 1) and interpolated linearly in eta, gamma_eta at A = (-1, 0) and C = (1, 0),
linearly in xi: no transverse shear locking. Membrane and bending strains: full 2 x 2 Gauss
(D102). At each Gauss point the covariant strains are transformed to an orthonormal frame
(e1 = X_,xi / |X_,xi|, e2 = n x e1) with T_ia = e_i . G^a (contravariant base vectors), and the
plane-stress resultants of `shells.section` act on them:
N = E t/(1 - nu^2) Cp eps, M = E t^3/(12 (1 - nu^2)) Cp kappa, Q = k G t gamma (k = 5/6).
The energy is hyperelastic (W = 1/2 int e . S dA), so the tangent
K = int (B^T C B + sum_i S_i d^2 e_i/dq^2) dA is exact and symmetric; the second derivatives
are formed as the Hessian of S . e with S fixed (geometric stiffness, module code).

Evaluation (D130, D131, D180, D181, D185): the element works on the covariant strains;
everything of the reference configuration is computed once per structure
(`reference_geometry`): with e_local = Tm e_cov, the membrane and bending energies are
1/2 e_cov . (c J Tm^T Cp Tm) e_cov, and the MITC4 shear energy summed over the Gauss points
is 1/2 gamma_t . A gamma_t in the four tying values (A = k G t sum_g J W_g^T W_g); both
matrices are kept as their upper Cholesky factors. The directors d_a, their derivatives and
the director-curvature term of the tangent are the assembly's, once per node and reference
director (D181). Inside the element loop only the current state is formed: the 12 membrane
rows (translations), 12 bending and 4 shear rows (all 24 DOFs, in the split order of
SPLIT_ORDER: the four nodes' translations, then their rotations), scaled by the Cholesky
factors (B~ = sqrt(c) U B, D185), on flat 16 x 24 arrays, and Ke = B~^T B~ on and above its
diagonal 4 x 4 blocks by rank-8 updates along the contiguous columns (D180).

Drilling (D103): the strain energy does not depend on the component of psi_a that turns D_a
about itself; a penalty 1/2 k_d (psi_a . D_a)^2 per element node, k_d = DRILLING D_b A_e/A_e
(D_b = E t^3 / (12 (1 - nu^2))), fixes it. Where all elements of a node share its director
the penalty does not change the solution (the director field is reached with psi . D = 0).

`linear=True`: the strains linearised about q = 0 (B at the reference state, no geometric
stiffness), the 3D counterpart of the paper's Eq. (16).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..errors import ShellError
from .director import director

SHEAR_CORRECTION = 5.0 / 6.0
DRILLING = 1.0e-3  # k_d / D_b (D103)
WIDTH = 24  # element DOFs: the row length of B, CB and Ke in `_material`
N_STRAINS = 8  # eps11, eps22, 2 eps12, kap11, kap22, 2 kap12, gam1, gam2 (local frame)
XI_NODES = np.array([-1.0, 1.0, 1.0, -1.0])
ETA_NODES = np.array([-1.0, -1.0, 1.0, 1.0])
_G = 1.0 / math.sqrt(3.0)
GAUSS_POINTS = np.array([[-_G, -_G], [_G, -_G], [_G, _G], [-_G, _G]])
# tying points: gamma_xi at B = (0, -1), D = (0, 1); gamma_eta at A = (-1, 0), C = (1, 0)
TYING_POINTS = np.array([[0.0, -1.0], [0.0, 1.0], [-1.0, 0.0], [1.0, 0.0]])
TYING_DIRECTION = np.array([0, 0, 1, 1])


def _shape_table(points):
    N = 0.25 * (1 + XI_NODES[None] * points[:, :1]) * (1 + ETA_NODES[None] * points[:, 1:])
    dN = np.stack([0.25 * XI_NODES[None] * (1 + ETA_NODES[None] * points[:, 1:]),
                   0.25 * ETA_NODES[None] * (1 + XI_NODES[None] * points[:, :1])], axis=2)
    return np.ascontiguousarray(N), np.ascontiguousarray(dN)


GP_N, GP_DN = _shape_table(GAUSS_POINTS)  # (4 points, 4 nodes), (4, 4, 2)
TY_N, TY_DN = _shape_table(TYING_POINTS)
# d^2 (covariant membrane strains) / d u_a d u_b at the Gauss points: (4, 3, 4, 4)
GP_PAIRS = np.stack([GP_DN[:, :, None, 0] * GP_DN[:, None, :, 0],
                     GP_DN[:, :, None, 1] * GP_DN[:, None, :, 1],
                     0.5 * (GP_DN[:, :, None, 0] * GP_DN[:, None, :, 1]
                            + GP_DN[:, :, None, 1] * GP_DN[:, None, :, 0])], axis=1)
GP_PAIRS_FLAT = np.ascontiguousarray(GP_PAIRS.reshape(4, 3, 16))  # [g, k, 4 a + b]


SPLIT_ORDER = np.array([6 * a + i for a in range(4) for i in range(3)]
                       + [6 * a + 3 + i for a in range(4) for i in range(3)])


@njit(cache=True)
def _dot(u, v):
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


@njit(cache=True)
def _combine(w, v, out):
    """out = sum_a w_a v_a (v: 4 x 3)."""
    for i in range(3):
        out[i] = w[0] * v[0, i] + w[1] * v[1, i] + w[2] * v[2, i] + w[3] * v[3, i]


@njit(cache=True)
def frame(Xxi, Xeta, T):
    """Area factor J = |X_,xi x X_,eta| and T_ia = e_i . G^a (2 x 2) of the local orthonormal
    frame e1 = X_,xi/|X_,xi|, e2 = n x e1 (G^a: contravariant base vectors)."""
    n0 = Xxi[1] * Xeta[2] - Xxi[2] * Xeta[1]
    n1 = Xxi[2] * Xeta[0] - Xxi[0] * Xeta[2]
    n2 = Xxi[0] * Xeta[1] - Xxi[1] * Xeta[0]
    J = math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
    g11, g12, g22 = _dot(Xxi, Xxi), _dot(Xxi, Xeta), _dot(Xeta, Xeta)
    det = g11 * g22 - g12 * g12
    # e1 . G1 = |G1|, e1 . G2 = g12/|G1|, e2 . G1 = 0, e2 . G2 = J/|G1|
    l1 = math.sqrt(g11)
    a1, a2 = l1, g12 / l1
    T[0, 0], T[0, 1] = (g22 * a1 - g12 * a2) / det, (-g12 * a1 + g11 * a2) / det
    a2 = J / l1
    T[1, 0], T[1, 1] = (-g12 * a2) / det, (g11 * a2) / det
    return J


@njit(cache=True)
def strain_transformation(T, Tm):
    """Tm (3 x 3): local (eps11, eps22, 2 eps12) = Tm (covariant eps_xixi, eps_etaeta,
    eps_xieta), from T of `frame`."""
    Tm[0, 0], Tm[0, 1], Tm[0, 2] = T[0, 0] ** 2, T[0, 1] ** 2, 2.0 * T[0, 0] * T[0, 1]
    Tm[1, 0], Tm[1, 1], Tm[1, 2] = T[1, 0] ** 2, T[1, 1] ** 2, 2.0 * T[1, 0] * T[1, 1]
    Tm[2, 0], Tm[2, 1] = 2.0 * T[0, 0] * T[1, 0], 2.0 * T[0, 1] * T[1, 1]
    Tm[2, 2] = 2.0 * (T[0, 0] * T[1, 1] + T[0, 1] * T[1, 0])


@njit(cache=True)
def local_frame(Xxi, Xeta, e):
    """e (3 x 3): rows e1, e2, n of the frame of `frame`."""
    l1 = math.sqrt(_dot(Xxi, Xxi))
    for i in range(3):
        e[0, i] = Xxi[i] / l1
    e[2, 0] = Xxi[1] * Xeta[2] - Xxi[2] * Xeta[1]
    e[2, 1] = Xxi[2] * Xeta[0] - Xxi[0] * Xeta[2]
    e[2, 2] = Xxi[0] * Xeta[1] - Xxi[1] * Xeta[0]
    ln = math.sqrt(_dot(e[2], e[2]))
    for i in range(3):
        e[2, i] /= ln
    e[1, 0] = e[2, 1] * e[0, 2] - e[2, 2] * e[0, 1]
    e[1, 1] = e[2, 2] * e[0, 0] - e[2, 0] * e[0, 2]
    e[1, 2] = e[2, 0] * e[0, 1] - e[2, 1] * e[0, 0]


@njit(cache=True)
def moduli(h, E, nu):
    """Membrane, bending and shear stiffness E t/(1-nu^2), E t^3/(12(1-nu^2)), k G t."""
    cm = E * h / (1.0 - nu * nu)
    return cm, cm * h * h / 12.0, SHEAR_CORRECTION * E / (2.0 * (1.0 + nu)) * h


@njit(cache=True)
def plane_stress(k, nu, e0, e1, e2):
    """k Cp (e0, e1, 2 e12 = e2): the isotropic plane-stress law."""
    return k * (e0 + nu * e1), k * (nu * e0 + e1), k * 0.5 * (1.0 - nu) * e2


@njit(cache=True)
def shear_weights(gp, T, W):
    """W (2 x 4): local shear at Gauss point gp = W . tying values (MITC4 interpolation)."""
    xi, eta = GAUSS_POINTS[gp, 0], GAUSS_POINTS[gp, 1]
    w = (0.5 * (1.0 - eta), 0.5 * (1.0 + eta), 0.5 * (1.0 - xi), 0.5 * (1.0 + xi))
    for i in range(2):
        for t in range(4):
            W[i, t] = T[i, TYING_DIRECTION[t]] * w[t]


@njit(cache=True)
def reference_geometry(X, h, E, nu, Xg, Cg, A, Xt, mod):
    """Everything of the reference configuration, once per structure (D130): per element e
    and Gauss point g the base vectors Xg[e, g] = (X_,xi, X_,eta) and the covariant
    plane-stress matrix Cg[e, g] = J Tm^T Cp Tm (Cp of `plane_stress` with k = 1, Tm of
    `strain_transformation`); the shear matrix A[e] = k G t sum_g J W_g^T W_g (4 x 4, W of
    `shear_weights`: the shear energy is 1/2 gamma_t . A gamma_t in the tying values); the
    tying base vectors Xt[e, t] = X_,k at tying point t; mod[e] = (sqrt(E t/(1-nu^2)),
    sqrt(E t^3/(12 (1-nu^2))), k_d): the element works on strain rows scaled by these
    factors and by the Cholesky factors of Cg and A (`reference_arrays`, D185)."""
    T, Tm, W, CT = np.zeros((2, 2)), np.zeros((3, 3)), np.zeros((2, 4)), np.zeros((3, 3))
    for k in range(X.shape[0]):
        cm, cb, cs = moduli(h[k], E[k], nu[k])
        mod[k, 0], mod[k, 1], mod[k, 2] = math.sqrt(cm), math.sqrt(cb), DRILLING * cb
        A[k] = 0.0
        for g in range(4):
            dN = GP_DN[g]
            _combine(dN[:, 0], X[k], Xg[k, g, 0])
            _combine(dN[:, 1], X[k], Xg[k, g, 1])
            J = frame(Xg[k, g, 0], Xg[k, g, 1], T)
            strain_transformation(T, Tm)
            for s in range(3):
                CT[0, s], CT[1, s], CT[2, s] = plane_stress(1.0, nu[k], Tm[0, s], Tm[1, s],
                                                            Tm[2, s])
            for r in range(3):
                for s in range(3):
                    Cg[k, g, r, s] = J * (Tm[0, r] * CT[0, s] + Tm[1, r] * CT[1, s]
                                          + Tm[2, r] * CT[2, s])
            shear_weights(g, T, W)
            for t in range(4):
                for s in range(4):
                    A[k, t, s] += J * cs * (W[0, t] * W[0, s] + W[1, t] * W[1, s])
        for t in range(4):
            _combine(TY_DN[t, :, TYING_DIRECTION[t]], X[k], Xt[k, t])


def reference_arrays(X, h, E, nu):
    """(Xg, Cg, A, Xt, mod) of `reference_geometry` for the element coordinates X (n, 4, 3),
    Cg and A replaced by their upper Cholesky factors U (U^T U = the matrix, D185)."""
    n = X.shape[0]
    out = (np.zeros((n, 4, 2, 3)), np.zeros((n, 4, 3, 3)), np.zeros((n, 4, 4)),
           np.zeros((n, 4, 3)), np.zeros((n, 3)))
    Xg, Cg, A, Xt, mod = out
    reference_geometry(X, h, E, nu, *out)
    try:
        Cg, A = (np.ascontiguousarray(np.swapaxes(np.linalg.cholesky(M), -1, -2))
                 for M in (Cg, A))
    except np.linalg.LinAlgError:
        low = np.minimum(np.linalg.eigvalsh(Cg).min(axis=(1, 2)), np.linalg.eigvalsh(A).min(1))
        bad = int(np.flatnonzero(~(low > 0))[0])
        raise ShellError(f"shell element {bad}: its stiffness matrices are not positive "
                         "definite (a degenerate element, or |poisson_ratio| >= 1)") from None
    return Xg, Cg, A, Xt, mod


@njit(cache=True)
def workspace():
    """Scratch arrays of the element evaluations, allocated once per assembly (none inside
    the element loop). The membrane rows Bm have 16 rows (the last 4 stay zero) so that
    `_material` takes them in passes of 8 rows (D180)."""
    rows = np.zeros((2, 16 * WIDTH))  # Bm, Bs flat, and their 16 x WIDTH views
    Bm, Bs = rows[0].reshape(16, WIDTH), rows[1].reshape(16, WIDTH)
    return (np.zeros((4, 3)), np.zeros((4, 3, 3)), np.zeros(3), np.zeros((4, 3)),
            np.zeros((4, 3)), Bm, Bs, np.zeros((8, 3)), np.zeros((4, 3)), np.zeros(4),
            np.zeros(4), np.zeros(24), np.zeros(16), np.zeros(16), np.zeros(6), rows)


@njit(cache=True)
def nodal_state(D, q, linear, d, L, psi, u, dd):
    """Nodal displacements u (4x3), directors d (4x3), d d_a/d psi_a (4x3x3) and director
    changes dd = d - D (4x3), which the strains use instead of differences of nearly equal
    numbers (round-off, D102); q node-major."""
    for a in range(4):
        for i in range(3):
            u[a, i] = 0.0 if linear else q[6 * a + i]
            psi[i] = 0.0 if linear else q[6 * a + 3 + i]
        director(psi, D[a], d[a], L[a], dd[a])


@njit(cache=True, fastmath=True)
def gauss_rows(g, Xg, u, d, dd, L, Bm, Bs, v):
    """Covariant membrane (c) and bending (k) strains at Gauss point g and their rows: Bm[3g +
    r] (translations, split order) and Bs[3g + r] (all 24 DOFs, split order). v gets u_,xi,
    u_,eta, d_,xi, d_,eta, (d - D)_,xi, (d - D)_,eta, x_,xi, x_,eta. Returns (c0, c1, c2, k0,
    k1, k2) = (eps_xixi, eps_etaeta, eps_xieta, kappa_xixi, kappa_etaeta, kappa_xieta)."""
    dN = GP_DN[g]
    Xxi, Xeta = Xg[g, 0], Xg[g, 1]
    uxi, ueta, dxi, deta, ddxi, ddeta, xxi, xeta = v[0], v[1], v[2], v[3], v[4], v[5], v[6], \
        v[7]
    _combine(dN[:, 0], u, uxi)
    _combine(dN[:, 1], u, ueta)
    _combine(dN[:, 0], d, dxi)
    _combine(dN[:, 1], d, deta)
    _combine(dN[:, 0], dd, ddxi)
    _combine(dN[:, 1], dd, ddeta)
    for i in range(3):
        xxi[i] = Xxi[i] + uxi[i]
        xeta[i] = Xeta[i] + ueta[i]
    # eps = X . u' + u' . u' / 2, kappa = X . (d - D)' + u' . d' (no cancellation)
    c0 = _dot(Xxi, uxi) + 0.5 * _dot(uxi, uxi)
    c1 = _dot(Xeta, ueta) + 0.5 * _dot(ueta, ueta)
    c2 = 0.5 * (_dot(Xxi, ueta) + _dot(uxi, Xeta) + _dot(uxi, ueta))
    k0 = _dot(Xxi, ddxi) + _dot(uxi, dxi)
    k1 = _dot(Xeta, ddeta) + _dot(ueta, deta)
    k2 = 0.5 * (_dot(Xxi, ddeta) + _dot(uxi, deta) + _dot(Xeta, ddxi) + _dot(ueta, dxi))
    r0 = 3 * g
    for a in range(4):
        n0, n1 = dN[a, 0], dN[a, 1]
        for i in range(3):
            t, r = 3 * a + i, 12 + 3 * a + i
            lx = xxi[0] * L[a, 0, i] + xxi[1] * L[a, 1, i] + xxi[2] * L[a, 2, i]
            le = xeta[0] * L[a, 0, i] + xeta[1] * L[a, 1, i] + xeta[2] * L[a, 2, i]
            Bm[r0, t] = n0 * xxi[i]
            Bm[r0 + 1, t] = n1 * xeta[i]
            Bm[r0 + 2, t] = 0.5 * (n0 * xeta[i] + n1 * xxi[i])
            Bs[r0, t] = n0 * dxi[i]
            Bs[r0 + 1, t] = n1 * deta[i]
            Bs[r0 + 2, t] = 0.5 * (n0 * deta[i] + n1 * dxi[i])
            Bs[r0, r] = n0 * lx
            Bs[r0 + 1, r] = n1 * le
            Bs[r0 + 2, r] = 0.5 * (n1 * lx + n0 * le)
    return c0, c1, c2, k0, k1, k2


@njit(cache=True, fastmath=True)
def tying_rows(Xt, u, d, dd, L, Bs, xt, values, w):
    """Covariant gamma_xi at B, D and gamma_eta at A, C: values (4) and rows Bs[12 + t] (split
    order); gamma = X_,k . (d - D) + u_,k . d; xt[t] = x_,k at tying point t."""
    ua, da, dda = w[0], w[1], w[2]
    for t in range(4):
        k = TYING_DIRECTION[t]
        N, dN = TY_N[t], TY_DN[t, :, k]
        _combine(dN, u, ua)
        _combine(N, d, da)
        _combine(N, dd, dda)
        xa = xt[t]
        for i in range(3):
            xa[i] = Xt[t, i] + ua[i]
        for a in range(4):
            for i in range(3):
                Bs[12 + t, 3 * a + i] = dN[a] * da[i]
                Bs[12 + t, 12 + 3 * a + i] = N[a] * (xa[0] * L[a, 0, i] + xa[1] * L[a, 1, i]
                                                     + xa[2] * L[a, 2, i])
        values[t] = _dot(Xt[t], dda) + _dot(ua, da)


@njit(cache=True, fastmath=True)
def element_force_tangent(D, q, d, L, dd, Xg, Cg, A, Xt, mod, linear, tangent, fe, Ke, V,
                          ws):
    """Internal force fe (24) and, if `tangent`, tangent Ke (24 x 24, flat row-major) of one
    element in the split DOF order (translations of the four nodes, then their rotations:
    SPLIT_ORDER), and its strain energy; q node-major; (d, L, dd): the nodal directors of
    `director` at the element's nodes (formed once per node by the assembly, D181); (Xg, Cg,
    A, Xt, mod): the element's reference arrays (`reference_geometry`); ws: `workspace()`.
    The strain rows are scaled by the Cholesky factors of the stiffness (D185): with y = s U e
    (U^T U = C), the energy is |y|^2 / 2, fe = B~^T y and the material stiffness B~^T B~ for
    the scaled rows B~ = s U B. Ke holds every term but the director curvature v_a . d^2 d_a /
    d psi_a^2 of the psi_a-psi_a blocks: V[a] gets v_a, and the assembly adds the term once
    per node for the sum of its elements' v_a (linear in v_a, D181). tangent=False: the same
    fe and energy, Ke and V not touched (the residuals of a Newton with a kept LU, D87)."""
    _, _, _, u, _, Bm, Bs, v, xt, values, fq, qs, Guu, Gup, S, rows = ws
    Bmf, Bsf = rows[0], rows[1]  # flat (D180)
    for a in range(4):
        for i in range(3):
            u[a, i] = 0.0 if linear else q[6 * a + i]
    if linear:
        for s in range(24):
            qs[s] = q[SPLIT_ORDER[s]]
    sm, sb, kd = mod[0], mod[1], mod[2]
    fe[:] = 0.0
    Guu[:] = 0.0
    Gup[:] = 0.0
    V[:, :] = 0.0
    energy = 0.0
    for g in range(4):
        c0, c1, c2, k0, k1, k2 = gauss_rows(g, Xg, u, d, dd, L, Bm, Bs, v)
        r0 = 3 * g
        o = r0 * WIDTH
        if linear:
            c0, c1, c2 = _row_dot(Bm[r0], qs, 12), _row_dot(Bm[r0 + 1], qs, 12), \
                _row_dot(Bm[r0 + 2], qs, 12)
            k0, k1, k2 = _row_dot(Bs[r0], qs, 24), _row_dot(Bs[r0 + 1], qs, 24), \
                _row_dot(Bs[r0 + 2], qs, 24)
        U = Cg[g]
        S[0] = sm * (U[0, 0] * c0 + U[0, 1] * c1 + U[0, 2] * c2)  # y = s U e
        S[1] = sm * (U[1, 1] * c1 + U[1, 2] * c2)
        S[2] = sm * U[2, 2] * c2
        S[3] = sb * (U[0, 0] * k0 + U[0, 1] * k1 + U[0, 2] * k2)
        S[4] = sb * (U[1, 1] * k1 + U[1, 2] * k2)
        S[5] = sb * U[2, 2] * k2
        energy += 0.5 * (S[0] * S[0] + S[1] * S[1] + S[2] * S[2] + S[3] * S[3] + S[4] * S[4]
                         + S[5] * S[5])
        _unscale(U, sm, sb, S)  # the covariant resultants (s U)^T y = c C e
        for j in range(12):
            fe[j] += Bmf[o + j] * S[0] + Bmf[o + WIDTH + j] * S[1] \
                + Bmf[o + 2 * WIDTH + j] * S[2]
        for j in range(24):
            fe[j] += Bsf[o + j] * S[3] + Bsf[o + WIDTH + j] * S[4] \
                + Bsf[o + 2 * WIDTH + j] * S[5]
        if tangent:
            _scale_rows(U, sm, Bmf, o, 12)
            _scale_rows(U, sb, Bsf, o, 24)
            if not linear:
                _gauss_geometric(g, S, v, Guu, Gup, V)
    tying_rows(Xt, u, d, dd, L, Bs, xt, values, v)
    o = 12 * WIDTH
    if linear:
        for t in range(4):
            values[t] = _row_dot(Bs[12 + t], qs, 24)
    for t in range(4):  # y = A gamma (A: the upper Cholesky factor)
        fq[t] = A[t, t] * values[t]
        for s in range(t + 1, 4):
            fq[t] += A[t, s] * values[s]
        energy += 0.5 * fq[t] * fq[t]
    for s in range(3, -1, -1):  # the shear forces A^T y, conjugate to the tying values
        fq[s] = A[s, s] * fq[s]
        for t in range(s):
            fq[s] += A[t, s] * fq[t]
    for j in range(24):
        fe[j] += Bsf[o + j] * fq[0] + Bsf[o + WIDTH + j] * fq[1] \
            + Bsf[o + 2 * WIDTH + j] * fq[2] + Bsf[o + 3 * WIDTH + j] * fq[3]
    energy += _drilling_force(D, q, kd, fe)
    if not tangent:
        return energy
    _scale_shear_rows(A, Bsf, o)
    Ke[:] = 0.0
    if not linear:
        _tying_geometric(fq, xt, Gup, V)
        _add_geometric(L, Guu, Gup, Ke)
    _drilling_tangent(D, kd, Ke)
    _material(Bmf, Bsf, Ke)
    return energy


@njit(cache=True, fastmath=True, inline="always")
def _scale_rows(U, s, Bf, o, n):
    """The three rows of a Gauss point (flat from o, n columns) -> s U B (U upper
    triangular), in place (D185)."""
    u00, u01, u02, u11, u12, u22 = s * U[0, 0], s * U[0, 1], s * U[0, 2], s * U[1, 1], \
        s * U[1, 2], s * U[2, 2]
    for j in range(n):
        b0, b1, b2 = Bf[o + j], Bf[o + WIDTH + j], Bf[o + 2 * WIDTH + j]
        Bf[o + j] = u00 * b0 + u01 * b1 + u02 * b2
        Bf[o + WIDTH + j] = u11 * b1 + u12 * b2
        Bf[o + 2 * WIDTH + j] = u22 * b2


@njit(cache=True, inline="always")
def _unscale(U, sm, sb, S):
    """S (the scaled strains y) -> the covariant resultants (s U)^T y, in place."""
    for o, s in ((0, sm), (3, sb)):
        y0, y1, y2 = S[o], S[o + 1], S[o + 2]
        S[o] = s * U[0, 0] * y0
        S[o + 1] = s * (U[0, 1] * y0 + U[1, 1] * y1)
        S[o + 2] = s * (U[0, 2] * y0 + U[1, 2] * y1 + U[2, 2] * y2)


@njit(cache=True, fastmath=True, inline="always")
def _scale_shear_rows(A, Bsf, o):
    """The four tying rows Bs[12 + t] (flat from o) -> A Bs (A upper triangular, D185)."""
    for j in range(24):
        b0, b1, b2, b3 = Bsf[o + j], Bsf[o + WIDTH + j], Bsf[o + 2 * WIDTH + j], \
            Bsf[o + 3 * WIDTH + j]
        Bsf[o + j] = A[0, 0] * b0 + A[0, 1] * b1 + A[0, 2] * b2 + A[0, 3] * b3
        Bsf[o + WIDTH + j] = A[1, 1] * b1 + A[1, 2] * b2 + A[1, 3] * b3
        Bsf[o + 2 * WIDTH + j] = A[2, 2] * b2 + A[2, 3] * b3
        Bsf[o + 3 * WIDTH + j] = A[3, 3] * b3


@njit(cache=True, fastmath=True, inline="always")
def _row_dot(row, x, n):
    acc = 0.0
    for j in range(n):
        acc += row[j] * x[j]
    return acc


@njit(cache=True, fastmath=True, inline="always")
def _rank8(B, CB, r, n, Ke):
    """Ke[i, j] += sum over the rows s = r..r+7 of B[s, i] CB[s, j], for i, j < n on and
    above the diagonal 4 x 4 blocks (j >= 4 (i // 4)). Flat row-major arrays of row length
    WIDTH (a compile-time stride) and the contiguous j innermost: the loop vectoriser packs
    it (D180)."""
    for i in range(n):
        o = r * WIDTH + i
        b0, b1, b2, b3 = B[o], B[o + WIDTH], B[o + 2 * WIDTH], B[o + 3 * WIDTH]
        b4, b5, b6, b7 = B[o + 4 * WIDTH], B[o + 5 * WIDTH], B[o + 6 * WIDTH], B[o + 7 * WIDTH]
        for j in range((i // 4) * 4, n):
            o = r * WIDTH + j
            Ke[i * WIDTH + j] += (b0 * CB[o] + b1 * CB[o + WIDTH] + b2 * CB[o + 2 * WIDTH]
                                  + b3 * CB[o + 3 * WIDTH] + b4 * CB[o + 4 * WIDTH]
                                  + b5 * CB[o + 5 * WIDTH] + b6 * CB[o + 6 * WIDTH]
                                  + b7 * CB[o + 7 * WIDTH])


@njit(cache=True, fastmath=True)
def _material(Bm, Bs, Ke):
    """Ke += Bs^T Bs (the 12 bending and 4 shear rows, all DOFs) + Bm^T Bm (the 12 membrane
    rows and 4 zero rows, translations only), the rows scaled (D185), on and above the
    diagonal 4 x 4 blocks, in rank-8 updates (`_rank8`); then the lower triangle is mirrored
    from the upper one (D131): of the other terms of Ke only their upper part counts. All
    arrays flat (16 x WIDTH, WIDTH x WIDTH row-major)."""
    _rank8(Bs, Bs, 0, 24, Ke)
    _rank8(Bs, Bs, 8, 24, Ke)
    _rank8(Bm, Bm, 0, 12, Ke)
    _rank8(Bm, Bm, 8, 12, Ke)
    for i in range(4, 24):
        for j in range((i // 4) * 4):
            Ke[i * WIDTH + j] = Ke[j * WIDTH + i]


@njit(cache=True, fastmath=True)
def _gauss_geometric(g, S, v, Guu, Gup, V):
    """Accumulate the Hessian of S . e at Gauss point g as node-pair scalars (membrane Guu,
    bending u-psi Gup, flat [4 a + b]) and the vectors V_a contracted with d^2 d_a (psi-psi);
    S: the covariant resultants (they include the area factor J)."""
    dN, P = GP_DN[g], GP_PAIRS_FLAT[g]
    s0, s1, s2, m0, m1, m2 = S[0], S[1], S[2], S[3], S[4], S[5]
    for ab in range(16):
        Guu[ab] += s0 * P[0, ab] + s1 * P[1, ab] + s2 * P[2, ab]
        Gup[ab] += m0 * P[0, ab] + m1 * P[1, ab] + m2 * P[2, ab]
    xxi, xeta = v[6], v[7]
    for a in range(4):
        w0 = m0 * dN[a, 0] + 0.5 * m2 * dN[a, 1]
        w1 = m1 * dN[a, 1] + 0.5 * m2 * dN[a, 0]
        for i in range(3):
            V[a, i] += w0 * xxi[i] + w1 * xeta[i]


@njit(cache=True, fastmath=True)
def _tying_geometric(fq, xt, Gup, V):
    """The shear part: fq[t] (the shear force conjugate to tying value t) times the Hessian
    of gamma_t = x_,k . d - X_,k . D (u-psi and psi-psi terms)."""
    for t in range(4):
        N, dN = TY_N[t], TY_DN[t, :, TYING_DIRECTION[t]]
        for a in range(4):
            w = fq[t] * dN[a]
            for b in range(4):
                Gup[4 * a + b] += w * N[b]
            for i in range(3):
                V[a, i] += fq[t] * N[a] * xt[t, i]


@njit(cache=True, fastmath=True)
def _add_geometric(L, Guu, Gup, Ke):
    """The geometric stiffness into a zeroed Ke (split order): Guu[a, b] I (u_a, u_b) and
    Gup[a, b] L_b (u_a, psi_b); the (psi_b, u_a) transpose lies below the diagonal blocks,
    where `_material` mirrors Ke. The psi_a-psi_a term v_a . d^2 d_a / d psi_a^2 is the
    assembly's (`element_force_tangent`, D181)."""
    for a in range(4):
        for i in range(3):
            r = 3 * a + i
            for b in range(4):
                w = Gup[4 * a + b]
                o = r * WIDTH + 3 * b
                Ke[o + i] = Guu[4 * a + b]
                Ke[o + 12] = w * L[b, i, 0]
                Ke[o + 13] = w * L[b, i, 1]
                Ke[o + 14] = w * L[b, i, 2]


@njit(cache=True)
def _drilling_force(D, q, kd, fe):
    """Penalty 1/2 k_d (psi_a . D_a)^2 per node (module docstring, D103): energy, fe."""
    energy = 0.0
    for a in range(4):
        r = 6 * a + 3
        w = q[r] * D[a, 0] + q[r + 1] * D[a, 1] + q[r + 2] * D[a, 2]
        energy += 0.5 * kd * w * w
        for i in range(3):
            fe[12 + 3 * a + i] += kd * w * D[a, i]
    return energy


@njit(cache=True)
def _drilling_tangent(D, kd, Ke):
    for a in range(4):
        r = 12 + 3 * a
        for i in range(3):
            for j in range(3):
                Ke[(r + i) * WIDTH + r + j] += kd * D[a, i] * D[a, j]


@njit(cache=True)
def element_mass(X, rho, h, Me):
    """Consistent mass, 2 x 2 Gauss: rho t N_a N_b for translations, rho t^3/12 N_a N_b for
    the three rotation components (linearised rotary inertia, D104)."""
    Xxi, Xeta, T = np.zeros(3), np.zeros(3), np.zeros((2, 2))
    Me[:, :] = 0.0
    for gp in range(4):
        N, dN = GP_N[gp], GP_DN[gp]
        _combine(dN[:, 0], X, Xxi)
        _combine(dN[:, 1], X, Xeta)
        J = frame(Xxi, Xeta, T)
        for a in range(4):
            for b in range(4):
                m = J * N[a] * N[b] * rho * h
                for i in range(3):
                    Me[6 * a + i, 6 * b + i] += m
                    Me[6 * a + 3 + i, 6 * b + 3 + i] += m * h * h / 12.0
