"""`tankfsi optimize`: design mapping and baffle mass, the search on an analytic response with an
active stress constraint and a mass budget (in-process Dask workers), resume, clear errors for
bad specs, and the command end to end on short coupled runs."""

import math

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from tankfsi.analyses import register
from tankfsi.case import load_case
from tankfsi.cli import app
from tankfsi.optimize import OptimizeError, run_optimization
from tankfsi.optimize.design import Design, baffle_mass, design_at, grid_designs
from tankfsi.optimize.spec import DesignSpace

YIELD = 4.85e8


def _spec(tmp_path, cases_dir, analysis, design, extra=""):
    path = tmp_path / "optimize.toml"
    path.write_text(f'base = "{cases_dir / "quick.toml"}"\nanalysis = "{analysis}"\n'
                    '[objective]\nmetric = "bottom_centre.max_effective_stress_Pa"\n'
                    f"[design]\n{design}\n{extra}")
    return path


@register("test-bowl")
def _bowl(case, folder):
    """An analytic response: bottom stress least at top height 0.62 m, D_B = 0.12 m; baffle
    stress 0.3 m / D_B x 200 MPa (so D_B >= 0.1485 m for yield / 1.2)."""
    b = case.baffles
    top = max(b.heights) if b.count else 0.0
    d = b.hole_diameter if b.count else 0.0
    bottom = 1e8 * (1.5 if b.count == 0 else
                    1 + (top - 0.62) ** 2 + 4 * (d - 0.12) ** 2 + 0.05 * b.count)
    return {"bottom_centre": {"max_effective_stress_Pa": bottom},
            "baffles": {str(k): {"max_effective_stress_Pa": 2e8 * 0.3 / d}
                        for k in range(1, b.count + 1)}}


def test_designs_and_baffle_mass():
    space = DesignSpace(counts=[0, 2], height=(0.3, 0.8), hole_diameter=(0.1, 0.3))
    assert design_at(space, 2, np.array([1.0, 0.5])) == Design(2, (0.4, 0.8), 0.2)
    free = space.model_copy(update={"layout": "free"})
    assert design_at(free, 2, np.array([1.0, 0.0, 0.0])) == Design(2, (0.3, 0.8), 0.1)
    assert len(grid_designs(space)) == 1 + 9 and len(grid_designs(free)) == 1 + 27
    # one paper baffle (D_B = 0.2 m, t_B = 3 mm, aluminium): 2780 x 0.003 x pi (0.2^2 - 0.1^2)
    mass = baffle_mass(Design(1, (0.45,), 0.2), 0.2, 0.003, 2780.0)
    assert mass == pytest.approx(2780 * 0.003 * math.pi * 0.03) and mass == pytest.approx(0.786,
                                                                                      abs=1e-3)
    assert baffle_mass(Design(0, (), 0.0), 0.2, 0.003, 2780.0) == 0.0


def test_search_respects_stress_and_mass_constraints_and_resumes(tmp_path, cases_dir):
    spec = _spec(tmp_path, cases_dir, "test-bowl",
                 "counts = [0, 1, 2]\nheight = [0.3, 0.8]\nhole_diameter = [0.1, 0.3]\n"
                 "grid_points = 3",
                 "[search]\nrefine_rounds = 8\nmin_step = 0.02\n[constraints]\n"
                 "baffle_stress_safety_factor = 1.2\nbaffle_mass_budget_kg = 1.7\n")
    out = tmp_path / "out"
    summary = run_optimization(spec, out, workers=2, processes=False)
    best = summary["best"]
    allowable = YIELD / 1.2
    assert summary["allowable_baffle_stress_Pa"] == pytest.approx(allowable)
    assert best["count"] == 1
    assert best["heights_m"][0] == pytest.approx(0.62, abs=0.02)
    d_min = 2e8 * 0.3 / allowable  # the active stress constraint
    assert d_min <= best["hole_diameter_m"] <= d_min + 0.01
    assert best["max_baffle_stress_Pa"] <= allowable
    table = pd.read_csv(out / "designs.csv")
    over = table[table.status == "over mass budget"]
    assert len(over) > 0 and (over.baffle_mass_kg > 1.7).all() and (over.key.isna()).all()
    assert set(table.origin) >= {"grid", "poll", "surrogate"}
    assert not table[table.feasible].violation.any()
    assert (out / "optimize.png").stat().st_size > 1000
    text = (out / "best_case.toml").read_text()
    assert text.startswith("# Best design") and "hole_diameter" in text
    logs = list((out / "cases").glob("*/run.log"))
    # a rerun replays the same search from the finished cases: nothing runs twice
    again = run_optimization(spec, out, workers=2, processes=False)
    assert again["best"] == best
    assert all(log.read_text().count(": start") == 1 for log in logs)
    assert len(list((out / "cases").glob("*/run.log"))) == len(logs)


