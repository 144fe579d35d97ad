"""The coupled time loop of the paper's Figure 3 (docs/theory.md draws it for both schemes).

One step t^n -> t^{n+1}:
  1. time step: the case's rule (Eq. (37) 'paper', 'adaptive', 'fixed'), capped by max_dt and
     landing exactly on snapshot times and the end time;
  2. fuel prediction: v* = (3 v^n - v^{n-1})/2 (Eq. (23b)), ALE remeshing (Section 3.2: S1, S2,
     Eq. (36)), operators on the new mesh (Eqs. (A6), (A9));
  3. coupling: pressure p^{n+1/2} (Eq. (30)) and structure u^{n+1} (Eq. (19)), by the chosen
     scheme ('semi-implicit' together, 'staggered' one after the other);
  4. structure update (Eq. (18)) and wall velocity v_wall^{n+1} = T v_s^{n+1} (Eq. (26a));
  5. fuel velocity v^{n+1} (Eq. (31));
  6. records, snapshots, checkpoints, divergence checks.
No physics lives here: the loop calls the fuel, ALE, shell and coupling modules.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from .analyses import register
from .ale import ALEMotion, MeshInversionError
from .case import Case
from .coupling.interface import CoupledWall, WettedInterface
from .coupling.partners import PistonPartner, ShellPartner
from .coupling.schemes import (SCHEMES, CouplingDiverged, CouplingOptions,
                               consistent_initial_state)
from .fuel import FuelSolver, TimeStepContext, min_edge_length, time_step
from .fuel.setup import initial_mesh, solver_for_case
from .load import body_force
from .mesh import tank_meshes
from .runfolder import RunFolder
from .shells import ConvergenceError
from .shells.build import case_newmark, case_structure


class RunDiverged(RuntimeError):
    """The run stopped early; the message names the cause and what to change."""


@dataclass
class Model:
    case: Case
    fuel_mesh: object
    shell_mesh: object
    fuel: FuelSolver
    ale: ALEMotion
    partner: object
    interface: WettedInterface
    wall: CoupledWall
    scheme: object
    structure: object  # ShellStructure, or None for the elastic piston


def build_model(case: Case) -> Model:
    """Meshes, fuel solver with ALE motion, structure partner, interface and coupling scheme."""
    flat_mesh, shell_mesh = tank_meshes(case)
    fuel_mesh = initial_mesh(case, flat_mesh)  # with the initial free surface of the case
    g_at = lambda t: body_force(case.load, t, dim=2)  # noqa: E731  (tank-frame body force)
    wall = CoupledWall(len(fuel_mesh.points), fuel_mesh.dim)
    fuel = solver_for_case(case, fuel_mesh, wall=wall)
    ale = fuel.motion
    if case.numerics.structure_model == "elastic_piston":
        structure = None
        partner = PistonPartner(case.piston.mass, case.piston.stiffness, g_at)
        interface = WettedInterface.rigid_bottom(fuel_mesh)
    else:
        structure = case_structure(case, shell_mesh)
        integrator = case_newmark(case, structure, case.numerics.max_dt)
        partner = ShellPartner(structure, integrator, g_at)
        interface = WettedInterface.shell(fuel_mesh, shell_mesh, structure.dofs.equation)
    options = CouplingOptions(1.0 / case.fuel.bulk_modulus if case.fuel.compressible else 0.0,
                              case.numerics.newton_tolerance, case.numerics.newton_max_iterations)
    scheme = SCHEMES[case.numerics.coupling](fuel, partner, interface, options)
    model = Model(case, fuel_mesh, shell_mesh, fuel, ale, partner, interface, wall, scheme,
                  structure)
    initialize(model)
    return model


def initialize(model: Model) -> None:
    """Pressure and structure acceleration in equilibrium at t = 0 (fuel at rest, the load
    just applied): `consistent_initial_state`. The prediction with v = 0 leaves the mesh."""
    pred = model.fuel.predict(model.case.numerics.max_dt)
    model.fuel.state.p = consistent_initial_state(model.fuel, model.partner, model.interface,
                                                  pred, model.case.fuel.compressible)


@dataclass
class StepInfo:
    t: float
    dt: float
    iterations: int
    smoothed: bool
    smoothing_iterations: int
    volume_correction: float
    min_scaled_jacobian: float


def advance(model: Model, dt: float) -> StepInfo:
    """One coupled step (Figure 3)."""
    t = model.fuel.state.t
    model.partner.begin_step(t, dt)
    if model.case.fuel.compressible:
        update_target_volume(model)
    pred = model.fuel.predict(dt)  # v*, ALE remeshing, operators on x^{n+1}
    sol = model.scheme.solve(pred)  # p^{n+1/2} and u^{n+1}: Eqs. (30), (19)
    model.partner.commit(sol.x)  # Eq. (18)
    model.wall.set(t + dt, model.interface.wall_velocity(model.partner.velocity()))  # Eq. (26a)
    model.fuel.correct(pred, sol.p)  # Eq. (31)
    m = pred.mesh
    return StepInfo(t + dt, dt, sol.iterations, bool(m.smoothed), int(m.iterations),
                    float(m.volume_correction), float(m.min_scaled_jacobian))


def update_target_volume(model: Model) -> None:
    """Compressible fuel: the mass rho V is conserved, so Eq. (36) restores V0/(1 + p_mean/kappa)
    instead of V0 (p_mean: volume mean of p^{n-1/2})."""
    ale, st = model.ale, model.fuel.state
    cells = model.fuel_mesh.cells
    p_cell = st.p[cells].mean(axis=1)
    volumes = model.fuel_mesh.cell_volumes(st.points)
    p_mean = float((p_cell * volumes).sum() / volumes.sum())
    ale.target_volume = ale.initial_volume / (1.0 + p_mean / model.case.fuel.bulk_modulus)


def next_time_step(model: Model, t_next_stop: float) -> float:
    """The case's rule, capped by max_dt, landing on the next stop (snapshot or end)."""
    n, st = model.case.numerics, model.fuel.state
    g = body_force(model.case.load, st.t, dim=2)
    speed = float(np.sqrt((st.v**2).sum(axis=1)).max())  # bounds |v - v_hat| of Eq. (13)
    ctx = TimeStepContext(min_edge_length(st.points, model.fuel_mesh.cells), speed,
                          float(np.linalg.norm(g)), model.fuel_mesh.dim, model.case.fuel, n)
    dt = min(time_step(ctx), n.max_dt)
    remaining = t_next_stop - st.t
    if remaining <= dt * (1 + 1e-9):
        return remaining
    if remaining < 2 * dt:  # split the rest evenly rather than leave a sliver
        return 0.5 * remaining
    return dt


