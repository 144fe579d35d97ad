"""CLI acceptance of the foundation: `tankfsi mesh` output that meshio reads back, run folders."""

import json
import math
import tomllib

import meshio
import numpy as np
from typer.testing import CliRunner

from tankfsi.case import case_from_dict
from tankfsi.cli import app
from tankfsi.mesh.io import read_fuel_mesh


def test_mesh_two_baffles_written_and_read_back(tmp_path, cases_dir):
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["mesh", str(cases_dir / "paper" / "two_baffles.toml"),
                                      "-o", str(out), "--quiet"])
    assert result.exit_code == 0, result.output
    for name in ("case.resolved.toml", "run.log", "mesh/fuel.vtu", "mesh/structure.vtu",
                 "mesh/tags.json", "mesh/mesh.png"):
        assert (out / name).is_file(), name
    fuel = read_fuel_mesh(out / "mesh")
    tags = json.loads((out / "mesh" / "tags.json").read_text())["fuel_boundary_tags"]
    assert set(tags) == {"axis", "bottom", "wall", "free_surface", "baffle1_upper",
                         "baffle1_lower", "baffle2_upper", "baffle2_lower"}
    present = set(np.unique(fuel.facet_tags).tolist())
    assert present == set(tags.values())
    assert abs(fuel.volume() / (math.pi * 0.2**2 * 0.9) - 1) < 1e-10
    shell = meshio.read(out / "mesh" / "structure.vtu")
    assert shell.cells[0].type == "line" and len(shell.cell_data["part"][0]) > 0
    resolved = tomllib.loads((out / "case.resolved.toml").read_text())
    assert case_from_dict(resolved).baffles.count == 2  # the saved case is complete and valid


def test_output_folder_not_overwritten_silently(tmp_path, cases_dir):
    out = tmp_path / "out"
    case = str(cases_dir / "quick.toml")
    assert CliRunner().invoke(app, ["mesh", case, "-o", str(out), "-q"]).exit_code == 0
    again = CliRunner().invoke(app, ["mesh", case, "-o", str(out), "-q"])
    assert again.exit_code == 2 and "not empty" in again.output
    forced = CliRunner().invoke(app, ["mesh", case, "-o", str(out), "-q", "--overwrite"])
    assert forced.exit_code == 0
    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "thesis.tex").write_text("precious")
    refused = CliRunner().invoke(app, ["mesh", case, "-o", str(foreign), "--overwrite"])
    assert refused.exit_code == 2 and (foreign / "thesis.tex").exists()


def test_check_prints_resolved_case(cases_dir):
    result = CliRunner().invoke(app, ["check", str(cases_dir / "paper" / "one_baffle.toml"),
                                      "--set", "numerics.end_time=0.03"])
    assert result.exit_code == 0
    resolved = tomllib.loads(result.output)
    assert resolved["numerics"]["end_time"] == 0.03
    assert resolved["baffles"]["count"] == 1
