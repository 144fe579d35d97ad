"""The remesher's split fallback (D143): gmsh's mesh on every second boundary node, each cell
split into quads at its centroid and edge midpoints, the boundary midpoints placed at the
skipped boundary nodes. References: the exact invariants of a remesh that keeps the boundary
(every boundary node a node of the new mesh at its position, every boundary facet one cell
edge and no other boundary edge, the area of the same polygon to 1e-12 relative) and valid
quads (positive scaled Jacobian; in an acute corner of angle alpha about sin(alpha), the
corner cell's own angle, so above 0.3 for the 26-degree spike of the thin-layer study case)."""

import numpy as np
import pytest

from tankfsi.case import load_case
from tankfsi.cells.measures import min_scaled_jacobian
from tankfsi.mesh import remesh, tank_meshes
from tankfsi.mesh.axisymmetric import _counter_clockwise, gmsh_session
from tankfsi.mesh.subdivided import ParityError, coarse_boundary, split_into_quads

import test_remesh

SPIKE = np.radians(26.0)


def spike_domain(n_axis=24, n_tip=8, n_bottom=8):
    """An axis (r = 0) from z = 0 to 1, a free surface falling from the tip at (0, 1) at 26
    degrees from the axis and then flat, a wall and a bottom: the outer loop
    (counter-clockwise, fuel on the left), about evenly spaced (an even number of facets)."""
    tip_len = 0.3
    flank = np.array([np.sin(SPIKE), -np.cos(SPIKE)]) * tip_len
    s = np.arange(1, n_tip + 1) / n_tip
    surface = np.array([[0.0, 1.0]]) + s[:, None] * flank  # tip down its flank
    r_end = surface[-1, 0]
    flat = np.stack([np.linspace(r_end, 0.6, 9)[1:], np.full(8, surface[-1, 1])], axis=1)
    wall = np.stack([np.full(n_bottom, 0.6), np.linspace(surface[-1, 1], 0, n_bottom + 1)[1:]],
                    axis=1)
    bottom = np.stack([np.linspace(0.6, 0, n_bottom + 1)[1:], np.zeros(n_bottom)], axis=1)
    axis = np.stack([np.zeros(n_axis - 1), np.linspace(0, 1, n_axis + 1)[1:-1]], axis=1)
    clockwise = np.vstack([[[0.0, 1.0]], surface, flat, wall, bottom, axis])
    x = clockwise[::-1].copy()
    return x, np.arange(len(x))


def shoelace(points, cells):
    xy = points[cells]
    return 0.5 * (xy[..., 0] * np.roll(xy[..., 1], -1, 1)
                  - np.roll(xy[..., 0], -1, 1) * xy[..., 1]).sum(axis=1)


def boundary_edges(cells):
    """The edges of exactly one cell (sorted node pairs)."""
    edges = np.sort(np.stack([cells, np.roll(cells, -1, axis=1)], axis=-1).reshape(-1, 2), 1)
    unique, count = np.unique(edges, axis=0, return_counts=True)
    return {tuple(e) for e in unique[count == 1].tolist()}


def node_of(points, x):
    at = {tuple(p): i for i, p in enumerate(points)}
    return np.array([at.get(tuple(p), -1) for p in x])


@pytest.mark.parametrize("recombine", [True, False])
def test_split_mesh_of_an_acute_corner_keeps_the_boundary_and_the_area(recombine):
    x, loop = spike_domain()
    assert len(loop) % 2 == 0
    with gmsh_session():
        points, cells = remesh._split_mesh(x, loop, [], recombine)
    cells = _counter_clockwise(points, cells)
    assert cells.shape[1] == 4
    quality = min_scaled_jacobian("quad", points, cells)[0]
    assert quality > 0.3, quality  # the corner cells' sin(26 deg) = 0.44, less the split's skew
    node = node_of(points, x)
    assert (node >= 0).all()  # every boundary node, at its exact position
    expected = {tuple(sorted(e)) for e in zip(node[loop], np.roll(node[loop], -1))}
    assert boundary_edges(cells) == expected  # node to node, nothing added on the boundary
    area = shoelace(x, loop[None, :])[0]
    assert shoelace(points, cells).sum() == pytest.approx(area, rel=1e-12)
    assert (shoelace(points, cells) > 0).all()


