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
  6. divergence checks; a remesh if the mesh needs one (`remeshing`, D125-D126: after a step
     whose mesh quality fell too low, or before retaking a step that would fold the mesh);
     records, snapshots, checkpoints.
No physics lives here: the loop calls the fuel, ALE, shell and coupling modules.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from threadpoolctl import threadpool_limits

from .ale import MeshInversionError
from .case import Case
from .coupling.schemes import CouplingDiverged
from .fuel import TimeStepContext, time_step
from .fuel.solver import RemapError
from .mesh.remesh import RemeshError
from .model import Model, update_target_volume
from .remeshing import RemeshEvent, RemeshRule, remesh_model
from .shells import ConvergenceError


class RunDiverged(RuntimeError):
    """The run stopped early; the message names the cause and what to change."""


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


def next_time_step(model: Model, t_next_stop: float) -> float:
    """The case's rule, capped by max_dt, landing on the next stop (snapshot or end)."""
    n, st = model.case.numerics, model.fuel.state
    g = model.body_force(st.t)
    speed = float(np.sqrt((st.v**2).sum(axis=1)).max())  # bounds |v - v_hat| of Eq. (13)
    ctx = TimeStepContext(model.fuel_mesh.min_node_distance(st.points),
                          speed, float(np.linalg.norm(g)), model.space.dim, model.case.fuel, n)
    dt = min(time_step(ctx), n.max_dt)
    remaining = t_next_stop - st.t
    if remaining <= dt * (1 + 1e-9):
        return remaining
    if remaining < 2 * dt:  # split the rest evenly rather than leave a sliver
        return 0.5 * remaining
    return dt


def divergence_message(model: Model, t: float, cause: str, advice: bool = True) -> str:
    """A clear message for a stopped run, with the added-mass ratio for the staggered scheme."""
    case = model.case
    if case.numerics.coupling == "staggered":
        ratio = added_mass_ratio(case)
        return (f"staggered coupling diverged at t = {t:.6g} s ({cause}); added-mass ratio "
                f"~ {ratio:.3g} (fuel column rho_F H_F over plate rho_S t): the explicit "
                "scheme is unstable for ratios above 2 (D42) whatever the time step; use "
                "numerics.coupling = 'semi-implicit'")
    if not advice:  # the cause says what to change (the mesh monitors, D35, D160)
        return f"the run stopped at t = {t:.6g} s: {cause}"
    return (f"the run stopped at t = {t:.6g} s: {cause}; reduce numerics.max_dt or refine "
            "the mesh (numerics.element_size)")


def added_mass_ratio(case: Case) -> float:
    if case.numerics.structure_model == "elastic_piston":
        return case.fuel.density * case.geometry().fuel_volume / case.piston.mass
    return (case.fuel.density * case.fuel.fill_height
            / (case.structure.density * case.tank.bottom_thickness))


def check_state(model: Model, t: float) -> None:
    st = model.fuel.state
    u = model.partner.state.u
    if not (np.all(np.isfinite(st.v)) and np.all(np.isfinite(st.p)) and np.all(np.isfinite(u))):
        raise RunDiverged(divergence_message(model, t, "non-finite velocity, pressure or "
                                             "displacement"))
    limit = 0.25 * model.case.tank.diameter
    if u.size and np.abs(u).max() > limit:
        raise RunDiverged(divergence_message(model, t, f"runaway structural displacement "
                                             f"{np.abs(u).max():.3g} m > D/4 = {limit:.3g} m"))


def surface_points(model: Model) -> Callable[[], np.ndarray]:
    """The current free-surface node positions; the nodes looked up once per mesh (the first
    mesh, then each remeshed one)."""
    cached = [None, None]  # the mesh the surface nodes are of, and the nodes

    def points() -> np.ndarray:
        if cached[0] is not model.fuel_mesh:
            cached[:] = model.fuel_mesh, model.fuel_mesh.boundary_nodes("free_surface")
        return model.fuel.state.points[cached[1]]
    return points


