"""Axisymmetric tank meshes: volume, tags, slits, orientation, grading, fuel-shell conformity.

Reference: the fuel volume is pi R^2 H_F exactly (baffles are zero-thickness slits, D4); the
cell volumes are exact (Pappus) for straight-sided quads, so the tolerance is 1e-10 relative.
"""

import math

import numpy as np
import pytest

from tankfsi.case import case_from_dict
from tankfsi.mesh import tank_meshes
from tankfsi.mesh.grading import axis_nodes, graded_segments

LAYOUTS = [(n, d) for n in range(0, 6) for d in (0.1, 0.2, 0.3)] + [(1, 0.05), (2, 0.35)]


def _case(n, hole, size=0.02, grading=0.25):
    return case_from_dict({"baffles": {"count": n, "hole_diameter": hole},
                           "numerics": {"element_size": size, "edge_grading": grading}})


@pytest.fixture(scope="module", params=LAYOUTS, ids=lambda p: f"{p[0]}baffles-DB{p[1]}")
def meshes(request):
    case = _case(*request.param)
    return case, *tank_meshes(case)


def test_volume_is_pi_r2_hf(meshes):
    case, fuel, _ = meshes
    exact = math.pi * (case.tank.diameter / 2) ** 2 * case.fuel.fill_height
    assert abs(fuel.volume() / exact - 1) < 1e-10


def test_cells_counter_clockwise(meshes):
    _, fuel, _ = meshes
    xy = fuel.points[fuel.cells]
    x, y = xy[..., 0], xy[..., 1]
    area = 0.5 * (x * np.roll(y, -1, 1) - np.roll(x, -1, 1) * y).sum(1)
    assert area.min() > 0


def test_named_boundaries_and_both_baffle_faces(meshes):
    case, fuel, _ = meshes
    n = case.baffles.count
    expected = {"axis", "bottom", "wall", "free_surface"} | {
        f"baffle{k}_{f}" for k in range(1, n + 1) for f in ("upper", "lower")}
    assert set(fuel.tags) == expected
    for name in expected:
        assert len(fuel.facets_of(name)) > 0, name
    R, HF = case.tank.diameter / 2, case.fuel.fill_height
    assert np.allclose(fuel.points[fuel.boundary_nodes("axis"), 0], 0.0)
    assert np.allclose(fuel.points[fuel.boundary_nodes("wall"), 0], R)
    assert np.allclose(fuel.points[fuel.boundary_nodes("bottom"), 1], 0.0)
    assert np.allclose(fuel.points[fuel.boundary_nodes("free_surface"), 1], HF)
    for k, baffle in enumerate(case.geometry().baffles, start=1):
        for face in ("upper", "lower"):
            pts = fuel.points[fuel.boundary_nodes(f"baffle{k}_{face}")]
            assert np.allclose(pts[:, 1], baffle.height)
            assert pts[:, 0].min() == pytest.approx(baffle.hole_radius, abs=1e-14)
            assert pts[:, 0].max() == pytest.approx(R, abs=1e-14)


def test_slit_nodes_duplicated_except_hole_edge(meshes):
    _, fuel, _ = meshes
    for k in range(1, sum(name.endswith("_upper") for name in fuel.tags) + 1):
        up, lo = fuel.boundary_nodes(f"baffle{k}_upper"), fuel.boundary_nodes(f"baffle{k}_lower")
        shared = np.intersect1d(up, lo)
        assert len(shared) == 1  # the free-edge (tip) node
        assert len(up) == len(lo)
        # every cell touching a slit node lies entirely on one side of the baffle
        z_b = fuel.points[up[0], 1]
        for nodes, side in ((np.setdiff1d(up, shared), 1), (np.setdiff1d(lo, shared), -1)):
            touching = np.isin(fuel.cells, nodes).any(axis=1)
            zc = fuel.points[fuel.cells[touching], 1].mean(axis=1)
            assert np.all(side * (zc - z_b) > 0)


def test_facets_oriented_outward(meshes):
    """Outward normal (t_z, -t_r) of each facet points away from its cell centroid."""
    _, fuel, _ = meshes
    a, b = fuel.points[fuel.facets[:, 0]], fuel.points[fuel.facets[:, 1]]
    t = b - a
    normal = np.column_stack([t[:, 1], -t[:, 0]])
    mid = 0.5 * (a + b)
    centroids = fuel.points[fuel.cells].mean(axis=1)
    # the owning cell is the one holding both facet nodes (node ids differ across a slit)
    owner = np.array([np.flatnonzero(np.isin(fuel.cells, f).sum(1) == 2)[0]
                      for f in fuel.facets])
    assert np.all(((mid - centroids[owner]) * normal).sum(1) > 0)


def test_shell_nodes_coincide_with_wetted_fuel_nodes(meshes):
    case, fuel, shell = meshes
    wetted = ["bottom", "wall"] + [n for n in fuel.tags if n.startswith("baffle")]
    wet = np.unique(np.concatenate([fuel.boundary_nodes(n) for n in wetted]))
    assert np.array_equal(np.sort(shell.fuel_nodes), wet)
    assert np.array_equal(fuel.points[shell.fuel_nodes], shell.points[shell.shell_nodes])
    # each wetted fuel facet is exactly one shell element (node-to-node, facet-to-element)
    fuel_to_shell = dict(zip(shell.fuel_nodes, shell.shell_nodes))
    elements = {frozenset(e) for e in shell.elements.tolist()}
    for name in wetted:
        for a, b in fuel.facets_of(name):
            assert frozenset((fuel_to_shell[a], fuel_to_shell[b])) in elements


