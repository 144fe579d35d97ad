"""(S2-1) boundary rules (decisions D30, D32) and the mesh velocity, on the paper's meshes.

Reference: the exact constraints themselves (r = 0 on the axis, wetted nodes at x^c + v* dt
under no-slip, slit copies coincident, free surface on the polyline through its (S1) positions,
slip walls on their straight lines). Tolerance: 1e-12 m (round-off of metre-sized co-ordinates).
"""

import numpy as np
import pytest
from ale_fields import XI, numerics, paper_mesh, sloshing_velocity
from scipy.special import j0

from tankfsi.ale import ALEMotion

R, H_F, G = 0.2, 0.9, 10 * 9.80665
TOL = 1e-12


def wetted_nodes(mesh):
    return np.concatenate([mesh.boundary_nodes(n) for n in mesh.tags
                           if n not in ("free_surface", "axis")])


def disturbed_velocity(mesh, x, seed=0):
    """Sloshing flow plus a random jitter of 0.2 m/s: every node moves, the mesh distorts."""
    v = sloshing_velocity(x, 0.01, (0.02, 0.01), R, H_F, G)
    return v + 0.2 * np.random.default_rng(seed).normal(size=x.shape)


def distance_to_polyline(points, polyline):
    a, b = polyline[:-1], polyline[1:]
    ab = b - a
    w = np.clip(((points[:, None] - a) * ab).sum(-1) / (ab**2).sum(-1), 0, 1)
    gap = points[:, None] - (a + w[..., None] * ab)
    return np.sqrt((gap**2).sum(-1)).min(axis=1)


@pytest.mark.parametrize("name", ["one_baffle", "two_baffles"])
def test_no_slip_boundaries_after_smoothing(name):
    mesh = paper_mesh(name)
    ale = ALEMotion(mesh, numerics(name, smoothing="every_step"))
    x, dt = mesh.points.copy(), 2e-3
    v = disturbed_velocity(mesh, x)
    wet = wetted_nodes(mesh)
    v[wet] = [0.0, 0.01]  # the tank rises rigidly at 1 cm/s, no-slip: the fuel follows it
    update = ale.step(x, v, dt)
    xf = update.points
    assert update.smoothed and update.max_smoothing_shift > 1e-4
    assert np.all(xf[mesh.boundary_nodes("axis"), 0] == 0.0)
    assert np.abs(xf[wet] - (x[wet] + dt * v[wet])).max() < TOL  # attached to the shell nodes
    assert np.abs(xf[ale.roles.tie_from] - xf[ale.roles.tie_to]).max() == 0.0
    assert len(ale.roles.tie_from) == 20 * len([t for t in mesh.tags if t.endswith("_upper")])


def surface_step(name, boundary_curve, v):
    """One smoothing step; returns (S1 surface, final surface minus the Eq. (36) shift delta),
    both ordered from the axis to the wall."""
    mesh = paper_mesh(name)
    ale = ALEMotion(mesh, numerics(name, smoothing="every_step"), wall_slip=True,
                    boundary_curve=boundary_curve)
    x, dt = mesh.points.copy(), 1.0
    chain = ale.roles.chain_nodes[ale.roles.chain_ptr[0]:ale.roles.chain_ptr[1]]
    assert set(chain) == set(mesh.boundary_nodes("free_surface"))
    chain = chain[np.argsort(x[chain, 0])]
    s1 = ale.lagrangian_move(x, v, dt)[chain]
    xf = ale.step(x, v, dt).points[chain]
    delta = xf[0, 1] - s1[0, 1]  # the axis corner moves only by the shift
    assert abs(delta) > 0
    return s1, xf - [0.0, delta]


@pytest.mark.parametrize("name", ["no_baffle", "two_baffles"])
def test_free_surface_on_its_moved_polyline(name):
    """boundary_curve='linear': after smoothing and the vertical shift of Eq. (36), every
    surface node lies on the polyline through the (S1) surface positions (1e-12 m), and the
    nodes did slide along it."""
    mesh = paper_mesh(name)
    s1, xf = surface_step(name, "linear", disturbed_velocity(mesh, mesh.points, seed=1) * 1e-3)
    assert distance_to_polyline(xf, s1).max() < TOL
    assert np.abs(xf - s1)[1:-1, 0].max() > 1e-5


def test_free_surface_on_its_moved_smooth_curve():
    """boundary_curve='cubic' (default): the (S1) surface samples z = H_F + A J0(xi r/R)
    (A = 10 mm) at nodes that drifted tangentially by up to 3 mm; the slid nodes stay on that
    analytic surface within 1e-6 m, a tenth of the chord sag kappa h^2/8 = 4.6e-6 m of the
    10 mm surface cells (where the polyline would place them)."""
    mesh = paper_mesh("no_baffle")
    x = mesh.points
    v = np.zeros_like(x)
    v[:, 0] = 3e-3 * np.random.default_rng(0).uniform(-1, 1, len(x)) * np.sin(np.pi * x[:, 0] / R)
    v[:, 1] = 0.01 * j0(XI[0] * (x[:, 0] + v[:, 0]) / R) * x[:, 1] / H_F
    s1, xf = surface_step("no_baffle", "cubic", v)
    assert np.abs(xf[:, 1] - (H_F + 0.01 * j0(XI[0] * xf[:, 0] / R))).max() < 1e-6
    assert np.abs(xf - s1)[1:-1, 0].max() > 1e-3


