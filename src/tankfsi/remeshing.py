"""Remeshing in the run (issue 13): when the ALE smoothing of Section 3.2 can no longer keep
the fuel mesh valid, the fuel domain is meshed anew and the solution goes on on the new mesh.

One remesh, between two steps (the state of t^n, D125):
  1. a new all-quad mesh of the current domain that keeps every boundary node
     (`mesh.remesh.remesh_fuel`, D142), so the wetted nodes still meet the shell nodes;
  2. everything built on the fuel mesh built again (`model.replace_fuel_mesh`: ALE motion,
     fuel solver and its fixed sparsity patterns, wall levels, interface, coupling scheme);
  3. v^n, v^{n-1} and p^{n-1/2} by the L2 projection onto the new Q1 space (`fuel.transfer`;
     optionally then a projection with the pressure operator of Eq. (A9), D128);
  4. the event logged: time, cause, quality, kinetic energy and volume before and after.
When (`RemeshRule`, D126): the min scaled Jacobian of a step's mesh below
`numerics.remesh_quality` (and below 0.8 of its value just after the last remesh, so that a
domain that cannot be meshed better is not remeshed every step), a step that would fold the
mesh (the step is then taken again on the new mesh), every `remesh_every` smoothing events, or
at `remesh_times`. A remesh for quality that does not give a better mesh is not kept, nor a
new mesh under MIN_QUALITY whatever the cause, nor one
gmsh could not make all of quadrilaterals (the run goes on with its mesh and tries again below
0.8 of its quality; only a step that would fold stops the run if no mesh can be made).
"""

from __future__ import annotations

import logging
from dataclasses import asdict, dataclass

import numpy as np
from scipy.spatial import cKDTree

from .cells.measures import min_scaled_jacobian
from .energy import fuel_kinetic_energy
from .fuel import FuelState
from .fuel.transfer import divergence_projector, project_l2
from .mesh.remesh import RemeshError, remesh_fuel_with
from .model import Model, kept_inverse, replace_fuel_mesh

logger = logging.getLogger("tankfsi.remeshing")

HYSTERESIS = 0.8  # a quality remesh needs the mesh below this fraction of its last remesh's
MIN_QUALITY = 0.1  # no new mesh is kept below this min scaled Jacobian (2x D35's fold limit)


@dataclass
class RemeshEvent:
    t: float  # s
    cause: str  # 'quality', 'inversion', 'every', 'forced'
    accepted: bool
    quality_before: float  # min scaled Jacobian, -
    quality_after: float
    kinetic_energy_before: float  # J
    kinetic_energy_after: float
    volume_before: float  # m^3
    volume_after: float
    nodes_before: int
    nodes_after: int
    mesher: str = ""  # what made the new mesh: 'direct' (gmsh) or 'split' (D143, D146)

    def describe(self) -> str:
        what = "remeshed" if self.accepted else (
            "remesh not kept (no better mesh)" if self.nodes_after else "remeshing failed "
            "(gmsh; the mesh is kept)")
        return (f"t = {self.t:.6g} s: {what} ({self.cause}): min scaled Jacobian "
                f"{self.quality_before:.3f} -> {self.quality_after:.3f}, nodes "
                f"{self.nodes_before} -> {self.nodes_after}, kinetic energy "
                f"{self.kinetic_energy_before:.6g} -> {self.kinetic_energy_after:.6g} J, volume "
                f"{self.volume_before:.12g} -> {self.volume_after:.12g} m^3")


class RemeshRule:
    """When to remesh (module docstring); its memory is the model's `RemeshLog`."""

    def __init__(self, model: Model):
        n = model.case.numerics
        self.enabled = n.remeshing == "auto" and model.space.axisymmetric
        self.floor, self.every = n.remesh_quality, n.remesh_every
        self.pending = sorted(t for t in n.remesh_times if t > model.fuel.state.t)

    def after_step(self, model: Model, t: float, smoothed: bool, quality: float) -> str:
        """'' or the cause of a remesh after the step that ended at t."""
        if not self.enabled:
            return ""
        log = model.remeshing
        log.smoothing_since += int(smoothed)
        if self.pending and t >= self.pending[0] * (1 - 1e-12):
            while self.pending and t >= self.pending[0] * (1 - 1e-12):
                self.pending.pop(0)
            return "forced"
        if self.every and log.smoothing_since >= self.every:
            return "every"
        if quality < min(self.floor, HYSTERESIS * log.reference_quality):
            return "quality"
        return ""


