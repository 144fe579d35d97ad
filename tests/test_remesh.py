"""Remeshing of the current axisymmetric fuel domain (D142, issue 13): gmsh meshes the moved
domain anew, keeping every boundary node. References: the exact invariants (boundary nodes and
tags kept bit for bit, the slit copies coincident and split above/below the baffle, the fuel
volume of the same polygon to 1e-12 relative), valid all-quad cells."""

import numpy as np
import pytest

from tankfsi.ale.topology import duplicated_nodes, node_roles
from tankfsi.case import load_case
from tankfsi.cells.measures import measures_for
from tankfsi.mesh import tank_meshes
from tankfsi.mesh.remesh import remesh_fuel


def moved_points(mesh):
    """A smooth motion of every node (baffles bent by up to 3 mm, the surface waved, the bottom
    bulged), the same for both copies of a slit node."""
    r, z = mesh.points[:, 0], mesh.points[:, 1]
    x = mesh.points.copy()
    x[:, 1] += -0.003 * (1 - (r / 0.2) ** 2) * np.cos(np.pi * z) + 0.002 * np.cos(9 * r) * z
    x[:, 0] += 0.001 * np.sin(np.pi * r / 0.2) * np.sin(3 * z)
    return x


@pytest.mark.parametrize("name", ["no_baffle", "two_baffles"])
def test_remesh_keeps_the_boundary_and_the_volume(name):
    case = load_case(f"cases/paper/{name}.toml", ["numerics.element_size=0.02"])
    mesh = tank_meshes(case)[0]
    x = moved_points(mesh)
    new, kept = remesh_fuel(mesh, x)
    measures = measures_for(mesh.space.cell_type)
    old_volume = measures.volume(x, mesh.cells)
    assert abs(new.volume() / old_volume - 1) < 1e-12
    quality = measures.mesh_measures(new.points, new.cells)[0]
    assert quality > 0.3 and new.cells.shape[1] == 4
    assert new.tags == mesh.tags
    for tag_name in mesh.tags:  # every boundary node kept, with its tag and position
        nodes = new.boundary_nodes(tag_name)
        np.testing.assert_array_equal(np.sort(kept[nodes]), mesh.boundary_nodes(tag_name))
        assert np.array_equal(new.points[nodes], x[kept[nodes]])
    boundary = np.unique(mesh.facets)
    assert np.isin(boundary, kept).all() and (kept[np.unique(new.facets)] >= 0).all()
    tie_from, tie_to = duplicated_nodes(new.points)
    assert len(tie_from) == len(duplicated_nodes(mesh.points)[0])
    for k in range(1, len(case.geometry().baffles) + 1):  # upper copies only above the slit
        upper = new.boundary_nodes(f"baffle{k}_upper")
        lower = new.boundary_nodes(f"baffle{k}_lower")
        z_b = new.points[lower, 1].mean()
        for nodes, side in ((np.setdiff1d(upper, lower), 1), (np.setdiff1d(lower, upper), -1)):
            cells = np.isin(new.cells, nodes).any(axis=1)
            centre = new.points[new.cells[cells]].mean(axis=1)[:, 1]
            assert np.all(side * (centre - z_b) > 0)
    roles, before = node_roles(new, wall_slip=False), node_roles(mesh, wall_slip=False)
    np.testing.assert_array_equal(kept[roles.chain_nodes], before.chain_nodes)  # same chains


def test_remesh_leaves_the_gmsh_options_as_it_found_them():
    """gmsh's options are process-global: the structured meshers (transfinite blocks, the 3D
    O-grid) after a remesh must get the mesh they get without one."""
    case = load_case("cases/paper/one_baffle.toml", ["numerics.element_size=0.02"])
    before = tank_meshes(case)[0]
    remesh_fuel(before, moved_points(before))
    after = tank_meshes(case)[0]
    assert np.array_equal(before.points, after.points)
    assert np.array_equal(before.cells, after.cells)