def test_slip_walls_and_baffles_stay_on_their_lines():
    """wall_slip: wall nodes keep r = R, baffle nodes z = H_B (straight, rigid), and the two slit
    copies coincide although v* differs above and below the baffle."""
    name = "one_baffle"
    mesh = paper_mesh(name)
    ale = ALEMotion(mesh, numerics(name, smoothing="every_step"), wall_slip=True)
    x, dt = mesh.points.copy(), 2e-3
    v = disturbed_velocity(mesh, x, seed=2)
    wall = mesh.boundary_nodes("wall")
    baffle = np.union1d(mesh.boundary_nodes("baffle1_upper"), mesh.boundary_nodes("baffle1_lower"))
    bottom = mesh.boundary_nodes("bottom")
    v[baffle, 1] = 0.0  # impermeable rigid walls, tangential slip of opposite sign above/below
    v[mesh.boundary_nodes("baffle1_upper"), 0] = 0.3
    v[mesh.boundary_nodes("baffle1_lower"), 0] = -0.1
    v[wall, 0] = 0.0
    v[bottom, 1] = 0.0
    xf = ale.step(x, v, dt).points
    surface_wall = np.intersect1d(wall, mesh.boundary_nodes("free_surface"))
    assert np.abs(xf[wall, 0] - R).max() < TOL
    assert np.abs(xf[baffle, 1] - 0.45).max() < TOL
    assert np.abs(xf[bottom, 1]).max() < TOL
    assert np.abs(xf[ale.roles.tie_from] - xf[ale.roles.tie_to]).max() == 0.0
    slid = np.setdiff1d(wall, surface_wall)
    assert np.abs(xf[slid] - x[slid]).max() > 1e-5


@pytest.mark.parametrize("smoothing", ["never", "every_step"])
def test_mesh_velocity_consistent_with_positions(smoothing):
    """v_hat = (x^F - x^c)/dt (to round-off, 1e-12 m/s); without smoothing v_hat = v* except
    the vertical volume-correction shift of the free surface."""
    mesh = paper_mesh("one_baffle")
    ale = ALEMotion(mesh, numerics("one_baffle", smoothing=smoothing), wall_slip=True)
    x, dt = mesh.points.copy(), 1e-3
    v = disturbed_velocity(mesh, x, seed=3)
    v[mesh.boundary_nodes("axis"), 0] = 0.0
    v[ale.roles.tie_to] = v[ale.roles.tie_from]
    update = ale.step(x, v, dt)
    assert np.abs(x + dt * update.mesh_velocity - update.points).max() < 1e-15
    if smoothing == "never":
        others = np.setdiff1d(np.arange(len(x)), ale.roles.surface_shifted)
        assert np.abs(update.mesh_velocity[others] - v[others]).max() < 1e-12
        shift = update.mesh_velocity[ale.roles.surface_shifted] - v[ale.roles.surface_shifted]
        assert np.abs(shift[:, 0]).max() < 1e-12 and np.ptp(shift[:, 1]) < 1e-9


@pytest.mark.parametrize("wall_slip", [False, True])
def test_contact_line(wall_slip):
    """D32: under no-slip the free-surface node on the wall is pinned to its wall (shell) node,
    x^F = x^c + v* dt exactly, and the volume correction moves the other surface nodes only;
    under slip it slides up the wall with v* and takes the vertical shift of Eq. (36)."""
    mesh = paper_mesh("one_baffle")
    ale = ALEMotion(mesh, numerics("one_baffle", smoothing="every_step"), wall_slip=wall_slip)
    contact = np.intersect1d(mesh.boundary_nodes("free_surface"), mesh.boundary_nodes("wall"))
    assert len(contact) == 1
    x, dt = mesh.points.copy(), 1e-3
    v = np.zeros_like(x)
    v[:, 1] = 0.05 * (x[:, 0] / R) * (x[:, 1] / H_F)  # rises most at the wall: Delta V > 0
    if not wall_slip:
        v[wetted_nodes(mesh)] = 0.0
    update = ale.step(x, v, dt)
    surface = np.setdiff1d(mesh.boundary_nodes("free_surface"), contact)
    assert abs(update.volume_correction) > 1e-7
    s1 = ale.lagrangian_move(x, v, dt)
    delta = update.points[contact, 1] - s1[contact, 1]
    if wall_slip:
        assert delta[0] < -1e-6 and update.points[contact, 0][0] == R
    else:
        assert np.abs(update.points[contact] - s1[contact]).max() == 0.0
    assert (contact[0] in ale.roles.surface_shifted) == wall_slip
    assert np.all(np.isin(surface, ale.roles.surface_shifted))


