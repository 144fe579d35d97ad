"""Baffle damping benchmarks of issue 12 (docs/baffle-damping.md).

fuel-only: the fuel alone (no shells) in a rigid cylinder R = 0.2 m filled to 0.9 m with the
paper's fuel (Table I: rho_F = 815 kg/m^3, mu = 8.15e-4 Pa s, D6), one rigid annular baffle
(r = 0.1 .. 0.2 m at z = 0.45 m; a zero-thickness slit in our mesh, D4), no body force. The
bottom moves with the normal velocity

    w(r, t) = A omega (1 - (r/R)^2)^2 sin(omega t),   omega = 2 pi f, f = 42 Hz,

(A = centre displacement amplitude), from rest, for 4 periods; the free surface has p = 0
(Eq. (28a)). On a static mesh ("static") w is a transpiration velocity at the fixed bottom and
the flat top z = 0.9 m is a fixed p = 0 outflow section (the independent code's set-up); with
the ALE mesh ("ale", Section 3.2) the bottom nodes move with the wall and the free surface
with the fuel. Measured: the power the bottom delivers, P = -(B^T p) . v_wall (the pressure
load of the fuel on the wall nodes, B of Eq. (A9), at mid-step), the kinetic energy K, the
resolved viscous dissipation int 2 mu eps:eps dV (tankfsi.energy), and

    D = (energy delivered per period) / (2 pi max K)     over periods 3-4

(the damping ratio is D/2, the log decrement pi D of the equivalent oscillator).

    python benchmarks/baffle_damping.py fuel-only --amp 2.5e-3 [--meshes 0.02,0.01,0.005]
        [--motion static|ale|both] [--grading 0.25] [--steps-per-period 200]
        [--smoothing courant|every_step] [--event ale_step|remap] [--courant-limit C]

(--event remap: a smoothing event done as a remap, D166; --courant-limit: D36/D167; `record`
and `prescribed` take --event and --courant-limit too.)

The last printed line is one JSON object: D (finest mesh, static), D_by_mesh, D_no_baffle,
and the ALE values beside them.

    python benchmarks/baffle_damping.py stokes [--gradings 0.25,0.05]     (no baffle, ALE)
    python benchmarks/baffle_damping.py replay [--thickness 0.03] [--h 0.01]

`replay` runs the coupled case, records the fuel's wall velocities and drives the fuel alone
with them (`coupled_replay`): both energy losses and the energy-based D per period.

    python benchmarks/baffle_damping.py record [--h 0.01] [--surface-cell 0.005] -o REC.npz
    python benchmarks/baffle_damping.py prescribed REC.npz [--meshes 0.01] [--dt 5e-5]
        [--baffle moving,rigid] [--rigid-wall] [--scale 1]

Benchmark 2 (D76-D78): `record` runs the coupled case and saves the displacement of the fuel's
wall nodes at every time level with the run's loss and log decrement (`record_coupled`);
`prescribed` drives the fuel alone on any mesh with that motion (`SplineWall`: cubic spline in
time, linear along each wall) at a fixed step, with the baffle moving or held rigid, and
reports the walls' work W, the kinetic energy K and the absorbed energy E = W - K
(`prescribed_replay`); benchmarks/openfoam/moving_baffle.py runs the same motion in OpenFOAM.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import signal
import sys
import time
from dataclasses import asdict, dataclass

import numpy as np

from tankfsi.ale import motion_for_case
from tankfsi.case import Case
from tankfsi.energy import fuel_dissipation_rate, fuel_kinetic_energy
from tankfsi.fuel import (FuelSolver, MeshUpdate, StaticMesh, plate_mode_bottom, tank_conditions,
                          uniform_body_force, wall_acceleration)
from tankfsi.fuel.boundary import facet_quadrature
from tankfsi.geometry import Baffle, TankGeometry
from tankfsi.mesh.axisymmetric import fuel_mesh

RADIUS, FILL, BAFFLE_Z, HOLE_R, THICKNESS = 0.2, 0.9, 0.45, 0.1, 0.003
FREQUENCY = 42.0


@dataclass
class FuelOnlyResult:
    element_size: float
    grading: float
    baffle: bool
    motion: str
    amplitude: float
    dt: float
    cells: int
    D: float
    energy_per_period: float  # J, mean of periods 3 and 4
    peak_kinetic: float  # J, over periods 3-4
    viscous_per_period: float  # J, resolved viscous dissipation, mean of periods 3-4
    kinetic_change_per_period: float  # J, (K(4T) - K(2T)) / 2, both at zero bottom velocity
    kinetic_end: float  # J, K(4T): the energy left in the vortices
    wall_s: float


def geometry(baffle: bool) -> TankGeometry:
    baffles = (Baffle(BAFFLE_Z, 2 * HOLE_R, THICKNESS),) if baffle else ()
    return TankGeometry(RADIUS, 1.0, FILL, baffles)


class InteriorOscillation:
    """A prescribed mesh motion that leaves every boundary node in place: z-displacement
    a sin(omega t) |sin(2 pi z / H_F)| (1 - (r/R)^2), zero at the bottom, the baffle plane, the
    top and the wall. The fuel must not notice it (the ALE form, Eq. (13), is exact for any mesh
    velocity); comparing with the static mesh isolates what the moving-mesh step does."""

    def __init__(self, points: np.ndarray, amplitude: float, omega: float):
        X = points.copy()
        self.X, self.omega, self.t = X, omega, 0.0
        self.shape = amplitude * np.abs(np.sin(2 * np.pi * X[:, 1] / FILL)) * (
            1 - (X[:, 0] / RADIUS) ** 2)

    def step(self, points, v_star, dt):
        self.t += dt
        new = self.X.copy()
        new[:, 1] += self.shape * math.sin(self.omega * self.t)
        return MeshUpdate(new, (new - points) / dt)


def fuel_only_solver(element_size: float, grading: float, baffle: bool, motion: str,
                     amplitude: float, frequency: float = FREQUENCY, wall_slip: bool = False,
                     smoothing: str = "courant", numerics: dict | None = None,
                     remap_transfer: str = "l2"):
    """The fuel solver of benchmark 1: rigid tank walls, the plate-shaped bottom motion.
    motion: 'static' (transpiration), 'ale' (Section 3.2, the mesh follows the bottom and the
    free surface), 'interior' (transpiration with the interior mesh oscillating, 1 mm), 'rest'
    (walls and fuel at rest, the interior mesh oscillating: the fuel must stay at rest).
    numerics: further case keys of the ALE motion (smoothing_event, smoothing_courant_limit,
    D36, D166); remap_transfer: the solver's transfer of a remapped event (D166)."""
    case = Case.model_validate({"numerics": {"smoothing": smoothing} | (numerics or {})})
    mesh = fuel_mesh(geometry(baffle), element_size, grading)
    omega = 2 * math.pi * frequency
    centre = (lambda t: 0.0) if motion == "rest" else (
        lambda t: amplitude * omega * math.sin(omega * t))
    wall = plate_mode_bottom(mesh, centre)
    if motion == "ale":
        mesh_motion = motion_for_case(case, mesh, wall_slip)
    elif motion in ("interior", "rest"):
        mesh_motion = InteriorOscillation(mesh.points, 1e-3, omega)
    else:
        mesh_motion = StaticMesh()
    zero = np.zeros(2)
    solver = FuelSolver(mesh, case.fuel, tank_conditions(mesh, wall_slip), wall,
                        uniform_body_force(lambda t: zero), mesh_motion, contact_line="slip")
    solver.remap_transfer = remap_transfer
    return solver


