"""Shell sections: thickness and isotropic linear-elastic material per element, and the
resultant-strain law of the Reissner-Mindlin shell (plane stress through the thickness).

Generalised strains e = (eps_s, gamma, kappa_s, eps_theta, kappa_theta) and resultants
S = (N_s, Q, M_s, N_theta, M_theta), per unit reference length of meridian and circumference:

    N_s = C (eps_s + nu eps_theta),      N_theta = C (eps_theta + nu eps_s),   C = E t/(1 - nu^2)
    M_s = D (kappa_s + nu kappa_theta),  M_theta = D (kappa_theta + nu kappa_s),
    D = E t^3/(12(1 - nu^2)),
    Q   = k G t gamma,  G = E/(2(1 + nu)),  k = 5/6 (shear correction).

The law is hyperelastic (strain energy 1/2 e . S), so the tangent is symmetric.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import ShellError

SHEAR_CORRECTION = 5.0 / 6.0
N_STRAINS = 5  # eps_s, gamma, kappa_s, eps_theta, kappa_theta


@dataclass(frozen=True)
class ShellSection:
    """Per-element section data (arrays of length n_elements, SI units)."""

    thickness: np.ndarray  # t, m
    youngs_modulus: np.ndarray  # E, Pa
    poisson_ratio: np.ndarray  # nu, -
    density: np.ndarray  # rho_S, kg/m^3

    def __post_init__(self):
        checks = [("thickness", self.thickness, "m"), ("youngs_modulus", self.youngs_modulus, "Pa"),
                  ("density", self.density, "kg/m^3")]
        for name, values, unit in checks:
            bad = np.flatnonzero(~(np.asarray(values) > 0))
            if bad.size:
                raise ShellError(f"shell {name} must be positive; element {bad[0]} has "
                                 f"{name} = {values[bad[0]]!r} {unit}")
        nu = np.asarray(self.poisson_ratio)
        bad = np.flatnonzero(~((nu > -1.0) & (nu < 0.5)))
        if bad.size:
            raise ShellError(f"shell poisson_ratio must lie in (-1, 0.5); element {bad[0]} has "
                             f"{nu[bad[0]]!r}")

    @classmethod
    def uniform(cls, thickness, youngs_modulus, poisson_ratio, density, n_elements):
        """One material for all elements; `thickness` may be a scalar or per element."""
        full = lambda v: np.broadcast_to(np.asarray(v, dtype=float), (n_elements,)).copy()
        return cls(full(thickness), full(youngs_modulus), full(poisson_ratio), full(density))

    def resultant_stiffness(self) -> np.ndarray:
        """(n_elements, 5, 5) matrices C_e with S = C_e e (module docstring)."""
        t, E, nu = self.thickness, self.youngs_modulus, self.poisson_ratio
        membrane = E * t / (1 - nu**2)
        bending = E * t**3 / (12 * (1 - nu**2))
        shear = SHEAR_CORRECTION * E / (2 * (1 + nu)) * t
        c = np.zeros((len(t), N_STRAINS, N_STRAINS))
        c[:, 0, 0] = c[:, 3, 3] = membrane
        c[:, 0, 3] = c[:, 3, 0] = nu * membrane
        c[:, 2, 2] = c[:, 4, 4] = bending
        c[:, 2, 4] = c[:, 4, 2] = nu * bending
        c[:, 1, 1] = shear
        return c

    def flexural_rigidity(self) -> np.ndarray:
        """D = E t^3 / (12 (1 - nu^2)) per element, N m."""
        t, E, nu = self.thickness, self.youngs_modulus, self.poisson_ratio
        return E * t**3 / (12 * (1 - nu**2))
