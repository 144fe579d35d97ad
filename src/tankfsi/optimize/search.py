"""The search: a coarse grid over every baffle count, then rounds of local refinement around
the best feasible design (a batch compass poll, +-step along every variable, plus the optimum of
an RBF surrogate of the objective and constraints minimised with scipy.optimize), each round one
parallel batch of evaluations through `tankfsi.sweeps`. A round that improves moves the
incumbent; one that does not halves the step. Evaluations are cached by case key, so a rerun of
the same spec replays the same sequence without running anything twice (docs/optimize.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..case import case_from_dict, read_raw, set_fields
from ..sweeps import SweepSpec, evaluate_cases, expand, flatten
from .design import Design, baffle_mass, design_at, grid_designs, variable_names
from .spec import OptimizeSpec


class OptimizeError(RuntimeError):
    """The optimisation cannot go on (e.g. the objective metric does not exist)."""


@dataclass(eq=False)
class Evaluation:
    round: int
    origin: str  # "grid", "poll", "surrogate"
    count: int
    x: np.ndarray  # unit-cube coordinates
    design: Design
    mass_kg: float
    key: str = ""
    status: str = "pending"  # ok / failed / invalid / over mass budget
    error: str = ""
    metrics: dict = field(default_factory=dict)
    objective: float = math.nan
    violation: float = math.inf  # 0 when feasible; sum of relative constraint violations
    case_toml: str | None = None

    @property
    def feasible(self) -> bool:
        return self.status == "ok" and self.violation == 0.0


class Problem:
    """The spec resolved against its base case: designs -> evaluations."""

    def __init__(self, spec: OptimizeSpec, base_file, cases_dir, cluster: dict):
        self.spec, self.base_file, self.cases_dir, self.cluster = spec, base_file, cases_dir, \
            cluster
        raw = set_fields(read_raw(base_file), spec.set)
        base = case_from_dict(set_fields(raw, {"baffles.count": 0}), "optimisation base case")
        self.radius = 0.5 * base.tank.diameter
        self.thickness = base.baffles.thickness
        self.density = base.structure.density
        self.allowable = (base.structure.yield_strength /
                          spec.constraints.baffle_stress_safety_factor
                          if spec.constraints.baffle_stress_safety_factor else None)
        self.evaluations: list[Evaluation] = []

    # -- evaluation ----------------------------------------------------------------------------

    def new(self, round_: int, origin: str, count: int, x) -> Evaluation:
        design = design_at(self.spec.design, count, x)
        return Evaluation(round_, origin, count, np.asarray(x, float), design,
                          baffle_mass(design, self.radius, self.thickness, self.density))

    def evaluate(self, batch: list[Evaluation], on_done=None) -> list[Evaluation]:
        """Run a batch (skipping designs already evaluated); returns the new evaluations."""
        known = {e.design for e in self.evaluations}
        fresh, seen = [], set()
        for e in batch:
            if e.design not in known and e.design not in seen:
                seen.add(e.design)
                fresh.append(e)
        budget = self.spec.constraints.baffle_mass_budget_kg
        runnable = []
        for e in fresh:
            if budget is None or e.mass_kg <= budget:
                runnable.append(e)
            else:  # infeasible whatever the response: not run
                e.status, e.violation = "over mass budget", (e.mass_kg - budget) / budget
        sweep = SweepSpec(base=self.base_file, analysis=self.spec.analysis, set=self.spec.set,
                          cases=[e.design.overrides() for e in runnable])
        cases = expand(sweep, self.base_file) if runnable else []
        records = evaluate_cases(sweep, cases, self.cases_dir, on_done, **self.cluster)
        for e, case, record in zip(runnable, cases, records):
            e.key, e.case_toml = case.key, case.case_toml
            self._score(e, record)
        self.evaluations += fresh
        self._check_objective_exists()
        return fresh

    def _score(self, e: Evaluation, record: dict) -> None:
        e.status, e.error = record["status"], record.get("error", "")
        if e.status != "ok":
            return
        e.metrics = flatten(record.get("summary", {}), "")
        value = e.metrics.get(self.spec.objective.metric)
        e.objective = float(value) if isinstance(value, (int, float)) else math.nan
        e.violation = sum(self.violations(e).values())
        if not math.isfinite(e.objective):
            e.violation = math.inf

    def violations(self, e: Evaluation) -> dict[str, float]:
        """Relative violation of every constraint (0 = satisfied)."""
        out = {}
        budget = self.spec.constraints.baffle_mass_budget_kg
        if budget is not None:
            out["baffle_mass_kg"] = max(0.0, (e.mass_kg - budget) / budget)
        if self.allowable is not None and e.count > 0:
            out["baffle_stress_Pa"] = max(0.0, (self.max_baffle_stress(e) - self.allowable)
                                          / self.allowable)
        for limit in self.spec.constraints.limits:
            value = float(e.metrics.get(limit.metric, math.nan))
            if not math.isfinite(value):
                out[limit.metric] = math.inf
                continue
            if limit.max is not None:
                out[limit.metric] = max(0.0, (value - limit.max) / abs(limit.max or 1.0))
            if limit.min is not None:
                out[limit.metric] = out.get(limit.metric, 0.0) + max(
                    0.0, (limit.min - value) / abs(limit.min or 1.0))
        return out

    def max_baffle_stress(self, e: Evaluation) -> float:
        values = [v for k, v in e.metrics.items()
                  if k.startswith("baffles.") and k.endswith(".max_effective_stress_Pa")]
        return max(values) if values else math.nan

    def _check_objective_exists(self) -> None:
        ok = [e for e in self.evaluations if e.status == "ok"]
        if ok and not any(self.spec.objective.metric in e.metrics for e in ok):
            names = sorted(k for k, v in ok[0].metrics.items() if isinstance(v, (int, float)))
            raise OptimizeError(f"objective.metric {self.spec.objective.metric!r} is not a "
                                f"summary metric of analysis {self.spec.analysis!r}; "
                                f"available: {', '.join(names)}")
        for limit in self.spec.constraints.limits:
            if ok and not any(limit.metric in e.metrics for e in ok):
                raise OptimizeError(f"constraints.limits metric {limit.metric!r} is not a "
                                    f"summary metric of analysis {self.spec.analysis!r}")

    # -- ranking -------------------------------------------------------------------------------

    def signed(self, e: Evaluation) -> float:
        """The objective as a quantity to minimise."""
        return e.objective if self.spec.objective.sense == "min" else -e.objective

    def best(self, count: int | None = None) -> Evaluation | None:
        feasible = [e for e in self.evaluations if e.feasible and
                    (count is None or e.count == count)]
        return min(feasible, key=self.signed) if feasible else None


# ----------------------------------------------------------------------------------------------
# the search


def optimize(problem: Problem, on_done=None, log=lambda text: None) -> Evaluation | None:
    space, search = problem.spec.design, problem.spec.search
    problem.evaluate([problem.new(0, "grid", n, x) for n, x in grid_designs(space)], on_done)
    incumbent = problem.best()
    log(f"grid: {len(problem.evaluations)} designs, best {_text(incumbent)}")
    if incumbent is None or not variable_names(space, incumbent.count):
        return incumbent
    step = 0.5 / (space.grid_points - 1)
    for round_ in range(1, search.refine_rounds + 1):
        if step < search.min_step:
            break
        batch = poll(problem, incumbent, step, round_)
        if search.surrogate:
            batch += surrogate_proposal(problem, incumbent, round_)
        problem.evaluate(batch, on_done)
        best = problem.best()
        if best.origin != "poll" or best is incumbent:
            step *= 0.5  # the poll found nothing better: refine the mesh of the poll
        incumbent = best if best.count == incumbent.count else incumbent
        log(f"round {round_}: {len(batch)} proposed, best {_text(incumbent)}, step {step:.3g}")
    return problem.best()


def poll(problem: Problem, centre: Evaluation, step: float, round_: int) -> list[Evaluation]:
    """x +- step e_i, clipped to the unit cube."""
    out = []
    for i in range(len(centre.x)):
        for sign in (1.0, -1.0):
            x = centre.x.copy()
            x[i] = min(1.0, max(0.0, x[i] + sign * step))
            if not np.allclose(x, centre.x):
                out.append(problem.new(round_, "poll", centre.count, x))
    return out


def surrogate_proposal(problem: Problem, centre: Evaluation, round_: int) -> list[Evaluation]:
    """Minimise an RBF (thin-plate spline) model of the objective over the unit cube, subject
    to an RBF model of the constraint violation <= 0 (SLSQP from the incumbent)."""
    from scipy.interpolate import RBFInterpolator
    from scipy.optimize import minimize

    done = [e for e in problem.evaluations if e.count == centre.count and e.status == "ok"
            and math.isfinite(e.objective)]
    dims = len(centre.x)
    if len(done) < dims + 2:
        return []
    points = np.array([e.x for e in done])
    objective = RBFInterpolator(points, [problem.signed(e) for e in done], smoothing=1e-9)
    violation = RBFInterpolator(points, [min(e.violation, 10.0) for e in done], smoothing=1e-9)
    scale = np.ptp([problem.signed(e) for e in done]) or 1.0
    result = minimize(lambda x: float(objective(x[None])[0]) / scale, centre.x,
                      method="SLSQP", bounds=[(0.0, 1.0)] * dims,
                      constraints=[{"type": "ineq",
                                    "fun": lambda x: -float(violation(x[None])[0])}])
    return [problem.new(round_, "surrogate", centre.count, np.clip(result.x, 0.0, 1.0))]


def _text(e: Evaluation | None) -> str:
    return "none feasible" if e is None else f"{e.design.describe()}: {e.objective:.6g}"


__all__ = ["Evaluation", "OptimizeError", "Problem", "optimize"]
