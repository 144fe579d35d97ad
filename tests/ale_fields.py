"""Prescribed analytic velocity fields and meshes for the ALE tests (no fuel solver involved).

- `sloshing_velocity`: linear potential flow of axisymmetric sloshing modes (0, n) in a rigid
  cylinder of radius R filled to h: phi_n ~ J0(xi_n r/R) cosh(xi_n z/R) sin(omega_n t), xi_n the
  zeros of J1 (so v_r = 0 at the wall and on the axis), omega_n^2 = (g xi_n/R) tanh(xi_n h/R).
  Two modes of incommensurate frequency make the particle paths non-periodic, so a Lagrangian
  mesh drifts; one mode alone would return to its start every period.
- `vortex_velocity`: a steady toroidal vortex from the Stokes stream function
  psi = U r^2 (1 - r/R)^2 f(z), f = (z/h)^2 (1 - z/h)^2: divergence-free in the axisymmetric
  sense, zero on every boundary (no-slip walls, fixed free surface), with a rotation rate that
  varies across the streamlines, so a Lagrangian mesh shears and tangles.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.special import j0, j1

from tankfsi.case import load_case
from tankfsi.mesh.axisymmetric import fuel_mesh

XI = (3.831705970207512, 7.015586669815619)  # first two zeros of J1


@lru_cache(maxsize=None)
def paper_case(name: str):
    return load_case(f"cases/paper/{name}.toml")


@lru_cache(maxsize=None)
def paper_mesh(name: str, element_size: float | None = None, edge_grading: float | None = None):
    """Fuel mesh of a paper case (optionally coarser); cached, never modify it."""
    case = paper_case(name)
    n = case.numerics
    return fuel_mesh(case.geometry(), element_size or n.element_size,
                     edge_grading or n.edge_grading)


def numerics(name: str = "no_baffle", **changes):
    return paper_case(name).numerics.model_copy(update=changes)


def mode_frequency(n: int, radius: float, depth: float, g: float) -> float:
    xi = XI[n - 1]
    return float(np.sqrt(g * xi / radius * np.tanh(xi * depth / radius)))


def sloshing_velocity(points, t, amplitudes, radius, depth, g):
    """v = grad phi of the superposed (0, n) modes with surface elevations a_n J0 cos(omega_n t)."""
    r, z = points[:, 0], points[:, 1]
    v = np.zeros_like(points)
    for n, a in enumerate(amplitudes, start=1):
        xi, omega = XI[n - 1], mode_frequency(n, radius, depth, g)
        k = xi / radius
        scale = -a * omega / (np.tanh(k * depth) * np.cosh(k * depth)) * np.sin(omega * t)
        v[:, 0] += scale * (-j1(k * r)) * np.cosh(k * z)
        v[:, 1] += scale * j0(k * r) * np.sinh(k * z)
    return v


def vortex_velocity(points, scale, radius, depth):
    """Steady no-slip toroidal vortex (Stokes stream function, see the module docstring);
    `scale` (m/s) multiplies the dimensionless field, whose peak is 0.125 (vertical, on the axis
    at mid-depth)."""
    r, z = points[:, 0] / radius, points[:, 1] / depth
    f, df = z**2 * (1 - z) ** 2, 2 * z * (1 - z) * (1 - 2 * z)
    v_r = -(radius / depth) * r * (1 - r) ** 2 * df
    v_z = 2 * (1 - r) * (1 - 2 * r) * f
    return scale * np.column_stack([v_r, v_z])