def wall_power_nodes(solver: FuelSolver, pred, p: np.ndarray) -> np.ndarray:
    """Power each wall node delivers to the fuel at mid-step, -(B^T p)_a . v_wall,a^{n+1/2}."""
    v_mid = 0.5 * (solver.wall.velocity(pred.t) + solver.wall.velocity(pred.t + pred.dt))
    load = (solver.wall_normal_matrix(pred).T @ p).reshape(v_mid.shape)
    return -(load * v_mid).sum(axis=1)


def wall_power(solver: FuelSolver, pred, p: np.ndarray) -> float:
    """Power the walls deliver to the fuel at mid-step: -(B^T p) . v_wall^{n+1/2}, W."""
    return float(wall_power_nodes(solver, pred, p).sum())


def run_energy(solver: FuelSolver, dt: float, steps: int):
    """Steps the solver; returns arrays t, cumulative wall work, K, cumulative viscous D."""
    t, work, kin, visc = [0.0], [0.0], [0.0], [0.0]
    phi_last = 0.0
    for _ in range(steps):
        pred = solver.predict(dt)
        p, _ = solver.solve_pressure(pred, wall_acceleration(solver.wall, pred.t, dt))
        power = wall_power(solver, pred, p)
        solver.correct(pred, p)
        phi = fuel_dissipation_rate(solver)
        t.append(solver.state.t)
        work.append(work[-1] + dt * power)
        kin.append(fuel_kinetic_energy(solver))
        visc.append(visc[-1] + 0.5 * dt * (phi + phi_last))
        phi_last = phi
    return tuple(np.array(a) for a in (t, work, kin, visc))


BUDGET_TERMS = ("convection", "pressure", "viscous", "balancing_Q", "balancing_R",
                "balancing_S", "body_force", "wall_nodes", "mesh", "remap")


def budget_step(solver: FuelSolver, dt: float) -> tuple[float, dict[str, float]]:
    """One step with its kinetic-energy budget by term of Eq. (31): with the lumped F,
    K^{n+1} - K^n = rho sum_a F_a^{n+1} vbar_a . (v_a^{n+1} - v_a^n) + rho/2 sum (F^{n+1} - F^n)
    |v^n|^2, vbar = (v^n + v^{n+1})/2, and v^{n+1} - v^n = dt/F (-A v^n + G p - L v*
    - (dt/2)(Q v* + R p - S) + ...) + the wall constraints' correction. Returns the wall power
    per node (W) and every term's energy (J) for the step; their sum is the step's change of K
    (plus the body force's work, b_V, when there is one). The
    terms are summed over the unconstrained nodes; on the constrained (wall, axis, contact)
    nodes the velocity is imposed, and their whole change of K is one term, 'wall_nodes'.
    A smoothing event done as a remap (D166) adds 'remap', the change of K by the transfer
    of the state from the (S1) mesh the step ran on to the smoothed one."""
    from tankfsi.fuel.elements import cell_geometry
    from tankfsi.fuel.operators import F_lumped, momentum_terms

    st = solver.state
    geom = cell_geometry(st.points, solver.mesh.cells, solver.mesh.space)
    F_old = F_lumped(solver.mesh.cells, geom, len(st.points))
    pred = solver.predict(dt)
    p, _ = solver.solve_pressure(pred, wall_acceleration(solver.wall, pred.t, dt))
    power = wall_power_nodes(solver, pred, p)
    v_n = st.v.copy()
    m = momentum_terms(solver.mesh.cells, pred.geom, v_n, pred.v_star, pred.s, p, pred.g_q,
                       solver.nu, solver.fuel.density)
    parts = {"convection": -m.A_v, "pressure": m.G_p, "viscous": -m.L_v,
             "balancing_Q": -0.5 * dt * m.Q_v, "balancing_R": -0.5 * dt * m.R_p,
             "balancing_S": 0.5 * dt * m.S, "body_force": m.b_V}
    solver.correct(pred, p)
    remap = solver.last_remap
    v_new = solver.state.v if remap is None else remap.v
    vbar = 0.5 * (v_n + v_new)
    rho, F = solver.fuel.density, pred.F
    c = solver.constraints
    fixed = np.zeros(len(F), bool)
    fixed[np.concatenate([c.full, c.slip, c.tangential])] = True
    free = ~fixed
    out = {k: rho * dt * float((vbar[free] * f[free]).sum()) for k, f in parts.items()}
    out["wall_nodes"] = rho * float((F[fixed, None] * vbar[fixed] * (v_new - v_n)[fixed]).sum())
    out["mesh"] = 0.5 * rho * float(((F - F_old) * (v_n**2).sum(axis=1)).sum())
    out["remap"] = 0.0 if remap is None else (
        fuel_kinetic_energy(solver) - 0.5 * rho * float((F * (v_new**2).sum(axis=1)).sum()))
    return power, out


