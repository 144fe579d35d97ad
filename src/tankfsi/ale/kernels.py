"""Numba node and cell loops of the ALE mesh motion (connectivity fixed, arrays contiguous).

The sweeps act on nodes and neighbour lists: the interior averaging has a 2D and a
dimension-generic form; the boundary chains are curves of the meridian plane (3D boundary
surfaces need their own). The cell measures (quality, Eq. (37) length, volume) live with each
element type in `tankfsi.cells`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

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
def chain_sweep(x, curve, curve_s, chain_ptr, chain_nodes, projected, sigma, t, d):
    """Eq. (34) along each boundary chain (2D: a boundary curve between two corners).

    The tangential co-ordinate of a node is its spacing parameter t along the curve through
    the chain's positions after (S1) (`curve`: points, tangents and spacing parameters,
    `curve_s`: cumulative chord lengths; `chain_curves`); t moves to the average of its two
    chain neighbours (offsets from the reference parameters `sigma`), and the normal position
    follows from the curve: the node is placed on it at the new t. End nodes (corners) keep
    t = 0 and t = 1.
    """
    for ch in range(chain_ptr.shape[0] - 1):
        lo, hi = chain_ptr[ch], chain_ptr[ch + 1]
        for q in range(lo + 1, hi - 1):
            t[q] = sigma[q] + 0.5 * ((t[q - 1] - sigma[q - 1]) + (t[q + 1] - sigma[q + 1]))
            a = chain_nodes[q]
            s = arc_length_at(curve, curve_s, lo, hi, t[q], projected[ch])
            r, z = point_on_curve(curve, curve_s, lo, hi, s)
            d[a] = math.sqrt((r - x[a, 0]) ** 2 + (z - x[a, 1]) ** 2)
            x[a, 0], x[a, 1] = r, z


@njit(cache=True)
def chain_solve(x, curve, curve_s, chain_ptr, chain_nodes, projected, sigma, t):
    """The converged limit of `chain_sweep`: the offsets t - sigma are linear in the node index
    between the two corners (t = sigma when sigma is the initial parametrisation)."""
    for ch in range(chain_ptr.shape[0] - 1):
        lo, hi = chain_ptr[ch], chain_ptr[ch + 1]
        first, last = t[lo] - sigma[lo], t[hi - 1] - sigma[hi - 1]
        for q in range(lo + 1, hi - 1):
            w = (q - lo) / (hi - 1 - lo)
            t[q] = sigma[q] + (1.0 - w) * first + w * last
    place_on_chains(x, curve, curve_s, chain_ptr, chain_nodes, projected, t)


@njit(cache=True)
def place_on_chains(x, curve, curve_s, chain_ptr, chain_nodes, projected, t):
    """Put every inner chain node on its curve at its parameter t."""
    for ch in range(chain_ptr.shape[0] - 1):
        lo, hi = chain_ptr[ch], chain_ptr[ch + 1]
        for q in range(lo + 1, hi - 1):
            a = chain_nodes[q]
            s = arc_length_at(curve, curve_s, lo, hi, t[q], projected[ch])
            x[a, 0], x[a, 1] = point_on_curve(curve, curve_s, lo, hi, s)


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
def chain_curves(x, chain_ptr, chain_nodes, curve, curve_s, t, cubic, projected):
    """Curve through the current chain positions: points, cumulative chord length, the
    normalised spacing parameter t of each node (also kept in curve[:, 4]) and, if `cubic`,
    the node tangents dx/ds of the parabola through each node and its two neighbours
    (one-sided at the ends; chains of two segments or more), which make the curve a C1 cubic
    interpolant exact for parabolas. Collinear nodes give collinear tangents: straight
    boundaries stay straight.

    The spacing parameter is the normalised chord length along the chain or, for a chain with
    `projected[ch]` set (the free surface, D140), the normalised length of the segments'
    projections on the chain's end-to-end chord: a node kept at its parameter keeps its
    fraction of the distance from the axis to the contact node along the undisturbed surface,
    however steep the surface is locally (a meniscus at the wall no longer takes the parameter
    of the node beside the contact node). The curve itself is the same either way."""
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
        spacing_parameter(curve, curve_s, lo, hi, projected[ch])
        for q in range(lo, hi):
            t[q] = curve[q, 4]
        if cubic and hi - lo >= 3:
            parabola_tangents(curve, curve_s, lo, hi)


@njit(cache=True)
def spacing_parameter(curve, curve_s, lo, hi, projected):
    """curve[lo:hi, 4]: 0 at the first node, 1 at the last, non-decreasing; the normalised chord
    length, or the normalised cumulative |projection on the end-to-end chord| if `projected`
    (chord length where the chain is closed or pinched to a point)."""
    ur, uz = curve[hi - 1, 0] - curve[lo, 0], curve[hi - 1, 1] - curve[lo, 1]
    chord = math.hypot(ur, uz)
    along = projected and chord > 0.0
    total = 0.0
    curve[lo, 4] = 0.0
    for q in range(lo + 1, hi):
        dr, dz = curve[q, 0] - curve[q - 1, 0], curve[q, 1] - curve[q - 1, 1]
        total += abs(dr * ur + dz * uz) / chord if along else math.hypot(dr, dz)
        curve[q, 4] = total
    for q in range(lo + 1, hi):
        curve[q, 4] = curve[q, 4] / total if total > 0.0 else 0.0
    curve[hi - 1, 4] = 1.0


@njit(cache=True)
def arc_length_at(curve, curve_s, lo, hi, t, projected):
    """Chord-length position s on the curve of spacing parameter t: linear between the nodes'
    (t, s) pairs (exact for a chain that is not projected, where t = s / length); on a
    projected chain, the point of the curve whose projection on the end-to-end chord is the
    fraction t of the chain's (bisection within the bracketing segment; the linear value
    where a folded segment does not bracket it)."""
    j = np.searchsorted(curve[lo:hi, 4], t) + lo
    j = min(max(j, lo + 1), hi - 1)
    dt = curve[j, 4] - curve[j - 1, 4]
    u = (t - curve[j - 1, 4]) / dt if dt > 0.0 else 0.0
    s_lin = curve_s[j - 1] + u * (curve_s[j] - curve_s[j - 1])
    if not projected or dt <= 0.0 or u < 0.0 or u > 1.0:
        return s_lin
    ur, uz = curve[hi - 1, 0] - curve[lo, 0], curve[hi - 1, 1] - curve[lo, 1]
    chord2 = ur * ur + uz * uz
    if chord2 <= 0.0:
        return s_lin
    f0 = ((curve[j - 1, 0] - curve[lo, 0]) * ur + (curve[j - 1, 1] - curve[lo, 1]) * uz) / chord2
    f1 = ((curve[j, 0] - curve[lo, 0]) * ur + (curve[j, 1] - curve[lo, 1]) * uz) / chord2
    if not f0 <= t <= f1:
        return s_lin
    a, b = curve_s[j - 1], curve_s[j]
    for _ in range(60):
        m = 0.5 * (a + b)
        r, z = point_on_curve(curve, curve_s, lo, hi, m)
        if ((r - curve[lo, 0]) * ur + (z - curve[lo, 1]) * uz) / chord2 < t:
            a = m
        else:
            b = m
        if b - a <= 1e-15 * (curve_s[hi - 1] + 1.0):
            break
    return 0.5 * (a + b)


@njit(cache=True)
def parabola_tangents(curve, curve_s, lo, hi):
    for q in range(lo, hi):
        m = min(max(q, lo + 1), hi - 2)  # centre of the three nodes used
        h0, h1 = curve_s[m] - curve_s[m - 1], curve_s[m + 1] - curve_s[m]
        if h0 <= 0.0 or h1 <= 0.0:  # coincident nodes (a tied slit copy, a pinched chain):
            h = h0 + h1  # no parabola through them; the chord of the three is the tangent
            for k in range(2):
                curve[q, 2 + k] = (curve[m + 1, k] - curve[m - 1, k]) / h if h > 0.0 else 0.0
            continue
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
        for j in range(x.shape[1]):
            x[tie_to[k], j] = x[tie_from[k], j]
