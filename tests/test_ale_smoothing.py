"""(S2) smoothing, the Eq. (38) trigger and the mesh-quality monitor (decisions D31, D33-D35).

References and tolerances are stated per test. Meshes: those of cases/paper/*.toml.
Prescribed motions (tests/ale_fields.py): two-mode linear sloshing with slip walls, and a
steady no-slip toroidal vortex that shears and tangles a Lagrangian mesh.
"""

import numpy as np
import pytest
from ale_fields import (mode_frequency, numerics, paper_mesh, sloshing_velocity,
                        vortex_velocity)

from tankfsi.ale import ALEMotion, MeshInversionError
from tankfsi.cells.measures import min_scaled_jacobian

R, H_F, G = 0.2, 0.9, 10 * 9.80665
PAPER = ["no_baffle", "one_baffle", "two_baffles"]


def min_quality(ale, x):
    return min_scaled_jacobian("quad", x, ale.cells)[0]


def jittered(mesh, ale, fraction, seed=0):
    """Interior nodes displaced randomly by `fraction` of the smallest cell size."""
    x = mesh.points.copy()
    rng = np.random.default_rng(seed)
    h = ale.initial_time_step * ale.signal_speed
    x[ale.roles.interior] += fraction * h * rng.uniform(-1, 1, (len(ale.roles.interior), 2))
    return x


@pytest.mark.parametrize("name", PAPER)
def test_gauss_seidel_converges_in_a_few_iterations(name):
    """The paper's iteration to Eq. (39) (eps_S = 0.1) on a local distortion (interior nodes
    jittered by 30% of h_min, min scaled Jacobian ~0.5): at most 6 iterations (the paper: "a
    few"), and the quality comes back above 0.9."""
    mesh = paper_mesh(name)
    ale = ALEMotion(mesh, numerics(name, smoothing="every_step"), smoother="gauss-seidel")
    x = jittered(mesh, ale, 0.3)
    assert min_quality(ale, x) < 0.7
    update = ale.step(x, np.zeros_like(x), 1e-6)
    assert update.iterations <= 6
    assert update.min_scaled_jacobian > 0.9


@pytest.mark.parametrize("name", PAPER)
def test_direct_smoother_is_the_limit_of_the_iteration(name):
    """The direct smoother equals Gauss-Seidel iterated to convergence (eps_S = 1e-9, 20,000
    sweeps allowed), to 1e-8 m; the initial mesh is its fixed point (to 1e-15 m)."""
    mesh = paper_mesh(name, element_size=0.025, edge_grading=0.5)  # coarse: GS converges
    x = jittered(mesh, ALEMotion(mesh, numerics(name)), 0.3)
    direct = ALEMotion(mesh, numerics(name, smoothing="every_step"))
    iterated = ALEMotion(mesh, numerics(name, smoothing="every_step", eps_S=1e-9),
                         smoother="gauss-seidel", max_iterations=20000)
    a, b = direct.step(x, 0 * x, 1e-6).points, iterated.step(x, 0 * x, 1e-6).points
    assert np.abs(a - b).max() < 1e-8
    rest = direct.step(mesh.points, 0 * x, 1e-6)
    assert np.abs(rest.points - mesh.points).max() < 1e-15


def run(mesh, ale, velocity, dt, steps):
    """March the prescribed motion; returns (worst min scaled Jacobian, smoothing events,
    error or None)."""
    x, worst, events = mesh.points.copy(), 1.0, 0
    for n in range(steps):
        try:
            update = ale.step(x, velocity(x, n * dt), dt)
        except MeshInversionError as err:
            return worst, events, err
        x, worst = update.points, min(worst, update.min_scaled_jacobian)
        events += update.smoothed
    return worst, events, None