def test_chain_curve_through_coincident_nodes():
    """Issue 13: a boundary chain with a zero-length segment (a node that has run onto its
    neighbour, as the surface node beside the contact line does on the finest mesh, or two tied
    copies) crashed `chain_curves` with a ZeroDivisionError in the parabola tangents. The
    tangent there is now the chord of the three nodes, the curve still passes through every
    node, and a chain of one point only gets zero tangents."""
    import numpy as np

    from tankfsi.ale import kernels

    x = np.array([[0.0, 0.0], [0.1, 0.0], [0.1, 0.0], [0.3, 0.05]])
    curve, s, t = np.empty((4, 5)), np.empty(4), np.empty(4)
    kernels.chain_curves(x, np.array([0, 4]), np.arange(4), curve, s, t, True, np.array([False]))
    assert np.all(np.isfinite(curve)) and np.all(np.isfinite(t))
    np.testing.assert_allclose(curve[:, :2], x)
    chord = (x[3] - x[1]) / np.linalg.norm(x[3] - x[1])
    np.testing.assert_allclose(curve[2, 2:4], chord, rtol=1e-12)
    for s_q, point in zip(s, x):
        np.testing.assert_allclose(kernels.point_on_curve(curve, s, 0, 4, s_q), point, atol=1e-15)
    same = np.zeros((3, 2))
    curve3 = np.empty((3, 5))
    kernels.chain_curves(same, np.array([0, 3]), np.arange(3), curve3, np.empty(3), np.empty(3),
                         True, np.array([True]))
    np.testing.assert_allclose(curve3[:, 2:4], 0.0)


@pytest.mark.parametrize("spacing", ["chord", "arc_length"])
def test_contact_corner_keeps_wall_spacing(spacing):
    """Issue 13, the contact-line corner (D140). On the finest no-baffle mesh of the mesh study
    (h = 0.005 m, edge_grading 0.25: 1.25 mm corner cells) the coupled run folded at ~33 ms:
    the sliding contact node sat 1.2 mm below the surface node beside it, which the fuel had
    carried to 0.16 mm from the wall (docs/validation.md). One smoothing step from exactly that
    state: the chord spacing rule puts the node back at its initial 1.25 mm from the wall (to
    the 1% the meniscus' tilt of the chord allows); measuring spacing by arc length, the
    steep last segment takes the node's share of the parameter and leaves it within 0.25 mm
    of the wall, the drift the coupled run showed."""
    mesh = paper_mesh("no_baffle", 0.005, 0.25)
    ale = ALEMotion(mesh, numerics("no_baffle", smoothing="every_step"), surface_spacing=spacing)
    chain = ale.roles.chain_nodes[ale.roles.chain_ptr[0]:ale.roles.chain_ptr[1]]
    surface = mesh.boundary_nodes("free_surface")
    assert set(chain) == set(surface)
    x = mesh.points
    by_r = surface[np.argsort(x[surface, 0])]
    contact, beside = by_r[-1], by_r[-2]
    gap0 = R - x[beside, 0]
    assert abs(gap0 - 0.00125) < 1e-6 and x[contact, 0] == R
    dt = 1e-3
    v = np.zeros_like(x)
    v[contact] = [0.0, -1.2]  # the contact node slides 1.2 mm down the wall (D43) ...
    v[beside] = [1.09, 0.0]  # ... the node beside it is carried to 0.16 mm from the wall
    update = ale.step(x.copy(), v, dt)
    assert update.smoothed
    gap = R - update.points[beside, 0]
    if spacing == "chord":
        assert abs(gap - gap0) < 0.01 * gap0
        r = np.sort(update.points[surface, 0])
        np.testing.assert_allclose(r, np.sort(x[surface, 0]), atol=0.01 * gap0)
    else:
        assert gap < 0.2 * gap0
    assert update.min_scaled_jacobian > 0.05


def test_smoothing_through_a_zero_length_surface_segment():
    """Issue 13, the ZeroDivisionError of `chain_curves` (D97) through the whole (S2) step:
    the (S1) move puts the surface node beside the contact node exactly onto it (a zero-length
    segment of the surface chain). The step is a handled case: smoothing puts the node back at
    its initial spacing from the wall (D140) and the mesh is valid."""
    mesh = paper_mesh("no_baffle", 0.02, 0.25)
    ale = ALEMotion(mesh, numerics("no_baffle", smoothing="every_step"))
    x = mesh.points
    surface = mesh.boundary_nodes("free_surface")
    by_r = surface[np.argsort(x[surface, 0])]
    contact, beside = by_r[-1], by_r[-2]
    dt = 1e-3
    v = np.zeros_like(x)
    v[beside] = (x[contact] - x[beside]) / dt
    update = ale.step(x.copy(), v, dt)
    assert update.smoothed and np.all(np.isfinite(update.points))
    gap0 = R - x[beside, 0]
    assert abs((R - update.points[beside, 0]) - gap0) < 1e-3 * gap0
    assert update.min_scaled_jacobian > 0.5