def run_budget(solver: FuelSolver, dt: float, steps: int, period: float, first: int = 2,
               last: int = 4) -> dict[str, float]:
    """Energy per period (J) of the wall work and of each term of Eq. (31) over periods
    first+1 .. last, and the change of K over them (the terms sum to it)."""
    totals = dict.fromkeys(("wall_work",) + BUDGET_TERMS, 0.0)
    k_start = None
    for n in range(steps):
        t = solver.state.t
        inside = first * period - 0.5 * dt <= t < last * period - 0.5 * dt
        if inside and k_start is None:
            k_start = fuel_kinetic_energy(solver)
        power, parts = budget_step(solver, dt)
        if inside:
            totals["wall_work"] += dt * float(power.sum())
            for key, value in parts.items():
                totals[key] += value
    totals["kinetic_change"] = fuel_kinetic_energy(solver) - k_start
    return {k: v / (last - first) for k, v in totals.items()}


def damping_measure(t, work, kin, visc, period: float, first: int = 2, last: int = 4):
    """(D, energy per period, peak K, viscous per period, change of K per period, K at the
    end) over periods first+1 .. last."""
    i0, i1 = (int(np.argmin(np.abs(t - k * period))) for k in (first, last))
    n = last - first
    per = (work[i1] - work[i0]) / n
    peak = float(kin[i0:i1 + 1].max())
    D = per / (2 * math.pi * peak) if peak > 0 else float("nan")
    return D, per, peak, (visc[i1] - visc[i0]) / n, (kin[i1] - kin[i0]) / n, float(kin[i1])


def fuel_only(element_size: float, grading: float, baffle: bool, motion: str,
              amplitude: float, steps_per_period: int = 200, periods: int = 4,
              frequency: float = FREQUENCY, smoothing: str = "courant",
              numerics: dict | None = None, remap_transfer: str = "l2") -> FuelOnlyResult:
    solver = fuel_only_solver(element_size, grading, baffle, motion, amplitude, frequency,
                              smoothing=smoothing, numerics=numerics,
                              remap_transfer=remap_transfer)
    period = 1.0 / frequency
    dt = period / steps_per_period
    start = time.perf_counter()
    t, work, kin, visc = run_energy(solver, dt, steps_per_period * periods)
    wall = time.perf_counter() - start
    measures = damping_measure(t, work, kin, visc, period, periods - 2, periods)
    return FuelOnlyResult(element_size, grading, baffle, motion, amplitude, dt,
                          len(solver.mesh.cells), *measures, wall)