def test_sloshing_lagrangian_degrades_smoothed_stays_good():
    """Two sloshing modes (surface amplitudes 20 and 10 mm, 10 g, slip walls), 5 periods of
    mode 1: the Lagrangian mesh drops below a scaled Jacobian of 0.5, the smoothed one
    ('courant' trigger, D33) stays above 0.5 at every step."""
    mesh = paper_mesh("no_baffle")
    period = 2 * np.pi / mode_frequency(1, R, H_F, G)
    dt = 2e-4
    steps = int(5 * period / dt)

    def velocity(x, t):
        return sloshing_velocity(x, t, (0.02, 0.01), R, H_F, G)

    lagrangian = ALEMotion(mesh, numerics("no_baffle", smoothing="never"), wall_slip=True)
    smoothed = ALEMotion(mesh, numerics("no_baffle"), wall_slip=True)
    worst_l, _, _ = run(mesh, lagrangian, velocity, dt, steps)
    worst_s, events, err = run(mesh, smoothed, velocity, dt, steps)
    assert worst_l < 0.5
    assert err is None and worst_s > 0.5 and events >= 1


@pytest.mark.parametrize("name", ["no_baffle", "one_baffle"])
def test_vortex_tangles_lagrangian_mesh_smoothed_stays_good(name):
    """Steady no-slip vortex (peak 0.125 m/s), 4 s: the Lagrangian mesh reaches a scaled
    Jacobian below 0.15 (or folds), the smoothed mesh stays above 0.5 at every step. With a
    baffle the field also crosses the (fixed) slit: a pure mesh-motion stress test, in which the
    Lagrangian nodes above the baffle run into it."""
    mesh = paper_mesh(name)
    wet = np.concatenate([mesh.boundary_nodes(n) for n in mesh.tags
                          if n not in ("free_surface", "axis")])

    def velocity(x, t):
        v = vortex_velocity(x, 1.0, R, H_F)
        v[wet] = 0.0  # rigid no-slip tank, as the fuel solver imposes
        return v

    lagrangian = ALEMotion(mesh, numerics(name, smoothing="never"))
    smoothed = ALEMotion(mesh, numerics(name))
    worst_l, _, folded = run(mesh, lagrangian, velocity, 2e-3, 2000)
    worst_s, events, err = run(mesh, smoothed, velocity, 2e-3, 2000)
    assert folded is not None or worst_l < 0.15
    assert err is None and worst_s > 0.5 and events >= 2


@pytest.mark.parametrize("squeeze, fires", [(0.45, False), (0.41, False), (0.39, True),
                                            (0.30, True)])
def test_courant_trigger_eq38(squeeze, fires):
    """The first cell row above the bottom (2.5 mm, the finest cells) squeezed by s, everything
    above moved down with it: every cell stays rectangular (scaled Jacobian 1, so the quality
    trigger stays silent) and h_min scales by s, so Eq. (38) fires iff s <= eps_T = 0.4."""
    mesh = paper_mesh("one_baffle")
    ale = ALEMotion(mesh, numerics("one_baffle"), wall_slip=True)
    x, dt = mesh.points.copy(), 1e-3
    first_row = np.unique(x[:, 1])[1]
    v = np.column_stack([np.zeros(len(x)), (squeeze - 1) * np.minimum(x[:, 1], first_row) / dt])
    update = ale.step(x, v, dt)
    assert update.smoothed is fires
    assert update.trigger == ("courant" if fires else "")
    if not fires:
        assert update.critical_time_step == pytest.approx(squeeze * ale.initial_time_step,
                                                          rel=1e-9)