def remesh_model(model: Model, cause: str) -> tuple[RemeshEvent, np.ndarray | None]:
    """Remesh the model's fuel domain at its current state (module docstring). Returns the
    event and, if the new mesh is kept, each old node's new node (its own where kept, else
    the nearest: probes follow it)."""
    old_mesh, st, ale, log = model.fuel_mesh, model.fuel.state, model.ale, model.remeshing
    quality_before = ale.measure(st.points).min_scaled_jacobian
    energy_before, volume_before = fuel_kinetic_energy(model.fuel), ale.volume(st.points)
    log.smoothing_since = 0
    try:
        mesh, kept, mesher = remesh_fuel_with(old_mesh, st.points, _last_mesher(log))
    except RemeshError as err:
        if cause == "inversion":  # the step cannot go on without a new mesh
            raise RemeshError(f"remeshing at t = {st.t:.6g} s ({cause}) failed: {err}") from None
        logger.warning("remeshing at t = %.6g s (%s) failed, the mesh is kept: %s", st.t, cause,
                       err)
        mesh, kept, mesher = None, None, ""
    quality = _quality(mesh) if mesh is not None else 0.0
    keep = mesh is not None and quality >= MIN_QUALITY and (cause != "quality"
                                                           or quality > quality_before)
    event = RemeshEvent(st.t, cause, keep, quality_before, quality, energy_before,
                        energy_before, volume_before, volume_before, len(old_mesh.points),
                        len(mesh.points) if mesh is not None else 0, mesher)
    if not keep:
        log.reference_quality = quality_before
        log.events.append(asdict(event))
        return event, None
    t_prev = model.wall.levels[0][0]
    replace_fuel_mesh(model, mesh, kept)
    transfer_state(model, old_mesh.cells, st, kept, t_prev)
    to_new = _old_to_new(kept, st.points, mesh.points)
    log.node_map = to_new if log.node_map is None else to_new[log.node_map]
    log.reference_quality = quality
    event.kinetic_energy_after = fuel_kinetic_energy(model.fuel)
    event.volume_after = model.ale.volume(model.fuel.state.points)
    log.events.append(asdict(event))
    logger.info(event.describe())
    return event, to_new


def _last_mesher(log) -> str:
    """The mesher of the run's last kept mesh, tried first at the next remesh (D146): the
    boundary that defeated gmsh's direct recombination at one remesh is there at the next."""
    kept = [e.get("mesher") for e in log.events if e["accepted"] and e.get("mesher")]
    return kept[-1] if kept else "direct"


def _quality(mesh) -> float:
    """The min scaled Jacobian of a mesh at its own positions (the ALE monitor's measure)."""
    cells = np.ascontiguousarray(mesh.cells, dtype=np.int64)
    return min_scaled_jacobian(mesh.space.cell_type, mesh.points, cells)[0]


def transfer_state(model: Model, old_cells: np.ndarray, old: FuelState, kept: np.ndarray,
                   t_prev: float) -> None:
    """The fuel state of t^n on the model's new mesh (D128): v^n, v^{n-1} and p^{n-1/2} by the
    L2 projection (kept nodes keep their values); with `remesh_transfer = 'l2-projected'` the
    velocities then projected with the H of Eq. (A9) (with the wall velocities of their
    levels); the nodes at the new mesh's own positions."""
    fuel = model.fuel
    mesh = fuel.mesh
    x = mesh.points

    d = old.v.shape[1]  # the three fields in one projection: one point location, one LU
    fields = np.column_stack([old.v, old.v_prev, old.p])
    moved = project_l2(old.points, old_cells, fields, x, mesh.cells, kept, mesh.space)
    fuel.state = FuelState(old.t, x.copy(), np.ascontiguousarray(moved[:, :d]),
                           np.ascontiguousarray(moved[:, d:2 * d]),
                           np.ascontiguousarray(moved[:, 2 * d]))
    if model.case.numerics.remesh_transfer == "l2-projected":
        project = divergence_projector(fuel)
        v, v_prev = project(fuel.state.v, old.t), project(fuel.state.v_prev, t_prev)
        fuel.state = FuelState(old.t, x.copy(), v, v_prev, fuel.state.p)


def _old_to_new(kept: np.ndarray, old_points: np.ndarray, new_points: np.ndarray) -> np.ndarray:
    """Each old node's new node: the same node where kept, else the nearest new node."""
    to_new = kept_inverse(kept, len(old_points))
    lost = np.flatnonzero(to_new < 0)
    if len(lost):
        to_new[lost] = cKDTree(new_points).query(old_points[lost])[1]
    return to_new
