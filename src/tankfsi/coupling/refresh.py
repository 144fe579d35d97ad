"""When the semi-implicit Newton refactorizes its block Jacobian: a cost-aware rule (D138; the
default of both models, in the axisymmetric one with Anderson mixing: D187, D188).

The LU of the block Jacobian is kept across steps (`coupling.schemes.SemiImplicit`); an old LU
costs iterations (the modified Newton contracts linearly, more slowly as the Jacobian drifts
with the shell tangent and the mesh), a new one costs a factorization, `cost` iterations' worth
(its time over that of one iteration: residual + block solve; a constant of the model, not a
clock, so that runs repeat exactly). Two tests:

- in a step: with the contraction rho = e_k / e_{k-1} of the kept LU, the iterations still
  needed are log(tol / e_k) / log(rho); refactor when they exceed `cost` + the iterations of a
  fresh LU, when they would overrun the iteration limit, or when rho >= `stall`;
- at the start of a step (optimal replacement, a renewal argument): a cycle of m steps since
  the last refactorization costs cost + sum_k x_k, x_k the step's extra iterations over the
  cycle's first step; its mean cost per step is lowest when the LU is replaced as soon as the
  last step's extra iterations reach that mean, x_m >= (cost + sum_k x_k) / m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

# the rule, a factorization's cost in iterations and the Anderson depth of the modified Newton
# (`coupling.schemes.Anderson`), by model. Axisymmetric (D187, D188): the fuel mesh moves with
# the flow (ALE step S1), so the pressure block H of the Jacobian drifts by ~0.4% a step in a
# baffle's jet and a one-step-old LU needs 8 iterations where a fresh one needs 3-4; D89's
# rules then refactored 493 times in the 604 steps of the one-baffle paper case. With Anderson
# mixing an LU of any age needs ~8 iterations, and the cost rule at 20 iterations per
# factorization refactors 80 times (one-baffle case: the coupled solve 0.58 of D89's CPU time,
# the no-baffle case 1.05-1.1). 3D: ~66 iterations in the minimum-degree order (D138: 4.9 s
# against 74 ms for a residual and a block solve, load ~10) and ~25-30 in METIS's nested-
# dissection order (D183: 0.69-0.93 s against 25-35 ms, paper resolution, no-baffle tank,
# 2-core Xeon VM at load 3.4); no Anderson mixing there (not measured in 3D)
REFRESH_RULES = {"axisymmetric": ("cost", 20.0, 3), "3d": ("cost", 30.0, 0)}


@dataclass
class CostRefresh:
    cost: float  # a factorization in iterations
    max_iterations: int = 25
    stall: float = 0.9  # refactor when an iteration contracts the error less than this

    def __post_init__(self):
        self.reset()

    def reset(self) -> None:
        self.steps, self.extra, self.fresh, self.last_extra = 0, 0.0, None, 0.0

    def at_start(self) -> bool:
        """Refactor before the first iteration of this step?"""
        return self.steps > 0 and self.last_extra > 0 and \
            self.last_extra * self.steps >= self.cost + self.extra

    def in_step(self, done: int, error: float, last: float, tolerance: float) -> bool:
        """Refactor now, after `done` iterations of this step with the kept LU, at error e_k
        (e_{k-1} = last)?"""
        rho = error / last
        if rho >= self.stall:
            return True
        needed = math.log(tolerance / error) / math.log(rho)
        return needed > self.cost + (self.fresh or 2) or done + needed > self.max_iterations - 1

    def refreshed(self) -> None:
        """A new LU: a new cycle."""
        self.steps, self.extra, self.fresh, self.last_extra = 0, 0.0, None, 0.0

    def end_step(self, iterations: int) -> None:
        """The step needed `iterations` with the current LU (since its factorization if that
        was in this step)."""
        if self.fresh is None:
            self.fresh = iterations
        self.steps += 1
        self.last_extra = max(iterations - self.fresh, 0)
        self.extra += self.last_extra