def divergence_message(model: Model, t: float, cause: str) -> str:
    """A clear message for a stopped run, with the added-mass ratio for the staggered scheme."""
    case = model.case
    if case.numerics.coupling == "staggered":
        ratio = added_mass_ratio(case)
        return (f"staggered coupling diverged at t = {t:.6g} s ({cause}); added-mass ratio "
                f"~ {ratio:.3g} (fuel column rho_F H_F over plate rho_S t): the explicit "
                "scheme is unstable for ratios above 2 (D42) whatever the time step; use "
                "numerics.coupling = 'semi-implicit'")
    return (f"the run stopped at t = {t:.6g} s: {cause}; reduce numerics.max_dt or refine "
            "the mesh (numerics.element_size)")


def added_mass_ratio(case: Case) -> float:
    if case.numerics.structure_model == "elastic_piston":
        area = math.pi * (0.5 * case.tank.diameter) ** 2
        return case.fuel.density * area * case.fuel.fill_height / case.piston.mass
    return (case.fuel.density * case.fuel.fill_height
            / (case.structure.density * case.tank.bottom_thickness))


def model_state(model: Model) -> dict[str, np.ndarray]:
    """Everything the next steps depend on (checkpoint): the fuel's t, x, v^n, v^{n-1}, p;
    the structure's u, v, a; the wall velocities of the last two levels."""
    st = model.fuel.state
    times, velocities = zip(*model.wall.levels)
    out = {"fuel_t": st.t, "fuel_points": st.points, "fuel_v": st.v, "fuel_v_prev": st.v_prev,
           "fuel_p": st.p, "wall_t": np.array(times), "wall_v": np.stack(velocities)}
    return out | {f"structure_{k}": v for k, v in model.partner.snapshot().items()}


