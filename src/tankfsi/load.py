"""The load: acceleration of the tank frame (the vehicle boost) as a function of time.

Everything is solved in the tank-fixed frame. The frame accelerates with a(t) e (e = unit
`load.direction`, +z upward); a body force per unit mass g(t) = -a(t) e acts on fuel and
structure (Eq. (1), (5): g_i), plus gravity -g0 e_z when `load.gravity` is on.
"""

from __future__ import annotations

import numpy as np

from .case import Load
from .units import STANDARD_GRAVITY


def frame_acceleration(load: Load, t: float) -> float:
    """Magnitude a(t) of the frame acceleration along `load.direction`, m/s^2."""
    if t < 0:
        return 0.0
    if load.profile == "step":
        return load.acceleration
    if load.profile == "ramp":
        return load.acceleration * min(1.0, t / load.ramp_time)
    times, values = np.array(load.table, dtype=float).T
    return float(np.interp(t, times, values))


def body_force(load: Load, t: float, dim: int = 2) -> np.ndarray:
    """Body force per unit mass in the tank frame, m/s^2: -a(t) e (+ gravity).

    Axisymmetric (dim = 2) vectors are (r, z) components; 3D vectors are (x, y, z).
    """
    e = np.asarray(load.direction, dtype=float)
    e = e / np.linalg.norm(e)
    g = -frame_acceleration(load, t) * e
    if load.gravity:
        g[2] -= STANDARD_GRAVITY
    return np.array([g[0], g[2]]) if dim == 2 else g