def test_unknown_objective_metric_is_named(tmp_path, cases_dir):
    spec = _spec(tmp_path, cases_dir, "test-bowl",
                 "counts = [1]\nheight = [0.3, 0.8]\nhole_diameter = [0.1, 0.3]\n"
                 "grid_points = 2")
    spec.write_text(spec.read_text().replace("bottom_centre.max_effective_stress_Pa",
                                             "bottom_centre.max_stress"))
    with pytest.raises(OptimizeError, match="max_stress.*available: .*max_effective_stress"):
        run_optimization(spec, tmp_path / "out", workers=1, processes=False)


@pytest.mark.parametrize("design, extra, message", [
    ("counts = [1]\nheight = [0.8, 0.3]\nhole_diameter = [0.1, 0.3]", "", "low <= high"),
    ("counts = []\nheight = [0.3, 0.8]\nhole_diameter = [0.1, 0.3]", "", "design.counts"),
    ("counts = [1]\nheight = [0.3, 0.8]", "", "hole_diameter"),
    ("counts = [1]\nheight = [0.3, 0.8]\nhole_diameter = [0.1, 0.3]\nspacing = 1", "",
     "spacing"),
    ("counts = [1]\nheight = [0.3, 0.8]\nhole_diameter = [0.1, 0.3]",
     '[[constraints.limits]]\nmetric = "x"\n', "needs max or min"),
])
def test_bad_specs_give_clear_errors(tmp_path, cases_dir, design, extra, message):
    spec = _spec(tmp_path, cases_dir, "run", design, extra)
    result = CliRunner().invoke(app, ["optimize", str(spec), "-o", str(tmp_path / "out")])
    assert result.exit_code == 2, result.output
    assert message in result.output


def test_missing_base_and_spec_files(tmp_path):
    result = CliRunner().invoke(app, ["optimize", str(tmp_path / "none.toml"), "-o",
                                      str(tmp_path / "o")])
    assert result.exit_code == 2 and "no such optimisation spec" in result.output
    spec = tmp_path / "s.toml"
    spec.write_text('base = "missing.toml"\n[objective]\nmetric = "a"\n[design]\ncounts = [0]\n'
                    "height = [0.3, 0.8]\nhole_diameter = [0.1, 0.3]\n")
    result = CliRunner().invoke(app, ["optimize", str(spec), "-o", str(tmp_path / "o")])
    assert result.exit_code == 2 and "no such base case file" in result.output


def test_optimize_cli_on_short_coupled_runs(tmp_path, cases_dir):
    """Minimise the bottom-centre displacement of 12 ms quick runs over one baffle's height and
    hole: a 2 x 2 grid and one compass round, every evaluation a real coupled run."""
    spec = _spec(tmp_path, cases_dir, "run",
                 "counts = [1]\nheight = [0.3, 0.7]\nhole_diameter = [0.1, 0.3]\n"
                 "grid_points = 2",
                 '[set]\n"numerics.end_time" = 0.012\n"output.snapshot_interval" = 0.0\n'
                 "[search]\nrefine_rounds = 1\nsurrogate = false\n[constraints]\n"
                 "baffle_stress_safety_factor = 1.5\n")
    spec.write_text(spec.read_text().replace("max_effective_stress_Pa", "max_displacement_m"))
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["optimize", str(spec), "-o", str(out), "--workers", "2",
                                      "-q"])
    assert result.exit_code == 0, result.output
    table = pd.read_csv(out / "designs.csv")
    assert len(table) >= 5 and set(table.status) == {"ok"}
    grid = table[table.origin == "grid"]
    feasible = table[table.feasible]
    best = load_case(out / "best_case.toml")  # a valid case file
    assert best.baffles.count == 1
    assert min(feasible.objective) == pytest.approx(
        pd.read_json(out / "optimize.json", typ="series")["best"]["objective"])
    assert min(feasible.objective) <= min(grid[grid.feasible].objective)
    assert 5e-3 < min(feasible.objective) < 9e-3  # the bottom-centre peak is ~7 mm


def test_shipped_example_spec_is_valid(cases_dir):
    from tankfsi.optimize import read_optimize_spec

    spec, base = read_optimize_spec(cases_dir / "optimize" / "bottom_stress.toml")
    assert base == (cases_dir / "paper" / "one_baffle.toml").resolve()
    assert spec.objective.metric == "bottom_centre.max_effective_stress_Pa"
    assert len(grid_designs(spec.design)) == 27
