"""Remeshing in the run (issue 13, D125-D128): a forced remesh of the shipped quick case
(history continuous across it, the fuel volume kept, restart across it == the continuous
run, the fields' second mesh), the retaken step when a step would fold the mesh, the
trigger's rule, the L2 transfer, the case checks.

References: the run without the remesh (same case, same steps); exactness of the L2
projection for fields in the Q1 space; the remeshed domain is the same polygon, so the
volume is kept to round-off (criterion 1e-9 relative, issue 13)."""

import json
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest
from typer.testing import CliRunner

from conftest import CASES, restart_copy
from tankfsi.ale import MeshInversionError
from tankfsi.case import load_case
from tankfsi.cli import app
from tankfsi.fuel.transfer import interpolate_nodal, project_l2
from tankfsi.mesh.remesh import remesh_fuel
from tankfsi.model import build_model
from tankfsi.output.history import read_history
from tankfsi.remeshing import RemeshRule
from tankfsi.timeloop import run_steps

REMESH_AT = 0.005


def _run(out, *extra):
    result = CliRunner().invoke(app, ["run", str(CASES / "quick.toml"), "-o", str(out),
                                      "--quiet", *extra])
    assert result.exit_code == 0, result.output
    return out


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("remesh")
    plain = _run(root / "plain")
    forced = _run(root / "forced", "--set", f"numerics.remesh_times=[{REMESH_AT}]",
                  "--checkpoint-every", "40")
    return plain, forced


def test_forced_remesh_is_logged_counted_and_keeps_the_volume(runs):
    _, forced = runs
    summary = json.loads((forced / "summary.json").read_text())
    assert summary["status"] == "completed" and summary["run"]["remeshes"] == 1
    (event,) = summary["remeshing"]
    assert event["cause"] == "forced" and event["accepted"]
    assert event["t"] == pytest.approx(REMESH_AT)
    assert event["nodes_after"] != event["nodes_before"]  # a new mesh, not a copy
    assert abs(event["volume_after"] / event["volume_before"] - 1) < 1e-9
    assert "remeshed (forced)" in (forced / "run.log").read_text()
    volume = np.array(read_history(forced / "history.csv")["fuel_volume_m3"])
    assert np.abs(volume / volume[0] - 1).max() < 1e-9


def test_history_is_continuous_across_the_remesh(runs):
    """Against the run without the remesh: the rows up to the remesh the same (to 1e-7 of the
    column's largest value, the Newton tolerance: the checkpoint at step 40 drops cached
    factorizations, a round-off change); after it the
    bottom-centre deflection within 0.5% of its peak (issue 13; measured 0.34%) and the peak
    within 0.5%; the pressure at the bottom centre within 3% of its peak (measured 2.3% on the
    coarse quick mesh: the transfer moves the pressure most)."""
    plain, forced = runs
    a, b = read_history(plain / "history.csv"), read_history(forced / "history.csv")
    t = np.array(a["time_s"])
    assert np.array_equal(t, b["time_s"])
    before = t < REMESH_AT * (1 - 1e-9)
    for column, tolerance in (("bottom_centre_displacement_m", 5e-3),
                              ("bottom_centre_pressure_Pa", 3e-2)):
        x, y = np.array(a[column]), np.array(b[column])
        assert np.abs(x[before] - y[before]).max() <= 1e-7 * np.abs(x).max(), column
        assert np.abs(x - y).max() <= tolerance * np.abs(x).max(), column
    peak_a = json.loads((plain / "summary.json").read_text())["bottom_centre"]
    peak_b = json.loads((forced / "summary.json").read_text())["bottom_centre"]
    assert peak_b["max_displacement_m"] == pytest.approx(peak_a["max_displacement_m"],
                                                         rel=5e-3)


def test_restart_across_the_remesh_repeats_the_continuous_run(runs, tmp_path):
    """From the checkpoint after the remesh (step 80: it holds the new mesh) and from the one
    before it (step 40: the remesh happens again): the history of the continuous run to
    1e-10 of each column's largest value."""
    _, forced = runs
    a = read_history(forced / "history.csv")
    for step in (80, 40):
        copy = restart_copy(forced, tmp_path / f"from{step}", step=step, every=40)
        b = read_history(copy / "history.csv")
        assert len(a["time_s"]) == len(b["time_s"])
        for column in a:
            x, y = np.array(a[column]), np.array(b[column])
            assert np.abs(x - y).max() <= 1e-10 * np.abs(x).max(), (step, column)
        summary = json.loads((copy / "summary.json").read_text())
        assert summary["run"]["remeshes"] == 1


