"""The structure partner of the coupled step: any `Structure` (the tank shells, the elastic
piston) integrated by the shared Newmark average acceleration (Eqs. (17)-(19), beta = 1/4,
gamma = 1/2) with u^{n+1} (free equations) as the unknown x of the step. It offers what the
coupling schemes need (`tankfsi.coupling.protocols.StructurePartner`):

- `begin_step(t, dt)`: fixes the step and the body load at t^{n+1};
- `residual(x)`: the Newmark residual of Eq. (17) *without* the fuel pressure, and its
  effective tangent dr/dx = M/(beta dt^2) + C gamma/(beta dt) + K_T(x); `force_residual(x)`
  the residual alone and `tangent(x)` the tangent alone (the semi-implicit Newton assembles the
  tangent only when it refreshes its factorization, D87);
- `start()`: the predictor of u^{n+1}, constant acceleration at the last step's mean
  acceleration (v^n - v^{n-1})/dt (D135);
- `velocity_affine()`: v^{n+1} = v0 + c x (Eq. (18a) with (18b) solved for a^{n+1});
- `start_residual()`: the same residual at t^n (for the midpoint form of the semi-implicit
  scheme);
- `commit(x)`: the new state; `energy()`: kinetic and strain energy.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Callable

import numpy as np
import scipy.sparse as sp

from ..shells import Newmark, ShellLoad, ShellState
from .protocols import Structure

BodyForceAt = Callable[[float], np.ndarray]  # t -> g in the space's co-ordinates, m/s^2


class StructurePartner:
    """A structure and its Newmark integrator, with the fuel pressure added by the coupling
    scheme; the body force of the frame load acts on the structure's mass."""

    def __init__(self, structure: Structure, integrator: Newmark, body_force: BodyForceAt):
        self.structure, self.integrator, self.body_force = structure, integrator, body_force
        self.dofs = structure.dofs
        self.state = integrator.initial_state(self._load(0.0))
        self.mean_acceleration = self.state.a  # (v^n - v^{n-1})/dt of the last step (D135)
        self.n_equations = self.dofs.n_equations
        self.dt = 0.0

    def _load(self, t: float) -> ShellLoad:
        return ShellLoad(body_force=tuple(float(c) for c in self.body_force(t)))

    def begin_step(self, t: float, dt: float) -> None:
        self.dt, self._load_new = dt, self._load(t + dt)
        # the body load at t^{n+1} on the free equations (it does not depend on u)
        self._force_new = self.dofs.restrict(self._load_new.force(self.structure,
                                                                  self.state.u))
        self._free_state = self.state.restricted(self.dofs)  # u^n, v^n, a^n on the equations

    def start_residual(self) -> np.ndarray:
        """Eq. (17) at t^n without the fuel pressure: M a^n + C v^n + f_int(u^n) - f^n."""
        M, f = self.inertia_problem()
        return M @ self.dofs.restrict(self.state.a) - f

    def start(self) -> np.ndarray:
        """Predictor of u^{n+1}: constant acceleration over the step, the last step's mean
        acceleration (v^n - v^{n-1})/dt rather than a^n. The midpoint form of the
        semi-implicit scheme (D41) leaves a^n free up to an alternating part (-1)^n e (it
        cancels from u, v and the residual), which grows where the structure rings at the
        step's Nyquist frequency (the baffle's hole edge: 2e6 rad/s^2 after 350 steps) and
        would put a constant-acceleration predictor 5 step increments off (D135)."""
        s, dt = self.state, self.dt
        return self.dofs.restrict(s.u + dt * s.v + 0.5 * dt**2 * self.mean_acceleration)

    def velocity(self) -> np.ndarray:
        return self.dofs.restrict(self.state.v)

    def velocity_affine(self) -> tuple[np.ndarray, float]:
        it = self.integrator
        v0, _ = it.kinematics(np.zeros_like(self.state.u), self.state, self.dt)
        return self.dofs.restrict(v0), it.velocity_coefficient(self.dt)

    def residual(self, x: np.ndarray) -> tuple[np.ndarray, sp.csr_matrix]:
        r, K, _ = self.integrator.residual_and_tangent(self.dofs.expand(x), self.state,
                                                       self._load_new, self.dt)
        return r, K

    def force_residual(self, x: np.ndarray) -> np.ndarray:
        """The residual of `residual` without its tangent."""
        return self.integrator.residual(x, self._free_state, self._force_new, self.dt)

    def tangent(self, x: np.ndarray) -> sp.csr_matrix:
        """The effective tangent of `residual` alone."""
        return self.integrator.effective_tangent(self.dofs.expand(x), self._load_new, self.dt)

    def inertia_problem(self) -> tuple[sp.csr_matrix, np.ndarray]:
        """M and f - f_int(u) - C v at the current state (Eq. (17) solved for a)."""
        it, s = self.integrator, self.state
        f = self.dofs.restrict(self._load(s.t).force(self.structure, s.u))
        return it.mass, f - self.structure.internal_force(s.u) - it.damping @ self.velocity()

    def set_acceleration(self, a: np.ndarray) -> None:
        self.state = replace(self.state, a=self.dofs.expand(a))
        self.mean_acceleration = self.state.a

    def commit(self, x: np.ndarray) -> None:
        u = self.dofs.expand(x)
        v, a = self.integrator.kinematics(u, self.state, self.dt)
        self.mean_acceleration = (v - self.state.v) / self.dt
        self.state = ShellState(self.state.t + self.dt, u, v, a)

    def energy(self) -> dict[str, float]:
        v = self.dofs.restrict(self.state.v)
        return {"kinetic": 0.5 * float(v @ (self.integrator.mass @ v)),
                "strain": self.structure.strain_energy(self.state.u)}

    def snapshot(self) -> dict[str, np.ndarray]:
        s = self.state
        return {"t": s.t, "u": s.u, "v": s.v, "a": s.a, "a_mean": self.mean_acceleration}

    def restore(self, data: dict) -> None:
        self.state = ShellState(float(data["t"]), data["u"], data["v"], data["a"])
        # checkpoints written before D135 have no mean acceleration: a^n instead
        self.mean_acceleration = data.get("a_mean", data["a"])
