"""1-D graded node distributions for structured (transfinite) meshes.

Each interval between two breakpoints is refined towards its "special" ends (baffle edges,
baffle planes, the bottom, the wall). An interval with two special ends is split at its
midpoint. Cells grow geometrically from `h_min` at a special end towards `h` (ratio <= q_max).

The fuel's top cell row (the wetted wall's top cell, where the sliding contact node lives,
D43) is at least `surface_cell` tall (D163): on a mesh with h below it the cells under the
fill height grow from h to `surface_cell` (ratio <= q_max; at the joint q_max times h over
the graded cell below, which ends a little under h), so that the contact node cannot
slide down onto the wall node below it when the surface at the wall drops (D160).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .dome import junction_arc, split_radius

Q_MAX = 1.15  # largest ratio of neighbouring cell sizes


@dataclass(frozen=True)
class Segment:
    """Cells on [x0, x1]; sizes form a progression with ratio `ratio` from x0 to x1."""

    x0: float
    x1: float
    cells: int
    ratio: float

    def nodes(self) -> list[float]:
        sizes = [self.ratio**i for i in range(self.cells)]
        total = sum(sizes)
        out, x = [self.x0], self.x0
        for s in sizes:
            x += (self.x1 - self.x0) * s / total
            out.append(x)
        out[-1] = self.x1
        return out


def graded_segments(breaks: list[float], special: set[float], h: float, h_min: float,
                    q_max: float = Q_MAX) -> list[Segment]:
    """Segments covering sorted `breaks`, refined towards the breakpoints in `special`."""
    segments = []
    for a, b in zip(breaks, breaks[1:]):
        sa, sb = a in special, b in special
        if sa and sb:
            m = 0.5 * (a + b)
            segments += [_graded(a, m, h, h_min, q_max, True),
                         _graded(m, b, h, h_min, q_max, False)]
        elif sa or sb:
            segments.append(_graded(a, b, h, h_min, q_max, sa))
        else:
            segments.append(Segment(a, b, max(1, math.ceil((b - a) / h - 1e-9)), 1.0))
    return segments


def _graded(a: float, b: float, h: float, h_min: float, q_max: float,
            fine_at_start: bool) -> Segment:
    length = b - a
    if length <= 2 * h_min or h_min >= h:
        n = max(1, math.ceil(length / h_min - 1e-9))
        return Segment(a, b, n, 1.0)
    # geometric series from h_min to h summing to length: q = (L - h_min) / (L - h)
    q = (length - h_min) / (length - h) if length > h else q_max
    q = min(max(q, 1.0 + 1e-9), q_max)
    n = max(1, round(math.log(1 + length * (q - 1) / h_min) / math.log(q)))
    q = _ratio_for(n, h_min, length)
    return Segment(a, b, n, q if fine_at_start else 1.0 / q)


def _ratio_for(n: int, first: float, length: float) -> float:
    """Ratio q with first * (1 + q + ... + q^(n-1)) = length (bisection, monotone in q)."""
    def total(q: float) -> float:
        return first * n if abs(q - 1) < 1e-12 else first * (q**n - 1) / (q - 1)

    lo, hi = 0.2, 5.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if total(mid) < length else (lo, mid)
    return 0.5 * (lo + hi)


def fuel_axes(geo, element_size: float, edge_grading: float, surface_cell: float = 0.0
              ) -> tuple[list[Segment], list[Segment]]:
    """The r and z segments of the structured fuel mesh of `geo` (a `TankGeometry`): graded
    towards baffle edges, baffles, bottom and wall, the top row at least `surface_cell` tall
    (D163; 0: as graded). The mesh has sum(r cells) x sum(z cells) quads, which
    `tankfsi.sweeps` uses to rank cases by cost without meshing them."""
    h, h_min = element_size, element_size * edge_grading
    r_breaks = _radial_breaks(geo)
    r_special = set(r_breaks) - {0.0}
    if not geo.bottom.flat:  # the O-grid's block split (D124), not a refinement target
        r_breaks = sorted({*r_breaks, dome_split(geo, element_size)})
    wet = [b for _, b in geo.wet_baffles()]  # dry baffles (D141) are no part of the fuel
    z_breaks = sorted({geo.bottom_junction, geo.fill_height, *(b.height for b in wet)})
    z_special = set(z_breaks) - {geo.fill_height}
    z_breaks, top = _surface_rows(z_breaks, h, surface_cell)
    return (graded_segments(r_breaks, r_special, h, h_min),
            graded_segments(z_breaks, z_special, h, h_min) + top)


def _surface_rows(z_breaks: list[float], h: float, surface_cell: float,
                  q_max: float = Q_MAX) -> tuple[list[float], list[Segment]]:
    """The z breaks without the cells under the fill height z_breaks[-1], and those cells when
    h < `surface_cell` (D163): n cells of h q, h q^2, ..., h q^n = surface_cell with the least n
    for q <= q_max, i.e. sizes continuous with the h of the graded cells below. Unchanged
    (no extra segment) when h >= surface_cell or the interval below the fill height is too
    short for the transition and one h cell under it."""
    if surface_cell <= h:
        return z_breaks, []
    n = max(1, math.ceil(math.log(surface_cell / h) / math.log(q_max) - 1e-9))
    q = (surface_cell / h) ** (1.0 / n)
    length = h * q * (q**n - 1) / (q - 1)
    top, below = z_breaks[-1], z_breaks[-2]
    if top - length < below + h:
        return z_breaks, []
    return z_breaks[:-1] + [top - length], [Segment(top - length, top, n, q)]


def _radial_breaks(geo) -> list[float]:
    """0, R and the hole radii of the wet baffles (dry baffles, D141, are no part of the fuel)."""
    return sorted({0.0, geo.radius, *(b.hole_radius for _, b in geo.wet_baffles())})


def dome_split(geo, element_size: float) -> float:
    """The radius where the domed bottom's O-grid blocks 1 and 2 meet (D124)."""
    return split_radius(geo.bottom, _radial_breaks(geo), element_size)


def head_fractions(head, element_size: float, edge_grading: float) -> list[float]:
    """Node fractions (0 at the junction) of a domed bottom's arc from the junction to the
    O-grid's corner P, graded fine at the junction as the cylinder is (D124)."""
    length = junction_arc(head)
    seg = graded_segments([0.0, length], {0.0}, element_size, element_size * edge_grading)[0]
    return [x / length for x in seg.nodes()]


def axis_nodes(breaks: list[float], special: set[float], h: float, h_min: float) -> list[float]:
    """All node coordinates along one axis (for tests and for the structure mesh)."""
    out = [breaks[0]]
    for seg in graded_segments(breaks, special, h, h_min):
        out += seg.nodes()[1:]
    return out
