"""Case schema: defaults from the paper's Table I, units, overrides, spacing rule, round trip."""

import math
import tomllib

import pytest

from tankfsi.case import Case, case_from_dict, load_case, resolved_toml
from tankfsi.geometry import uniform_baffle_heights
from tankfsi.units import STANDARD_GRAVITY, parse_acceleration


def test_defaults_are_table_one():
    c = Case()
    assert (c.tank.diameter, c.tank.height, c.tank.wall_thickness) == (0.4, 1.0, 0.0025)
    assert (c.fuel.density, c.fuel.bulk_modulus, c.fuel.viscosity, c.fuel.fill_height) == (
        815.0, 2.2e9, 8.15e-4, 0.9)
    assert (c.structure.density, c.structure.youngs_modulus, c.structure.poisson_ratio) == (
        2780.0, 7.24e10, 0.33)
    assert c.structure.yield_strength == 4.85e8  # decision D1
    assert c.load.acceleration == pytest.approx(10 * STANDARD_GRAVITY)
    assert c.numerics.end_time == 0.06 and c.numerics.eps_T == 0.4 and c.numerics.eps_S == 0.1


@pytest.mark.parametrize("text, value", [("10 g", 98.0665), ("1g", 9.80665), (" 2.5e1 m/s^2", 25.0),
                                         (98.0, 98.0), ("-3 g", -29.41995)])
def test_acceleration_units(text, value):
    assert parse_acceleration(text) == pytest.approx(value, rel=1e-12)


@pytest.mark.parametrize("n", range(0, 6))
def test_uniform_spacing_rule(n):
    """D3: bottom, baffles and free surface equally spaced: H_B,j = j H_F/(n+1)."""
    heights = uniform_baffle_heights(n, 0.9)
    levels = [0.0, *heights, 0.9]
    gaps = [b - a for a, b in zip(levels, levels[1:])]
    assert len(heights) == n
    assert max(gaps) - min(gaps) < 1e-15


def test_baffles_numbered_from_free_surface():
    """Table III numbering: baffle 1 is nearest the free surface."""
    geo = case_from_dict({"baffles": {"count": 3}}).geometry()
    assert [b.height for b in geo.baffles] == pytest.approx([0.675, 0.45, 0.225])


def test_explicit_items_and_heights():
    geo = case_from_dict({"baffles": {"items": [
        {"height": 0.2, "hole_diameter": 0.1}, {"height": 0.7, "hole_diameter": 0.3,
                                                "thickness": 0.004}]}}).geometry()
    assert [(b.height, b.hole_diameter, b.thickness) for b in geo.baffles] == [
        (0.7, 0.3, 0.004), (0.2, 0.1, 0.003)]
    geo = case_from_dict({"baffles": {"count": 1, "heights": [0.63]}}).geometry()
    assert geo.baffles[0].height == 0.63


def test_paper_cases_load(cases_dir):
    for name, count in (("no_baffle", 0), ("one_baffle", 1), ("two_baffles", 2)):
        case = load_case(cases_dir / "paper" / f"{name}.toml")
        geo = case.geometry()
        assert len(geo.baffles) == count
        assert all(b.hole_diameter / case.tank.diameter == 0.5 for b in geo.baffles)
        assert case.numerics.end_time == 0.06
    load_case(cases_dir / "quick.toml")


def test_overrides(cases_dir):
    case = load_case(cases_dir / "paper" / "two_baffles.toml",
                     ["fuel.fill_height=0.8", "baffles.count=3", "load.acceleration='5 g'",
                      "title=hello world"])
    assert case.fuel.fill_height == 0.8
    assert len(case.geometry().baffles) == 3
    assert case.load.acceleration == pytest.approx(5 * STANDARD_GRAVITY)
    assert case.title == "hello world"


def test_resolved_round_trip(cases_dir):
    case = load_case(cases_dir / "paper" / "one_baffle.toml", ["load.profile='ramp'",
                                                                "load.ramp_time=0.002"])
    text = resolved_toml(case)
    again = case_from_dict(tomllib.loads(text))
    assert again == case
    assert "bulk_modulus = 2200000000.0" in text


def test_table_profile_values_accept_units():
    case = case_from_dict({"load": {"profile": "table", "table": [[0.0, "0 g"], [0.01, "10 g"]]}})
    assert case.load.table[1][1] == pytest.approx(10 * STANDARD_GRAVITY)


def test_fuel_volume_formula():
    geo = Case().geometry()
    assert geo.fuel_volume == pytest.approx(math.pi * 0.2**2 * 0.9, rel=1e-15)
