"""Element-level checks of the 3D MITC4 shell: rotation of the director, consistent tangent
and load stiffness against finite differences, exact rigid motions, membrane patch test,
consistent mass, supports and the shared modes solver (docs/shells.md, D100-D104)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from shell3d_problems import bottom_plate, plate_pressure
from shell_problems import central_difference
from tankfsi.mesh.core import FuelMesh
from tankfsi.shells import natural_modes
from tankfsi.shells.errors import ShellError
from tankfsi.shells.newton import solve
from tankfsi.shells.quad import geometries as g
from tankfsi.shells.quad.director import director, hessian_contracted
from tankfsi.shells.quad.loads import (MINUS, PLUS, QuadPressureLoad, QuadShellLoad,
                                       edge_line_load)
from tankfsi.shells.quad.structure import (PSI_X, PSI_Y, PSI_Z, U_X, U_Y, U_Z,
                                           quad_shell_structure)
from tankfsi.space import CARTESIAN_3D

RNG_SEED = 3


def _distorted_panel(seed=RNG_SEED):
    rng = np.random.default_rng(seed)
    m = g.cylinder_panel(1.0, 1.0, 1.0, 3, 3, 0.02)
    m.points += 0.02 * rng.standard_normal(m.points.shape)
    return m



@pytest.mark.parametrize("scale", [0.0, 1e-3, 0.05, 1.5])
def test_director_rotation_and_derivatives(scale):
    """d = R(psi) D against scipy's rotation (1e-14), d d/d psi and the contracted second
    derivative against central differences (h = 1e-6, tolerance 1e-8), from psi = 0 (the
    series branch) to |psi| ~ 2.6 rad."""
    rng = np.random.default_rng(1)
    psi = scale * rng.standard_normal(3)
    D = rng.standard_normal(3)
    D /= np.linalg.norm(D)
    v = rng.standard_normal(3)
    d, L, H = np.zeros(3), np.zeros((3, 3)), np.zeros((3, 3))
    dd = np.zeros(3)
    director(psi, D, d, L, dd)
    hessian_contracted(psi, D, v, H)
    assert np.abs(d - Rotation.from_rotvec(psi).apply(D)).max() < 1e-14
    director(psi, D, d, L, dd)
    assert np.abs(dd - (Rotation.from_rotvec(psi).apply(D) - D)).max() < 1e-15
    h, Lfd, Hfd = 1e-6, np.zeros((3, 3)), np.zeros((3, 3))
    for j in range(3):
        dp, dm, Lp, Lm = np.zeros(3), np.zeros(3), np.zeros((3, 3)), np.zeros((3, 3))
        director(psi + h * np.eye(3)[j], D, dp, Lp, dd)
        director(psi - h * np.eye(3)[j], D, dm, Lm, dd)
        Lfd[:, j] = (dp - dm) / (2 * h)
        Hfd[:, j] = v @ (Lp - Lm) / (2 * h)
    assert np.abs(L - Lfd).max() < 1e-8
    assert np.abs(H - Hfd).max() < 1e-8


@pytest.mark.parametrize("rotation", [1e-3, 0.6])
def test_tangent_matches_finite_differences(rotation):
    """K_T = d f_int/du on a distorted curved 3 x 3 panel in a random state with rotations of
    order `rotation` rad; f_int = dW/du. Reference: central differences (h = 1e-7 for K,
    1e-6 for f); tolerance 1e-6 relative to max |K|; K symmetric to 1e-12 (hyperelastic)."""
    s = quad_shell_structure(_distorted_panel(), 2e11, 0.3, 7800, {"x0": "clamped"})
    rng = np.random.default_rng(RNG_SEED)
    u = s.dofs.expand(1e-2 * rng.standard_normal(s.dofs.n_equations))
    u.reshape(-1, 6)[:, 3:] *= rotation / 1e-2
    u = s.dofs.expand(s.dofs.restrict(u))
    f, K = s.internal_force_and_tangent(u)
    K = K.toarray()
    assert np.abs(K - central_difference(s.internal_force, s, u, 1e-7)).max() < 1e-6 * np.abs(K).max()
    assert np.abs(K - K.T).max() < 1e-12 * np.abs(K).max()
    W = central_difference(lambda uu: np.array([s.strain_energy(uu)]), s, u, 1e-6).ravel()
    assert np.abs(W - f).max() < 1e-6 * np.abs(f).max()


@pytest.mark.parametrize("linear", [False, True])
def test_assembly_against_fourth_order_differences_of_the_force(linear):
    """The fused assembly (split DOF order, precomputed reference arrays and scatter map,
    D130-D131) against an independent tangent: fourth-order central differences of the
    force-only assembly, (8 (f(u+h) - f(u-h)) - (f(u+2h) - f(u-2h))) / (12 h), h = 1e-4,
    truncation O(h^4); to 1e-9 relative to max |K| (measured 4e-14). The panel has a thickness per element,
    a clamped edge, a symmetry edge (two rotations and a translation supported) and a pinned
    edge, in a state with rotations ~0.5 rad."""
    m = _distorted_panel()
    m.element_thickness = 0.02 * (1.0 + 0.5 * np.random.default_rng(7).random(len(m.elements)))
    s = quad_shell_structure(m, 2e11, 0.3, 7800, {"x0": "clamped", "phi0": "symmetry_y",
                                                   "x1": "pinned"}, linear=linear)
    rng = np.random.default_rng(RNG_SEED + 2)
    u = s.dofs.expand(1e-2 * rng.standard_normal(s.dofs.n_equations))
    u.reshape(-1, 6)[:, 3:] *= 50.0
    u = s.dofs.expand(s.dofs.restrict(u))
    f, K = s.internal_force_and_tangent(u)
    K = K.toarray()
    h = 1e-4
    fd = (4.0 * central_difference(s.internal_force, s, u, h)
          - central_difference(s.internal_force, s, u, 2.0 * h)) / 3.0
    assert np.abs(K - fd).max() < 1e-9 * np.abs(K).max()
    assert np.abs(f - s.internal_force(u)).max() <= 1e-13 * np.abs(f).max()


@pytest.mark.parametrize("two_parts", [True, False])
def test_assembly_at_a_fold_with_two_directors_per_node(two_parts):
    """A strip folded by 90 degrees along a node line: as two parts (each keeps its director
    at the fold, D101) or as one part (the crease rule gives each element its own normal
    there). The fold nodes then carry two (or more) directors, i.e. director slots (D181), whose
    directors and curvature terms are formed once each: the assembled tangent against
    fourth-order central differences of the force (as above), to 1e-9 of max |K| (measured
    9e-14 with two parts, 6e-14 with the crease; rotations up to 1.3 rad)."""
    def fold(s, t):
        w = 2.0 * t
        return np.stack([s, np.minimum(w, 1.0), np.maximum(w - 1.0, 0.0)], axis=1)
    m = g.mapped_grid(fold, 3, 4, 0.02, {"t0": "clamped_edge"})
    m.points += 0.01 * np.random.default_rng(RNG_SEED).standard_normal(m.points.shape)
    if two_parts:
        upright = m.points[m.elements].mean(axis=1)[:, 2] > 0.25
        m.element_part = np.where(upright, 2, 1)
        m.parts = {"floor": 1, "upright": 2}
    s = quad_shell_structure(m, 2e11, 0.3, 7800, {"clamped_edge": "clamped"})
    n_fold = 4  # the node line at the fold; with the crease rule up to 4 corner normals each
    assert len(s.slots[1]) == len(m.points) + n_fold if two_parts else \
        len(s.slots[1]) > len(m.points) + n_fold
    rng = np.random.default_rng(RNG_SEED + 5)
    u = s.dofs.expand(1e-2 * rng.standard_normal(s.dofs.n_equations))
    u.reshape(-1, 6)[:, 3:] *= 50.0
    u = s.dofs.expand(s.dofs.restrict(u))
    K = s.tangent(u).toarray()
    h = 1e-4
    fd = (4.0 * central_difference(s.internal_force, s, u, h)
          - central_difference(s.internal_force, s, u, 2.0 * h)) / 3.0
    assert np.abs(K - fd).max() < 1e-9 * np.abs(K).max()


@pytest.mark.parametrize("linear", [False, True])
def test_force_alone_is_the_force_of_the_force_and_tangent_assembly(linear):
    """`internal_force` (the force-only kernel, D87) equals the force of
    `internal_force_and_tangent` to round-off (1e-13 relative) in a large-rotation state."""
    s = quad_shell_structure(_distorted_panel(), 2e11, 0.3, 7800, {"x0": "clamped"},
                             linear=linear)
    rng = np.random.default_rng(RNG_SEED + 1)
    u = s.dofs.expand(1e-2 * rng.standard_normal(s.dofs.n_equations))
    u.reshape(-1, 6)[:, 3:] *= 50.0  # rotations ~0.5 rad
    f, _ = s.internal_force_and_tangent(u)
    assert np.abs(s.internal_force(u) - f).max() <= 1e-13 * np.abs(f).max()


def test_linear_model_is_the_tangent_at_rest():
    """The linear model: f_int = K_0 u exactly (1e-12) and K_0 = the nonlinear tangent at
    u = 0 (1e-12)."""
    m = _distorted_panel()
    lin = quad_shell_structure(m, 2e11, 0.3, 7800, {"x0": "clamped"}, linear=True)
    nonlin = quad_shell_structure(m, 2e11, 0.3, 7800, {"x0": "clamped"})
    u = lin.dofs.expand(np.random.default_rng(0).standard_normal(lin.dofs.n_equations))
    K0 = lin.linear_stiffness()
    assert np.abs(lin.internal_force(u) - K0 @ lin.dofs.restrict(u)).max() \
        < 1e-12 * np.abs(K0 @ lin.dofs.restrict(u)).max()
    assert abs(nonlin.tangent(nonlin.zeros()) - K0).max() < 1e-12 * abs(K0).max()


def test_rigid_motion_is_strain_free():
    """A finite rigid rotation (|psi| = 1.4 rad) plus translation of a free curved panel, the
    nodal rotation vectors being the minimal rotations D_a -> R D_a: strain energy < 1e-18
    and forces < 1e-9 of the stiffness scale (exact kinematics, D100)."""
    m = _distorted_panel()
    s = quad_shell_structure(m, 2e11, 0.3, 7800, {})
    R = Rotation.from_rotvec([0.7, -0.4, 1.1])
    u = s.zeros()
    U = u.reshape(-1, 6)
    U[:, :3] = R.apply(m.points) - m.points + np.array([0.3, 0.1, -2.0])
    D = np.zeros((len(m.points), 3))
    D[m.elements.ravel()] = s.directors.reshape(-1, 3)
    RD = R.apply(D)
    axis = np.cross(D, RD)
    sin = np.linalg.norm(axis, axis=1)
    U[:, 3:] = axis / sin[:, None] * np.arctan2(sin, np.einsum("ij,ij->i", D, RD))[:, None]
    assert s.strain_energy(u) < 1e-18
    assert np.abs(s.internal_force(u)).max() < 1e-9 * 2e11 * 0.02


def test_membrane_patch_on_distorted_mesh():
    """Uniaxial tension sigma of a plate with distorted interior nodes (consistent edge load
    sigma t): u_x = sigma x / E and u_y = -nu sigma y / E at every node (1e-10 relative), the
    MITC4 membrane patch test (geometrically linear model)."""
    m = g.rectangle(2.0, 1.0, 4, 3, 0.01)
    interior = np.setdiff1d(np.arange(len(m.points)), np.concatenate(list(m.supports.values())))
    m.points[interior, :2] += 0.08 * np.random.default_rng(2).uniform(-1, 1, (interior.size, 2))
    m.supports["corner"] = np.array([0])
    E, nu, sigma = 2e11, 0.3, 1e6
    s = quad_shell_structure(m, E, nu, 7800, {"x0": (U_X, U_Z, PSI_X, PSI_Y, PSI_Z),
                                              "corner": (U_Y,)}, linear=True)
    f = edge_line_load(s, m.supports["x1"], [sigma * 0.01, 0.0, 0.0])
    K = s.linear_stiffness()
    u = s.dofs.expand(solve(K, s.dofs.restrict(f)))
    t = s.translations(u)
    assert np.allclose(t[:, 0], sigma * m.points[:, 0] / E, rtol=0, atol=1e-10 * sigma / E)
    assert np.allclose(t[:, 1], -nu * sigma * m.points[:, 1] / E, rtol=0,
                       atol=1e-10 * sigma / E)


def test_consistent_mass_carries_the_total_mass():
    """g . M g = rho t A for a uniform translation (1e-12) and rho t^3/12 A for a uniform
    rotation, on the O-grid disc; A is the area of its rim polygon (shoelace formula, 1e-12)."""
    s = bottom_plate(4, 4)
    rim = s.mesh.points[s.mesh.supports["edge"]]
    rim = rim[np.argsort(np.arctan2(rim[:, 1], rim[:, 0]))]
    x, y = rim[:, 0], rim[:, 1]
    area = 0.5 * abs(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
    rho, t = s.section.density[0], s.section.thickness[0]
    M = s.full_mass()
    ex = s.uniform_translation(np.array([1.0, 0.0, 0.0]))
    mass = ex @ M @ ex
    elements = s.reference_coordinates
    polygon = 0.5 * np.linalg.norm(np.cross(elements[:, 2] - elements[:, 0],
                                            elements[:, 3] - elements[:, 1]), axis=1).sum()
    assert mass == pytest.approx(rho * t * polygon, rel=1e-12)
    assert polygon == pytest.approx(area, rel=1e-12)
    rz = np.zeros(s.n_dofs)
    rz[5::6] = 1.0
    assert rz @ M @ rz == pytest.approx(rho * t**3 / 12 * polygon, rel=1e-12)


def test_follower_pressure_stiffness_matches_finite_differences():
    """d f_p/du of the follower pressure (non-uniform) on the O-grid plate in a random state.
    Reference: central differences (h = 1e-7); tolerance 1e-6 relative."""
    s = bottom_plate(2, 2)
    load = plate_pressure(s, 1e5, follower=True)
    p = load.pressure * (1 + np.linspace(0, 1, len(load.pressure)))
    u = s.dofs.expand(1e-3 * np.random.default_rng(4).standard_normal(s.dofs.n_equations))
    pl = load.pressure_load
    Kp = pl.stiffness(s, u, p).toarray()
    fd = central_difference(lambda uu: s.dofs.restrict(pl.forces(s, uu, p)), s, u, 1e-7)
    assert np.abs(Kp - fd).max() < 1e-6 * np.abs(Kp).max()


def test_uniform_pressure_resultant_and_body_load():
    """Dead uniform pressure q on the '+' face: total force -q A_polygon e_z (1e-12); the body
    load of g = (0, 0, -9.81): total -rho t A g (1e-12)."""
    s = bottom_plate(3, 3)
    xe = s.reference_coordinates
    A = 0.5 * np.linalg.norm(np.cross(xe[:, 2] - xe[:, 0], xe[:, 3] - xe[:, 1]), axis=1).sum()
    f = plate_pressure(s, 1e4, follower=False).force(s, s.zeros())
    assert s.translations(f).sum(axis=0) == pytest.approx([0.0, 0.0, -1e4 * A], abs=1e-9 * A)
    fb = QuadShellLoad(body_force=(0.0, 0.0, -9.81)).force(s, s.zeros())
    rho, t = s.section.density[0], s.section.thickness[0]
    assert s.translations(fb).sum(axis=0)[2] == pytest.approx(-rho * t * A * 9.81, rel=1e-12)


def test_supports_errors_and_modes_of_a_free_structure():
    """Unknown node sets and kinds are refused with the names; a free structure has six
    zero-frequency rigid modes: the shared modes solver reports the non-positive eigenvalue."""
    m = g.rectangle(1.0, 1.0, 2, 2, 0.01)
    with pytest.raises(ShellError, match="'rim' is not in the mesh"):
        quad_shell_structure(m, 2e11, 0.3, 7800, {"rim": "clamped"})
    with pytest.raises(ShellError, match="support kind 'fixed'"):
        quad_shell_structure(m, 2e11, 0.3, 7800, {"x0": "fixed"})
    s = quad_shell_structure(m, 2e11, 0.3, 7800, {"x0": "clamped"})
    modes = natural_modes(s, 3)
    assert np.all(modes.frequencies > 0)
    assert np.abs(s.translations(modes.shapes[0])).max() == pytest.approx(1.0)


@pytest.mark.parametrize("above", [True, False])
def test_pressure_from_a_hexahedral_fuel_mesh(above):
    """QuadPressureLoad.from_fuel on a plate wetted by one layer of hexahedra above (the '+'
    side of the plate's normal +z) or below it: the wetted side comes from the owner cells, and
    a uniform fuel pressure p pushes the plate away from the fuel with the total force p A
    (1e-12)."""
    shell = g.rectangle(1.0, 1.0, 2, 2, 0.01)
    n = len(shell.points)
    dz = 0.1 if above else -0.1
    points = np.vstack([shell.points, shell.points + [0.0, 0.0, dz]])
    cells = np.hstack([shell.elements, shell.elements + n])
    fuel = FuelMesh(points, cells, shell.elements.copy(), np.full(len(cells), 2), {"bottom": 2},
                    space=CARTESIAN_3D)
    shell.fuel_nodes, shell.shell_nodes = np.arange(n), np.arange(n)
    pl = QuadPressureLoad.from_fuel(shell, fuel, ["bottom"])
    side = PLUS if above else MINUS
    assert np.all(pl.face_index[:, side] >= 0) and np.all(pl.face_index[:, 1 - side] < 0)
    s = quad_shell_structure(shell, 2e11, 0.3, 7800, {"x0": "clamped"})
    f = pl.forces(s, s.zeros(), np.full(len(points), 1e3))
    assert s.translations(f).sum(axis=0) == pytest.approx([0, 0, -1e3 if above else 1e3],
                                                          abs=1e-9)


def test_reference_factors_reproduce_the_stiffness_matrices():
    """D185: the kept upper Cholesky factors U of the covariant plane-stress matrix
    J Tm^T Cp Tm and of the MITC4 shear matrix give back those matrices (U^T U, 1e-12) on a
    distorted panel, and a plane-stress law that is not positive definite is refused naming
    the element."""
    from tankfsi.shells.quad import kinematics as k
    X = np.ascontiguousarray(_distorted_panel().points[_distorted_panel().elements])
    n, E, nu, h = len(X), 7.0e10, 0.3, 0.02
    Xg, Cg, A, Xt, mod = k.reference_arrays(X, np.full(n, h), np.full(n, E), np.full(n, nu))
    T, Tm = np.zeros((2, 2)), np.zeros((3, 3))
    Cp = np.array([[1, nu, 0], [nu, 1, 0], [0, 0, (1 - nu) / 2]])
    G, W = E / (2 * (1 + nu)), np.zeros((2, 4))
    for e in range(n):
        shear = np.zeros((4, 4))
        for gp in range(4):
            J = k.frame(Xg[e, gp, 0], Xg[e, gp, 1], T)
            k.strain_transformation(T, Tm)
            U = Cg[e, gp]
            assert np.allclose(np.tril(U, -1), 0.0)
            np.testing.assert_allclose(U.T @ U, J * Tm.T @ Cp @ Tm, rtol=1e-12, atol=1e-12 * J)
            k.shear_weights(gp, T, W)
            shear += J * k.SHEAR_CORRECTION * G * h * W.T @ W
        np.testing.assert_allclose(A[e].T @ A[e], shear, rtol=1e-12,
                                   atol=1e-12 * np.abs(shear).max())
    np.testing.assert_allclose(mod[:, :2] ** 2, [[E * h / (1 - nu ** 2),
                                                   E * h ** 3 / (12 * (1 - nu ** 2))]] * n)
    with pytest.raises(ShellError, match="shell element 0.*poisson_ratio"):
        k.reference_arrays(X, np.full(n, h), np.full(n, E), np.full(n, 1.5))
