"""The rotated director d = R(psi) D of the 3D shell and its first and second derivatives with
respect to the total rotation vector psi (decision D100).

Rodrigues' formula with theta = |psi|, s = theta^2:

    d = a(s) D + b(s) psi x D + c(s) (psi . D) psi,
    a = cos theta,  b = sin theta / theta,  c = (1 - cos theta) / theta^2,

so that d/dpsi_j = 2 psi_j w1 + b e_j x D + c (D_j psi + (psi . D) e_j) with
w1 = a' D + b' psi x D + c' (psi . D) psi (primes: d/ds), and the second derivatives follow by
differentiating once more (`hessian_contracted`). The coefficients and their s-derivatives are
evaluated from their Taylor series for s < 1e-2 (no 0/0 at psi = 0) and in closed form
otherwise:  a' = -b/2,  b' = (a - b)/(2 s),  c' = (b/2 - c)/s,  a'' = -b'/2,
b'' = (-b/2 - 3 b')/(2 s),  c'' = (b'/2 - 2 c')/s.
At psi = 0: d = D, d/dpsi = [e_j x D] (the infinitesimal rotation delta x D).
The total rotation vector is additive, so the shared Newmark and Newton update it like any other
DOF; it is unique for |psi| < pi (shell problems stay far below).
"""

from __future__ import annotations

import math

from numba import njit

_SERIES = 1e-2


@njit(cache=True)
def coefficients(s):
    """(a, b, c, a', b', c', a'', b'', c'') of the module docstring at s = theta^2."""
    if s < _SERIES:  # Horner forms (no pow calls)
        a = 1.0 + s * (-1.0 / 2.0 + s * (1.0 / 24.0 + s * (-1.0 / 720.0 + s / 40320.0)))
        b = 1.0 + s * (-1.0 / 6.0 + s * (1.0 / 120.0 + s * (-1.0 / 5040.0 + s / 362880.0)))
        c = 0.5 + s * (-1.0 / 24.0 + s * (1.0 / 720.0 + s * (-1.0 / 40320.0 + s / 3628800.0)))
        b1 = -1.0 / 6.0 + s * (1.0 / 60.0 + s * (-1.0 / 1680.0 + s / 90720.0))
        c1 = -1.0 / 24.0 + s * (1.0 / 360.0 + s * (-1.0 / 13440.0 + s / 907200.0))
        b2 = 1.0 / 60.0 + s * (-1.0 / 840.0 + s * (1.0 / 30240.0 - s / 1995840.0))
        c2 = 1.0 / 360.0 + s * (-1.0 / 6720.0 + s * (1.0 / 302400.0 - s / 23950080.0))
    else:
        theta = math.sqrt(s)
        a = math.cos(theta)
        b = math.sin(theta) / theta
        c = (1.0 - a) / s
        b1 = (a - b) / (2.0 * s)
        c1 = (0.5 * b - c) / s
        b2 = (-0.5 * b - 3.0 * b1) / (2.0 * s)
        c2 = (0.5 * b1 - 2.0 * c1) / s
    return a, b, c, -0.5 * b, b1, c1, -0.5 * b1, b2, c2


@njit(cache=True)
def director(psi, D, d, L, dd):
    """d = R(psi) D, L[:, j] = d d / d psi_j (3 x 3) and dd = d - D, formed without the
    cancellation of d - D (a - 1 = -s c)."""
    p0, p1, p2 = psi[0], psi[1], psi[2]
    D0, D1, D2 = D[0], D[1], D[2]
    a, b, c, a1, b1, c1, _, _, _ = coefficients(p0 * p0 + p1 * p1 + p2 * p2)
    x0, x1, x2 = p1 * D2 - p2 * D1, p2 * D0 - p0 * D2, p0 * D1 - p1 * D0  # psi x D
    pD = p0 * D0 + p1 * D1 + p2 * D2
    am1 = -(p0 * p0 + p1 * p1 + p2 * p2) * c
    dd[0] = am1 * D0 + b * x0 + c * pD * p0
    dd[1] = am1 * D1 + b * x1 + c * pD * p1
    dd[2] = am1 * D2 + b * x2 + c * pD * p2
    d[0], d[1], d[2] = D0 + dd[0], D1 + dd[1], D2 + dd[2]
    w0 = a1 * D0 + b1 * x0 + c1 * pD * p0
    w1 = a1 * D1 + b1 * x1 + c1 * pD * p1
    w2 = a1 * D2 + b1 * x2 + c1 * pD * p2
    # columns e_j x D: (0, -D2, D1), (D2, 0, -D0), (-D1, D0, 0)
    L[0, 0] = 2 * p0 * w0 + c * (D0 * p0 + pD)
    L[1, 0] = 2 * p0 * w1 - b * D2 + c * D0 * p1
    L[2, 0] = 2 * p0 * w2 + b * D1 + c * D0 * p2
    L[0, 1] = 2 * p1 * w0 + b * D2 + c * D1 * p0
    L[1, 1] = 2 * p1 * w1 + c * (D1 * p1 + pD)
    L[2, 1] = 2 * p1 * w2 - b * D0 + c * D1 * p2
    L[0, 2] = 2 * p2 * w0 - b * D1 + c * D2 * p0
    L[1, 2] = 2 * p2 * w1 + b * D0 + c * D2 * p1
    L[2, 2] = 2 * p2 * w2 + c * (D2 * p2 + pD)


@njit(cache=True)
def hessian_contracted(psi, D, v, H):
    """H[j, k] = v . d^2 d / (d psi_j d psi_k) (symmetric 3 x 3)."""
    p = (psi[0], psi[1], psi[2])
    Dv = (D[0], D[1], D[2])
    a, b, c, a1, b1, c1, a2, b2, c2 = coefficients(p[0] * p[0] + p[1] * p[1] + p[2] * p[2])
    pxD = (p[1] * D[2] - p[2] * D[1], p[2] * D[0] - p[0] * D[2], p[0] * D[1] - p[1] * D[0])
    pD = p[0] * D[0] + p[1] * D[1] + p[2] * D[2]
    vD = v[0] * D[0] + v[1] * D[1] + v[2] * D[2]
    vp = v[0] * p[0] + v[1] * p[1] + v[2] * p[2]
    vpxD = v[0] * pxD[0] + v[1] * pxD[1] + v[2] * pxD[2]
    v_w1 = a1 * vD + b1 * vpxD + c1 * pD * vp
    v_w2 = a2 * vD + b2 * vpxD + c2 * pD * vp
    # g_j = v . [b' e_j x D + c' (D_j psi + (psi . D) e_j)];  v . (e_j x D) = (D x v)_j
    Dxv = (D[1] * v[2] - D[2] * v[1], D[2] * v[0] - D[0] * v[2], D[0] * v[1] - D[1] * v[0])
    g = (b1 * Dxv[0] + c1 * (Dv[0] * vp + pD * v[0]),
         b1 * Dxv[1] + c1 * (Dv[1] * vp + pD * v[1]),
         b1 * Dxv[2] + c1 * (Dv[2] * vp + pD * v[2]))
    for j in range(3):
        for m in range(3):
            h = 4.0 * p[j] * p[m] * v_w2 + 2.0 * p[j] * g[m] + 2.0 * p[m] * g[j] \
                + c * (Dv[j] * v[m] + Dv[m] * v[j])
            if j == m:
                h += 2.0 * v_w1
            H[j, m] = h