def dry_baffle_check(model: Model) -> Callable[[float], None]:
    """A check of the dry baffles (D141) after a step: they have no fuel on them, so stop if
    the free surface under one (r at least its hole radius) rises to its lower face, which the
    model does not handle. The baffles are looked up once, the surface nodes once per mesh."""
    dry = model.case.geometry().dry_baffles() if model.space.dim == 2 else []
    surface = surface_points(model)

    def check(t: float) -> None:
        if not dry:
            return
        x = surface()
        for k, b in dry:
            under = x[x[:, 0] >= b.hole_radius, 1]
            if len(under) and under.max() >= b.height - 0.5 * b.thickness:
                raise RunDiverged(f"the run stopped at t = {t:.6g} s: the free surface rose to "
                                  f"z = {under.max():.4g} m, the lower face of dry baffle {k} "
                                  f"at {b.height:g} m; fuel reaching a baffle above the "
                                  "surface is not modelled (D141): lower fuel.fill_height or "
                                  "raise the baffle")
    return check


def top_plate_check(model: Model) -> Callable[[float], None]:
    """A check of the top plate after a step (D144): the fuel never touches it in the model
    (no contact, no wetted face), so stop if the free surface rises to its lower face (its
    mid-surface, from the shell mesh, less half its thickness) rather than go on with fuel
    through the shell, as a jet through a small baffle hole can reach it (a diverging
    staggered run says so first, `divergence_message`). Axisymmetric
    model only, as the dry-baffle check."""
    if model.space.dim != 2 or "top" not in model.shell_mesh.parts:
        return lambda t: None
    top = model.shell_mesh.points[model.shell_mesh.part_nodes("top")]
    top = top[np.argsort(top[:, 0])]
    half = 0.5 * model.case.tank.top_thickness
    surface = surface_points(model)

    def check(t: float) -> None:
        x = surface()
        gap = np.interp(x[:, 0], top[:, 0], top[:, 1]) - half - x[:, 1]
        if gap.min() <= 0.0:
            r, z = x[np.argmin(gap)]
            raise RunDiverged(divergence_message(
                model, t, f"the free surface rose to the top plate's lower face at (r, z) = "
                f"({r:.4g}, {z:.4g}) m; fuel touching the top is not modelled (D144)",
                advice=False))
    return check


OnRemesh = Callable[[RemeshEvent, "np.ndarray | None"], None]


def run_steps(model: Model, end_time: float, stops: list[float],
              on_step: Callable[[StepInfo], None], should_stop: Callable[[], bool] = lambda: False,
              on_remesh: OnRemesh = lambda event, to_new: None) -> None:
    """Advance to `end_time`, landing on every time in `stops`; `on_step` after each step,
    `on_remesh` after each remesh (before the `on_step` of its step). BLAS runs on one thread
    meanwhile (D186: its threads cost milliseconds a vector norm on a shared machine)."""
    with threadpool_limits(limits=1, user_api="blas"):
        _run_steps(model, end_time, stops, on_step, should_stop, on_remesh)


def _run_steps(model: Model, end_time: float, stops: list[float],
               on_step: Callable[[StepInfo], None], should_stop: Callable[[], bool],
               on_remesh: OnRemesh) -> None:
    pending = sorted(t for t in stops if t > model.fuel.state.t) + [end_time]
    check_dry_baffles, check_top = dry_baffle_check(model), top_plate_check(model)
    rule = RemeshRule(model)
    refolded_at = None  # the time of a step retaken on a new mesh after it would fold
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
            if rule.enabled and refolded_at != t:  # remesh the state of t, take the step again
                refolded_at = t
                _remesh(model, "inversion", on_remesh)
                continue
            raise RunDiverged(divergence_message(model, t + dt, f"the fuel mesh is about to "
                                                 f"invert ({err})", advice=False)) from None
        except (ConvergenceError, FloatingPointError, np.linalg.LinAlgError) as err:
            raise RunDiverged(divergence_message(model, t + dt, str(err))) from None
        except RemapError as err:  # D148: stop with the summary kept, name the way out
            raise RunDiverged(divergence_message(
                model, t + dt, f"{err}; numerics.smoothing_event = 'ale_step' (the paper's "
                "event) avoids the remap", advice=False)) from None
        check_state(model, info.t)
        check_dry_baffles(info.t)
        check_top(info.t)
        cause = rule.after_step(model, info.t, info.smoothed, info.min_scaled_jacobian)
        if cause:
            _remesh(model, cause, on_remesh)
        on_step(info)


def _remesh(model: Model, cause: str, on_remesh: OnRemesh) -> None:
    t = model.fuel.state.t  # (a failed transfer leaves the new mesh's empty state)
    try:
        event, to_new = remesh_model(model, cause)
    except (RemeshError, ValueError) as err:  # the remesher says what failed and where
        raise RunDiverged(divergence_message(model, t, str(err), advice=False)) from None
    on_remesh(event, to_new)
