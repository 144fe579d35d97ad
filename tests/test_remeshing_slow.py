"""Remeshing on the paper's meshes (issue 13, D125-D129; slow: two to three 60 ms runs).

- On a case that never needs it (the one-baffle paper case, h = 0.01 m), a remesh forced at
  8 ms, before the first deflection peak: the bottom-centre peak deflection within 0.5% of the
  run without it and the kinetic energy across the remesh within 1%, the fuel volume to 1e-9
  (the criteria of issue 13).
- The study case that folded (H_B/H = 0.85, D_B/D = 1/2: the 5 cm layer above the baffle)
  runs to 60 ms with its remeshes.
- Its D_B/D = 1/4 neighbour, whose jet raises an acute spike over the axis that gmsh's
  recombination cannot mesh, is remeshed by the split fallback (D143) until the jet reaches
  the top plate (D144; measured 38.06 ms, 8 remeshes, in the study's case).
"""

import json

import pytest
from typer.testing import CliRunner

from conftest import CASES
from tankfsi.cli import app

pytestmark = pytest.mark.slow


def _run(out, *sets):
    args = ["run", str(CASES / "paper" / "one_baffle.toml"), "-o", str(out), "--quiet"]
    for s in sets:
        args += ["--set", s]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 0, result.output
    return json.loads((out / "summary.json").read_text())


def test_a_forced_remesh_changes_the_one_baffle_case_by_less_than_half_a_percent(tmp_path):
    plain = _run(tmp_path / "plain")
    forced = _run(tmp_path / "forced", "numerics.remesh_times=[0.008]")
    (event,) = forced["remeshing"]
    assert event["accepted"] and forced["run"]["remeshes"] == 1
    assert abs(event["kinetic_energy_after"] / event["kinetic_energy_before"] - 1) < 0.01
    assert abs(event["volume_after"] / event["volume_before"] - 1) < 1e-9
    w0 = plain["bottom_centre"]["max_displacement_m"]
    assert forced["bottom_centre"]["max_displacement_m"] == pytest.approx(w0, rel=5e-3)


def test_the_thin_layer_study_case_runs_to_the_end(tmp_path):
    summary = _run(tmp_path / "h085", "baffles.hole_diameter=0.2", "baffles.heights=[0.85]")
    assert summary["status"] == "completed"
    assert summary["run"]["end_time_s"] == pytest.approx(0.06)
    assert summary["run"]["remeshes"] >= 1


def test_the_small_hole_case_is_remeshed_until_its_jet_reaches_the_top(tmp_path):
    out = tmp_path / "h085-quarter"
    args = ["run", str(CASES / "paper" / "one_baffle.toml"), "-o", str(out), "--quiet",
            "--set", "baffles.hole_diameter=0.1", "--set", "baffles.heights=[0.85]"]
    result = CliRunner().invoke(app, args)
    assert result.exit_code != 0 and "top plate" in result.output, result.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["run"]["end_time_s"] > 0.035 and summary["run"]["remeshes"] >= 5
    events = summary["remeshing"]
    assert events[0]["cause"] == "inversion" and events[0]["accepted"]
    assert all(e["quality_after"] >= 0.1 for e in events if e["accepted"])
