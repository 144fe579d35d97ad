"""Coupling schemes, registered by name (`numerics.coupling`). Both take the fuel's prediction
of the step (v*, ALE mesh, operators: `FuelSolver.predict`) and return the pressure p^{n+1/2}
and the structure's u^{n+1}; the fuel velocity update follows (Eq. (31)).

- staggered (the paper's Figure 3): the structure step is loaded by the lagged pressure
  (Eq. (20): f^{n+1} = f^n + int Phi^T (p^n - p^{n-1}) ds, i.e. by the last pressure computed),
  then the pressure Poisson equation gets the structure acceleration as its Neumann data
  (Eq. (28b)). Explicit in the added mass: unstable when the fuel's added mass exceeds the
  structure's mass (Causin, Gerbeau & Nobile 2005), whatever the time step.
- semi-implicit (default): the pressure equation (30) and the structure's Newmark equation (19)
  are solved together in every step (Fernandez, Gerbeau & Grandmont 2007); convection,
  viscosity and the ALE geometry stay explicit. With x = u^{n+1} and v^{n+1} = v0 + c x,

      R_f = H p - b + B T (v0 + c x - v^n) / dt = 0          (Eq. (30), Theta = -B a_wall)
      R_s = (r(x) + r^n)/2 - (B T)^T p = 0                    (Eq. (17) at t^{n+1/2})

  solved by Newton on (p, x); the LU of the block Jacobian (`coupling.linear`, D86) is kept
  across steps (the Jacobian changes with the mesh, dt and the shell tangent) and refactored
  by the cost-aware rule of `coupling.refresh` (D138, D183, D188; `refresh = 'd89'`: when
  convergence slows or at the start of a step after one that exhausted it, D89); between
  refreshes the modified Newton is Anderson-mixed (`Anderson`, D187; axisymmetric model);
  the predictor is the last step's mean acceleration (D135), and the Newton stops at the
  residual's round-off floor (D136); the residuals between refreshes assemble the shell
  forces without the tangent (D87).
  The structure equation is taken at mid-step, the mean of Eq. (17) at t^n and t^{n+1}
  (decision D41): the fuel pressure p^{n+1/2} balances the mean wall acceleration
  (v^{n+1} - v^n)/dt of Eq. (28b), so loading the t^{n+1} equation with it would give the
  added mass a first-order, dissipative time lag (measured: log decrement 0.04 at dt = 1e-4 s
  on the elastic piston, halving with dt); the mean form is the trapezoidal rule of the whole
  coupled system, which conserves the energy of a linear one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..fuel import FuelSolver, Prediction
from ..shells import ConvergenceError, NewtonOptions
from ..shells.newton import newton
from ..registry import registrar
from .interface import WettedInterface
from .linear import coupled_factorization
from .refresh import CostRefresh

SCHEMES: dict[str, type] = {}


scheme = registrar(SCHEMES, name_attribute="name")


class CouplingDiverged(RuntimeError):
    pass


@dataclass
class CoupledSolution:
    p: np.ndarray  # p^{n+1/2} at every fuel node, Pa
    x: np.ndarray  # u^{n+1} on the structure's free equations
    iterations: int
    factorizations: int


@dataclass(frozen=True)
class CouplingOptions:
    compressibility: float = 0.0  # 1/kappa of a weakly compressible fuel, 1/Pa (0: incompressible)
    tolerance: float = 1e-8
    max_iterations: int = 25
    refresh_after: int = 8  # iterations with an old LU before it is refreshed
    refresh_steps: int = 10  # steps that refresh at their start once an LU did not last (D89)
    round_off_floor: float = 1e-6  # accepted error where a fresh LU cannot reduce it (D136)
    slow_contraction: float = 0.7  # refresh the LU when an iteration reduces the error less
    # (an LU of the block Jacobian costs more than ~10 iterations with an old one: measured
    # on the no-baffle case, 200 steps: 3.95 s CPU reusing, 4.95 s refreshing after 4)
    refresh: str = "d89"  # when to refactor: 'd89' (the rules above) or 'cost' (D138)
    factorization_cost: float = 13.0  # a factorization in iterations, for 'cost' (D138)
    linear_solver: str = "block-lu"  # `coupling.linear.COUPLED_SOLVERS` (D92)
    pressure_method: str = "lu-cg"  # `fuel.pressure.PRECONDITIONERS`, for the Schur path
    ordering: str = "mmd"  # `sparse_lu.ORDERINGS`: fill-reducing ordering of the LUs (D183)
    acceleration: int = 0  # Anderson depth of the modified Newton (0: plain)


class _Scheme:
    def __init__(self, fuel: FuelSolver, partner, interface: WettedInterface,
                 options: CouplingOptions = CouplingOptions()):
        self.fuel, self.partner, self.interface, self.options = fuel, partner, interface, options

    def reset(self) -> None:
        """Drop cached factorizations (checkpoints: restart == continuous run)."""

    def wall_terms(self, pred: Prediction):
        """B T (fuel pressure nodes x structure equations) and the fuel rhs without Theta."""
        BT = self.interface.coupling_operator(self.fuel.wall_normal_matrix(pred))
        zero = np.zeros_like(pred.mesh.points)
        return BT, self.fuel.pressure_rhs(pred, zero)


class Anderson:
    """Anderson mixing of the modified Newton in residual space (D187): before the step
    z <- z - J_0^-1 R(z) with the kept LU J_0, the iterate and its residual are replaced by
    z - sum_j g_j (z - z_j), R - sum_j g_j (R - R_j) over the last `depth` iterates, with the
    g_j that minimise the weighted residual |W (R - sum_j g_j (R - R_j))| (the test's scaling),
    i.e. a GMRES-like correction of the kept LU's error, exact for a linear residual. The
    combination's residual is only used for the step; the next iterate's residual is evaluated
    as before, so the convergence test and the solution are those of the Newton. The weighted
    residuals' Gram matrix is kept, so that a mix costs ~3 depth vector operations and a
    depth x depth solve (numpy's least squares on the differences cost ~0.5 ms on the paper
    meshes, about a block solve), regularised by 1e-10 of its trace."""

    def __init__(self, depth: int, weight: np.ndarray, size: int):
        self.depth, self.square_weight = depth, weight**2
        self.Z, self.R = np.empty((depth, size)), np.empty((depth, size))
        self.gram = np.empty((depth, depth))  # W R_i . W R_j of the stored slots
        self.stored = 0  # iterates seen; slot of iterate k: k % depth

    def mix(self, z: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if not self.depth:
            return z, r
        m = min(self.stored, self.depth)
        weighted = self.square_weight * r
        dots, square = self.R[:m] @ weighted, float(r @ weighted)
        mixed_z, mixed_r = z, r
        if m:
            G = square - dots[:, None] - dots[None, :] + self.gram[:m, :m]
            G[np.diag_indices(m)] += 1e-10 * np.trace(G) + 1e-300  # nearly parallel differences
            g = np.linalg.solve(G, square - dots)
            keep = 1.0 - g.sum()
            mixed_z, mixed_r = keep * z + g @ self.Z[:m], keep * r + g @ self.R[:m]
        slot = self.stored % self.depth  # the oldest when the buffers are full
        self.Z[slot], self.R[slot] = z, r
        self.gram[slot, :m] = self.gram[:m, slot] = dots
        self.gram[slot, slot] = square
        self.stored += 1
        return mixed_z, mixed_r


def consistent_initial_state(fuel: FuelSolver, partner, interface: WettedInterface,
                             pred: Prediction, compressible: bool = False,
                             options: CouplingOptions = CouplingOptions()) -> np.ndarray:
    """Pressure p^0 and structure acceleration a^0 in equilibrium at t = 0 (the fuel at rest,
    the load just applied): the added-mass problem

        H p + B T a = b            (Eq. (30) with v = 0 and Theta = -B T a)
        M a - (B T)^T p = f - f_int

    Starting Newmark (Eqs. (17)-(19)) from this a^0 avoids the undamped +-a oscillation that an
    inconsistent initial acceleration leaves in the average-acceleration rule. Returns p^0 and
    sets the partner's a^0."""
    free = fuel.pressure_solver.free
    H = fuel.pressure_solver.H
    BT = interface.coupling_operator(fuel.wall_normal_matrix(pred))
    b = fuel.pressure_rhs(pred, np.zeros_like(pred.mesh.points))
    M, f = partner.inertia_problem()
    p = pred.p_dirichlet.copy()
    if compressible:  # the pressure starts from zero: a compressible fuel needs time to load
        partner.set_acceleration(spla.spsolve(M.tocsc(), f + BT.T @ p).reshape(-1))
        return p
    rhs_f = (b - H @ p)[free]
    rhs_s = f + BT.T @ p
    solver = coupled_factorization(options.linear_solver, H, BT, free, 1.0, M,
                                   options.pressure_method, options.ordering)
    y = solver.solve(np.concatenate([rhs_f, rhs_s]))
    p[free] = y[: len(free)]
    partner.set_acceleration(y[len(free):])
    return p


@scheme("staggered")
class Staggered(_Scheme):
    """The paper's explicit sequence (Figure 3)."""

    def solve(self, pred: Prediction) -> CoupledSolution:
        BT, _ = self.wall_terms(pred)
        load = BT.T @ self.fuel.state.p  # lagged pressure, Eq. (20)
        x, iterations = structure_newton(self.partner, load, self.options)
        v0, c = self.partner.velocity_affine()
        a_wall = self.interface.wall_velocity((v0 + c * x - self.partner.velocity()) / pred.dt)
        p, _ = self.fuel.solve_pressure(pred, a_wall)  # Eq. (30) with Neumann data (28b)
        return CoupledSolution(p, x, iterations, 0)


def structure_newton(partner, load: np.ndarray, options: CouplingOptions):
    """The structure's Newmark step under a fixed fuel load, by the shells' Newton (residual
    and increment tolerances); a failure to converge means the explicit coupling diverged."""
    def system(x):
        r, K = partner.residual(x)
        return r - load, K

    M, _ = partner.inertia_problem()
    inertia = M @ partner.dofs.restrict(partner.state.a)  # the scale Newmark.step uses too
    reference = max(np.linalg.norm(load), np.linalg.norm(inertia))
    newton_options = NewtonOptions(options.tolerance, options.tolerance, options.max_iterations)
    try:
        x, report = newton(system, partner.start(), reference, newton_options,
                           "structure Newton of the staggered step")
    except ConvergenceError as err:
        raise CouplingDiverged(str(err)) from None
    return x, report.iterations


@scheme("semi-implicit")
class SemiImplicit(_Scheme):
    """Pressure and structure together, Newton on (p, x) with a reused block LU."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.factorizations = 0
        # (step, iteration, cause) of every factorization: `benchmarks/bench_coupled.py --causes`
        self.refresh_log: list[tuple[int, int, str]] = []
        self._steps = 0  # steps solved by this scheme
        self.reset()

    def reset(self) -> None:
        self._lu, self._last_stale = None, 0
        self._lu_age = 0  # steps begun with the kept LU
        self._every_step = 0  # steps left that refresh the LU at their start (D89)
        opt = self.options
        self._rule = CostRefresh(opt.factorization_cost, opt.max_iterations) \
            if opt.refresh == "cost" else None

    def solve(self, pred: Prediction) -> CoupledSolution:
        fuel, partner, opt = self.fuel, self.partner, self.options
        free = fuel.pressure_solver.free
        H = fuel.pressure_solver.H
        BT, b = self.wall_terms(pred)
        BT_T = BT.T.tocsr()  # once per step, not per residual
        v0, c = partner.velocity_affine()
        v_n, dt = partner.velocity(), pred.dt
        p = pred.p_dirichlet.copy()
        p[free] = fuel.state.p[free]
        x = partner.start()
        r_start = partner.start_residual()
        mass = self._pressure_mass(pred)
        p_old = fuel.state.p

        compressible = bool(mass.any())

        def residuals(p, x):  # no tangent: it is assembled only for a new factorization (D87)
            R_f = H @ p - b + BT @ ((v0 + c * x - v_n) / dt)
            if compressible:
                R_f += mass * (p - p_old)
            return R_f[free], 0.5 * (partner.force_residual(x) + r_start) - BT_T @ p

        R_f, R_s = residuals(p, x)
        ref_f = max(np.linalg.norm(b[free]), np.linalg.norm(R_f), 1e-300)
        ref_s = max(np.linalg.norm(R_s), np.linalg.norm(BT_T @ p), 1e-300)
        # refresh before the first iteration rather than after `refresh_after` of them when the
        # last step needed as many iterations with its LU as the in-step rule allows, or while
        # LUs do not last a step (D89)
        rule = self._rule  # D138, else the rules of D89
        if rule is None:
            start_refresh = self._last_stale >= opt.refresh_after or self._every_step > 0
            start_cause = "start: LUs exhausted lately" if self._every_step > 0 else \
                "start: last step's limit"
            self._every_step = max(self._every_step - 1, 0)
        else:
            start_refresh = rule.at_start()
            start_cause = "start: cost"
        stale = opt.refresh_after if start_refresh and rule is None else 0
        if self._lu is None:
            start_cause = "no LU"
        self._lu_age += 1
        self._steps += 1
        last, fresh = math.inf, False
        nf = len(free)
        weight = np.concatenate([np.full(nf, 1.0 / ref_f), np.full(len(x), 1.0 / ref_s)])
        mixer = Anderson(opt.acceleration, weight, len(weight))
        for it in range(1, opt.max_iterations + 1):
            error = max(np.linalg.norm(R_f) / ref_f, np.linalg.norm(R_s) / ref_s)
            if not np.isfinite(error):
                raise CouplingDiverged("non-finite residual in the coupled pressure-structure "
                                       "solve")
            slow = error > opt.slow_contraction * last
            if error <= opt.tolerance or (fresh and slow and error <= opt.round_off_floor):
                # the second test: an iteration with the Jacobian of its own iterate did not
                # reduce the residual, i.e. it is at its round-off floor (D136)
                self._last_stale = stale
                if rule is not None:
                    rule.end_step(stale)
                return CoupledSolution(p, x, it - 1, self.factorizations)
            fresh = False
            if rule is not None:
                refresh = self._lu is None or (it == 1 and start_refresh) or (
                    it > 1 and rule.in_step(stale, error, last, opt.tolerance))
            else:
                refresh = self._lu is None or stale >= opt.refresh_after or slow
            if refresh:
                self.refresh_log.append((self._steps, it, start_cause if it == 1 else
                                         self._in_step_cause(stale)))
                if self._lu is not None and it > 1 and self._lu_age <= 2:
                    # an LU from the last step is exhausted in this one: the Jacobian changes
                    # faster than an LU pays; refresh at the start of the next steps
                    self._every_step = opt.refresh_steps
                A = H + sp.diags(mass) if compressible else H
                self._factor(A, BT, 0.5 * partner.tangent(x), free, c / dt)
                self._lu_age, stale, fresh = 1, 0, True
                if rule is not None:
                    rule.refreshed()
            z, r = mixer.mix(np.concatenate([p[free], x]), np.concatenate([R_f, R_s]))
            z = z + self._lu.solve(-r)
            p[free] = z[:nf]
            x = z[nf:]
            stale, last = stale + 1, error
            R_f, R_s = residuals(p, x)
        raise CouplingDiverged(f"the coupled pressure-structure Newton did not converge in "
                               f"{opt.max_iterations} iterations (residual {error:.3g})")

    def _in_step_cause(self, stale: int) -> str:
        """Why the LU is refactored after `stale` iterations with it in this step."""
        if self._lu is None:
            return "no LU"
        if self._rule is not None:
            return "in step: cost"
        return "in step: iteration limit" if stale >= self.options.refresh_after else \
            "in step: slow contraction"

    def _pressure_mass(self, pred: Prediction) -> np.ndarray:
        """Weakly compressible fuel: continuity div v^{n+1} = -(p^{n+1/2} - p^{n-1/2})/(kappa dt)
        adds F (p - p_old)/(kappa dt^2) to Eq. (30) (F: lumped nodal volumes, 2 pi r dA).
        Zero for the incompressible fuel of the paper."""
        return pred.F * (self.options.compressibility / pred.dt**2)

    def _factor(self, H, BT, K, free, coefficient) -> None:
        """The kept solver of the block Jacobian (`coupling.linear`)."""
        opt = self.options
        self._lu = coupled_factorization(opt.linear_solver, H, BT, free, coefficient, K,
                                         opt.pressure_method, opt.ordering)
        self.factorizations += 1
