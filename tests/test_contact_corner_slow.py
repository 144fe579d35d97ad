"""Issue 13, the contact-line corner on the finest mesh of the no-baffle mesh study (D140):
h = 0.005 m with edge_grading 0.25 (1.25 mm corner cells). Before D140 the coupled run folded
the corner cell at 34.8 ms (docs/validation.md); it must now run the paper's 60 ms with the
surface node beside the contact node kept away from the wall. Slow: ~3 min on 2 cores."""

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from conftest import CASES
from tankfsi.case import load_case
from tankfsi.cli import app
from tankfsi.mesh import tank_meshes


@pytest.mark.slow
def test_finest_no_baffle_mesh_runs_60_ms(tmp_path):
    out = tmp_path / "h0.005"
    result = CliRunner().invoke(app, ["run", str(CASES / "paper" / "no_baffle.toml"), "-o",
                                      str(out), "--quiet", "--checkpoint-every", "600",
                                      "--set", "numerics.element_size=0.005"])
    assert result.exit_code == 0, result.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "completed" and summary["run"]["end_time_s"] == 0.06
    data = np.load(sorted((out / "checkpoints").glob("step_*.npz"))[-1])
    x = data["fuel_points"]
    case = load_case(CASES / "paper" / "no_baffle.toml", ["numerics.element_size=0.005"])
    surface = tank_meshes(case)[0].boundary_nodes("free_surface")
    beside = surface[np.argsort(x[surface, 0])][-2]  # [-1] is the contact node, on the wall
    assert 0.2 - x[beside, 0] > 0.5 * 0.00125  # the node beside the contact node: >= half its
    # initial 1.25 mm from the wall (before D140: 0.16 mm at 34 ms)
    # reference: Table II's no-baffle peak (7.81 mm, paper); ours at h = 0.01 m 7.82 mm
    assert summary["bottom_centre"]["max_displacement_m"] == pytest.approx(7.82e-3, rel=0.01)