def test_shell_parts_and_supports(meshes):
    case, _, shell = meshes
    R, H = case.tank.diameter / 2, case.tank.height
    n = case.baffles.count
    assert set(shell.parts) == {"bottom", "wall", "top"} | {f"baffle{k}" for k in range(1, n + 1)}
    assert np.array_equal(shell.points[shell.supports["bottom_edge"][0]], [R, 0.0])
    assert np.array_equal(shell.points[shell.supports["top_edge"][0]], [R, H])
    assert np.allclose(shell.points[shell.supports["axis"]], [[0, 0], [0, H]])
    for k, baffle in enumerate(case.geometry().baffles, start=1):
        nodes = shell.part_nodes(f"baffle{k}")
        assert shell.points[nodes[0], 0] == pytest.approx(baffle.hole_radius)
        assert nodes[-1] in shell.part_nodes("wall")  # rigid baffle-wall joint (shared node)
        thick = shell.element_thickness[shell.part_elements(f"baffle{k}")]
        assert np.all(thick == baffle.thickness)
    # the element chain of every part is connected and has no zero-length element
    lengths = np.linalg.norm(np.diff(shell.points[shell.elements], axis=1)[:, 0], axis=1)
    assert lengths.min() > 0


def test_grading_reaches_edge_size():
    """Cells next to special points are edge_grading x element_size; ratios <= 1.15."""
    h, h_min = 0.01, 0.0025
    nodes = np.array(axis_nodes([0.0, 0.1, 0.2], {0.1, 0.2}, h, h_min))
    sizes = np.diff(nodes)
    assert sizes.max() <= h * 1.05
    near = [sizes[np.argmin(np.abs(nodes[:-1] - x))] for x in (0.1,)]
    assert near[0] == pytest.approx(h_min, rel=1e-6)
    assert sizes[-1] == pytest.approx(h_min, rel=1e-6)
    ratios = sizes[1:] / sizes[:-1]
    assert np.all(ratios < 1.151) and np.all(ratios > 1 / 1.151)
    assert nodes[0] == 0.0 and nodes[-1] == 0.2
    segs = graded_segments([0.0, 0.3], set(), h, h_min)
    assert segs[0].ratio == 1.0 and segs[0].cells == 30


def test_mesh_generation_is_fast():
    import time

    case = _case(5, 0.2, size=0.01)
    tank_meshes(case)
    t0 = time.perf_counter()
    fuel, _ = tank_meshes(case)
    assert len(fuel.cells) > 5000
    assert time.perf_counter() - t0 < 2.0  # generous: ~0.05 s measured


def _wall_cells(fuel, shell):
    """Heights of the wetted wall's fuel cells (bottom to top) and the wall shell's elements."""
    z = np.unique(fuel.points[fuel.boundary_nodes("wall"), 1])
    wall = shell.part_elements("wall")
    lengths = np.linalg.norm(np.diff(shell.points[shell.elements[wall]], axis=1)[:, 0], axis=1)
    return np.diff(z), lengths


def test_top_wall_cell_at_least_surface_cell_min():
    """D163: with element_size below numerics.surface_cell_min the top row of fuel cells (the
    wetted wall's top cell, where the sliding contact node lives) is surface_cell_min tall, the
    cells under it grow to it with ratio <= 1.15, the volume is unchanged, and the wall shell
    shares the nodes (its top wetted element is as tall). Scaled: h = 0.02 m, minimum 0.05 m
    (the paper case's h = 0.0025 m, minimum 5 mm, in fuel_axes below)."""
    case = case_from_dict({"baffles": {"count": 1, "hole_diameter": 0.2},
                           "numerics": {"element_size": 0.02, "surface_cell_min": 0.05}})
    fuel, shell = tank_meshes(case)
    cells, lengths = _wall_cells(fuel, shell)
    assert cells[-1] >= 0.05 * (1 - 1e-9)
    # ratios <= 1.15, at the joint to the graded cells 1.15 x h / the graded cell below it
    # (0.0197 m of h = 0.02 m here: the graded segment ends a little under h)
    ratios = np.maximum(cells[1:] / cells[:-1], cells[:-1] / cells[1:])
    joint = np.argmax(ratios)
    assert ratios[joint] <= 1.15 * 0.02 / cells[joint] * (1 + 1e-9)
    assert np.all(np.delete(ratios, joint) < 1.151)
    assert np.any(np.isclose(lengths, cells[-1], rtol=1e-9))
    exact = math.pi * (case.tank.diameter / 2) ** 2 * case.fuel.fill_height
    assert abs(fuel.volume() / exact - 1) < 1e-10
    from tankfsi.mesh.grading import fuel_axes

    paper = case_from_dict({"baffles": {"count": 1, "hole_diameter": 0.2}})
    for h in (0.0035, 0.0025):
        _, z_segs = fuel_axes(paper.geometry(), h, 0.25, 0.005)
        top = z_segs[-1].nodes()
        assert top[-1] == paper.fuel.fill_height
        assert top[-1] - top[-2] == pytest.approx(0.005, rel=1e-9)  # was h (D160)


def test_surface_cell_rule_leaves_coarser_meshes_unchanged():
    """D163: element_size >= surface_cell_min (the paper-resolution h = 0.01 m and 0.005 m with
    the default 5 mm) gives the mesh of the plain grading, node for node."""
    for h in (0.01, 0.005):
        meshes = [tank_meshes(case_from_dict({"baffles": {"count": 1, "hole_diameter": 0.2},
                                              "numerics": {"element_size": h,
                                                           "surface_cell_min": s}}))
                  for s in (0.005, 0.0)]
        (fa, sa), (fb, sb) = meshes
        assert np.array_equal(fa.points, fb.points) and np.array_equal(fa.cells, fb.cells)
        assert np.array_equal(sa.points, sb.points)