def stokes_layer_estimate(element_size: float, grading: float, amplitude: float,
                          steps_per_period: int = 200, frequency: float = FREQUENCY) -> float:
    """D of the oscillating Stokes layers on the wetted walls (no baffle): an outer tangential
    velocity U_s cos(omega t) dissipates rho U_s^2 sqrt(nu omega / 2) / 2 per unit area on
    average (Stokes' second problem), so D = rho sqrt(nu omega/2) / 2 int U_s^2 dS / (omega K).
    U_s and K are those of the inviscid flow: a slip-wall ALE run at the velocity peak t = T/4."""
    solver = fuel_only_solver(element_size, grading, False, "ale", amplitude, frequency,
                              wall_slip=True)
    dt = 1.0 / frequency / steps_per_period
    for _ in range(steps_per_period // 4):
        solver.step(dt)
    mesh, st = solver.mesh, solver.state
    walls = np.flatnonzero(np.isin(mesh.facet_tags, [mesh.tags["bottom"], mesh.tags["wall"]]))
    fq = facet_quadrature(st.points, mesh.facets[walls], mesh.space)
    v_q = np.einsum("qa,fad->fqd", fq.phi, st.v[mesh.facets[walls]])
    tangent = np.column_stack([-fq.normal[:, 1], fq.normal[:, 0]])
    u_s2 = np.einsum("fqd,fd->fq", v_q, tangent) ** 2
    omega, fuel = 2 * math.pi * frequency, Case().fuel
    nu = fuel.viscosity / fuel.density
    per_area = 0.5 * fuel.density * math.sqrt(nu * omega / 2)
    return per_area * float((u_s2 * fq.weight).sum()) / (omega * fuel_kinetic_energy(solver))


def cmd_stokes(args) -> dict:
    estimate = stokes_layer_estimate(args.h, 0.25, args.amp, args.steps_per_period)
    print(f"Stokes-layer estimate D = {estimate:.3e}", flush=True)
    out = {"D_stokes_estimate": estimate, "amp": args.amp, "h": args.h, "D_by_wall_grading": {}}
    for g in (float(x) for x in args.gradings.split(",")):
        r = fuel_only(args.h, g, False, "ale", args.amp, args.steps_per_period)
        out["D_by_wall_grading"][f"{g:g}"] = r.D
        print(f"ale no baffle h={args.h} wall cell {g * args.h * 1e3:.3f} mm: D={r.D:.3e} "
              f"(viscous part {r.viscous_per_period / (2 * math.pi * r.peak_kinetic):.3e}) "
              f"cells={r.cells} wall={r.wall_s:.0f}s", flush=True)
    out["machine"] = machine()
    return out


class RecordedWall:
    """Wall velocities recorded per time level of a coupled run, replayed on the fuel alone."""

    def __init__(self, levels: dict[float, np.ndarray]):
        self.times = np.array(sorted(levels))
        self.values = [levels[t] for t in self.times]

    def velocity(self, t: float) -> np.ndarray:
        i = int(np.argmin(np.abs(self.times - t)))
        if abs(self.times[i] - t) > 1e-9:
            raise KeyError(f"no recorded wall velocity at t = {t}")
        return self.values[i]


def coupled_replay(case, end_time: float) -> dict:
    """The coupled run of `case` to end_time, recording the fuel's wall velocity at every time
    level and its energy loss W_g - (K_F + K_S + U_S) (tankfsi.energy; rows t, loss, W_g,
    K_F + K_S); then the fuel alone on
    the same initial mesh, driven by the recorded wall velocities with the same time steps
    (ALE mesh following the walls), and its loss int (P_wall + P_body) dt - K_F, with the
    kinetic-energy budget of `budget_step` over the run and the work of each wall group. Equal losses
    mean the coupled loss is the fuel's response to that motion (no coupling artefact)."""
    from tankfsi.ale import motion_for_case
    from tankfsi.energy import EnergyBalance, fuel_body_power
    from tankfsi.fuel import solver_for_case
    from tankfsi.model import build_model
    from tankfsi.timeloop import run_steps

    model = build_model(case)
    g = model.body_force
    balance, levels, steps = EnergyBalance(), {0.0: np.zeros_like(model.fuel.state.v)}, []
    balance.update(model, g(0.0))

    def record(info):
        levels[info.t] = model.wall.velocity(info.t).copy()
        steps.append(info.dt)
        balance.update(model, g(info.t))
    run_steps(model, end_time, [], record)
    coupled = [(r["t"], r["work"] - r["kinetic_fuel"] - r["kinetic_structure"] - r["strain"],
                r["work"], r["kinetic_fuel"] + r["kinetic_structure"])
               for r in balance.history]
    fuel = solver_for_case(case, model.fuel_mesh, motion_for_case(case, model.fuel_mesh),
                           wall=RecordedWall(levels))
    mesh = model.fuel_mesh
    groups = {"bottom": ["bottom"], "wall": ["wall"],
              "baffles": [n for n in mesh.tags if n.startswith("baffle")]}
    members = {k: np.unique(np.concatenate([mesh.boundary_nodes(n) for n in names]))
               for k, names in groups.items() if names}
    work, p_body_last, rows = 0.0, 0.0, [(0.0, 0.0)]
    budget = dict.fromkeys(BUDGET_TERMS, 0.0) | {f"work_{k}": 0.0 for k in members}
    for dt in steps:
        power, parts = budget_step(fuel, dt)
        p_body = fuel_body_power(fuel, g(fuel.state.t))
        work += dt * float(power.sum()) + 0.5 * dt * (p_body + p_body_last)
        p_body_last = p_body
        rows.append((fuel.state.t, work - fuel_kinetic_energy(fuel)))
        for key, value in parts.items():
            budget[key] += value
        for key, nodes in members.items():
            budget[f"work_{key}"] += dt * float(power[nodes].sum())
    bottom = mesh.facets[mesh.facet_tags == mesh.tags["bottom"]]
    fq = facet_quadrature(mesh.points, bottom, mesh.space)
    flux = [(t, -float((np.einsum("qa,fad->fqd", fq.phi, v[bottom]) @ [0.0, -1.0]
                        * fq.weight).sum() * -1)) for t, v in sorted(levels.items())]
    return {"coupled_loss": coupled, "fuel_alone_loss": rows, "bottom_flux": flux,
            "budget": budget,
            "peak_work": max(row[2] for row in coupled)}


WALL_PARTS = ("bottom", "wall", "baffle1_lower", "baffle1_upper")


class _StopRequested(Exception):
    """SIGUSR1 arrived during `record_coupled`."""


def record_coupled(case, end_time: float, progress: int = 0) -> dict:
    """The coupled run of `case` to end_time, recording at every time level the displacement of
    the fuel's wall nodes (bottom, wall, both faces of baffle 1; the fuel wall nodes follow the
    shells, D30), the energy loss W_g - (K_F + K_S + U_S) (tankfsi.energy) and the bottom-centre
    and baffle-edge displacements (positive downward, D9). Benchmark 2 prescribes these wall
    motions on the fuel alone, in our solver (`prescribed_replay`) and in OpenFOAM
    (benchmarks/openfoam/moving_baffle.py)."""
    from tankfsi.energy import EnergyBalance
    from tankfsi.metrics import response_metrics
    from tankfsi.model import build_model
    from tankfsi.probes import TankProbes
    from tankfsi.timeloop import RunDiverged, run_steps

    model = build_model(case)
    g, mesh = model.body_force, model.fuel_mesh
    nodes = {k: mesh.boundary_nodes(k) for k in WALL_PARTS if k in mesh.tags}
    x0 = {k: model.fuel.state.points[n].copy() for k, n in nodes.items()}
    probes = TankProbes(case.geometry(), mesh, model.shell_mesh)
    vertical = mesh.space.vertical
    edge = probes.baffles[0].edge_node if probes.baffles else None
    times, disp, centre, tip = [], {k: [] for k in nodes}, [], []
    balance = EnergyBalance()

    def sample(info=None):
        times.append(model.fuel.state.t)
        for k, n in nodes.items():
            disp[k].append(model.fuel.state.points[n] - x0[k])
        down = -model.structure.translations(model.partner.state.u)[:, vertical]
        centre.append(down[probes.bottom_centre])
        tip.append(down[edge] if edge is not None else 0.0)
        balance.update(model, g(model.fuel.state.t))
        if progress and len(times) % progress == 0:
            step = f"dt {info.dt:.3g} s, " if info is not None else ""
            print(f"  t = {1e3 * times[-1]:.2f} ms, {len(times) - 1} steps, {step}"
                  f"bottom centre {1e3 * centre[-1]:.3f} mm, W_g {balance.work:.3f} J, "
                  f"{step_limits(model)}, {time.perf_counter() - start:.0f} s", flush=True)

    # SIGUSR1 ends the run after the current step (a long run cut to the time available);
    # a run that diverges (the contact-line fold, validation.md) ends where it stopped
    stop = {"requested": False, "reason": None}
    signal.signal(signal.SIGUSR1, lambda *_: stop.update(requested=True))

    def sample_or_stop(info):
        sample(info)
        if stop["requested"]:
            raise _StopRequested

    start = time.perf_counter()
    sample()
    try:
        run_steps(model, end_time, [], sample_or_stop)
    except _StopRequested:
        stop["reason"] = f"stopped on request at t = {times[-1]:.5f} s"
    except RunDiverged as exc:
        stop["reason"] = f"diverged after t = {times[-1]:.5f} s: {exc}"
    wall_s = time.perf_counter() - start
    loss = np.array([r["work"] - r["kinetic_fuel"] - r["kinetic_structure"] - r["strain"]
                     for r in balance.history])
    work = np.array([r["work"] for r in balance.history])
    # the work of the walls and of the body force on the fuel, W = W_g - K_S - U_S = loss + K_F
    # (the structure's energy equation; D78's W, benchmark 2's measure of the damping)
    fuel_work = loss + np.array([r["kinetic_fuel"] for r in balance.history])
    t = np.array(times)
    bottom = response_metrics(t, np.array(centre))
    return {"t": t, "reference": x0, "displacement": {k: np.array(v) for k, v in disp.items()},
            "bottom_centre": np.array(centre), "baffle_edge": np.array(tip), "loss": loss,
            "work": work, "fuel_work": fuel_work, "viscous": np.array([r["dissipation"] for r in balance.history]),
            "log_decrement": bottom.log_decrement, "frequency": bottom.frequency,
            "peak": bottom.peak, "wall_s": wall_s, "steps": len(t) - 1,
            "stopped": stop["reason"]}


def step_limits(model) -> str:
    """Where the adaptive step's limits sit: the shortest node distance of a cell (D91), with
    its cell's centre (r, z) in mm and the boundary tags of its two nodes (D160), and the
    largest fuel speed with its (r, z)."""
    mesh = model.fuel_mesh
    x, v = model.fuel.state.points, model.fuel.state.v
    c = x[mesh.cells]
    pairs = [(0, 1), (1, 2), (2, 3), (3, 0), (0, 2), (1, 3)]
    d = np.stack([np.linalg.norm(c[:, a] - c[:, b], axis=1) for a, b in pairs], axis=1)
    i, speed = int(np.argmin(d.min(1))), np.linalg.norm(v, axis=1)
    ends = [int(mesh.cells[i][k]) for k in pairs[int(np.argmin(d[i]))]]
    tags = lambda n: "+".join(k for k in mesh.tags if n in mesh.boundary_nodes(k)) or "interior"
    j = int(np.argmax(speed))
    at = lambda y: f"({1e3 * y[0]:.1f}, {1e3 * y[1]:.1f})"
    return (f"h_min {1e3 * d[i].min():.3f} mm at {at(c[i].mean(0))} "
            f"({tags(ends[0])} / {tags(ends[1])}), |v|max {speed[j]:.2f} m/s at {at(x[j])}")


def save_record(rec: dict, path: str, meta: dict) -> None:
    arrays = {k: v for k, v in rec.items() if isinstance(v, np.ndarray)}
    for k in rec["reference"]:
        arrays[f"reference_{k}"] = rec["reference"][k]
        arrays[f"displacement_{k}"] = rec["displacement"][k]
    np.savez_compressed(path, **arrays, meta=json.dumps(meta))


def load_record(path: str, scale: float = 1.0) -> dict:
    """A record of `save_record`; scale multiplies every wall displacement (the amplitude
    experiment of benchmark 2)."""
    data = np.load(path)
    rec = {k: data[k] for k in data.files if not k.startswith(("reference_", "displacement_"))}
    rec["meta"] = json.loads(str(data["meta"]))
    rec["parts"] = {k[len("reference_"):]: (data[k], scale * data["displacement_"
                                                                   + k[len("reference_"):]])
                    for k in data.files if k.startswith("reference_")}
    return rec


def part_coordinate(part: str, points: np.ndarray) -> np.ndarray:
    """Reference co-ordinate along a wall part: z on the cylindrical wall, r elsewhere."""
    return points[:, 1] if part == "wall" else points[:, 0]


class SplineWall:
    """Wall velocity from a recorded coupled run (`record_coupled`): per wall part, the
    displacement d(s, t) of the recorded nodes (s = r on the bottom and the baffle faces, z on
    the wall), a cubic spline in t (not-a-knot) and linear in s, evaluated at the wall nodes of
    any fuel mesh: the velocity is the spline's time derivative. The parts not listed rest
    (the baffle held rigid: parts without the baffle faces)."""

    def __init__(self, mesh, record: dict, parts):
        from scipy.interpolate import CubicSpline

        self.n, self.dim, self.entries = len(mesh.points), mesh.dim, []
        for part in parts:
            ref, disp = record["parts"][part]
            s_rec = part_coordinate(part, ref)
            order = np.argsort(s_rec)
            nodes = mesh.boundary_nodes(part)
            s = part_coordinate(part, mesh.points[nodes])
            weights = np.array([np.interp(s, s_rec[order], np.eye(len(order))[j])
                                for j in range(len(order))]).T
            rate = CubicSpline(record["t"], disp[:, order, :], axis=0).derivative()
            # the wall moves radially only: its recorded axial motion is the shell's
            # (micrometres) plus the sliding contact node's, which is not a wall motion (D76)
            mask = np.array([1.0, 0.0]) if part == "wall" else np.ones(2)
            self.entries.append((nodes, weights, rate, mask))

    def velocity(self, t: float) -> np.ndarray:
        v = np.zeros((self.n, self.dim))
        for nodes, weights, rate, mask in self.entries:
            v[nodes] = (weights @ rate(t)) * mask
        return v


def prescribed_replay(case, record: dict, parts, dt: float, end_time: float,
                      report_every: float = 0.01, static: bool = False) -> dict:
    """Benchmark 2 in our code: the fuel alone (mesh of `case`, ALE as in the coupled runs,
    the case's body force) driven by the recorded wall motions of `parts` (SplineWall), fixed
    time step dt, from rest; absorbed energy E(t) = int (P_walls + P_body) dt - K_F (the work of
    the walls on the fuel, -(B^T p) . v_wall at mid-step, and of the body force, minus the
    fuel's kinetic energy), its history every report_every, and the budget of Eq. (31)."""
    from tankfsi.ale import motion_for_case
    from tankfsi.energy import fuel_body_power
    from tankfsi.fuel.setup import initial_mesh, solver_for_case
    from tankfsi.mesh import tank_meshes

    mesh = initial_mesh(case, tank_meshes(case)[0])
    fuel = solver_for_case(case, mesh, StaticMesh() if static else motion_for_case(case, mesh),
                           wall=SplineWall(mesh, record, parts))
    g = lambda t: mesh.space.body_force(case.load, t)
    members = {k: mesh.boundary_nodes(k) for k in WALL_PARTS if k in mesh.tags}
    work, p_body_last = 0.0, fuel_body_power(fuel, g(0.0))
    budget = dict.fromkeys(BUDGET_TERMS, 0.0) | {f"work_{k}": 0.0 for k in members}
    history, steps = [(0.0, 0.0, 0.0)], int(round(end_time / dt))
    every = max(1, int(round(report_every / dt)))
    start = time.perf_counter()
    events = lambda: getattr(fuel.motion, "smoothing_events", 0)
    at_events = dict.fromkeys(BUDGET_TERMS, 0.0)  # the share of the smoothing-event steps
    for n in range(steps):
        before = events()
        power, parts_e = budget_step(fuel, dt)
        p_body = fuel_body_power(fuel, g(fuel.state.t))
        work += dt * float(power.sum()) + 0.5 * dt * (p_body + p_body_last)
        p_body_last = p_body
        for key, value in parts_e.items():
            budget[key] += value
            if events() > before:
                at_events[key] += value
        for key, nodes in members.items():
            budget[f"work_{key}"] += dt * float(power[nodes].sum())
        if (n + 1) % every == 0 or n + 1 == steps:
            k = fuel_kinetic_energy(fuel)
            history.append((fuel.state.t, work - k, k))
    return {"absorbed": history[-1][1], "history": history, "budget": budget,
            "budget_at_smoothing_events": at_events, "smoothing_events": events(),
            "cells": len(mesh.cells), "steps": steps, "wall_s": time.perf_counter() - start}


def _coupled_case(args):
    """The case file with the command's baffle thickness and (optional) element size."""
    from tankfsi.case import load_case

    case = load_case(args.case)
    numerics = {"element_size": args.h} if args.h else {}
    if getattr(args, "surface_cell", None) is not None:  # D163's top-row height, m
        numerics["surface_cell_min"] = args.surface_cell
    if getattr(args, "event", None) is not None:  # D36, D166
        numerics |= ale_numerics(args)
    return case.model_copy(update={
        "baffles": case.baffles.model_copy(update={"thickness": args.thickness}),
        "numerics": case.numerics.model_copy(update=numerics)})


def cmd_record(args) -> dict:
    case = _coupled_case(args)
    rec = record_coupled(case, args.end_time, args.progress)
    peak_work = float(rec["work"].max())
    out = {"case": args.case, "h": case.numerics.element_size, "thickness": args.thickness,
           "surface_cell_min": case.numerics.surface_cell_min, "ale": ale_numerics(args),
           "end_time": float(rec["t"][-1]), "stopped": rec["stopped"], "steps": rec["steps"],
           "coupled_loss": float(rec["loss"][-1]),
           "fuel_work": float(rec["fuel_work"][-1]),
           "peak_work": peak_work, "loss_over_peak_work": float(rec["loss"][-1]) / peak_work,
           "viscous": float(rec["viscous"][-1]), "log_decrement": rec["log_decrement"],
           "frequency": rec["frequency"], "peak_displacement": rec["peak"],
           "max_baffle_edge_displacement": float(np.abs(rec["baffle_edge"]).max()),
           "loss_by_10ms": [float(np.interp(t, rec["t"], rec["loss"]))
                            for t in np.arange(0.01, rec["t"][-1] + 1e-9, 0.01)],
           "fuel_work_by_10ms": [float(np.interp(t, rec["t"], rec["fuel_work"]))
                                 for t in np.arange(0.01, rec["t"][-1] + 1e-9, 0.01)],
           "wall_s": rec["wall_s"], "machine": machine()}
    if args.output:
        save_record(rec, args.output, out)
    print(f"coupled h={out['h']}: loss {out['coupled_loss']:.4f} J "
          f"({100 * out['loss_over_peak_work']:.1f}% of peak work {peak_work:.2f} J), "
          f"W {out['fuel_work']:.4f} J, log decrement {out['log_decrement']:.4f}, {out['steps']} steps, "
          f"{out['wall_s']:.0f} s", flush=True)
    return out


def cmd_prescribed(args) -> dict:
    from tankfsi.case import load_case

    record = load_record(args.record, args.scale)
    case = load_case(args.case)
    if args.no_body_force:  # the set-up of the independent code (D77)
        case = case.model_copy(update={"load": case.load.model_copy(
            update={"acceleration": 0.0})})
    out = {"record": record["meta"], "scale": args.scale, "dt": args.dt,
           "body_force": not args.no_body_force, "ale": ale_numerics(args),
           "smoothing": args.smoothing,
           "end_time": args.end_time,
           "machine": machine(), "runs": []}
    for h in (float(x) for x in args.meshes.split(",")):
        update = {"element_size": h, "edge_grading": args.grading} | ale_numerics(args)
        if args.smoothing:
            update["smoothing"] = args.smoothing
        case_h = case.model_copy(update={"numerics": case.numerics.model_copy(update=update)})
        for baffle in args.baffle.split(","):
            parts = ["bottom"] + ([] if args.rigid_wall else ["wall"]) + (
                ["baffle1_lower", "baffle1_upper"] if baffle == "moving" else [])
            r = prescribed_replay(case_h, record, parts, args.dt, args.end_time,
                                  static=args.static)
            row = {"h": h, "grading": args.grading, "baffle": baffle,
                   "wall_moves": not args.rigid_wall,
                   "mesh_motion": "static (transpiration)" if args.static else "ALE",
                   "cells": r["cells"], "absorbed": r["absorbed"],
                   "absorbed_by_10ms": [e for _, e, _ in r["history"][1:]],
                   "kinetic_by_10ms": [k for _, _, k in r["history"][1:]],
                   "kinetic_end": r["history"][-1][2],
                   "work_end": r["history"][-1][1] + r["history"][-1][2], "budget": r["budget"],
                   "budget_at_smoothing_events": r["budget_at_smoothing_events"],
                   "smoothing_events": r["smoothing_events"],
                   "wall_s": r["wall_s"]}
            out["runs"].append(row)
            print(f"tankfsi prescribed h={h} baffle={baffle} cells={r['cells']}: absorbed "
                  f"{r['absorbed']:.4f} J, K_end {row['kinetic_end']:.4f} J, "
                  f"W {row['work_end']:.4f} J, "
                  f"{r['wall_s']:.0f} s", flush=True)
    return out


def cmd_replay(args) -> dict:
    case = _coupled_case(args)
    r = coupled_replay(case, args.end_time)
    c, f = np.array(r["coupled_loss"]), np.array(r["fuel_alone_loss"])
    out = {"case": args.case, "thickness": args.thickness, "h": case.numerics.element_size,
           "coupled_loss": float(c[-1, 1]), "fuel_alone_loss": float(f[-1, 1]),
           "peak_work": r["peak_work"], "budget": r["budget"], "D_by_period": []}
    period = 1.0 / args.frequency
    for k in range(int(args.end_time / period)):
        i0, i1 = (int(np.argmin(np.abs(c[:, 0] - m * period))) for m in (k, k + 1))
        peak = float(c[i0:i1 + 1, 3].max())
        out["D_by_period"].append(float(c[i1, 1] - c[i0, 1]) / (2 * math.pi * peak))
    print(f"coupled loss {out['coupled_loss']:.4f} J, fuel alone {out['fuel_alone_loss']:.4f} J,"
          f" energy-based D by period {[round(d, 4) for d in out['D_by_period']]}", flush=True)
    return out


def machine() -> str:
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    return f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, load {load:.1f}"


def ale_numerics(args) -> dict:
    """The case keys of the ALE smoothing events from the command line (D36, D166)."""
    return {"smoothing_event": args.event, "smoothing_courant_limit": args.courant_limit}


def add_ale_options(parser) -> None:
    parser.add_argument("--event", choices=["ale_step", "remap"], default="ale_step",
                        help="smoothing event as one ALE step (paper) or a remap (D166)")
    parser.add_argument("--courant-limit", type=float, default=None,
                        help="largest node move of one smoothing event, cells (D36)")


def cmd_fuel_only(args) -> dict:
    meshes = [float(h) for h in args.meshes.split(",")]
    motions = ["static", "ale"] if args.motion == "both" else [args.motion]
    rows: list[FuelOnlyResult] = []
    for motion in motions:
        for baffle in (True, False):
            for h in (meshes if baffle else meshes[-1:]):
                r = fuel_only(h, args.grading, baffle, motion, args.amp, args.steps_per_period,
                              smoothing=args.smoothing, numerics=ale_numerics(args),
                              remap_transfer=args.remap_transfer)
                rows.append(r)
                print(f"{motion:6s} baffle={int(baffle)} h={h:.4f} cells={r.cells:6d} "
                      f"dt={r.dt:.2e} D={r.D:.5f} E/period={r.energy_per_period:.4e} J "
                      f"Kmax={r.peak_kinetic:.4e} J viscous/period={r.viscous_per_period:.3e} J"
                      f" dK/period={r.kinetic_change_per_period:.3e} J wall={r.wall_s:.1f}s",
                      flush=True)
    first = motions[0]
    out = {"amp": args.amp, "frequency": FREQUENCY, "grading": args.grading,
           "steps_per_period": args.steps_per_period, "motion": first, "machine": machine(),
           "smoothing": args.smoothing, "ale": ale_numerics(args),
           "remap_transfer": args.remap_transfer}
    for motion in motions:
        key = "" if motion == first else f"_{motion}"
        with_b = [r for r in rows if r.motion == motion and r.baffle]
        out["D" + key] = with_b[-1].D
        out["D_by_mesh" + key] = {f"{r.element_size:g}": r.D for r in with_b}
        out["D_no_baffle" + key] = next(r.D for r in rows if r.motion == motion and not r.baffle)
    out["runs"] = [asdict(r) for r in rows]
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    fo = sub.add_parser("fuel-only", help="benchmark 1: prescribed bottom, rigid baffle")
    fo.add_argument("--amp", type=float, default=2.5e-3, help="centre amplitude A, m")
    fo.add_argument("--meshes", default="0.02,0.01,0.005", help="element sizes h, m")
    fo.add_argument("--grading", type=float, default=0.25, help="edge cell size / h")
    fo.add_argument("--motion", choices=["static", "ale", "both", "interior", "rest"],
                    default="static")
    fo.add_argument("--steps-per-period", type=int, default=200)
    fo.add_argument("--smoothing", choices=["courant", "every_step", "never"],
                    default="courant", help="ALE smoothing trigger (numerics.smoothing)")
    fo.add_argument("--remap-transfer", choices=["l2", "nodal"], default="l2",
                    help="transfer of a remapped smoothing event (D166)")
    add_ale_options(fo)
    st = sub.add_parser("stokes", help="no baffle, moving bottom: D vs the Stokes-layer estimate")
    st.add_argument("--amp", type=float, default=2.5e-3)
    st.add_argument("--h", type=float, default=0.01)
    st.add_argument("--gradings", default="0.25,0.05,0.01", help="wall cell / h")
    st.add_argument("--steps-per-period", type=int, default=400)
    rp = sub.add_parser("replay", help="coupled run, then the fuel alone driven by its walls")
    rp.add_argument("--case", default="cases/paper/one_baffle.toml")
    rp.add_argument("--thickness", type=float, default=0.003, help="baffle thickness t_B, m")
    rp.add_argument("--h", type=float, default=None, help="element size, m (default: the case's)")
    rp.add_argument("--end-time", type=float, default=0.06)
    rp.add_argument("--frequency", type=float, default=40.6,
                    help="response frequency for the energy-based D per period, Hz")
    rc = sub.add_parser("record", help="coupled run; save its wall motions for benchmark 2")
    rc.add_argument("--case", default="cases/paper/one_baffle.toml")
    rc.add_argument("--thickness", type=float, default=0.003, help="baffle thickness t_B, m")
    rc.add_argument("--h", type=float, default=None, help="element size, m (default: the case's)")
    rc.add_argument("--end-time", type=float, default=0.06)
    rc.add_argument("--surface-cell", type=float, default=None,
                    help="least height of the fuel's top cell row, m (numerics."
                         "surface_cell_min, D163; default: the case's; 0: as graded)")
    rc.add_argument("-o", "--output", default=None, help="record file (.npz)")
    rc.add_argument("--progress", type=int, default=0, help="print the time every N steps")
    add_ale_options(rc)
    pr = sub.add_parser("prescribed", help="benchmark 2: the fuel alone driven by a record")
    pr.add_argument("record", help="record file of the `record` command (.npz)")
    pr.add_argument("--case", default="cases/paper/one_baffle.toml")
    pr.add_argument("--meshes", default="0.02,0.01,0.005", help="element sizes h, m")
    pr.add_argument("--grading", type=float, default=0.25)
    pr.add_argument("--baffle", default="moving,rigid", help="moving, rigid or moving,rigid")
    pr.add_argument("--rigid-wall", action="store_true",
                    help="hold the cylindrical wall still (default: its recorded motion)")
    pr.add_argument("--dt", type=float, default=5e-5, help="fixed time step, s")
    pr.add_argument("--end-time", type=float, default=0.06)
    pr.add_argument("--scale", type=float, default=1.0, help="factor on the recorded motion")
    pr.add_argument("--no-body-force", action="store_true",
                    help="no frame acceleration on the fuel (the independent code's set-up)")
    pr.add_argument("--static", action="store_true",
                    help="static mesh: the wall motion as a transpiration velocity")
    pr.add_argument("--smoothing", choices=["courant", "every_step", "never"], default=None,
                    help="ALE smoothing trigger (default: the case's)")
    add_ale_options(pr)
    args = ap.parse_args(argv)
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    print(f"# {' '.join(sys.argv)}; {machine()}", flush=True)
    result = {"fuel-only": cmd_fuel_only, "stokes": cmd_stokes,
              "replay": cmd_replay, "record": cmd_record,
              "prescribed": cmd_prescribed}[args.command](args)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
