"""The optimisation spec (TOML; SI units; paths relative to the spec file). See docs/optimize.md.

    base = "../cases/paper/one_baffle.toml"
    analysis = "run"
    [set]                                   # fixed overrides of every evaluation
    "numerics.end_time" = 0.03
    [objective]
    metric = "bottom_centre.max_effective_stress_Pa"   # a summary metric, flattened name
    sense = "min"                                      # or "max"
    [design]
    counts = [1, 2]                         # baffle counts considered
    layout = "uniform_below_top"            # or "free"
    height = [0.3, 0.8]                     # m: top-baffle (or every baffle's) height bounds
    hole_diameter = [0.1, 0.3]              # m: bounds of D_B (common to all baffles)
    grid_points = 3                         # coarse grid per variable
    [search]
    refine_rounds = 3
    min_step = 0.05                         # stop below this step (fraction of each range)
    surrogate = true
    [constraints]
    baffle_stress_safety_factor = 1.5       # max baffle stress <= yield_strength / factor
    baffle_mass_budget_kg = 2.0             # sum of rho_S t_B pi (R^2 - (D_B/2)^2)
    [[constraints.limits]]
    metric = "bottom_centre.max_displacement_m"
    max = 0.008
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from ..case import CaseError


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Objective(Strict):
    metric: str = Field(description="summary metric to optimise, e.g. "
                        "'bottom_centre.max_effective_stress_Pa'")
    sense: Literal["min", "max"] = "min"


Bounds = tuple[float, float]


class DesignSpace(Strict):
    counts: list[int] = Field(min_length=1, description="baffle counts considered")
    layout: Literal["uniform_below_top", "free"] = Field(
        "uniform_below_top", description="'uniform_below_top': variables top height and D_B, "
        "the other baffles at j/n of the top height; 'free': one height per baffle and D_B")
    height: Bounds = Field(description="bounds of the (top) baffle height, m")
    hole_diameter: Bounds = Field(description="bounds of D_B, m")
    grid_points: int = Field(3, ge=2, le=9, description="coarse-grid points per variable")

    @model_validator(mode="after")
    def _check(self):
        for name in ("height", "hole_diameter"):
            low, high = getattr(self, name)
            if not 0 < low <= high:
                raise ValueError(f"design.{name} = [{low}, {high}] must satisfy 0 < low <= high")
        if any(n < 0 for n in self.counts):
            raise ValueError("design.counts must be >= 0")
        return self


class Search(Strict):
    refine_rounds: int = Field(3, ge=0, le=50, description="local refinement rounds")
    min_step: float = Field(0.05, gt=0, le=1, description="smallest poll step (fraction)")
    surrogate: bool = Field(True, description="add the RBF-surrogate optimum to every round")


class Limit(Strict):
    metric: str
    max: float | None = None
    min: float | None = None

    @model_validator(mode="after")
    def _check(self):
        if self.max is None and self.min is None:
            raise ValueError(f"constraints.limits for {self.metric!r} needs max or min")
        return self


class Constraints(Strict):
    baffle_stress_safety_factor: float | None = Field(
        None, gt=0, description="max baffle effective stress <= yield_strength / factor")
    baffle_mass_budget_kg: float | None = Field(None, gt=0, description="total baffle mass, kg")
    limits: list[Limit] = []


class OptimizeSpec(Strict):
    base: Path
    analysis: str = "run"
    set: dict = {}
    objective: Objective
    design: DesignSpace
    search: Search = Search()
    constraints: Constraints = Constraints()


def read_optimize_spec(path: Path) -> tuple[OptimizeSpec, Path]:
    """The spec and the absolute base-case path; CaseError with every problem otherwise."""
    path = Path(path)
    try:
        spec = OptimizeSpec.model_validate(tomllib.loads(path.read_text()))
    except FileNotFoundError:
        raise CaseError([("(file)", str(path), "no such optimisation spec")],
                        "optimisation spec") from None
    except tomllib.TOMLDecodeError as err:
        raise CaseError([("(syntax)", str(path), str(err))], f"optimisation spec {path}") from None
    except ValueError as err:  # pydantic ValidationError
        problems = [(".".join(str(p) for p in e["loc"]) or "(spec)", e.get("input", ""),
                     e["msg"]) for e in getattr(err, "errors", lambda: [])()] or \
            [("(spec)", str(path), str(err))]
        raise CaseError(problems, f"optimisation spec {path}") from None
    base = (path.parent / spec.base).resolve()
    if not base.is_file():
        raise CaseError([("base", str(spec.base), f"no such base case file ({base})")],
                        f"optimisation spec {path}")
    return spec, base
