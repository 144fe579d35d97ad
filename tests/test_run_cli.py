"""`tankfsi run` end to end on the shipped quick case: outputs, restart == continuous run,
divergence of the paper's staggered scheme stopping cleanly with everything kept."""

import json

import meshio
import numpy as np
import pytest
from typer.testing import CliRunner

from conftest import restart_copy
from tankfsi.cli import app
from tankfsi.output.history import read_history


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory, cases_dir_module):
    out = tmp_path_factory.mktemp("run") / "quick"
    result = CliRunner().invoke(app, ["run", str(cases_dir_module / "quick.toml"), "-o", str(out),
                                      "--checkpoint-every", "40", "--quiet"])
    assert result.exit_code == 0, result.output
    return out


@pytest.fixture(scope="module")
def cases_dir_module():
    from conftest import CASES

    return CASES


def test_run_writes_every_output(quick_run):
    out = quick_run
    for name in ("case.resolved.toml", "run.log", "history.csv", "summary.json", "fields.xdmf",
                 "mesh/fuel.vtu", "plots/bottom_centre_history.png", "plots/baffle_history.png",
                 "checkpoints/step_0000040.npz", "checkpoints/step_0000080.npz"):
        assert (out / name).is_file(), name
    h = read_history(out / "history.csv")
    for column in ("time_s", "bottom_centre_displacement_m", "bottom_centre_effective_stress_Pa",
                   "bottom_centre_pressure_Pa", "baffle1_edge_displacement_m",
                   "baffle1_effective_stress_Pa", "baffle1_max_effective_stress_Pa",
                   "fuel_volume_m3", "free_surface_centre_z_m"):
        assert column in h
    assert h["time_s"][-1] == pytest.approx(0.01)
    volume = np.array(h["fuel_volume_m3"])
    assert np.abs(volume / volume[0] - 1).max() < 1e-10  # Eq. (36) keeps the fuel volume
    assert max(h["bottom_centre_displacement_m"]) > 1e-3  # the plate deflects downward
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "completed" and summary["run"]["steps"] == 100
    assert set(summary["baffles"]) == {"1"}
    with meshio.xdmf.TimeSeriesReader(out / "fields.xdmf") as reader:
        reader.read_points_cells()
        times = [reader.read_data(k)[0] for k in range(reader.num_steps)]
        _, data, _ = reader.read_data(reader.num_steps - 1)
    assert times == pytest.approx([0.0, 0.0025, 0.005, 0.0075, 0.01])
    assert {"displacement", "velocity", "pressure", "effective_stress"} <= set(data)


def test_restart_reproduces_the_continuous_run(quick_run, tmp_path):
    """Checkpoints hold the whole state and both runs drop cached factorizations there, so the
    restarted history equals the continuous one (tolerance 1e-10 relative)."""
    copy = restart_copy(quick_run, tmp_path, step=40, every=40)
    a, b = read_history(quick_run / "history.csv"), read_history(copy / "history.csv")
    assert len(a["time_s"]) == len(b["time_s"])
    for column in a:
        x, y = np.array(a[column]), np.array(b[column])
        assert np.abs(x - y).max() <= 1e-10 * np.abs(x).max(), column
    with meshio.xdmf.TimeSeriesReader(copy / "fields.xdmf") as reader:
        assert reader.num_steps == 5


def test_restart_argument_errors(tmp_path, cases_dir):
    result = CliRunner().invoke(app, ["run", "--restart", str(tmp_path / "nope.npz")])
    assert result.exit_code == 2 and "does not exist" in result.output
    result = CliRunner().invoke(app, ["run", str(cases_dir / "quick.toml")])
    assert result.exit_code == 2 and "-o/--output" in result.output


def test_staggered_scheme_diverges_on_the_paper_tank(tmp_path, cases_dir):
    """Added-mass ratio of the bottom plate rho_F H_F/(rho_S t) = 105.5 >> 2 (D42): the paper's explicit coupling
    must stop with a clear message, exit code 4, and keep what it wrote."""
    out = tmp_path / "stag"
    result = CliRunner().invoke(app, ["run", str(cases_dir / "quick.toml"), "-o", str(out),
                                      "--set", "numerics.coupling='staggered'", "--quiet"])
    assert result.exit_code == 4, result.output
    assert "staggered coupling diverged" in result.output
    assert "added-mass ratio ~ 106" in result.output and "semi-implicit" in result.output
    assert "Traceback" not in result.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "diverged"
    assert len(read_history(out / "history.csv")["time_s"]) >= 2
