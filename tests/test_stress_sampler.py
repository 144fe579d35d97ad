"""The 3D history rows' stresses (D137): `StressSampler` against the full patch recovery of
`shell_stresses` (the fields' stresses), to round-off (1e-12 of the largest value), at the
nodes, element corners and Gauss points a row reads; and a 3D run's row through
`ShellResponse.sample` against the row of the full recovery."""

from dataclasses import replace

import numpy as np
import pytest

from tankfsi.case import load_case
from tankfsi.model import build_model
from tankfsi.probes import ProbeSet, UserProbes, frame_probes
from tankfsi.responses import SURFACES, ShellResponse
from tankfsi.shells.build import structure_stresses
from tankfsi.shells.quad.stress import StressSampler, shell_stresses

TOL = 1e-12


@pytest.fixture(scope="module")
def model(request):
    case = load_case(request.config.rootpath / "cases" / "3d" / "quick.toml",
                     ["baffles.count=1", "baffles.hole_diameter=0.2", "baffles.thickness=0.003"])
    return build_model(case)


def _displacement(structure, seed=5):
    """Random nodal displacements and rotations of 1e-3 (m, rad)."""
    rng = np.random.default_rng(seed)
    x = structure.dofs.expand(rng.standard_normal(structure.dofs.n_equations))
    return 1e-3 * x


def test_sampler_equals_the_full_recovery(model):
    structure = model.structure
    mesh = structure.mesh
    u = _displacement(structure)
    full = shell_stresses(structure, u)
    top_bottom = lambda d: np.maximum(d["top"], d["bottom"])  # noqa: E731
    rng = np.random.default_rng(1)
    nodes = np.sort(rng.choice(len(mesh.points), 25, replace=False))
    slots = rng.choice(4 * len(mesh.elements), 40, replace=False)
    elements = np.flatnonzero(mesh.element_part == mesh.parts["baffle1"])
    sampler = StressSampler(structure, nodes, slots, elements)
    assert len(sampler.elements) < len(mesh.elements)  # only the patches it needs
    at_nodes, corners, points = sampler(u)
    for got, want in [(at_nodes, top_bottom(full.nodal_von_mises)[nodes]),
                      (corners, top_bottom(full.element_nodal_von_mises).ravel()[slots]),
                      (points, top_bottom(full.von_mises)[elements])]:
        assert np.abs(got - want).max() <= TOL * np.abs(want).max()


def test_a_3d_history_row_equals_the_row_of_the_full_recovery(model):
    case = model.case
    u = _displacement(model.structure, seed=7)
    model.partner.state = replace(model.partner.state, u=u)
    response = ShellResponse(case, model)
    probes = ProbeSet(response.probes, UserProbes(case.output.probes, model.fuel_mesh,
                                                  model.shell_mesh),
                      frame_probes(case, model.fuel_mesh))
    row = response.sample(probes)
    s = structure_stresses(model.structure, u)
    nodal = np.maximum(s.nodal_von_mises["inner"], s.nodal_von_mises["outer"])
    want = probes.sample(model, nodal)
    assert row.keys() == want.keys()
    for key, value in want.items():
        assert abs(row[key] - value) <= TOL * max(abs(value), 1.0), key
    point = np.max([s.von_mises[k] for k in SURFACES], axis=0)
    for part, value in response.ip_max.items():
        expected = point[model.shell_mesh.part_elements(part)].max()
        assert value == pytest.approx(expected, rel=TOL)
    corner = np.max([s.element_nodal_von_mises[k] for k in SURFACES], axis=0).ravel()
    np.testing.assert_allclose(response.figure_data.stress[-1],
                               corner[response.figure_data.stress_index], rtol=TOL, atol=0)
