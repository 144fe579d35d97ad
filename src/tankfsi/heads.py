"""Tank heads (bulkheads): flat, hemispherical, ellipsoidal and torispherical meridians (D122).
SI units (m).

A head lives in its own frame: r is the radius and w the depth below (bottom head) or above
(top head) the junction plane with the cylinder. Its meridian runs from the apex (r = 0,
w = depth) to the junction (r = R, w = 0). Every curved head here meets the wall tangentially,
as the standard heads of the pressure-vessel codes do:

- hemispherical: a sphere of radius R; depth R;
- ellipsoidal: a semi-ellipse with semi-axes R (radial) and R / k (axial), k = aspect_ratio
  (k = 2 is the common "2:1" head); depth R / k;
- torispherical: a spherical crown of radius R_c joined tangentially to a toroidal knuckle of
  radius r_k that meets the wall tangentially: sin phi_k = (R - r_k) / (R_c - r_k) at the
  crown-knuckle line, depth R_c (1 - cos phi_k) + r_k cos phi_k.

Meshes place nodes by arc length along the meridian (`points`); the exact curve is evaluated
at every node, so the shell and fuel nodes lie on the head.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

HEAD_SHAPES = ("flat", "hemispherical", "ellipsoidal", "torispherical")
_TABLE = 4097  # parameter samples of the arc-length table


@dataclass(frozen=True)
class Head:
    """One head of a tank of radius `radius` (m)."""

    shape: str
    radius: float
    aspect_ratio: float = 2.0  # ellipsoidal: R / depth
    crown_radius: float = 0.0  # torispherical R_c
    knuckle_radius: float = 0.0  # torispherical r_k

    @property
    def flat(self) -> bool:
        return self.shape == "flat"

    @cached_property
    def knuckle_angle(self) -> float:
        """phi_k, the normal's angle from the axis at the crown-knuckle line (torispherical)."""
        R, rc, rk = self.radius, self.crown_radius, self.knuckle_radius
        return math.asin((R - rk) / (rc - rk))

    @property
    def depth(self) -> float:
        R = self.radius
        if self.shape == "hemispherical":
            return R
        if self.shape == "ellipsoidal":
            return R / self.aspect_ratio
        if self.shape == "torispherical":
            pk = self.knuckle_angle
            return self.crown_radius * (1 - math.cos(pk)) + self.knuckle_radius * math.cos(pk)
        return 0.0

    @property
    def apex_radius(self) -> float:
        """Radius of curvature at the apex (both principal radii there), m; inf if flat."""
        if self.shape == "hemispherical":
            return self.radius
        if self.shape == "ellipsoidal":
            return self.radius * self.aspect_ratio  # a^2 / b
        if self.shape == "torispherical":
            return self.crown_radius
        return math.inf

    # -- the meridian as a function of a parameter tau in [0, 1] (apex to junction) ----------

    def _curve(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(r, w) at the parameter tau: the normal angle phi = tau pi/2 for the circular heads,
        the ellipse's parametric angle for the ellipsoid, r/R for the flat plate."""
        R, d = self.radius, self.depth
        if self.shape == "flat":
            return R * tau, 0.0 * tau
        t = 0.5 * math.pi * tau
        if self.shape in ("hemispherical", "ellipsoidal"):
            return R * np.sin(t), d * np.cos(t)
        rc, rk, pk = self.crown_radius, self.knuckle_radius, self.knuckle_angle
        crown = t <= pk
        r = np.where(crown, rc * np.sin(t), R - rk + rk * np.sin(t))
        w = np.where(crown, d - rc * (1 - np.cos(t)), rk * np.cos(t))
        return r, w

    def _tangent(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(dr/d tau, dw/d tau) at the parameters tau (array)."""
        R, t, q = self.radius, 0.5 * math.pi * np.asarray(tau, float), 0.5 * math.pi
        if self.shape == "flat":
            return np.full_like(t, R), np.zeros_like(t)
        if self.shape in ("hemispherical", "ellipsoidal"):
            return q * R * np.cos(t), -q * self.depth * np.sin(t)
        rho = np.where(t <= self.knuckle_angle, self.crown_radius, self.knuckle_radius)
        return q * rho * np.cos(t), -q * rho * np.sin(t)

    @cached_property
    def _arc_table(self) -> tuple[np.ndarray, np.ndarray]:
        """Parameter samples (the torispherical crown-knuckle line among them) and the arc
        length at each, by 8-point Gauss-Legendre on every interval (smooth within each)."""
        tau = np.linspace(0.0, 1.0, _TABLE)
        if self.shape == "torispherical":
            tau = np.union1d(tau, [2 * self.knuckle_angle / math.pi])
        x, wts = np.polynomial.legendre.leggauss(8)
        a, b = tau[:-1, None], tau[1:, None]
        nodes = 0.5 * (a + b) + 0.5 * (b - a) * x
        speed = np.hypot(*self._tangent(nodes))
        pieces = 0.5 * (b - a)[:, 0] * (speed @ wts)
        return tau, np.concatenate([[0.0], np.cumsum(pieces)])

    @property
    def length(self) -> float:
        """Arc length of the meridian from the apex to the junction, m."""
        return float(self._arc_table[1][-1])

    def points(self, s: np.ndarray) -> np.ndarray:
        """(n, 2) (r, w) on the meridian at arc lengths `s` from the apex (exactly on the
        curve; the arc length is that of a 4,097-point table, interpolated)."""
        tau, arc = self._arc_table
        r, w = self._curve(np.interp(np.asarray(s, dtype=float), arc, tau))
        return np.column_stack([r, w])

    def arc_length_at_normal(self, phi: float) -> float:
        """Arc length from the apex to the point whose normal makes the angle `phi` (rad)
        with the axis (curved heads)."""
        if self.shape == "ellipsoidal":
            t = math.atan(self.aspect_ratio * math.tan(phi))  # tan t = (R / d) tan phi
        else:
            t = phi
        tau, arc = self._arc_table
        return float(np.interp(t / (0.5 * math.pi), tau, arc))

    @cached_property
    def volume(self) -> float:
        """Volume between the head and its junction plane, pi int r^2 dw, m^3."""
        if self.flat:
            return 0.0
        from scipy.integrate import quad  # here: scipy.integrate costs ~1 s at start-up

        def integrand(tau: float) -> float:
            r = self._curve(np.array([tau]))[0][0]
            return -math.pi * r * r * float(self._tangent(np.array([tau]))[1][0])

        breaks = [2 * self.knuckle_angle / math.pi] if self.shape == "torispherical" else None
        return quad(integrand, 0.0, 1.0, points=breaks, epsabs=0.0, epsrel=1e-10, limit=200)[0]


def flat_head(radius: float) -> Head:
    return Head("flat", radius)
