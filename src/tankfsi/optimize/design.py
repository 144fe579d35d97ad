"""Designs: baffle count, heights and hole diameter; their coordinates in the unit cube of the
design variables, their case overrides and their baffle mass (SI units)."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from .spec import DesignSpace


@dataclass(frozen=True)
class Design:
    count: int
    heights: tuple[float, ...]  # m, ascending
    hole_diameter: float  # m (0 when there is no baffle)

    def overrides(self) -> dict:
        if self.count == 0:
            return {"baffles.count": 0}
        return {"baffles.count": self.count, "baffles.heights": list(self.heights),
                "baffles.hole_diameter": self.hole_diameter}

    def describe(self) -> str:
        if self.count == 0:
            return "no baffle"
        heights = ", ".join(f"{h:.3f}" for h in self.heights)
        return f"{self.count} baffle(s) at [{heights}] m, D_B = {self.hole_diameter:.3f} m"


def variable_names(space: DesignSpace, count: int) -> list[str]:
    if count == 0:
        return []
    if space.layout == "uniform_below_top":
        return ["top_height_m", "hole_diameter_m"]
    return [f"height_{j}_m" for j in range(1, count + 1)] + ["hole_diameter_m"]


def design_at(space: DesignSpace, count: int, x: np.ndarray) -> Design:
    """The design at unit-cube coordinates x (one per variable of `variable_names`)."""
    if count == 0:
        return Design(0, (), 0.0)
    x = np.clip(np.asarray(x, float), 0.0, 1.0)
    d = _scale(space.hole_diameter, x[-1])
    if space.layout == "uniform_below_top":
        top = _scale(space.height, x[0])
        heights = [top * j / count for j in range(1, count + 1)]
    else:
        heights = sorted(_scale(space.height, xi) for xi in x[:-1])
    return Design(count, tuple(_tidy(h) for h in heights), _tidy(d))


def grid_designs(space: DesignSpace) -> list[tuple[int, np.ndarray]]:
    """The coarse grid: `grid_points` per variable for every count (one point for no baffle)."""
    levels = np.linspace(0.0, 1.0, space.grid_points)
    out = []
    for count in space.counts:
        dims = len(variable_names(space, count))
        out += [(count, np.array(point)) for point in itertools.product(levels, repeat=dims)]
    return out


def baffle_mass(design: Design, tank_radius: float, thickness: float, density: float) -> float:
    """Sum over the baffles of rho_S t_B pi (R^2 - (D_B/2)^2), kg (annuli to the wall)."""
    area = math.pi * (tank_radius**2 - (0.5 * design.hole_diameter) ** 2)
    return design.count * density * thickness * area


def _scale(bounds: tuple[float, float], x: float) -> float:
    low, high = bounds
    return low + float(x) * (high - low)


def _tidy(value: float) -> float:
    """Round to 0.1 mm-fractions so that equal designs give equal cases (and case keys)."""
    return round(value, 6)
