"""Sweeps: grid expansion, a 6-case sweep on a 2-worker LocalCluster, resume after a kill
(no case lost or run twice), failing and invalid cases recorded while the others finish."""

import json
import os
import sys
import tomllib

import pandas as pd
import pytest
from typer.testing import CliRunner

from tankfsi.analyses import register
from tankfsi.cli import app
from tankfsi.sweeps import (BAFFLE_COST_EXPONENT, estimated_cost, expand, read_spec,
                            run_cases)


def _spec(tmp_path, cases_dir, analysis="mesh", extra=""):
    spec = tmp_path / "sweep.toml"
    spec.write_text(f'base = "{cases_dir / "quick.toml"}"\nanalysis = "{analysis}"\n'
                    '[set]\n"numerics.element_size" = 0.04\n'
                    '[grid]\n"baffles.count" = [0, 1, 2]\n"baffles.hole_diameter" = [0.1, 0.3]\n'
                    + extra)
    return spec


def _start_counts(out):
    counts = {}
    for folder in (out / "cases").iterdir():
        log = folder / "run.log"
        if log.exists():
            counts[folder.name] = log.read_text().count(": start")
    return counts


def test_grid_expansion_and_keys(tmp_path, cases_dir):
    spec, base = read_spec(_spec(tmp_path, cases_dir))
    cases = expand(spec, base)
    assert len(cases) == 6
    assert len({c.key for c in cases}) == 6
    assert {(c.overrides["baffles.count"], c.overrides["baffles.hole_diameter"])
            for c in cases} == {(n, d) for n in (0, 1, 2) for d in (0.1, 0.3)}
    assert expand(spec, base)[3].key == cases[3].key  # deterministic


def test_sweep_cases_draw_no_figures_unless_asked(tmp_path, cases_dir):
    """D81: a sweep's cases run with output.plots = false unless the base case or the spec
    sets output.plots."""
    def plots(extra="", base=cases_dir / "quick.toml"):
        spec_file = tmp_path / "s.toml"
        spec_file.write_text(f'base = "{base}"\n' + extra)
        spec, base_file = read_spec(spec_file)
        return [tomllib.loads(c.case_toml)["output"]["plots"] for c in expand(spec, base_file)]

    assert plots() == [False]
    assert plots('[set]\n"output.plots" = true\n') == [True]
    assert plots('[grid]\n"output.plots" = [true, false]\n') == [True, False]
    base = tmp_path / "base.toml"
    base.write_text((cases_dir / "quick.toml").read_text() + "plots = true\n")  # in [output]
    assert plots(base=base) == [True]


def test_six_case_sweep_two_workers_and_resume(tmp_path, cases_dir):
    spec = _spec(tmp_path, cases_dir)
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["sweep", str(spec), "-o", str(out), "--workers", "2",
                                      "-q"])
    assert result.exit_code == 0, result.output
    table = pd.read_csv(out / "results.csv")
    assert len(table) == 6 and set(table.status) == {"ok"}
    assert table["fuel_volume_m3"].between(0.1130, 0.1131).all()
    assert set(pd.read_parquet(out / "results.parquet").key) == set(table.key)
    assert set(_start_counts(out).values()) == {1}
    processes = {json.loads((out / "cases" / k / "record.json").read_text())["process"]
                 for k in table.key}
    assert len(processes) <= 2  # one process per worker runs many cases, not one per case

    # simulate a kill: two finished cases never finished, one was half-written
    keys = sorted(table.key)
    for key in keys[:2]:
        os.rename(out / "cases" / key, out / "cases" / f".partial-{key}")
    (out / "cases" / f".partial-{keys[0]}" / "record.json").unlink()
    untouched = (out / "cases" / keys[3] / "record.json").stat().st_mtime_ns
    again = CliRunner().invoke(app, ["sweep", str(spec), "-o", str(out), "--workers", "2"])
    assert again.exit_code == 0, again.output
    assert "2 run now" in again.output
    assert (out / "cases" / keys[3] / "record.json").stat().st_mtime_ns == untouched
    counts = _start_counts(out)
    assert len(counts) == 6 and set(counts.values()) == {1}  # fresh folders for the 2 re-runs
    assert not list((out / "cases").glob(".partial-*"))
    assert set(pd.read_csv(out / "results.csv").status) == {"ok"}
    # a third run has nothing to do
    third = CliRunner().invoke(app, ["sweep", str(spec), "-o", str(out)])
    assert "0 run now" in third.output


