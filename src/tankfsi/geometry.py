"""Tank geometry resolved from a case: radius, heights and the baffle layout (SI units, m).

The paper's Figure 1 / Figure 6(a): a cylinder of inner diameter D and height H, filled to H_F,
with disc baffles (annuli from the hole radius D_B/2 to the wall) at heights H_B above the
bottom. Baffle number k = 1 is the one nearest the free surface, as in the paper's Table III.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .heads import Head


@dataclass(frozen=True)
class Baffle:
    """One disc baffle: height above the tank bottom, hole diameter and thickness (m)."""

    height: float
    hole_diameter: float
    thickness: float

    @property
    def hole_radius(self) -> float:
        return 0.5 * self.hole_diameter


@dataclass(frozen=True)
class TankGeometry:
    """Meridian geometry of the tank and its fuel (axisymmetric view, r-z plane)."""

    radius: float
    height: float
    fill_height: float
    baffles: tuple[Baffle, ...]  # k = 1 (nearest the free surface) first
    bottom: Head | None = None  # the ends (D122); None: the paper's flat plate
    top: Head | None = None

    def __post_init__(self):
        """Ends not given are flat heads, so that `bottom` and `top` are always a `Head`."""
        for end in ("bottom", "top"):
            if getattr(self, end) is None:
                object.__setattr__(self, end, Head("flat", self.radius))

    @property
    def bottom_junction(self) -> float:
        """Height of the bottom end's junction with the cylinder (0 for a flat bottom), m."""
        return self.bottom.depth

    @property
    def top_junction(self) -> float:
        """Height of the top end's junction with the cylinder (H for a flat top), m."""
        return self.height - self.top.depth

    def wet_baffles(self) -> list[tuple[int, Baffle]]:
        """(k, baffle) of the baffles below the free surface: slits in the fuel mesh, wetted on
        both faces. The others are dry shells above the surface (D141)."""
        return [(k, b) for k, b in enumerate(self.baffles, start=1) if b.height < self.fill_height]

    def dry_baffles(self) -> list[tuple[int, Baffle]]:
        """(k, baffle) of the baffles above the free surface (D141): shells on the dry wall,
        loaded only by the frame acceleration through their mass."""
        return [(k, b) for k, b in enumerate(self.baffles, start=1)
                if b.height > self.fill_height]

    @property
    def fuel_volume(self) -> float:
        """Fuel volume: the bottom head's plus pi R^2 (H_F - its depth); pi R^2 H_F for a flat
        bottom (baffles are zero-thickness slits in the fuel mesh)."""
        return self.bottom.volume + math.pi * self.radius**2 * (self.fill_height
                                                                 - self.bottom_junction)


def uniform_baffle_heights(count: int, fill_height: float, base: float = 0.0) -> list[float]:
    """Uniform spacing rule: the bottom, the baffles and the free surface are equally spaced.

    H_B,j = j H_F / (n + 1), j = 1..n counted from the bottom (decision D3 in docs/decisions.md);
    above a domed bottom the spacing starts at its junction with the wall, `base` (D123):
    H_B,j = base + j (H_F - base) / (n + 1).
    """
    return [base + j * (fill_height - base) / (count + 1) for j in range(1, count + 1)]


def baffle_list(b, fill_height: float, base: float = 0.0) -> list[Baffle]:
    """The baffles of a case's `baffles` section (any order): explicit `items`, or `count`
    at `heights` (default: the uniform spacing rule above `base`, the bottom junction's
    height); consistency is checked elsewhere."""
    if b.items is not None:
        return [Baffle(i.height, i.hole_diameter, i.thickness) for i in b.items]
    heights = (b.heights if b.heights is not None
               else uniform_baffle_heights(b.count, fill_height, base))
    return [Baffle(h, b.hole_diameter, b.thickness) for h in heights]


def order_from_free_surface(baffles: list[Baffle]) -> tuple[Baffle, ...]:
    """Number baffles as the paper's Table III does: k = 1 is the highest (nearest the surface)."""
    return tuple(sorted(baffles, key=lambda b: -b.height))
