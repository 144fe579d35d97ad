"""The fuel in a domed bottom head: a three-block O-grid in the meridian plane (D124).

Below the junction plane z = d (d the head's depth; the apex A at z = 0) the fuel fills a region
bounded by the axis, the head and the plane, three corners of about 90 degrees. It is meshed by
three structured blocks that meet at an inner corner C on the inward normal of the head point P
whose normal is at 45 degrees, C = P + mu (d - z_P) (-1, 1), mu = 0.3 (so the corners at P are
right angles and the columns of block 3 stay nearly vertical under a shallow head), kept at
r_C >= 0.3 r_P under a deep one:

    block 1  the rectangle [0, r_C] x [z_C, d] under the cylinder's columns r < r_C;
    block 2  Q = (r_C, d), J = (R, d) (the junction), P, C: under the columns r > r_C, its
             side J -> P on the head;
    block 3  S = (0, z_C), C, P, A: its side A -> P on the head, S -> A on the axis.

The top rows are the cylinder mesh's bottom row (conforming, the same nodes). Block 2's side
J -> P is graded fine at the junction J (as the cylinder is graded towards it); the cells along
the head inherit the cylinder's grading towards the wall through the shared columns, so the
head is lined by the same thin cells as the wall. Interior nodes by transfinite (Coons)
interpolation; every head node is evaluated on the exact meridian.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..heads import Head

MU = 0.3  # inner corner C on P's normal, at MU times P's height below the junction plane
MIN_SPLIT = 0.3  # r_C >= MIN_SPLIT r_P


def split_radius(head: Head, r_breaks: list[float], element_size: float) -> float:
    """r_C, the radius where blocks 1 and 2 meet: that of C, or a break of the cylinder's r
    axis (a baffle hole radius) within one element of it, so that no sliver segment appears."""
    r_c = _corner_c(head)[0]
    near = [r for r in r_breaks if 0 < r < head.radius and abs(r - r_c) < element_size]
    return min(near, key=lambda r: abs(r - r_c)) if near else r_c


def _corner_c(head: Head) -> np.ndarray:
    """The O-grid's inner corner C (r, z) before the r axis snaps it to a node."""
    (r_p, z_p), _ = _point_p(head)
    rise = MU * (head.depth - z_p)
    return np.array([max(r_p - rise, MIN_SPLIT * r_p), z_p + rise])


def _point_p(head: Head) -> tuple[np.ndarray, float]:
    """P (r, z) and its arc length from the apex."""
    s_p = head.arc_length_at_normal(0.25 * math.pi)
    r, w = head.points([s_p])[0]
    return np.array([r, head.depth - w]), s_p


def junction_arc(head: Head) -> float:
    """Length of the head arc J -> P (the side of block 2 on the head), m."""
    return head.length - _point_p(head)[1]


