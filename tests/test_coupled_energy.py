"""Energy balance of the coupled tank (issue 5, `tankfsi.energy`):

    W_g(t) = K_F + K_S + U_S + D     (work of the frame acceleration = kinetic energy of fuel
                                      and shell + strain energy + viscous dissipation)

References and tolerances (measured values in brackets, docs/validation.md):
- the energy terms themselves on known fields (uniform flow, linear shear, the column's
  potential energy): exact quadrature, 1e-10;
- elastic piston (rigid disc on a spring under a plug-flow fuel column, slip walls): the
  semi-implicit step is the trapezoidal rule of a linear system (decision D41), so the balance
  holds to round-off: 1e-9 of the peak work over 60 ms [5e-14];
- the tank without baffle on the quick mesh (element_size 0.025 m), nonlinear shells, no-slip
  fuel, 60 ms (two cycles of the plate response): within 3% of the peak work [1.8%, a slow
  loss from the explicit convective terms of the C-fractional step; viscous dissipation is
  only 1.6e-5 of the budget];
- the shipped quick case (one baffle), 30 ms: the scheme never creates energy (stored <= work
  + 0.5% of the peak work) [it loses 12% of the peak work: the flow separating at the baffle
  edge is damped numerically on this coarse mesh, see docs/validation.md].
"""

import math

import numpy as np
import pytest

from tankfsi.case import case_from_dict, load_case
from tankfsi.energy import (EnergyBalance, fuel_body_power, fuel_dissipation_rate,
                            fuel_kinetic_energy, fuel_potential_energy)
from tankfsi.energy_balance import balance_error, energy_history
from tankfsi.model import build_model

RHO, R, HF = 815.0, 0.2, 0.9
M_F = RHO * math.pi * R**2 * HF


def test_energy_terms_of_known_fields(quick_case):
    """On the quick tank's fuel mesh (the cylinder R = 0.2 m filled to H_F = 0.9 m): a uniform
    axial velocity U has K_F = rho V U^2/2, no dissipation and power rho V g U; the shear flow
    v_z = gamma r (bilinear, so exact on Q1) dissipates mu gamma^2 V; the potential energy of
    the column in g = (0, -g0) is rho g0 V H_F/2. Tolerance 1e-10 (exact quadrature)."""
    model = build_model(load_case(quick_case))
    fuel = model.fuel
    V, x = math.pi * R**2 * HF, fuel.state.points
    U, gamma, g0 = 0.7, 3.0, 98.0
    fuel.state.v = np.c_[np.zeros(len(x)), np.full(len(x), U)]
    assert fuel_kinetic_energy(fuel) == pytest.approx(0.5 * RHO * V * U**2, rel=1e-10)
    assert abs(fuel_dissipation_rate(fuel)) < 1e-12
    assert fuel_body_power(fuel, np.array([0.0, -g0])) == pytest.approx(-RHO * V * g0 * U,
                                                                        rel=1e-10)
    fuel.state.v = np.c_[np.zeros(len(x)), gamma * x[:, 0]]
    mu = fuel.fuel.viscosity
    assert fuel_dissipation_rate(fuel) == pytest.approx(mu * gamma**2 * V, rel=1e-10)
    assert fuel_potential_energy(fuel, np.array([0.0, -g0])) == pytest.approx(
        RHO * g0 * V * HF / 2, rel=1e-10)


def test_piston_conserves_energy():
    mass = 20.0
    k = (2 * math.pi * 50.0) ** 2 * (mass + M_F)
    case = case_from_dict({
        "piston": {"mass": mass, "stiffness": k},
        "numerics": {"structure_model": "elastic_piston", "coupling": "semi-implicit",
                     "wall_slip": True, "element_size": 0.05, "edge_grading": 1.0,
                     "time_step": "fixed", "dt": 1e-4, "end_time": 0.06},
        "output": {"snapshot_interval": 0.0}})
    e = energy_history(build_model(case))
    assert e["work"].max() > 20.0  # ~ (m + m_F) a^2 / k: the run does something
    assert np.abs(e["stored"] - e["work"]).max() <= 1e-9 * e["work"].max()


@pytest.fixture(scope="module")
def quick_case():
    from conftest import CASES

    return CASES / "quick.toml"


def test_tank_energy_balance_without_baffle(quick_case):
    case = load_case(quick_case, ["baffles.count=0", "numerics.end_time=0.06",
                                  "output.snapshot_interval=0.0"])
    e = energy_history(build_model(case))
    peak = e["work"].max()
    assert peak > 20.0  # J; the plate deflects ~7 mm under the 10 g column
    assert np.abs(e["stored"] - e["work"]).max() <= 0.03 * peak
    assert 0 < e["dissipation"][-1] < 1e-3 * peak  # no-slip viscous dissipation is tiny
    # W_g includes the free-surface motion: its fuel part equals the potential-energy decrease
    # computed from the mesh geometry (the structure's share is g . M u, small).
    fuel_drop = e["potential_fuel"][0] - e["potential_fuel"]
    assert np.abs(fuel_drop - e["work"]).max() <= 0.02 * peak


def test_baffled_tank_never_creates_energy(quick_case):
    case = load_case(quick_case, ["numerics.end_time=0.03", "output.snapshot_interval=0.0"])
    e = energy_history(build_model(case))
    assert (e["stored"] - e["work"]).max() <= 5e-3 * e["work"].max()


@pytest.mark.slow
def test_3d_tank_energy_balance_without_baffle():
    """The 3D model (cases/3d/quick.toml: hexahedral fuel, MITC4 shells) over 60 ms keeps the
    energy balance of the axisymmetric model on the same (swept) mesh: the work of the frame
    acceleration minus the stored energy, relative to the peak work, 6.99% (3D) against 6.92%
    (axisymmetric) on this coarse mesh (0.05 m); the error is the mesh's (3.7% at 0.025 m, 0.3%
    on the paper mesh of docs/validation.md, both axisymmetric). Tolerance: within 0.5% of the
    peak of the axisymmetric value, and 8% absolute. 15 min on the 2-core VM at load ~6."""
    from conftest import CASES

    base = ["numerics.end_time=0.06", "output.snapshot_interval=0.0"]
    peak, error = balance_error(energy_history(build_model(load_case(CASES / "3d/quick.toml", base))))
    peak_2d, error_2d = balance_error(energy_history(build_model(
        load_case(CASES / "3d/quick.toml", base + ["model='axisymmetric'"]))))
    assert peak == pytest.approx(peak_2d, rel=0.02)  # ~31 J
    assert abs(error - error_2d) <= 0.005
    assert error <= 0.08
