"""Eq. (36): the free-surface volume correction keeps the fuel volume at its initial value.

Reference: the initial axisymmetric fuel volume of the mesh (pi R^2 H_F, decision D4).
Tolerance: 1e-10 relative after every step (issue 4), whatever the volume error of (S1).
"""

import numpy as np
import pytest
from ale_fields import numerics, paper_mesh, sloshing_velocity

from tankfsi.ale import ALEMotion

R, H_F, G = 0.2, 0.9, 10 * 9.80665


@pytest.mark.parametrize("name", ["no_baffle", "one_baffle", "two_baffles"])
@pytest.mark.parametrize("smoothing", ["never", "every_step"])
def test_volume_kept_to_1e10_with_a_compressing_field(name, smoothing):
    """A radially converging field (div v != 0) changes the (S1) volume by ~1e-4 relative per
    step; after the correction the error is below 1e-10; without smoothing the reported Delta V
    is that of (S1) (to 1e-9 relative, round-off of a difference of two volumes)."""
    mesh = paper_mesh(name)
    ale = ALEMotion(mesh, numerics(name, smoothing=smoothing), wall_slip=True)
    x, dt = mesh.points.copy(), 1e-4
    for _ in range(5):
        v = np.column_stack([-0.5 * x[:, 0] / R, np.zeros(len(x))])  # -0.5 m/s at the wall
        lagrangian_volume = ale.volume(x + dt * v)
        update = ale.step(x, v, dt)
        x = update.points
        assert abs(ale.volume(x) / ale.initial_volume - 1) < 1e-10
        if smoothing == "never":  # smoothing a curved surface along its chords also counts
            assert update.volume_correction == pytest.approx(
                lagrangian_volume - ale.initial_volume, rel=1e-9)
    assert ale.initial_volume == pytest.approx(np.pi * R**2 * H_F, rel=1e-12)


def test_volume_kept_over_a_sloshing_run():
    """200 steps of large-amplitude sloshing (no-slip walls, pinned contact line): the
    relative volume error stays below 1e-10 at every step."""
    mesh = paper_mesh("one_baffle")
    ale = ALEMotion(mesh, numerics("one_baffle"))
    wetted = np.concatenate([mesh.boundary_nodes(n) for n in mesh.tags
                             if n not in ("free_surface", "axis")])
    x, t, dt = mesh.points.copy(), 0.0, 2e-4
    for _ in range(200):
        v = sloshing_velocity(x, t, (0.02, 0.01), R, H_F, G)
        v[wetted] = 0.0  # what the fuel solver imposes on a rigid no-slip tank
        x = ale.step(x, v, dt).points
        t += dt
        assert abs(ale.volume(x) / ale.initial_volume - 1) < 1e-10
