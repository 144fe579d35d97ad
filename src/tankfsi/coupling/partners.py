"""Structure partners of the coupled step. Each integrates its equation of motion by Newmark
average acceleration (Eqs. (17)-(19), beta = 1/4, gamma = 1/2) with u^{n+1} (free equations) as
the unknown x of the step, and offers what the coupling schemes need:

- `begin_step(t, dt)`: fixes the step and the body load at t^{n+1};
- `residual(x)`: the Newmark residual of Eq. (17) *without* the fuel pressure, and its
  effective tangent dr/dx = M/(beta dt^2) + C gamma/(beta dt) + K_T(x);
- `velocity_affine()`: v^{n+1} = v0 + c x (Eq. (18a) with (18b) solved for a^{n+1});
- `start_residual()`: the same residual at t^n (for the midpoint form of the semi-implicit
  scheme);
- `commit(x)`: the new state; `energy()`: kinetic and strain energy.

`ShellPartner` is the tank shell (issue 3); `PistonPartner` is the elastic-piston verification
model (a rigid bottom disc on a spring, one axial DOF).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable

import numpy as np
import scipy.sparse as sp

from ..shells import Newmark, ShellLoad, ShellState, ShellStructure

BodyForceAt = Callable[[float], np.ndarray]  # t -> (g_r, g_z), m/s^2


def newmark_kinematics(u_new, u, v, a, dt: float, beta: float = 0.25, gamma: float = 0.5):
    """Eq. (18): v^{n+1}, a^{n+1} from u^{n+1} (Eq. (18b) solved for a^{n+1})."""
    a_new = (u_new - u - dt * v) / (beta * dt**2) - (0.5 / beta - 1.0) * a
    return v + dt * ((1.0 - gamma) * a + gamma * a_new), a_new


class ShellPartner:
    """The tank shell: `tankfsi.shells` Newmark-Newton with the fuel pressure added by the
    coupling scheme."""

    def __init__(self, structure: ShellStructure, integrator: Newmark, body_force: BodyForceAt):
        self.structure, self.integrator, self.body_force = structure, integrator, body_force
        self.dofs = structure.dofs
        self.state = integrator.initial_state(self._load(0.0))
        self.n_equations = self.dofs.n_equations

    def _load(self, t: float) -> ShellLoad:
        g = self.body_force(t)
        return ShellLoad(body_force=(float(g[0]), float(g[1])))

    def begin_step(self, t: float, dt: float) -> None:
        self.integrator.dt = dt
        self._load_new = self._load(t + dt)

    def start_residual(self) -> np.ndarray:
        """Eq. (17) at t^n without the fuel pressure: M a^n + C v^n + f_int(u^n) - f^n."""
        M, f = self.inertia_problem()
        return M @ self.dofs.restrict(self.state.a) - f

    def start(self) -> np.ndarray:
        """Predictor of u^{n+1}: constant acceleration over the step."""
        s, dt = self.state, self.integrator.dt
        return self.dofs.restrict(s.u + dt * s.v + 0.5 * dt**2 * s.a)

    def velocity(self) -> np.ndarray:
        return self.dofs.restrict(self.state.v)

    def velocity_affine(self) -> tuple[np.ndarray, float]:
        it = self.integrator
        v0, _ = it.kinematics(np.zeros_like(self.state.u), self.state)
        return self.dofs.restrict(v0), it.gamma / (it.beta * it.dt)

    def residual(self, x: np.ndarray) -> tuple[np.ndarray, sp.csr_matrix]:
        r, K, _ = self.integrator.residual_and_tangent(self.dofs.expand(x), self.state,
                                                       self._load_new)
        return r, K

    def inertia_problem(self) -> tuple[sp.csr_matrix, np.ndarray]:
        """M and f - f_int(u) - C v at the current state (Eq. (17) solved for a)."""
        it, s = self.integrator, self.state
        f = self.dofs.restrict(self._load(s.t).force(self.structure, s.u))
        return it.mass, f - self.structure.internal_force(s.u) - it.damping @ self.velocity()

    def set_acceleration(self, a: np.ndarray) -> None:
        self.state = replace(self.state, a=self.dofs.expand(a))

    def commit(self, x: np.ndarray) -> None:
        u = self.dofs.expand(x)
        v, a = self.integrator.kinematics(u, self.state)
        self.state = ShellState(self.state.t + self.integrator.dt, u, v, a)

    def energy(self) -> dict[str, float]:
        v = self.dofs.restrict(self.state.v)
        return {"kinetic": 0.5 * float(v @ (self.integrator.mass @ v)),
                "strain": self.structure.strain_energy(self.state.u)}

    def snapshot(self) -> dict[str, np.ndarray]:
        s = self.state
        return {"t": s.t, "u": s.u, "v": s.v, "a": s.a}

    def restore(self, data: dict) -> None:
        self.state = ShellState(float(data["t"]), data["u"], data["v"], data["a"])


@dataclass
class PistonState:
    t: float
    u: np.ndarray  # (1,) axial displacement of the disc, m (positive up)
    v: np.ndarray
    a: np.ndarray


class PistonPartner:
    """Rigid bottom disc of mass m on a spring k (elastic-piston verification, issue 5):
    m u'' + k u = m g_z(t) + F_pressure, the fuel column above it."""

    n_equations = 1

    def __init__(self, mass: float, stiffness: float, body_force: BodyForceAt):
        self.m, self.k, self.body_force = mass, stiffness, body_force
        g0 = body_force(0.0)[1]
        self.state = PistonState(0.0, np.zeros(1), np.zeros(1), np.array([g0]))
        self.beta, self.gamma = 0.25, 0.5

    def begin_step(self, t: float, dt: float) -> None:
        self.dt, self._g_new = dt, self.body_force(t + dt)[1]

    def start_residual(self) -> np.ndarray:
        M, f = self.inertia_problem()
        return M @ self.state.a - f

    def start(self) -> np.ndarray:
        s, dt = self.state, self.dt
        return s.u + dt * s.v + 0.5 * dt**2 * s.a

    def velocity(self) -> np.ndarray:
        return self.state.v.copy()

    def velocity_affine(self) -> tuple[np.ndarray, float]:
        s = self.state
        v0, _ = newmark_kinematics(np.zeros(1), s.u, s.v, s.a, self.dt, self.beta, self.gamma)
        return v0, self.gamma / (self.beta * self.dt)

    def residual(self, x: np.ndarray) -> tuple[np.ndarray, sp.csr_matrix]:
        s = self.state
        _, a = newmark_kinematics(x, s.u, s.v, s.a, self.dt, self.beta, self.gamma)
        r = self.m * a + self.k * x - self.m * self._g_new
        return r, sp.csr_matrix([[self.m / (self.beta * self.dt**2) + self.k]])

    def inertia_problem(self) -> tuple[sp.csr_matrix, np.ndarray]:
        s = self.state
        return sp.csr_matrix([[self.m]]), self.m * self.body_force(s.t)[1:2] - self.k * s.u

    def set_acceleration(self, a: np.ndarray) -> None:
        self.state = replace(self.state, a=np.asarray(a, float).copy())

    def commit(self, x: np.ndarray) -> None:
        s = self.state
        v, a = newmark_kinematics(x, s.u, s.v, s.a, self.dt, self.beta, self.gamma)
        self.state = PistonState(s.t + self.dt, x.copy(), v, a)

    def energy(self) -> dict[str, float]:
        s = self.state
        return {"kinetic": 0.5 * self.m * float(s.v[0] ** 2),
                "strain": 0.5 * self.k * float(s.u[0] ** 2)}

    def snapshot(self) -> dict[str, np.ndarray]:
        s = self.state
        return {"t": s.t, "u": s.u, "v": s.v, "a": s.a}

    def restore(self, data: dict) -> None:
        self.state = PistonState(float(data["t"]), data["u"], data["v"], data["a"])
