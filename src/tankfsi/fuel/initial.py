"""Initial state of the fuel: at rest (Eq. (7)), free surface flat or perturbed by an
axisymmetric sloshing mode (case section `initial`)."""

from __future__ import annotations

import numpy as np
from scipy.special import j0, jn_zeros

from ..geometry import TankGeometry
from ..mesh.core import FuelMesh


def mode_root(n: int) -> float:
    """xi_n: n-th positive root of J0' = -J1 (3.8317, 7.0156, ...), mode J0(xi_n r / R)."""
    return float(jn_zeros(1, n)[-1])


def surface_mode(r: np.ndarray, radius: float, amplitude: float, n: int) -> np.ndarray:
    """eta(r) = amplitude J0(xi_n r / R): volume-neutral since J1(xi_n) = 0."""
    return amplitude * j0(mode_root(n) * r / radius)


def perturbed_points(mesh: FuelMesh, geo: TankGeometry, amplitude: float, n: int) -> np.ndarray:
    """Node positions with the free surface raised by eta(r); the fuel column between the top
    baffle (or the bottom) and the surface is stretched linearly, baffles stay put."""
    points, up = mesh.points.copy(), mesh.space.vertical
    floor = max([0.0] + [b.height for _, b in geo.wet_baffles()])
    z = points[:, up]
    r = np.linalg.norm(np.delete(points, up, axis=1), axis=1)  # distance from the tank axis
    above = z > floor
    eta = surface_mode(r[above], geo.radius, amplitude, n)
    points[above, up] = floor + (z[above] - floor) * (1 + eta / (geo.fill_height - floor))
    return points