def test_fields_have_a_mesh_per_remesh(runs):
    """fields.xdmf: the snapshots before the remesh on the first mesh, those after on the
    new one; every grid's point fields have its own mesh's point count."""
    _, forced = runs
    root = ET.parse(forced / "fields.xdmf").getroot()
    grids = root.findall(".//Grid[@GridType='Uniform']")
    meshes = []
    for grid in grids:
        geometry = grid.find("Geometry/DataItem")
        n_points = int(geometry.get("Dimensions").split()[0])
        meshes.append(geometry.text.split(":")[0])
        for item in grid.findall("Attribute[@Center='Node']/DataItem"):
            assert int(item.get("Dimensions").split()[0]) == n_points
        with h5py.File(forced / geometry.text.split(":")[0], "r") as h5:
            assert h5["points"].shape[0] == n_points
    times = [float(g.find("Time").get("Value")) for g in grids]
    assert times == pytest.approx([0.0, 0.0025, 0.005, 0.0075, 0.01])
    assert meshes[:2] == ["fields_mesh.h5"] * 2 and meshes[2:] == ["fields_mesh_1.h5"] * 3


def test_the_projected_transfer_removes_divergence(tmp_path):
    """remesh_transfer = 'l2-projected' (D128): the run completes, and the transferred field's
    discrete divergence is below the L2 transfer's alone."""
    from tankfsi.fuel.transfer import discrete_divergence
    from tankfsi.remeshing import remesh_model

    out = {}
    for transfer in ("l2", "l2-projected"):
        case = load_case(CASES / "quick.toml", ["numerics.end_time=0.002",
                                                f"numerics.remesh_transfer={transfer}"])
        model = build_model(case)
        run_steps(model, 0.002, [], lambda info: None)
        event, _ = remesh_model(model, "forced")
        assert event.accepted
        out[transfer] = np.abs(discrete_divergence(model.fuel, model.fuel.state.v)).sum()
    assert out["l2-projected"] < out["l2"]


def test_a_step_that_would_fold_is_retaken_on_a_new_mesh(monkeypatch):
    """The ALE step refuses the mesh once (as before a fold): the loop remeshes the state of
    t^n and takes the step again; a second refusal at the same time stops the run."""
    case = load_case(CASES / "quick.toml", ["numerics.end_time=0.002"])
    model = build_model(case)
    calls = {"n": 0}
    step = type(model.ale).step

    def refuse_once(self, points, v_star, dt):
        calls["n"] += 1
        if calls["n"] == 5:
            raise MeshInversionError("test", points, points, 0, -1.0)
        return step(self, points, v_star, dt)

    monkeypatch.setattr(type(model.ale), "step", refuse_once)
    events = []
    run_steps(model, 0.002, [], lambda info: None, on_remesh=lambda e, m: events.append(e))
    assert [e.cause for e in events] == ["inversion"] and model.remeshing.count == 1
    assert model.fuel.state.t == pytest.approx(0.002)


def test_the_rule(monkeypatch):
    """Quality below the floor remeshes; just after a remesh to quality q the next one waits
    for 0.8 q (hysteresis, D126); every-N counts smoothing events; 3D never remeshes."""
    case = load_case(CASES / "quick.toml", ["numerics.remesh_every=3"])
    model = build_model(case)
    rule = RemeshRule(model)
    assert rule.after_step(model, 1e-4, False, 0.39) == "quality"
    model.remeshing.reference_quality = 0.45
    assert rule.after_step(model, 1e-4, False, 0.39) == ""
    assert rule.after_step(model, 1e-4, False, 0.35) == "quality"
    model.remeshing.smoothing_since = 0
    assert [rule.after_step(model, 1e-4, True, 0.9) for _ in range(3)] == ["", "", "every"]


def test_l2_transfer_is_exact_on_linear_fields_and_best_in_l2():
    """On a remesh of the quick case's moved mesh: a field linear in (r, z) is reproduced to
    round-off (it is in the new Q1 space); for a field singular at the baffle's hole edge,
    |v| ~ d^-1/2, the L2 projection's error, int |v_new - v_old|^2 dV on the new cells (6 x 6
    Gauss points), is no larger than nodal interpolation's (it is the best fit with the same
    kept nodes: the property that keeps the kinetic energy, D128)."""
    from tankfsi.cells.reference import quad4
    from tankfsi.fuel.kernels import kernels_for
    from tankfsi.fuel.transfer import bilinear, locate

    case = load_case(CASES / "quick.toml")
    mesh = build_model(case).fuel_mesh
    x = mesh.points.copy()
    x[:, 1] += 0.002 * np.sin(np.pi * x[:, 0] / 0.2) * x[:, 1]  # a moved mesh
    new, kept = remesh_fuel(mesh, x)
    linear = np.c_[1 + 2 * x[:, 0] - x[:, 1], 3 * x[:, 1]]
    exact = np.c_[1 + 2 * new.points[:, 0] - new.points[:, 1], 3 * new.points[:, 1]]
    out = project_l2(x, mesh.cells, linear, new.points, new.cells, kept, mesh.space)
    assert np.abs(out - exact).max() < 1e-10
    edge = np.array([0.1, case.geometry().baffles[0].height])
    rough = (np.linalg.norm(x - edge, axis=1) + 1e-3) ** -0.5
    ref = quad4(6)
    _, w, xq, _ = kernels_for("quad").geometry(new.points, new.cells.astype(np.int64), ref.dphi,
                                               ref.phi, ref.weights, True)
    cell, xi = locate(x, mesh.cells, xq.reshape(-1, 2))
    old_at_q = np.einsum("ka,ka->k", bilinear(xi), rough[mesh.cells[cell]]).reshape(w.shape)

    def error(v):
        return float((w * (np.einsum("qa,ca->cq", ref.phi, v[new.cells]) - old_at_q) ** 2).sum())

    l2 = project_l2(x, mesh.cells, rough, new.points, new.cells, kept, mesh.space)
    nodal = interpolate_nodal(x, mesh.cells, rough, new.points, kept)
    assert error(l2) < error(nodal)


