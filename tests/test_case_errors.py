"""Malformed or inconsistent case files: each gives a clear error naming the field, a non-zero
exit code, no traceback, and nothing written (acceptance of the foundation issue)."""

import pytest
from typer.testing import CliRunner

from tankfsi.cli import app

BAD_CASES = {
    # name: (case file text, field that the message must name)
    "fill_above_tank": ("[fuel]\nfill_height = 1.2", "fuel.fill_height"),
    "fill_equals_tank": ("[fuel]\nfill_height = 1.0", "fuel.fill_height"),
    "negative_thickness": ("[tank]\nwall_thickness = -0.001", "tank.wall_thickness"),
    "zero_diameter": ("[tank]\ndiameter = 0", "tank.diameter"),
    "poisson_too_high": ("[structure]\npoisson_ratio = 0.5", "structure.poisson_ratio"),
    "poisson_too_low": ("[structure]\npoisson_ratio = -1.0", "structure.poisson_ratio"),
    "negative_modulus": ("[structure]\nyoungs_modulus = -7e10", "structure.youngs_modulus"),
    "zero_bulk_modulus": ("[fuel]\nbulk_modulus = 0.0", "fuel.bulk_modulus"),
    "unknown_key": ("[fuel]\ndensty = 815.0", "fuel.densty"),
    "unknown_section": ("[fuels]\ndensity = 815.0", "fuels"),
    "hole_wider_than_tank": ("[baffles]\ncount = 1\nhole_diameter = 0.5",
                             "baffles.hole_diameter"),
    "baffle_at_surface": ("[baffles]\ncount = 1\nheights = [0.91]", "baffles.heights"),  # D141
    "dry_baffle_at_top": ("[baffles]\ncount = 1\nheights = [0.995]", "baffles.heights"),
    "baffle_touches_bottom": ("[baffles]\ncount = 1\nheights = [0.005]", "baffles.heights"),
    "baffles_too_close": ("[baffles]\ncount = 2\nheights = [0.4, 0.405]", "baffles.heights"),
    "heights_count_mismatch": ("[baffles]\ncount = 2\nheights = [0.3]", "baffles.heights"),
    "items_and_count": ("[baffles]\ncount = 1\n[[baffles.items]]\nheight = 0.4\n"
                        "hole_diameter = 0.2", "baffles.items"),
    "item_hole_zero": ("[[baffles.items]]\nheight = 0.4\nhole_diameter = 0.0",
                       "baffles.items.0.hole_diameter"),
    "too_many_uniform_baffles": ("[baffles]\ncount = 20\n[numerics]\nelement_size = 0.04",
                                 "baffles.count"),
    "bad_acceleration_unit": ("[load]\nacceleration = '10 furlongs'", "load.acceleration"),
    "radial_load_axisymmetric": ("[load]\ndirection = [1.0, 0.0, 0.0]", "load.direction"),
    "ramp_without_time": ("[load]\nprofile = 'ramp'", "load.ramp_time"),
    "table_not_increasing": ("[load]\nprofile = 'table'\ntable = [[0.0, 0.0], [0.0, 98.0]]",
                             "load.table"),
    "unknown_profile": ("[load]\nprofile = 'impulse'", "load.profile"),
    "negative_end_time": ("[numerics]\nend_time = -0.06", "numerics.end_time"),
    "fixed_without_dt": ("[numerics]\ntime_step = 'fixed'", "numerics.dt"),
    "dt_beyond_end": ("[numerics]\ntime_step = 'fixed'\ndt = 1.0", "numerics.dt"),
    "coarse_mesh": ("[numerics]\nelement_size = 0.2", "numerics.element_size"),
    "unknown_coupling": ("[numerics]\ncoupling = 'monolithic-magic'", "numerics.coupling"),
    "snapshot_after_end": ("[output]\nsnapshot_times = [0.1]", "output.snapshot_times"),
    "huge_initial_wave": ("[initial]\nsurface_amplitude = 0.5", "initial.surface_amplitude"),
    "probe_outside": ("[[output.probes]]\nname = 'p1'\nkind = 'fuel_pressure'\n"
                      "position = [0.5, 0.1]", "output.probes[0].position"),
    "toml_syntax": ("[fuel\nfill_height = 0.9", "(syntax)"),
    "wrong_type": ("[baffles]\ncount = 'two'", "baffles.count"),
    "compressible_staggered": ("[fuel]\ncompressible = true\n[numerics]\n"
                               "coupling = 'staggered'", "fuel.compressible"),
}


@pytest.mark.parametrize("name", sorted(BAD_CASES))
@pytest.mark.parametrize("command", ["check", "mesh"])
def test_bad_case_is_refused_cleanly(name, command, tmp_path):
    text, field = BAD_CASES[name]
    case = tmp_path / f"{name}.toml"
    case.write_text(text + "\n")
    out = tmp_path / "out"
    args = [command, str(case)] + (["-o", str(out)] if command == "mesh" else [])
    result = CliRunner().invoke(app, args)
    message = result.output
    assert result.exit_code == 2, message
    assert "Traceback" not in message
    assert result.exception is None or isinstance(result.exception, SystemExit)
    assert f"field `{field}`" in message, message
    assert message.count("\n") < 12  # one short paragraph, not a dump
    assert not out.exists()


def test_override_errors_name_the_field(tmp_path, cases_dir):
    out = tmp_path / "out"
    result = CliRunner().invoke(app, ["mesh", str(cases_dir / "quick.toml"), "-o", str(out),
                                      "--set", "fuel.fill_height=2.0"])
    assert result.exit_code == 2
    assert "field `fuel.fill_height` = 2.0" in result.output
    assert not out.exists()


def test_missing_file(tmp_path):
    result = CliRunner().invoke(app, ["check", str(tmp_path / "nope.toml")])
    assert result.exit_code == 2 and "no such case file" in result.output


def test_cholesky_without_scikit_sparse_is_refused_before_any_work(monkeypatch):
    """D92: the optional CHOLMOD pressure solver is checked with the case, not at the first
    pressure solve."""
    import importlib.util

    from tankfsi.case import CaseError, case_from_dict

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "sksparse" else real(name, *a))
    with pytest.raises(CaseError, match="numerics.pressure_solver.*scikit-sparse"):
        case_from_dict({"numerics": {"pressure_solver": "cholesky"}})
    case_from_dict({"numerics": {"pressure_solver": "amg-cg"}})
