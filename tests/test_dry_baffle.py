"""Baffles above the free surface (D141, issue 13): dry shells welded to the dry wall, no fuel
on either face, loaded only by the frame acceleration through their mass; a baffle within
t_B + one element of the surface is refused naming the minimum clearance; wet and dry baffles
mix. The shipped case cases/dry_baffle.toml runs end to end.

Reference for the dry baffle's response: the nonlinear static analysis of the same shells under
the same 10 g (`tankfsi static`: for the dry baffle, its own weight and the wall it hangs on).
A step load on an undamped structure oscillates about the static state, so the mid-point of the
dry baffle edge's extreme deflections is the static deflection; tolerance 2% (the issue's).
"""

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from conftest import CASES
from tankfsi.case import CaseError, load_case
from tankfsi.cli import app
from tankfsi.mesh import tank_meshes
from tankfsi.output.history import read_history

DRY_CASE = CASES / "dry_baffle.toml"


def test_dry_and_wet_baffles_mesh():
    case = load_case(DRY_CASE)
    geo = case.geometry()
    assert [k for k, _ in geo.dry_baffles()] == [1] and [k for k, _ in geo.wet_baffles()] == [2]
    fuel, shell = tank_meshes(case)
    assert "baffle2_upper" in fuel.tags and "baffle2_lower" in fuel.tags
    assert not any(name.startswith("baffle1") for name in fuel.tags)
    assert fuel.points[:, 1].max() == pytest.approx(geo.fill_height, abs=1e-12)
    nodes = shell.part_nodes("baffle1")
    assert np.all(shell.points[nodes, 1] == 0.75)
    r = shell.points[nodes, 0]
    assert r.min() == pytest.approx(0.1) and r.max() == 0.2
    junction = nodes[np.argmax(r)]
    assert junction in shell.part_nodes("wall")  # welded to the dry wall
    assert not np.isin(nodes, shell.shell_nodes).any()  # no fuel on either face
    assert np.isin(shell.part_nodes("baffle2"), shell.shell_nodes).all()


@pytest.mark.parametrize("height, valid", [(0.61, False), (0.59, False), (0.63, True),
                                           (0.57, True), (0.975, False)])
def test_surface_clearance(height, valid):
    """t_B + one element = 0.028 m on either side of H_F = 0.6 m; 0.028 m below the top."""
    if valid:
        load_case(DRY_CASE, [f"baffles.items.0.height={height}"])
        return
    with pytest.raises(CaseError, match=r"0\.028 m|0\.972 m") as err:
        load_case(DRY_CASE, [f"baffles.items.0.height={height}"])
    assert "baffles.items[0].height" in str(err.value)


def test_dry_baffle_is_axisymmetric_only():
    with pytest.raises(CaseError, match="dry shell"):
        load_case(DRY_CASE, ["model='3d'"])


@pytest.fixture(scope="module")
def dry_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("dry") / "run"
    result = CliRunner().invoke(app, ["run", str(DRY_CASE), "-o", str(out), "--quiet"])
    assert result.exit_code == 0, result.output
    return out


def static_edge_deflections(case) -> dict[int, float]:
    """Baffle-edge deflections (m, downward positive) of the nonlinear static analysis."""
    from tankfsi.probes import TankProbes
    from tankfsi.shells import solve_static
    from tankfsi.shells.build import case_structure, hydrostatic_load, newton_options

    fuel, mesh = tank_meshes(case)
    structure = case_structure(case, mesh)
    result = solve_static(structure, hydrostatic_load(case, structure, fuel), 10,
                          newton_options(case))
    u = structure.translations(result.u)
    return {b.k: float(-u[b.edge_node, 1]) for b in TankProbes(case.geometry(), fuel,
                                                               mesh).baffles}


def test_dry_baffle_case_runs_like_a_dry_plate(dry_run):
    """The shipped case runs its 20 ms (about six periods of the dry baffle). The dry baffle's
    edge oscillates about the static deflection under its own weight at 10 g (mid-point of the
    extremes within 2%; measured 0.3%) with the step's dynamic amplification of 2 (peak within
    2% of twice the static; measured 1.3%)."""
    summary = json.loads((dry_run / "summary.json").read_text())
    assert summary["status"] == "completed"
    static = static_edge_deflections(load_case(DRY_CASE))
    w = np.asarray(read_history(dry_run / "history.csv")["baffle1_edge_displacement_m"])
    assert static[1] > 0
    assert abs(0.5 * (w.max() + w.min()) - static[1]) < 0.02 * static[1]
    assert abs(w.max() - 2 * static[1]) < 0.02 * 2 * static[1]
    assert summary["baffles"]["1"]["max_edge_displacement_m"] == pytest.approx(w.max())


def test_free_surface_reaching_a_dry_baffle_stops_the_run():
    """Fuel on a dry baffle is not modelled: when the surface under the baffle (r >= its hole
    radius) reaches its lower face, the time loop stops with a message naming the baffle; the
    surface inside the hole may rise higher."""
    from tankfsi.model import build_model
    from tankfsi.timeloop import RunDiverged, dry_baffle_check

    model = build_model(load_case(DRY_CASE, ["baffles.items.0.height=0.65"]))
    check_dry_baffles = dry_baffle_check(model)
    check_dry_baffles(0.0)
    x = model.fuel.state.points
    surface = model.fuel_mesh.boundary_nodes("free_surface")
    inside = surface[x[surface, 0] < 0.09]
    x[inside, 1] = 0.66  # inside the hole: no contact
    check_dry_baffles(0.0)
    under = surface[np.argmin(np.abs(x[surface, 0] - 0.15))]
    x[under, 1] = 0.6486  # the lower face is at 0.65 - 0.0015 m
    with pytest.raises(RunDiverged, match="dry baffle 1 at 0.65 m.*D141"):
        check_dry_baffles(0.001)


def test_free_surface_reaching_the_top_plate_stops_the_run():
    """Fuel on the top plate is not modelled either (D144): a surface node at the plate's
    lower face (z = H - t_top / 2) stops the time loop with a message naming where; just
    under it does not."""
    from tankfsi.model import build_model
    from tankfsi.timeloop import RunDiverged, top_plate_check

    case = load_case(CASES / "quick.toml")
    model = build_model(case)
    check_top = top_plate_check(model)
    check_top(0.0)
    x = model.fuel.state.points
    surface = model.fuel_mesh.boundary_nodes("free_surface")
    tip = surface[np.argmin(x[surface, 0])]  # the axis node, where a jet's spike rises
    face = case.tank.height - 0.5 * case.tank.top_thickness
    x[tip, 1] = face - 1e-6
    check_top(0.0)
    x[tip, 1] = face
    with pytest.raises(RunDiverged, match=r"top plate's lower face at \(r, z\) = \(0, .*D144"):
        check_top(0.001)