@dataclass(frozen=True)
class Layout:
    """The O-grid of one head: the corners and the three blocks as maps of their parameters
    (xi, eta) in [0, 1]^2 to (r, z), any array shapes (broadcast); `r_split` is r_C."""

    head: Head
    r_split: float

    @cached_property
    def corners(self) -> dict[str, np.ndarray]:
        head, d = self.head, self.head.depth
        P, _ = _point_p(head)
        C = np.array([self.r_split, _corner_c(head)[1]])
        return {"P": P, "C": C, "Q": np.array([self.r_split, d]), "S": np.array([0.0, C[1]]),
                "A": np.zeros(2), "J": np.array([head.radius, d])}

    @property
    def z_c(self) -> float:
        return float(self.corners["C"][1])

    def _arc(self, s: np.ndarray) -> np.ndarray:
        rw = self.head.points(np.ravel(s))
        return np.column_stack([rw[:, 0], self.head.depth - rw[:, 1]]).reshape(*np.shape(s), 2)

    def core(self, r: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """Block 1: (r, d - eta (d - z_C))."""
        r, eta = np.broadcast_arrays(r, eta)
        return np.stack([r, self.head.depth - eta * (self.head.depth - self.z_c)], axis=-1)

    def outer(self, xi: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """Block 2: xi from Q (0) to J (1) along the top, eta from the top (0) to C -> P."""
        c, L, s_p = self.corners, self.head.length, _point_p(self.head)[1]
        xi, eta = np.broadcast_arrays(xi, eta)
        return _tfi(top=c["Q"] + xi[..., None] * (c["J"] - c["Q"]),
                    bottom=c["C"] + xi[..., None] * (c["P"] - c["C"]),
                    left=c["Q"] + eta[..., None] * (c["C"] - c["Q"]),
                    right=self._arc(L - eta * (L - s_p)),
                    corners=(c["Q"], c["J"], c["C"], c["P"]), u=xi, v=eta)

    def cap(self, xi: np.ndarray, eta: np.ndarray) -> np.ndarray:
        """Block 3: xi from the axis (0) to C -> P (1), eta from S -> C (0) to the head."""
        c, s_p = self.corners, _point_p(self.head)[1]
        xi, eta = np.broadcast_arrays(xi, eta)
        return _tfi(top=c["S"] + xi[..., None] * (c["C"] - c["S"]),
                    bottom=self._arc(xi * s_p),
                    left=c["S"] + eta[..., None] * (c["A"] - c["S"]),
                    right=c["C"] + eta[..., None] * (c["P"] - c["C"]),
                    corners=(c["S"], c["C"], c["A"], c["P"]), u=xi, v=eta)


def _tfi(top, bottom, left, right, corners, u, v) -> np.ndarray:
    """Transfinite (Coons) interpolation: the sides evaluated at the points' own u (top,
    bottom) and v (left, right); corners (top-left, top-right, bottom-left, bottom-right)."""
    u, v = u[..., None], v[..., None]
    tl, tr, bl, br = corners
    return ((1 - v) * top + v * bottom + (1 - u) * left + u * right
            - ((1 - u) * (1 - v) * tl + u * (1 - v) * tr + (1 - u) * v * bl + u * v * br))


def attach(points: np.ndarray, bottom_row: np.ndarray, head: Head, r_split: float,
           g: np.ndarray):
    """Add the head's fuel to a cylinder mesh whose bottom row (node ids ordered by radius, at
    z = d) is `bottom_row`; `g` are the node fractions of the arc J -> P (0 at J, graded fine
    there). Returns (points, dome cells, head facets, axis facets)."""
    R = head.radius
    rs = points[bottom_row, 0]
    i_a = int(np.argmin(np.abs(rs - r_split)))
    layout = Layout(head, float(rs[i_a]))
    f_in = rs[: i_a + 1] / rs[i_a]  # block 1 / 3 columns, 0 at the axis
    f_out = (rs[i_a:] - rs[i_a]) / (R - rs[i_a])  # block 2 columns, 0 at Q, 1 at J
    nodes = _NodeTable(points)
    id1 = nodes.block(layout.core(rs[None, : i_a + 1], g[:, None]), top=bottom_row[: i_a + 1])
    id2 = nodes.block(layout.outer(f_out[None, :], g[:, None]), top=bottom_row[i_a:],
                      left=id1[:, -1])
    id3 = nodes.block(layout.cap(f_in[None, :], f_out[:, None]), top=id1[-1, :],
                      right=id2[-1, :])
    cells = np.vstack([_quads(ids) for ids in (id1, id2, id3)])
    head_facets = np.vstack([_chain(id3[-1, :]), _chain(id2[::-1, -1])])  # A -> P -> J
    axis_facets = np.vstack([_chain(id3[::-1, 0]), _chain(id1[::-1, 0])])  # A -> S -> (0, d)
    return nodes.points, cells, head_facets, axis_facets


class _NodeTable:
    """Node ids of structured blocks: the sides shared with earlier blocks (or the cylinder)
    reuse their ids, every other node is appended."""

    def __init__(self, points: np.ndarray):
        self.points = points

    def block(self, x, top=None, left=None, right=None) -> np.ndarray:
        rows, cols = x.shape[:2]
        ids = np.full((rows, cols), -1, dtype=np.int64)
        if top is not None:
            ids[0, :] = top
        if left is not None:
            ids[:, 0] = left
        if right is not None:
            ids[:, -1] = right
        new = ids < 0
        ids[new] = len(self.points) + np.arange(int(new.sum()))
        self.points = np.vstack([self.points, x[new]])
        return ids


def _quads(ids: np.ndarray) -> np.ndarray:
    return np.column_stack([ids[:-1, :-1].ravel(), ids[:-1, 1:].ravel(),
                            ids[1:, 1:].ravel(), ids[1:, :-1].ravel()])


def _chain(ids: np.ndarray) -> np.ndarray:
    return np.column_stack([ids[:-1], ids[1:]])


# ----------------------------------------------------------------------------------------------
# 3D: the same blocks swept round the axis under the cylinder's O-grid disc


def attach_3d(points: np.ndarray, disc_quads: np.ndarray, layout: Layout, radii: np.ndarray,
              g: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Hexahedra of the head's fuel under the cylinder's bottom disc (quads `disc_quads` at
    z = d, node ids into `points`). Every disc node keeps its azimuth and follows its meridian
    path: inside r_C down the core (block 1) and through the cap (block 3, xi = rho / r_C:
    the central square of the disc continues down to the apex, so no cell degenerates on the
    axis), outside r_C through block 2 (xi = (rho - r_C) / (R - r_C)). `radii` are the disc's
    ring radii from r_C to R (block 3's layers), `g` the junction fractions. Returns the points
    (new ones appended; block 2's last layer merged with block 3's outer side within `tol`) and
    the hexahedra (orientation not fixed)."""
    disc = np.unique(disc_quads)
    x = points[disc]
    rho = np.hypot(x[:, 0], x[:, 1])
    r_c, R = layout.r_split, layout.head.radius
    inner = rho <= r_c + tol
    f_out = (np.asarray(radii) - r_c) / (R - r_c)
    m, n_b = len(g) - 1, len(f_out) - 1
    meridian = np.full((len(disc), m + n_b, 2), np.nan)
    meridian[inner, :m] = layout.core(rho[inner, None], g[None, 1:])
    meridian[inner, m:] = layout.cap(rho[inner, None] / r_c, f_out[None, 1:])
    meridian[~inner, :m] = layout.outer((rho[~inner, None] - r_c) / (R - r_c), g[None, 1:])
    scale = np.divide(meridian[..., 0], rho[:, None], out=np.zeros_like(meridian[..., 0]),
                      where=rho[:, None] > 0)
    swept = np.stack([x[:, None, 0] * scale, x[:, None, 1] * scale, meridian[..., 1]], axis=-1)
    levels = np.full((len(disc), m + n_b + 1), -1, dtype=np.int64)
    levels[:, 0] = disc
    new = ~np.isnan(swept[..., 0])
    levels[:, 1:][new] = len(points) + np.arange(int(new.sum()))
    points = np.vstack([points, swept[new]])
    local = np.searchsorted(disc, disc_quads)
    in_core = inner[local].all(axis=1)
    hexes = [_swept(levels[local[in_core]]), _swept(levels[local[~in_core]][:, :, : m + 1])]
    return _merge(points, np.vstack(hexes), first_new=len(points) - int(new.sum()), tol=tol)


def _swept(levels: np.ndarray) -> np.ndarray:
    """Hexahedra between consecutive levels of quads: `levels` (quads, 4, levels) node ids ->
    (quads x (levels - 1), 8), the quad at level l then at l + 1."""
    below, above = levels[:, :, :-1], levels[:, :, 1:]
    return np.concatenate([below, above], axis=1).transpose(0, 2, 1).reshape(-1, 8)


def _merge(points, cells, first_new, tol):
    """Merge coincident appended nodes (ids >= first_new) and drop the unused ones."""
    from scipy.spatial import cKDTree

    target = np.arange(len(points))
    for a, b in sorted(cKDTree(points[first_new:]).query_pairs(tol)):
        target[first_new + b] = target[first_new + a]
    cells = target[cells]
    used = np.zeros(len(points), bool)
    used[:first_new] = True
    used[cells.ravel()] = True
    renumber = np.cumsum(used) - 1
    return points[used], renumber[cells]
