"""The contract of a fuel mesh motion (the ALE remeshing of Section 3.2, `tankfsi.ale`, or a
fixed Eulerian mesh, `tankfsi.fuel.StaticMesh`) and the one result type of a motion step, so
that the fuel solver and the ALE motion share it without knowing each other."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np


@dataclass
class MeshUpdate:
    """x^{n+1} and v_hat^n of one step, and what the motion did (ALE smoothing events)."""

    points: np.ndarray  # final node positions x^F, (n, dim)
    mesh_velocity: np.ndarray  # v_hat^n = (x^F - x^c)/dt, (n, dim)
    smoothed: bool = False
    iterations: int = 0  # smoothing iterations of (S2-1)/(S2-2), 0 if not smoothed
    volume_correction: float = 0.0  # Delta V corrected by Eq. (36), m^3
    min_scaled_jacobian: float = float("nan")  # of the final mesh
    trigger: str = ""  # why it smoothed: 'courant' (Eq. (38)), 'quality' (D33), 'every_step'
    critical_time_step: float = math.inf  # Eq. (37) of the final mesh, s
    max_smoothing_shift: float = 0.0  # largest |x^F - x^0| of the smoothing, m
    smoothing_courant: float = 0.0  # largest |x^F - x^0| / (local cell size): the convective
    #   Courant number that the smoothing adds through v* - v_hat (D36)
    smoothing_rejected: bool = False  # the smoothing would have folded a cell (D35)
    remap_points: np.ndarray | None = None  # a smoothing event done as a remap (D166): the
    #   step runs on `points` (the Lagrangian mesh of (S1), volume-corrected) with the mesh
    #   velocity of (S1) only; the fuel state is then transferred to these smoothed positions


class MeshMotion(Protocol):
    """x^{n+1} and v_hat^n from x^n and the extrapolated velocity v*."""

    def step(self, points: np.ndarray, v_star: np.ndarray, dt: float) -> MeshUpdate: ...
