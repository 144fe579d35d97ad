"""The space objects (D90): measure, frame vectors, reference elements, volumes, Eq. (37)
length. References: exact polynomial integrals and closed-form volumes (round-off tolerances)."""

import math

import numpy as np
import pytest

from tankfsi.case import Case, Load
from tankfsi.cells.reference import hex8, line2, quad4
from tankfsi.mesh import FuelMesh, tank_meshes
from tankfsi.space import AXISYMMETRIC, CARTESIAN_3D, space_of


@pytest.mark.parametrize("ref", [line2(), quad4(), hex8()])
def test_reference_elements_are_partitions_of_unity_with_exact_gauss_rules(ref):
    np.testing.assert_allclose(ref.phi.sum(axis=1), 1.0, atol=1e-15)
    np.testing.assert_allclose(ref.dphi.sum(axis=1), 0.0, atol=1e-15)
    dim = ref.corners.shape[1]
    assert ref.weights.sum() == pytest.approx(2.0**dim, rel=1e-15)  # volume of [-1, 1]^dim
    # the basis reproduces linear functions: sum_a N_a xi_a is the Gauss point (+-1/sqrt 3 in
    # every co-ordinate) and sum_a dN_a/dxi_j xi_a,k = delta_jk
    xq = ref.phi @ ref.corners
    np.testing.assert_allclose(np.abs(xq), 1 / np.sqrt(3), rtol=1e-15)
    assert len({tuple(np.sign(x)) for x in xq}) == 2**dim
    grad = np.einsum("qaj,ak->qjk", ref.dphi, ref.corners)
    np.testing.assert_allclose(grad, np.broadcast_to(np.eye(dim), grad.shape), atol=1e-15)


def test_hex8_edges_and_pairs():
    ref = hex8()
    assert len(ref.edges) == 12 and len(ref.node_pairs) == 28
    lengths = np.linalg.norm(ref.corners[ref.edges[:, 1]] - ref.corners[ref.edges[:, 0]], axis=1)
    np.testing.assert_allclose(lengths, 2.0)  # every edge of [-1, 1]^3 joins neighbours


def test_3d_cell_volumes_exact_for_trilinear_hexahedra():
    """A unit cube, and a box sheared and stretched by an affine map (volume = det)."""
    cube = 0.5 * (hex8().corners + 1.0)
    A = np.array([[2.0, 0.3, 0.1], [0.0, 1.5, 0.2], [0.1, 0.0, 0.5]])
    points = np.vstack([cube, cube @ A.T + [1.0, 2.0, 3.0]])
    cells = np.array([np.arange(8), np.arange(8, 16)])
    v = CARTESIAN_3D.cell_volumes(points, cells)
    np.testing.assert_allclose(v, [1.0, np.linalg.det(A)], rtol=1e-14)


def test_axisymmetric_measure_and_volume_of_the_tank():
    case = Case()
    fuel, _ = tank_meshes(case)
    assert fuel.space is AXISYMMETRIC
    R, H = 0.5 * case.tank.diameter, case.fuel.fill_height
    assert fuel.volume() == pytest.approx(math.pi * R**2 * H, rel=1e-12)
    x = np.array([[0.1, 0.3], [0.2, 0.9]])
    np.testing.assert_allclose(AXISYMMETRIC.measure(x), 2 * math.pi * x[:, 0])
    np.testing.assert_allclose(CARTESIAN_3D.measure(np.ones((4, 3))), 1.0)


def test_frame_vectors_and_body_force():
    load = Load(acceleration="10 g", direction=[0.0, 0.0, 1.0], gravity=True)
    g = AXISYMMETRIC.body_force(load, 0.0)
    np.testing.assert_allclose(g, [0.0, -11 * 9.80665])
    np.testing.assert_allclose(CARTESIAN_3D.body_force(load, 0.0), [0.0, 0.0, -11 * 9.80665])
    lateral = Load(acceleration=2.0, direction=[1.0, 0.0, 0.0])
    np.testing.assert_allclose(CARTESIAN_3D.body_force(lateral, 0.1), [-2.0, 0.0, 0.0])
    np.testing.assert_allclose(AXISYMMETRIC.to_frame(np.array([[1.0, 2.0]])), [[1.0, 0.0, 2.0]])
    assert AXISYMMETRIC.vertical == 1 and CARTESIAN_3D.vertical == 2
    np.testing.assert_allclose(CARTESIAN_3D.up(), [0.0, 0.0, 1.0])


def test_eq37_length_is_the_smallest_node_distance_of_a_cell():
    """D91: the quad kernel (cells.quad4) equals the brute-force minimum over every node pair
    of every cell (the reference element's node_pairs), diagonals included."""
    fuel, _ = tank_meshes(Case())
    pairs = quad4().node_pairs
    d = fuel.points[fuel.cells[:, pairs[:, 1]]] - fuel.points[fuel.cells[:, pairs[:, 0]]]
    assert fuel.min_node_distance() == pytest.approx(np.sqrt((d * d).sum(-1)).min(), rel=1e-15)
    quad = np.array([[0.0, 0.0], [1.0, 0.0], [1.05, 0.02], [0.05, 0.02]])  # sheared flat
    flat = FuelMesh(quad, np.array([[0, 1, 2, 3]]), np.zeros((0, 2), int), np.zeros(0, int), {})
    assert flat.min_node_distance() == pytest.approx(math.hypot(0.05, 0.02))


def test_unknown_model_is_refused_clearly():
    with pytest.raises(ValueError, match="model = 'x'"):
        space_of("x")
    case = Case().model_copy(update={"model": "x"})
    with pytest.raises(NotImplementedError, match="model = 'x'.*axisymmetric, 3d"):
        tank_meshes(case)


def test_solver_defaults_by_space():
    assert AXISYMMETRIC.solver_choice("pressure", "auto") == "lu-cg"
    assert AXISYMMETRIC.solver_choice("coupled", "auto") == "block-lu"
    # D115: the 3D defaults by the 3D measurement (block LU to the paper's sizes and beyond)
    assert CARTESIAN_3D.solver_choice("pressure", "auto") == "lu-cg"
    assert CARTESIAN_3D.solver_choice("coupled", "auto") == "block-lu"
    assert CARTESIAN_3D.solver_choice("coupled", "schur") == "schur"
    # D183: METIS nested dissection for the 3D factorizations, SuperLU's minimum degree in 2D
    assert AXISYMMETRIC.solver_choice("ordering", "auto") == "mmd"
    assert CARTESIAN_3D.solver_choice("ordering", "auto") == "nested-dissection"