def test_trigger_modes_and_quality_trigger():
    """'never' never smooths, 'every_step' always; in 'courant' mode a shear that keeps h_min
    (no edge or diagonal shorter than 2.5 mm) but drops the quality to ~0.55 fires the quality
    rule (D33); with quality_trigger = 0 (the paper's rule alone) nothing fires."""
    mesh = paper_mesh("no_baffle")
    x, dt = mesh.points.copy(), 1e-3
    upper = np.clip((x[:, 1] - 0.44) / 0.01, 0, 1)  # the cell row 0.44 < z < 0.45 shears
    shear = np.column_stack([0.015 / dt * np.sin(np.pi * x[:, 0] / R) * upper,
                             np.zeros(len(x))])
    rest = np.zeros_like(x)
    assert not ALEMotion(mesh, numerics(smoothing="never")).step(x, shear, dt).smoothed
    assert ALEMotion(mesh, numerics(smoothing="every_step")).step(x, rest, dt).smoothed
    assert not ALEMotion(mesh, numerics()).step(x, rest, dt).smoothed
    courant = ALEMotion(mesh, numerics(), wall_slip=True)
    assert min_quality(courant, x + dt * shear) < 0.6
    assert courant.critical_time_step(x + dt * shear) > courant.preset_time_step
    update = courant.step(x, shear, dt)
    assert update.trigger == "quality" and update.min_scaled_jacobian > 0.9
    paper_only = ALEMotion(mesh, numerics(), wall_slip=True, quality_trigger=0.0)
    assert paper_only.step(x, shear, dt).trigger == ""


def test_inversion_is_refused_before_it_happens():
    """Lagrangian vortex without smoothing: the monitor raises MeshInversionError with a clear
    message; every accepted mesh had min scaled Jacobian > inversion_limit = 0.05, the refused
    one <= 0.05 and the carried last good mesh is the input of the refused step."""
    mesh = paper_mesh("no_baffle", element_size=0.025, edge_grading=0.5)
    ale = ALEMotion(mesh, numerics(smoothing="never"))
    x, dt = mesh.points.copy(), 5e-3
    with pytest.raises(MeshInversionError, match="about to fold") as info:
        for _ in range(20000):
            update = ale.step(x, vortex_velocity(x, 1.0, R, H_F), dt)
            assert update.min_scaled_jacobian > 0.05
            x = update.points
    err = info.value
    assert np.array_equal(err.last_good_points, x)
    assert min_quality(ale, err.last_good_points) > 0.05
    assert min_quality(ale, err.attempted_points) <= 0.05
    assert err.scaled_jacobian == pytest.approx(min_quality(ale, err.attempted_points))


def test_displacement_form_is_the_papers_on_a_uniform_mesh():
    """D31: on a uniform mesh (edge_grading = 1) averaging displacements with simple weights is
    the paper's literal averaging of positions, Eqs. (34)-(35): same result to 1e-10 m (round-off
    of a sparse solve whose matrix has a condition number ~1e4, times |x| ~ 1 m). On the
    graded paper mesh the literal form moves a fuel at rest (the reason for D31) by > 1 mm."""
    uniform = paper_mesh("no_baffle", element_size=0.02, edge_grading=1.0)
    ours = ALEMotion(uniform, numerics(smoothing="every_step"), weighting="simple")
    x = jittered(uniform, ours, 0.3)
    literal = ALEMotion(uniform, numerics(smoothing="every_step"), weighting="simple",
                        smoothing_form="position")
    a, b = ours.step(x, 0 * x, 1e-6).points, literal.step(x, 0 * x, 1e-6).points
    assert np.abs(a - b).max() < 1e-10
    graded = paper_mesh("no_baffle")
    at_rest = ALEMotion(graded, numerics(smoothing="every_step"), weighting="simple",
                        smoothing_form="position").step(graded.points, 0 * graded.points, 1e-6)
    assert at_rest.max_smoothing_shift > 1e-3


def test_smoothing_event_is_logged(caplog):
    """Each smoothing event logs its trigger, iterations and the volume change corrected."""
    mesh = paper_mesh("no_baffle")
    ale = ALEMotion(mesh, numerics(smoothing="every_step"), smoother="gauss-seidel")
    x = jittered(mesh, ale, 0.3)
    with caplog.at_level("INFO", logger="tankfsi.ale"):
        update = ale.step(x, 0 * x, 1e-6)
    message = caplog.records[-1].getMessage()
    assert f"{update.iterations} iterations" in message and "every_step" in message
    assert "volume change corrected" in message
    assert ale.smoothing_events == 1