def restore_state(model: Model, data: dict) -> None:
    from .fuel import FuelState

    model.fuel.state = FuelState(float(data["fuel_t"]), data["fuel_points"].copy(),
                                 data["fuel_v"].copy(), data["fuel_v_prev"].copy(),
                                 data["fuel_p"].copy())
    model.partner.restore({k[len("structure_"):]: v for k, v in data.items()
                           if k.startswith("structure_")})
    model.wall.levels = list(zip(data["wall_t"], data["wall_v"]))


def reset_caches(model: Model) -> None:
    """Forget cached factorizations (they only speed up the solves); done at every checkpoint
    so that a restarted run repeats the continuous one operation for operation."""
    model.scheme.reset()
    model.fuel.pressure_solver.reset()


def check_state(model: Model, t: float) -> None:
    st = model.fuel.state
    u = model.partner.state.u
    if not (np.all(np.isfinite(st.v)) and np.all(np.isfinite(st.p)) and np.all(np.isfinite(u))):
        raise RunDiverged(divergence_message(model, t, "non-finite velocity, pressure or "
                                             "displacement"))
    limit = 0.25 * model.case.tank.diameter
    if np.abs(u).max() > limit:
        raise RunDiverged(divergence_message(model, t, f"runaway structural displacement "
                                             f"{np.abs(u).max():.3g} m > D/4 = {limit:.3g} m"))


def run_steps(model: Model, end_time: float, stops: list[float],
              on_step: Callable[[StepInfo], None], should_stop: Callable[[], bool] = lambda: False
              ) -> None:
    """Advance to `end_time`, landing on every time in `stops`; `on_step` after each step."""
    pending = sorted(t for t in stops if t > model.fuel.state.t) + [end_time]
    while model.fuel.state.t < end_time * (1 - 1e-12) and not should_stop():
        while pending and pending[0] <= model.fuel.state.t * (1 + 1e-12):
            pending.pop(0)
        dt = next_time_step(model, pending[0] if pending else end_time)
        t = model.fuel.state.t
        try:
            info = advance(model, dt)
        except CouplingDiverged as err:
            raise RunDiverged(divergence_message(model, t + dt, str(err))) from None
        except MeshInversionError as err:
            raise RunDiverged(divergence_message(model, t + dt, f"the fuel mesh is about to "
                                                 f"invert ({err})")) from None
        except (ConvergenceError, FloatingPointError, np.linalg.LinAlgError) as err:
            raise RunDiverged(divergence_message(model, t + dt, str(err))) from None
        check_state(model, info.t)
        on_step(info)


@register("run")
def run_analysis(case: Case, folder: RunFolder, progress=None, checkpoint_every: int = 0,
                 restart: Path | None = None) -> dict:
    """The coupled FSI analysis of a case (`tankfsi run`); see `recorder` for the outputs."""
    from .recorder import Recorder

    started = time.perf_counter()
    model = build_model(case)
    recorder = Recorder(case, folder, model, checkpoint_every, restart)
    if restart is not None:
        folder.log(f"continuing to t = {case.numerics.end_time} s")
    try:
        run_steps(model, case.numerics.end_time, recorder.stop_times(),
                  lambda info: recorder.after_step(info, progress))
    except RunDiverged as err:
        recorder.finish("diverged", str(err), time.perf_counter() - started)
        raise
    return recorder.finish("completed", "", time.perf_counter() - started)
