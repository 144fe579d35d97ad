"""Numba node and cell loops of the ALE mesh motion (connectivity fixed, arrays contiguous).

Meshes are 4-node quadrilaterals in the (r, z) meridian plane; the interior averaging kernel is
dimension-generic (any `dim`, any neighbour lists), the cell kernels are the 2D quad ones
(hexahedra arrive with the 3D model).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

TWO_PI = 2.0 * math.pi


# ----------------------------------------------------------------------------------------------
# Cell measures: quality, Courant length, volume


@njit(cache=True)
def quad_scaled_jacobians(points, cells, out):
    """Scaled Jacobian of each quad: min over its corners of sin(corner angle) =
    (e_next x e_prev) / (|e_next| |e_prev|). 1 for a rectangle, <= 0 once a corner folds."""
    for c in range(cells.shape[0]):
        worst = 1.0
        for k in range(4):
            a, b, p = cells[c, k], cells[c, (k + 1) % 4], cells[c, (k + 3) % 4]
            ex, ey = points[b, 0] - points[a, 0], points[b, 1] - points[a, 1]
            fx, fy = points[p, 0] - points[a, 0], points[p, 1] - points[a, 1]
            norm = math.sqrt((ex * ex + ey * ey) * (fx * fx + fy * fy))
            sj = (ex * fy - ey * fx) / norm if norm > 0.0 else -1.0
            worst = min(worst, sj)
        out[c] = worst
    return out


@njit(cache=True)
def min_scaled_jacobian(points, cells):
    """(smallest scaled Jacobian over all quads, index of that quad)."""
    sj = quad_scaled_jacobians(points, cells, np.empty(cells.shape[0]))
    worst = int(np.argmin(sj))
    return sj[worst], worst


@njit(cache=True)
def quad_mesh_measures(points, cells):
    """One pass over the quads: (min scaled Jacobian, its cell, h of Eq. (37), axisymmetric
    volume 2 pi int r dA). Same definitions as the single-purpose kernels of this module."""
    worst, worst_cell, h2, moment = np.inf, -1, np.inf, 0.0
    ex, ey, l2 = np.empty(4), np.empty(4), np.empty(4)
    for c in range(cells.shape[0]):
        for i in range(4):
            a, b = cells[c, i], cells[c, (i + 1) % 4]
            ex[i], ey[i] = points[b, 0] - points[a, 0], points[b, 1] - points[a, 1]
            l2[i] = ex[i] * ex[i] + ey[i] * ey[i]
            ra, rb = points[a, 0], points[b, 0]
            moment += (ra + rb) * (ra * points[b, 1] - rb * points[a, 1])
        for i in range(4):  # corner i: e_i and -e_(i-1)
            j = (i + 3) % 4
            norm = math.sqrt(l2[i] * l2[j])
            sj = (ey[i] * ex[j] - ex[i] * ey[j]) / norm if norm > 0.0 else -1.0
            if sj < worst:
                worst, worst_cell = sj, c
        d0 = (ex[0] + ex[1]) ** 2 + (ey[0] + ey[1]) ** 2
        d1 = (ex[1] + ex[2]) ** 2 + (ey[1] + ey[2]) ** 2
        h2 = min(h2, l2[0], l2[1], l2[2], l2[3], d0, d1)
    return worst, worst_cell, math.sqrt(h2), TWO_PI * moment / 6.0


@njit(cache=True)
def min_node_distance(points, cells):
    """h of Eq. (37): smallest distance between two nodes of one cell (4 edges, 2 diagonals).
    The diagonals make a cell sheared flat visible even when its edges keep their length."""
    h2 = np.inf
    for c in range(cells.shape[0]):
        for i in range(4):
            for j in range(i + 1, 4):
                a, b = cells[c, i], cells[c, j]
                dx, dy = points[b, 0] - points[a, 0], points[b, 1] - points[a, 1]
                h2 = min(h2, dx * dx + dy * dy)
    return math.sqrt(h2)


@njit(cache=True)
def axisymmetric_volume(points, cells):
    """2 pi int r dA over the straight-sided quads (Pappus, exact for polygons)."""
    total = 0.0
    for c in range(cells.shape[0]):
        for k in range(4):
            a, b = cells[c, k], cells[c, (k + 1) % 4]
            ra, za, rb, zb = points[a, 0], points[a, 1], points[b, 0], points[b, 1]
            total += (ra + rb) * (ra * zb - rb * za)
    return TWO_PI * total / 6.0


@njit(cache=True)
def axisymmetric_volume_dz(points, cells, shifted):
    """d(volume)/d(z_A) summed over the nodes flagged in `shifted`: the volume is linear in the
    z co-ordinates, so a common vertical shift delta of them changes it by delta times this."""
    total = 0.0
    for c in range(cells.shape[0]):
        for k in range(4):
            a = cells[c, k]
            if shifted[a]:
                p, n = cells[c, (k + 3) % 4], cells[c, (k + 1) % 4]
                ra, rp, rn = points[a, 0], points[p, 0], points[n, 0]
                total += (rp + ra) * rp - (ra + rn) * rn
    return TWO_PI * total / 6.0


# ----------------------------------------------------------------------------------------------
# Smoothing sweeps (Gauss-Seidel, node by node). Both average node *offsets* from a reference
# mesh `ref`: x_A = ref_A + mean_M (x_M - ref_M). With ref = 0 this is the literal simple
# averaging of Eqs. (34)-(35); with ref = the initial mesh it averages displacements (D31).


@njit(cache=True)
def interior_sweep(x, ref, nodes, indptr, indices, weights, d):
    """Eq. (35) for the interior nodes: each moves to the (weighted) average of the other nodes
    of the cells supporting it (CSR lists; all weights 1 is the paper's simple averaging).
    Writes the move |x^l - x^(l-1)| of each node into d. 2D (scalar accumulators, 3x faster
    than the dimension-generic loop of `interior_sweep_nd`)."""
    for a in nodes:
        sr = sz = total = 0.0
        for q in range(indptr[a], indptr[a + 1]):
            b, w = indices[q], weights[q]
            total += w
            sr += w * (x[b, 0] - ref[b, 0])
            sz += w * (x[b, 1] - ref[b, 1])
        new_r, new_z = ref[a, 0] + sr / total, ref[a, 1] + sz / total
        dr, dz = new_r - x[a, 0], new_z - x[a, 1]
        d[a] = math.sqrt(dr * dr + dz * dz)
        x[a, 0], x[a, 1] = new_r, new_z


@njit(cache=True)
def interior_sweep_nd(x, ref, nodes, indptr, indices, weights, d):
    """`interior_sweep` for any dimension (3D meshes)."""
    dim = x.shape[1]
    shift = np.empty(dim)
    for a in nodes:
        shift[:] = 0.0
        total = 0.0
        for q in range(indptr[a], indptr[a + 1]):
            b, w = indices[q], weights[q]
            total += w
            for k in range(dim):
                shift[k] += w * (x[b, k] - ref[b, k])
        move2 = 0.0
        for k in range(dim):
            new = ref[a, k] + shift[k] / total
            move2 += (new - x[a, k]) ** 2
            x[a, k] = new
        d[a] = math.sqrt(move2)


@njit(cache=True)
def chain_sweep(x, curve, curve_s, chain_ptr, chain_nodes, sigma, t, d):
    """Eq. (34) along each boundary chain (2D: a boundary curve between two corners).

    The tangential co-ordinate of a node is its normalised arc length t along the curve through
    the chain's positions after (S1) (`curve`: points and tangents, `curve_s`: cumulative chord
    lengths); t moves to the average of its two chain neighbours (offsets from the reference
    parameters `sigma`), and the normal position follows from the curve: the node is placed on
    it at the new t. End nodes (corners) keep t = 0 and t = 1.
    """
    for ch in range(chain_ptr.shape[0] - 1):
        lo, hi = chain_ptr[ch], chain_ptr[ch + 1]
        length = curve_s[hi - 1]
        for q in range(lo + 1, hi - 1):
            t[q] = sigma[q] + 0.5 * ((t[q - 1] - sigma[q - 1]) + (t[q + 1] - sigma[q + 1]))
            a = chain_nodes[q]
            r, z = point_on_curve(curve, curve_s, lo, hi, t[q] * length)
            d[a] = math.sqrt((r - x[a, 0]) ** 2 + (z - x[a, 1]) ** 2)
            x[a, 0], x[a, 1] = r, z


@njit(cache=True)
def chain_solve(x, curve, curve_s, chain_ptr, chain_nodes, sigma, t):
    """The converged limit of `chain_sweep`: the offsets t - sigma are linear in the node index
    between the two corners (t = sigma when sigma is the initial parametrisation)."""
    for ch in range(chain_ptr.shape[0] - 1):
        lo, hi = chain_ptr[ch], chain_ptr[ch + 1]
        first, last = t[lo] - sigma[lo], t[hi - 1] - sigma[hi - 1]
        for q in range(lo + 1, hi - 1):
            w = (q - lo) / (hi - 1 - lo)
            t[q] = sigma[q] + (1.0 - w) * first + w * last
    place_on_chains(x, curve, curve_s, chain_ptr, chain_nodes, t)


@njit(cache=True)
def place_on_chains(x, curve, curve_s, chain_ptr, chain_nodes, t):
    """Put every inner chain node on its curve at its parameter t."""
    for ch in range(chain_ptr.shape[0] - 1):
        lo, hi = chain_ptr[ch], chain_ptr[ch + 1]
        for q in range(lo + 1, hi - 1):
            a = chain_nodes[q]
            x[a, 0], x[a, 1] = point_on_curve(curve, curve_s, lo, hi, t[q] * curve_s[hi - 1])


@njit(cache=True)
def point_on_curve(curve, curve_s, lo, hi, s):
    """Point at chord-length parameter s on the curve through the nodes curve[lo:hi, :2]:
    cubic Hermite segments with the node tangents curve[:, 2:] (all zero: piecewise linear)."""
    j = np.searchsorted(curve_s[lo:hi], s) + lo
    j = min(max(j, lo + 1), hi - 1)
    seg = curve_s[j] - curve_s[j - 1]
    u = (s - curve_s[j - 1]) / seg if seg > 0.0 else 0.0
    h01 = u * u * (3.0 - 2.0 * u)  # Hermite basis: h00 = 1 - h01
    h10, h11 = u * (1.0 - u) ** 2 * seg, -u * u * (1.0 - u) * seg
    r = curve[j - 1, 0] + h01 * (curve[j, 0] - curve[j - 1, 0]) + h10 * curve[j - 1, 2] \
        + h11 * curve[j, 2]
    z = curve[j - 1, 1] + h01 * (curve[j, 1] - curve[j - 1, 1]) + h10 * curve[j - 1, 3] \
        + h11 * curve[j, 3]
    return r, z


@njit(cache=True)
def chain_curves(x, chain_ptr, chain_nodes, curve, curve_s, t, cubic):
    """Curve through the current chain positions: points, cumulative chord length, the
    normalised parameter t of each node and, if `cubic`, the node tangents dx/ds of the
    parabola through each node and its two neighbours (one-sided at the ends; chains of two
    segments or more), which make the curve a C1 cubic interpolant exact for parabolas.
    Collinear nodes give collinear tangents: straight boundaries stay straight."""
    for ch in range(chain_ptr.shape[0] - 1):
        lo, hi = chain_ptr[ch], chain_ptr[ch + 1]
        curve_s[lo] = 0.0
        for q in range(lo, hi):
            a = chain_nodes[q]
            curve[q, 0], curve[q, 1] = x[a, 0], x[a, 1]
            curve[q, 2], curve[q, 3] = 0.0, 0.0
            if q > lo:
                curve_s[q] = curve_s[q - 1] + math.hypot(curve[q, 0] - curve[q - 1, 0],
                                                         curve[q, 1] - curve[q - 1, 1])
        length = curve_s[hi - 1]
        for q in range(lo, hi):
            t[q] = curve_s[q] / length if length > 0.0 else 0.0
        t[hi - 1] = 1.0
        if cubic and hi - lo >= 3:
            parabola_tangents(curve, curve_s, lo, hi)


@njit(cache=True)
def parabola_tangents(curve, curve_s, lo, hi):
    for q in range(lo, hi):
        m = min(max(q, lo + 1), hi - 2)  # centre of the three nodes used
        h0, h1 = curve_s[m] - curve_s[m - 1], curve_s[m + 1] - curve_s[m]
        for k in range(2):
            s0 = (curve[m, k] - curve[m - 1, k]) / h0
            s1 = (curve[m + 1, k] - curve[m, k]) / h1
            if q == m:
                curve[q, 2 + k] = (h1 * s0 + h0 * s1) / (h0 + h1)
            elif q < m:
                curve[q, 2 + k] = ((2 * h0 + h1) * s0 - h0 * s1) / (h0 + h1)
            else:
                curve[q, 2 + k] = ((2 * h1 + h0) * s1 - h1 * s0) / (h0 + h1)


@njit(cache=True)
def copy_ties(x, tie_from, tie_to):
    """Duplicated slit nodes take the position of their representative copy."""
    for k in range(tie_from.shape[0]):
        x[tie_to[k], 0] = x[tie_from[k], 0]
        x[tie_to[k], 1] = x[tie_from[k], 1]