def test_smoothing_courant_limit_spreads_an_event():
    """D36: with max_smoothing_courant = C, a smoothing event whose full correction would move a
    node by c > C local cell sizes takes the fraction C/c of it (interior nodes on the straight
    line to the smoothed position, to 1e-15 m), so smoothing_courant = C (to 1e-12)."""
    mesh = paper_mesh("one_baffle")
    full = ALEMotion(mesh, numerics("one_baffle", smoothing="every_step"))
    x = jittered(mesh, full, 0.3)
    complete = full.step(x, 0 * x, 1e-6)
    limit = complete.smoothing_courant / 4
    assert complete.smoothing_courant > 0.1
    limited = ALEMotion(mesh, numerics("one_baffle", smoothing="every_step"),
                        max_smoothing_courant=limit).step(x, 0 * x, 1e-6)
    assert limited.smoothing_courant == pytest.approx(limit, rel=1e-12)
    inner = full.roles.interior
    expected = x[inner] + 0.25 * (complete.points[inner] - x[inner])
    assert np.abs(limited.points[inner] - expected).max() < 1e-15


def test_smoothing_that_would_fold_is_rejected(caplog):
    """D35: a sharp dent of the no-slip bottom (10 mm high, 5 mm wide, the fuel above moving
    with it) is a valid (S1) mesh (scaled Jacobian 0.68), but its Laplacian smoothing folds the
    2.5 mm cells above the dent; the step keeps the unsmoothed mesh (to the last bit), says so
    in the update and in a warning, and does not raise."""
    mesh = paper_mesh("no_baffle")
    ale = ALEMotion(mesh, numerics(smoothing="every_step"))
    x, dt = mesh.points.copy(), 1.0
    v = np.zeros_like(x)
    v[:, 1] = 0.01 * np.exp(-((x[:, 0] - 0.1) / 0.005) ** 2) * np.exp(-x[:, 1] / 0.2)
    moved = ale.lagrangian_move(x, v, dt)
    ale.correct_volume(moved)
    with caplog.at_level("WARNING", logger="tankfsi.ale"):
        update = ale.step(x, v, dt)
    assert update.smoothing_rejected and not update.smoothed and update.trigger == "every_step"
    assert np.array_equal(update.points, moved)
    assert update.min_scaled_jacobian == pytest.approx(0.677, abs=1e-3)
    assert "would fold" in caplog.records[-1].getMessage()


@pytest.mark.parametrize("mode", ["never", "courant"])
def test_collapsing_corner_cell_is_refused(mode):
    """D160: the 2D contact node sliding down the no-slip wall (D43) onto the wall node below
    it squeezes the corner cell flat without folding it (its scaled Jacobian stays ~0.5), and
    the smoothing cannot move either node, so before the collapse monitor the adaptive step
    fell with the cell's height (h = 0.0025 m one-baffle run: 4e-5 s to 2e-8 s). Every
    accepted mesh keeps h of Eq. (37) above collapse_limit = 0.05 x the initial one; the
    refused one names the corner cell, which is not folded."""
    mesh = paper_mesh("no_baffle", element_size=0.025, edge_grading=0.5)
    ale = ALEMotion(mesh, numerics(smoothing=mode))
    contact = int(np.intersect1d(mesh.boundary_nodes("wall"),
                                 mesh.boundary_nodes("free_surface"))[0])
    x, dt = mesh.points.copy(), 1e-3
    v = np.zeros_like(x)
    v[contact, 1] = -0.5  # m/s: a cell height of 12.5 mm in 25 steps
    with pytest.raises(MeshInversionError, match="collapsing") as info:
        for _ in range(100):
            update = ale.step(x, v, dt)
            assert ale.measure(update.points).h_min > 0.05 * ale.initial_h_min
            x = update.points
    err = info.value
    assert contact in mesh.cells[err.cell]
    assert err.scaled_jacobian > ale.inversion_limit
    assert np.array_equal(err.last_good_points, x)