@pytest.mark.parametrize("sets, field", [
    (["model=3d", "numerics.remesh_times=[0.005]"], "numerics.remesh_times"),
    (["numerics.remeshing=never", "numerics.remesh_every=2"], "numerics.remesh_every"),
    (["numerics.remesh_times=[0.02]"], "numerics.remesh_times"),
])
def test_remeshing_options_are_checked(tmp_path, sets, field):
    args = ["check", str(CASES / "quick.toml")]
    for s in sets:
        args += ["--set", s]
    result = CliRunner().invoke(app, args)
    assert result.exit_code != 0 and field in result.output


def test_the_corner_bound_of_a_boundary_loop():
    """D146: no quad mesh keeping the boundary nodes beats sin(theta) at a boundary corner of
    interior angle theta < 90 degrees: a square allows 1; a spike of 30 degrees sin 30 = 0.5;
    the bound does not depend on where the loop starts."""
    from tankfsi.mesh.remesh import corner_bound

    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    assert corner_bound(square, np.arange(4)) == 1.0
    half = np.radians(15.0)  # a triangle-tipped domain: the tip's interior angle 30 degrees
    spike = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0],
                      [0.5, 1.0 + 0.5 / np.tan(half)], [0.0, 1.0]])
    for start in range(5):
        loop = np.roll(np.arange(5), start)
        assert np.isclose(corner_bound(spike, loop), 0.5)


def test_restart_right_before_a_remap_event_repeats_the_continuous_run(tmp_path):
    """D166: with `smoothing_event = 'remap'` the quick case's one smoothing event is at step
    88; restarted from the checkpoint of step 87, the event's remap needs the wall velocity of
    level n, which the checkpoint holds: the history of the continuous run to 1e-10 of each
    column's largest value (without it the restart differed by 3e-6)."""
    full = _run(tmp_path / "remap", "--set", "numerics.smoothing_event=remap",
                "--checkpoint-every", "29")
    log = (full / "run.log").read_text()
    assert "t = 0.0088 s: ALE smoothing" in log  # the event follows the step-87 checkpoint
    copy = restart_copy(full, tmp_path / "from87", step=87, every=29)
    a, b = read_history(full / "history.csv"), read_history(copy / "history.csv")
    assert len(a["time_s"]) == len(b["time_s"])
    for column in a:
        x, y = np.array(a[column]), np.array(b[column])
        assert np.abs(x - y).max() <= 1e-10 * np.abs(x).max(), column


def test_a_failed_remap_stops_the_run_with_its_summary(tmp_path, monkeypatch):
    """D148: when the remap of a smoothing event cannot place a node of the smoothed mesh
    (here forced: the transfer refuses every point), the run stops with a message naming
    `smoothing_event`, exit code 4, and keeps its summary (status 'diverged', the record up to
    the step before the event)."""
    import tankfsi.fuel.solver as solver

    def refuse(*args, **kwargs):
        raise ValueError("point [0.1 0.9] lies in no cell of the old mesh")

    monkeypatch.setattr(solver, "project_l2", refuse)
    out = tmp_path / "remap"
    result = CliRunner().invoke(app, ["run", str(CASES / "quick.toml"), "-o", str(out),
                                      "--quiet", "--set", "numerics.smoothing_event=remap"])
    assert result.exit_code == 4, result.output
    assert "smoothing_event" in result.output and "lies in no cell" in result.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "diverged" and 0.008 < summary["run"]["end_time_s"] < 0.0089


def test_an_unforeseen_error_keeps_the_summary(tmp_path, monkeypatch):
    """D149: an error the time loop does not expect (here a RuntimeError raised after the step
    at 5 ms) still ends the run with summary.json written (status 'failed', the error named,
    the record up to the step before) and the error passed on to the caller."""
    import tankfsi.timeloop as loop

    real = loop.check_state

    def fails_after_5_ms(model, t):
        if t > 0.005:
            raise RuntimeError("an unforeseen error (test)")
        return real(model, t)

    monkeypatch.setattr(loop, "check_state", fails_after_5_ms)
    out = tmp_path / "crash"
    result = CliRunner().invoke(app, ["run", str(CASES / "quick.toml"), "-o", str(out),
                                      "--quiet"])
    assert result.exit_code != 0 and isinstance(result.exception, RuntimeError)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "failed" and "RuntimeError" in summary["message"]
    assert 0.005 < summary["run"]["end_time_s"] < 0.0052
    assert summary["bottom_centre"]["max_displacement_m"] > 0
