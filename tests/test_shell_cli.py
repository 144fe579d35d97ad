"""`tankfsi static` and `tankfsi modes --dry` on the paper's no-baffle case: JSON written,
numbers next to their references, clean errors."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from tankfsi.cli import app

D_PLATE = 7.24e10 * 0.0025**3 / (12 * (1 - 0.33**2))


def _invoke(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def test_static_no_baffle(tmp_path, cases_dir):
    """Linear analytic w0 = q a^4/(64 D) with q = rho_F a H_F + rho_S t a (17.16 mm, exact
    formula check 1e-12); the nonlinear centre deflection is ~0.29 of it (membrane stiffening;
    von Karman at Q = 439 gives w0/t = 2.016 for nu = 0.3, i.e. 5.04 mm: accepted 4.9-5.2 mm)."""
    out = tmp_path / "static"
    result = _invoke("static", cases_dir / "paper" / "no_baffle.toml", "-o", out)
    assert result.exit_code == 0, result.output
    s = json.loads((out / "static.json").read_text())
    g = 10 * 9.80665
    q = 815.0 * g * 0.9 + 2780.0 * 0.0025 * g
    assert s["linear_analytic_centre_deflection_m"] == pytest.approx(-q * 0.2**4 / (64 * D_PLATE),
                                                                     rel=1e-12)
    assert -5.2e-3 < s["bottom_centre_deflection_m"] < -4.9e-3
    assert s["bottom_max_von_mises_pa"]["inner"] > s["bottom_max_von_mises_pa"]["mid"]
    assert "centre deflection" in result.output and (out / "case.resolved.toml").is_file()


def test_static_linear_model_matches_plate_formula(tmp_path, cases_dir):
    """structure_model = 'linear': the bottom centre deflection equals q a^4/(64 D) within 1%
    (the wall is not a perfect clamp: the corner node is fixed, so 0.5% mesh + shear + wall)."""
    out = tmp_path / "linear"
    result = _invoke("static", cases_dir / "paper" / "no_baffle.toml", "-o", out, "--quiet",
                     "--set", "numerics.structure_model='linear'")
    assert result.exit_code == 0, result.output
    s = json.loads((out / "static.json").read_text())
    assert s["bottom_centre_deflection_m"] == pytest.approx(
        s["linear_analytic_centre_deflection_m"], rel=1e-2)


def test_modes_dry_no_baffle(tmp_path, cases_dir):
    """Undeformed: the bottom and top plates' first axisymmetric modes at the clamped-plate
    value 158.6 Hz (within 0.5%); loaded: the bottom plate mode is stiffened (first loaded
    frequency above the top plate's ~158.6 Hz is the bottom's, >= 2x)."""
    out = tmp_path / "modes"
    result = _invoke("modes", cases_dir / "paper" / "no_baffle.toml", "--dry", "-o", out)
    assert result.exit_code == 0, result.output
    m = json.loads((out / "modes.json").read_text())
    assert m["analytic_clamped_plate_f1_hz"] == pytest.approx(158.59, abs=0.01)
    assert m["undeformed_frequencies_hz"][0] == pytest.approx(158.59, rel=5e-3)
    assert m["undeformed_frequencies_hz"][1] == pytest.approx(158.59, rel=5e-3)
    assert m["loaded_frequencies_hz"][0] == pytest.approx(158.59, rel=1e-2)  # unloaded top
    assert m["loaded_frequencies_hz"][1] > 2 * 158.59  # stiffened bottom plate


def test_negative_thickness_named(tmp_path, cases_dir):
    result = _invoke("static", cases_dir / "paper" / "no_baffle.toml", "-o", tmp_path / "x",
                     "--set", "tank.bottom_thickness=-0.001")
    assert result.exit_code == 2
    assert "bottom_thickness" in result.output and "Traceback" not in result.output


def test_no_convergence_is_a_clean_error(tmp_path, cases_dir):
    result = _invoke("static", cases_dir / "paper" / "no_baffle.toml", "-o", tmp_path / "x",
                     "--set", "numerics.newton_max_iterations=1")
    assert result.exit_code == 4, result.output
    assert "no convergence" in result.output and "Traceback" not in result.output


def test_modes_without_a_kind_is_an_input_error(tmp_path, cases_dir):
    """`modes` needs --dry and/or --wet (wet modes: tests/test_wet_modes.py)."""
    result = _invoke("modes", cases_dir / "paper" / "no_baffle.toml", "-o", tmp_path / "x")
    assert result.exit_code == 2 and "--dry" in result.output
