"""Velocity transfer onto a remeshed domain (D142): Q1 interpolation at the new nodes (exact for
fields linear in r and z; the kept boundary nodes keep their values bit for bit) and one
projection with the pressure operator, which removes the divergence a remesh leaves.
References: the linear field itself; a radial source field v = c (r, 0) (div v = 2c, every
node's G^T v nonzero), whose divergence the projection must remove to the splitting error
of the C-fractional step (measured below)."""

import numpy as np

from tankfsi.case import load_case
from tankfsi.fuel.setup import solver_for_case
from tankfsi.fuel.solver import StaticMesh
from tankfsi.fuel.transfer import discrete_divergence, interpolate_nodal, project_divergence_free
from tankfsi.mesh import tank_meshes
from tankfsi.mesh.remesh import remesh_fuel
from test_remesh import moved_points


def remeshed(name="one_baffle"):
    case = load_case(f"cases/paper/{name}.toml", ["numerics.element_size=0.02"])
    mesh = tank_meshes(case)[0]
    x = moved_points(mesh)
    new, kept = remesh_fuel(mesh, x)
    return case, mesh, x, new, kept


def test_interpolation_is_exact_for_linear_fields():
    case, mesh, x, new, kept = remeshed()
    linear = lambda p: np.column_stack([0.3 + 2 * p[:, 0] - p[:, 1],  # noqa: E731
                                        0.1 * p[:, 0] + 0.5 * p[:, 1]])
    out = interpolate_nodal(x, mesh.cells, linear(x), new.points, kept)
    np.testing.assert_allclose(out, linear(new.points), atol=1e-12)
    values = np.random.default_rng(0).normal(size=(len(x), 2))
    out = interpolate_nodal(x, mesh.cells, values, new.points, kept)
    assert np.array_equal(out[kept >= 0], values[kept[kept >= 0]])


def test_projection_removes_the_divergence():
    """A vertical source field v = (0, c z) (div v = c, tangential to the slip walls) on the
    remeshed (unstructured) no-baffle domain: one projection removes the divergence at the
    nodes where the pressure is solved for (all but the free surface) to under 5% (2.9%; the
    splitting error of H against G^T F^-1 G, first order in h: 0.6% and 0.3% at h = 0.02 and
    0.01 m on the structured mesh, 1.1% at 0.04 m)."""
    case = load_case("cases/paper/no_baffle.toml", ["numerics.element_size=0.02"])
    mesh = tank_meshes(case)[0]
    new, _ = remesh_fuel(mesh, mesh.points)
    solver = solver_for_case(case, new, StaticMesh(), wall_slip=True)
    v = np.zeros_like(new.points)
    v[:, 1] = 0.1 * new.points[:, 1]
    free = solver.pressure_solver.free
    before = np.abs(discrete_divergence(solver, v)[free]).sum()
    w = project_divergence_free(solver, v, 0.0)
    after = np.abs(discrete_divergence(solver, w)[free]).sum()
    assert after < 0.05 * before
    assert np.abs(w[new.boundary_nodes("wall"), 0]).max() < 1e-12  # slip wall: v . n = 0
    assert np.abs(w[new.boundary_nodes("bottom"), 1]).max() < 1e-12


def test_the_walk_from_a_hint_finds_the_cells_the_search_finds():
    """`locate` with a start cell per point (D166's remap: the same cell of the moved mesh)
    walks across faces; it must find what the centroid search finds, also for points many
    cells from their start and for the slit's doubled nodes."""
    from tankfsi.fuel.transfer import bilinear, locate

    case, mesh, x, new, kept = remeshed()
    cells = np.asarray(mesh.cells)
    rng = np.random.default_rng(1)
    which = rng.integers(0, len(cells), 3000)
    w = rng.random((3000, 4))
    targets = np.einsum("ka,kad->kd", w / w.sum(axis=1, keepdims=True), x[cells[which]])
    hint = (which + rng.integers(-40, 40, len(which))) % len(cells)
    for found in (locate(x, cells, targets), locate(x, cells, targets, hint=hint)):
        cell, xi = found
        at = np.einsum("ka,kad->kd", bilinear(xi), x[cells[cell]])
        np.testing.assert_allclose(at, targets, atol=1e-12)
