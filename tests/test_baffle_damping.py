"""Short versions of the fuel-only baffle-damping benchmark (issue 12, docs/baffle-damping.md).

The rigid-baffle benchmark (`benchmarks/baffle_damping.py fuel-only`): the bottom of the fuel
column moves with w(r, t) = A omega (1 - (r/R)^2)^2 sin(omega t), A = 2.5 mm, f = 42 Hz, past a
rigid annular baffle (hole radius 0.1 m at z = 0.45 m); D = energy delivered per period /
(2 pi peak kinetic energy) over periods 3-4.

Reference: OpenFOAM v1912 pimpleFoam on the same node distribution (benchmarks/openfoam/
fuel_only.py --h 0.01 --baffle thin, the script of commit 7c2c65a; the first version,
2526c3c, gave the same number): D = 0.02190 (zero-thickness
baffle, h = 0.01 m, edge cells 2.5 mm, dt = T/200). Our static-mesh value on this mesh is
0.01825 (-17%; on the 0.005 m mesh the two codes differ by 8%, docs/baffle-damping.md), so the
tolerance of this coarse check is 25%; it also pins our own number to 3% (a change of the
fuel scheme that moves the edge loss shows here first).
"""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import baffle_damping as bd  # noqa: E402

OPENFOAM_D_H001 = 0.02190  # benchmarks/openfoam/fuel_only.py --h 0.01 --baffle thin
OURS_D_H001 = 0.01825  # this test's configuration, static mesh, measured


def test_rigid_baffle_damping_against_openfoam():
    r = bd.fuel_only(0.01, 0.25, True, "static", 2.5e-3, steps_per_period=200)
    assert abs(r.D / OPENFOAM_D_H001 - 1) < 0.25
    assert abs(r.D / OURS_D_H001 - 1) < 0.03


def test_interior_mesh_motion_does_not_change_the_flow():
    """The ALE form (Eq. (13)) with a mesh that oscillates inside a fixed boundary (1 mm,
    `InteriorOscillation`) must give the static-mesh flow: work and kinetic energy after one
    period within 0.2% (measured 0.04% over 4 periods at h = 0.01 m without a baffle)."""
    out = {}
    for motion in ("static", "interior"):
        s = bd.fuel_only_solver(0.02, 0.25, True, motion, 2.5e-3)
        t, work, kin, visc = bd.run_energy(s, 1 / 42.0 / 100, 100)
        out[motion] = (work[-1], kin[len(kin) // 4])
    (w0, k0), (w1, k1) = out["static"], out["interior"]
    assert abs(w1 / w0 - 1) < 2e-3 and abs(k1 / k0 - 1) < 2e-3


def test_fuel_at_rest_stays_at_rest_in_a_moving_mesh():
    s = bd.fuel_only_solver(0.02, 0.25, True, "rest", 2.5e-3)
    for _ in range(50):
        s.step(1 / 42.0 / 100)
    assert np.abs(s.state.v).max() < 1e-12
    assert np.abs(s.state.p).max() < 1e-8


def test_coupled_loss_is_the_fuels_response_to_the_wall_motion():
    """Replay (benchmark 2 with our own fuel solver only): the fuel alone, driven by the wall
    velocities a coupled run recorded (bottom, wall, both faces of the flexible baffle) with
    the same time steps, loses the energy the coupled run loses, W_g - (K_F + K_S + U_S).
    Quick case (one baffle, coarse mesh), 10 ms: within 1% (measured 0.23%; on the paper's
    one-baffle case over 60 ms 5.260 vs 5.261 J, docs/baffle-damping.md). So the coupled
    damping is not an artefact of the coupling step."""
    from tankfsi.case import load_case

    case = load_case(Path(__file__).resolve().parents[1] / "cases" / "quick.toml")
    assert case.baffles.count == 1
    r = bd.coupled_replay(case, 0.01)
    coupled, alone = r["coupled_loss"][-1][1], r["fuel_alone_loss"][-1][1]
    assert coupled > 0.02 * r["peak_work"]
    assert abs(alone / coupled - 1) < 0.01


def _event_budget(event: str, steps: int = 150):
    """Benchmark 1, ALE, h = 0.02 m: the wall work and the streamline term's energy summed over
    the smoothing-event steps, the number of events and the fuel volume's relative drift."""
    s = bd.fuel_only_solver(0.02, 0.25, True, "ale", 2.5e-3,
                            numerics={"smoothing_event": event})
    dt, work, q_events, remap = 1 / 42.0 / 200, 0.0, 0.0, 0.0
    for _ in range(steps):
        before = s.motion.smoothing_events
        power, parts = bd.budget_step(s, dt)
        work += dt * float(power.sum())
        if s.motion.smoothing_events > before:
            q_events += parts["balancing_Q"]
        remap += parts["remap"]
    drift = s.motion.volume(s.state.points) / s.motion.initial_volume - 1
    return work, q_events, remap, s.motion.smoothing_events, drift


def test_smoothing_event_as_remap_keeps_the_jump_out_of_the_streamline_term():
    """D166: a smoothing event done as one ALE step puts the whole mesh jump into the
    convective velocity s = v* - v_hat of Eq. (13), and its streamline term (dt/2) Q v* takes
    energy out at the event steps only (D152); done as a remap (the step on the (S1) mesh,
    then the L2 transfer to the smoothed mesh) that term is zero at the events (s = 0 on the
    free nodes), the transfer's own change of K is a small loss, and the volume correction
    (Eq. (36)) still holds. Measured, 150 steps (0.75 period), h = 0.02 m, wall work ~3.1 J
    (mostly the column's reversible kinetic energy): paper's event, 6 events, streamline term
    at the events -0.0486 J (1.6% of the work); remap, 7 events, -7e-16 J, transfer -0.0305 J
    (1.0%). The first assert shows the test fails without the remap."""
    work, q, remap, events, drift = _event_budget("ale_step")
    assert events >= 3 and q < -0.01 * work  # the mechanism is there without the fix
    work, q, remap, events, drift = _event_budget("remap")
    assert events >= 3
    assert abs(q) < 1e-9 * work
    assert -0.02 * work < remap < 0.0  # the transfer takes a little energy, never gives
    assert abs(drift) < 1e-10