@register("test-flaky")
def _flaky(case, folder):
    if case.baffles.count == 1:
        raise RuntimeError("staggered coupling diverged (test)")
    return {"baffles": case.baffles.count}


def test_failed_and_invalid_cases_are_recorded(tmp_path, cases_dir):
    extra = '[[cases]]\n"fuel.fill_height" = 0.9\n[[cases]]\n"fuel.fill_height" = 1.5\n'
    spec, base = read_spec(_spec(tmp_path, cases_dir, "test-flaky", extra))
    cases = expand(spec, base)
    assert len(cases) == 12 and sum(c.case_toml is None for c in cases) == 6
    cases_dir_out = tmp_path / "out" / "cases"
    cases_dir_out.mkdir(parents=True)
    records = []
    run_cases(spec, cases, cases_dir_out, records.append, workers=2, processes=False)
    status = sorted(r["status"] for r in records)
    assert status == ["failed"] * 2 + ["ok"] * 4
    failed = [r for r in records if r["status"] == "failed"]
    assert all("diverged" in r["error"] for r in failed)
    from tankfsi.sweeps import record_invalid, write_results

    for c in cases:
        if c.case_toml is None:
            record_invalid(c, cases_dir_out)
    table = pd.read_csv(write_results(cases, tmp_path / "out"))
    assert sorted(table.status.value_counts().items()) == [("failed", 2), ("invalid", 6),
                                                           ("ok", 4)]
    assert table[table.status == "invalid"].error.str.contains("fuel.fill_height").all()


@register("test-stops")
def _stops(case, folder):
    folder.write_text("summary.json", json.dumps(
        {"status": "diverged", "run": {"end_time_s": 0.02},
         "bottom_centre": {"max_displacement_m": 1e-3}}))
    raise RuntimeError("the run stopped at t = 0.02 s (test)")


def test_a_stopped_run_keeps_its_partial_summary(tmp_path, cases_dir):
    """D145: a case that stops after writing its summary records it as partial_summary."""
    from tankfsi.sweeps import execute_case

    spec, base = read_spec(_spec(tmp_path, cases_dir, "test-stops"))
    case = expand(spec, base)[0]
    out = tmp_path / "out"
    out.mkdir()
    record = execute_case("test-stops", case.case_toml, str(out), case.key, case.overrides)
    assert record["status"] == "failed" and "stopped" in record["error"]
    assert record["partial_summary"]["run"]["end_time_s"] == 0.02
    saved = json.loads((out / case.key / "record.json").read_text())
    assert saved["partial_summary"]["bottom_centre"]["max_displacement_m"] == 1e-3
    from tankfsi.sweeps import results_table

    table = results_table([case], out)
    assert float(table["partial.bottom_centre.max_displacement_m"].iloc[0]) == 1e-3
    one = next(c for c in expand(spec, base) if c.overrides["baffles.count"] == 1)
    plain = execute_case("test-flaky", one.case_toml, str(out), one.key, one.overrides)
    assert plain["status"] == "failed" and "partial_summary" not in plain  # no summary written


STARTED = []


@register("test-order")
def _record_start(case, folder):
    STARTED.append(folder.path.name.removeprefix(".partial-"))
    return {}


def test_cost_estimate_and_long_cases_first(tmp_path, cases_dir):
    """D83, D173: the cost estimate is the mesh's quads x steps (counted without meshing) x
    (1 + baffles)^0.7, and cases start in decreasing estimated cost, so that the workers
    finish together."""
    from tankfsi.case import case_from_dict
    from tankfsi.mesh import tank_meshes

    spec, base = read_spec(_spec(tmp_path, cases_dir, "test-order"))
    cases = expand(spec, base)
    cost = {c.key: estimated_cost(c.case_toml) for c in cases}
    for c in cases:
        case = case_from_dict(tomllib.loads(c.case_toml))
        steps = case.numerics.end_time / case.numerics.max_dt
        baffles = (1 + case.baffles.count) ** BAFFLE_COST_EXPONENT
        assert cost[c.key] == pytest.approx(len(tank_meshes(case)[0].cells) * steps * baffles)
    assert len(set(cost.values())) > 3  # the grid spreads the costs
    longer = cases[0].case_toml.replace("end_time = 0.01", "end_time = 0.02")
    assert estimated_cost(longer) == pytest.approx(2 * cost[cases[0].key])
    STARTED.clear()
    run_cases(spec, cases, tmp_path / "cases", lambda record: None, workers=1,
              processes=False)
    assert [cost[k] for k in STARTED] == sorted(cost.values(), reverse=True)