def test_the_spike_is_a_coarse_corner():
    """The parity of the coarse loop keeps the sharpest corner: the tip is not a skipped
    node, whichever node the loop starts at."""
    x, loop = spike_domain()
    tip = int(np.flatnonzero((x == [0.0, 1.0]).all(axis=1))[0])
    for shift in (0, 1):
        coarse, _, midpoint = coarse_boundary(x, np.roll(loop, shift), [])
        assert tip in coarse and tip not in midpoint.values()
        assert len(coarse) == len(loop) // 2 and len(midpoint) == len(coarse)


def test_odd_chains_are_refused():
    x, loop = spike_domain()
    with pytest.raises(ParityError, match="odd"):
        coarse_boundary(x, loop[:-1], [])
    slit = np.array([[loop[3], 100], [100, 101], [101, 102]])
    x = np.vstack([x, np.zeros((103 - len(x), 2))])
    with pytest.raises(ParityError, match="slit has an odd"):
        coarse_boundary(x, loop, [slit])


def test_split_into_quads_of_a_triangle_and_a_quad():
    """Two cells sharing an edge: 3 + 4 quads, the shared edge's midpoint one node, the
    placed boundary midpoint where it was asked for, the area kept."""
    points = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.5, 1.6]])
    quad, triangle = np.array([[0, 1, 2, 3]]), np.array([[3, 2, 4]])
    fine = np.array([[0.5, -0.1]])  # the bottom edge's midpoint, moved off the chord
    new, cells, placed = split_into_quads(points, [triangle, quad], {(0, 1): 0}, fine)
    assert cells.shape == (7, 4)
    assert len(new) == 5 + 6 + 2  # corners, six distinct edges, two centroids
    assert (new == fine[0]).all(axis=1).sum() == 1 and (new[placed] == fine).all()
    area = 1.0 + 0.5 * 0.6 + 0.5 * 0.1  # the quad, the triangle, the bottom's new dent
    assert shoelace(new, cells).sum() == pytest.approx(area, rel=1e-12)
    assert (shoelace(new, cells) > 0).all()


@pytest.mark.parametrize("name", ["no_baffle", "two_baffles"])
def test_the_fallback_alone_remeshes_the_paper_domains(name, monkeypatch):
    """With no recombination attempt (as when all of them fail) remesh_fuel's result is the
    split mesh, and it passes every check of the recombined remesh (tags, slit copies split
    above and below, chains, volume to 1e-12), with about the nodes of the old mesh (measured
    1.37x on these strongly graded h = 0.02 m meshes, whose small boundary spacing the sizes
    carry into the interior; 1.04x on the thin-layer study case at h = 0.01 m)."""
    monkeypatch.setattr(remesh, "ATTEMPTS", ())
    test_remesh.test_remesh_keeps_the_boundary_and_the_volume(name)
    case = load_case(f"cases/paper/{name}.toml", ["numerics.element_size=0.02"])
    mesh = tank_meshes(case)[0]
    new, _ = remesh.remesh_fuel(mesh, test_remesh.moved_points(mesh))
    quality = min_scaled_jacobian("quad", new.points, np.ascontiguousarray(new.cells))[0]
    assert quality > 0.3 and 0.8 < len(new.points) / len(mesh.points) < 1.5


def test_the_last_mesher_goes_first(monkeypatch):
    """D146: with first = 'split' the split mesh is tried before gmsh's direct meshes and,
    reaching the quality asked for, is the only attempt; the run's memory of the mesher is
    the last accepted remesh's (default 'direct')."""
    from tankfsi.remeshing import _last_mesher
    from tankfsi.model import RemeshLog

    case = load_case("cases/paper/no_baffle.toml", ["numerics.element_size=0.02"])
    mesh = tank_meshes(case)[0]
    calls = []
    real_split, real_direct = remesh._split_mesh, remesh._all_quads
    monkeypatch.setattr(remesh, "_split_mesh",
                        lambda *a: calls.append("split") or real_split(*a))
    monkeypatch.setattr(remesh, "_all_quads",  # the direct meshes' last stage
                        lambda *a: calls.append("direct") or real_direct(*a))
    monkeypatch.setattr(remesh, "GOOD_QUALITY", 0.2)
    new, _, mesher = remesh.remesh_fuel_with(mesh, test_remesh.moved_points(mesh), "split")
    assert mesher == "split" and calls[0] == "split" and "direct" not in calls
    log = RemeshLog()
    assert _last_mesher(log) == "direct"
    log.events = [{"accepted": True, "mesher": "split"}, {"accepted": False, "mesher": ""},
                  {"accepted": True}]  # a checkpoint written before D146 has no mesher
    assert _last_mesher(log) == "split"