def test_sweep_refuses_foreign_folder(tmp_path, cases_dir):
    spec = _spec(tmp_path, cases_dir)
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("x")
    result = CliRunner().invoke(app, ["sweep", str(spec), "-o", str(out)])
    assert result.exit_code == 2 and "holds no sweep" in result.output
    bad = tmp_path / "bad.toml"
    bad.write_text('base = "x.toml"\nunknown = 1\n')
    result = CliRunner().invoke(app, ["sweep", str(bad), "-o", str(tmp_path / "o2")])
    assert result.exit_code == 2 and "unknown" in result.output


def test_registered_analyses_include_static(tmp_path, cases_dir):
    """The sweeps can run every CLI analysis by name; 'static' is `tankfsi static`'s code path
    (nonlinear static centre deflection 4.5-5.5 mm for the paper tank: tests/test_shell_tank)."""
    from tankfsi.analyses import ANALYSES, get_analysis
    from tankfsi.case import load_case
    from tankfsi.runfolder import RunFolder

    static = get_analysis("static")
    assert {"mesh", "static", "run"} <= set(ANALYSES)
    summary = static(load_case(cases_dir / "paper" / "no_baffle.toml"), RunFolder(tmp_path / "s"))
    assert (tmp_path / "s" / "static.json").is_file()
    assert -5.5e-3 < summary["bottom_centre_deflection_m"] < -4.5e-3


@pytest.mark.parametrize("command", ["sweep", "paper", "optimize"])
@pytest.mark.parametrize("missing", ["distributed", "pandas"])
def test_missing_sweep_extra_is_a_one_line_error(tmp_path, cases_dir, monkeypatch, command,
                                                 missing):
    """D84: without the `sweep` extra, sweep/paper/optimize stop with one line naming the
    install command and exit code 2 (no traceback), before writing anything."""
    monkeypatch.setitem(sys.modules, missing, None)  # `import missing` -> ModuleNotFoundError
    args = {"sweep": ["sweep", str(_spec(tmp_path, cases_dir))], "paper": ["paper"],
            "optimize": ["optimize", str(cases_dir / "optimize" / "bottom_stress.toml")]}
    out = tmp_path / "out"
    result = CliRunner().invoke(app, args[command] + ["-o", str(out)])
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.output
    assert f"`tankfsi {command}`" in lines[0] and f"'{missing}' is not installed" in lines[0]
    assert "pip install 'tankfsi[sweep]'" in lines[0]
    assert not out.exists()


def test_modes_and_static_sweep_with_options(tmp_path, cases_dir):
    """The modal analysis is swept with the spec's [options] (D94); the options are part of
    the case key. Reference: the first wet mode of the no-baffle paper tank, 20.2-20.3 Hz
    (test_wet_modes.py, Bessel-series reference 20.30 Hz), falls with a baffle."""
    from tankfsi.sweeps import evaluate_cases

    spec_file = tmp_path / "modes.toml"
    spec_file.write_text(f'base = "{cases_dir / "paper/no_baffle.toml"}"\nanalysis = "modes"\n'
                         '[options]\nwet = true\ncount = 2\n'
                         '[set]\n"numerics.element_size" = 0.04\n'
                         '[grid]\n"baffles.count" = [0, 1]\n')
    spec, base = read_spec(spec_file)
    cases = expand(spec, base)
    records = evaluate_cases(spec, cases, tmp_path / "cases", processes=False, workers=1)
    assert [r["status"] for r in records] == ["ok", "ok"]
    f0, f1 = (r["summary"]["wet_undeformed_f1_hz"] for r in records)
    assert 19.5 < f0 < 21.0 and f1 < f0
    static = spec.model_copy(update={"analysis": "static", "options": {"increments": 2}})
    assert {c.key for c in expand(static, base)}.isdisjoint({c.key for c in cases})
    records = evaluate_cases(static, expand(static, base), tmp_path / "static",
                             processes=False, workers=1)
    assert all(r["status"] == "ok" for r in records)
    assert records[0]["summary"]["bottom_centre_deflection_m"] < 0
