"""The coupled model of a case: meshes (with their space), the fuel solver with its ALE
motion, the structure (by `numerics.structure_model`), the wetted interface and the coupling
scheme; its consistent initial state, and its state for checkpoints (D45).

`timeloop` advances a Model; `recorder` reads it; neither knows how it is built.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass, field

import numpy as np

from .ale import ALEMotion, motion_for_case
from .case import Case
from .coupling.interface import CoupledWall, WettedInterface
from .coupling.partners import StructurePartner
from .coupling.protocols import FluidPartner, Structure
from .coupling.refresh import REFRESH_RULES
from .coupling.schemes import SCHEMES, CouplingOptions, consistent_initial_state
from .fuel import FuelState
from .fuel.setup import initial_mesh, solver_for_case
from .mesh import tank_meshes
from .mesh.core import FuelMesh, ShellMesh
from .space import Space
from .structure_models import build_structure


@dataclass
class RemeshLog:
    """What the run's remeshes (D125) leave for the steps after them and for restarts."""

    events: list[dict] = field(default_factory=list)  # one per remesh (accepted or not)
    origin: np.ndarray | None = None  # each node's node of the first mesh (-1: a new node)
    node_map: np.ndarray | None = None  # each first-mesh node's node now (kept, else nearest)
    smoothing_since: int = 0  # ALE smoothing events since the last remesh (remesh_every)
    reference_quality: float = 1.0  # min scaled Jacobian just after the last remesh

    @property
    def count(self) -> int:
        return sum(bool(e["accepted"]) for e in self.events)


@dataclass
class Model:
    case: Case
    fuel_mesh: FuelMesh
    shell_mesh: ShellMesh
    fuel: FluidPartner
    ale: ALEMotion
    partner: StructurePartner
    interface: WettedInterface
    wall: CoupledWall
    scheme: object  # a registered coupling scheme (`coupling.schemes.SCHEMES`)
    structure: Structure
    response: str  # what the recorder records of the structure (`responses.RESPONSES`)
    remeshing: "RemeshLog" = field(default_factory=lambda: RemeshLog())

    @property
    def space(self) -> Space:
        return self.fuel_mesh.space

    def body_force(self, t: float) -> np.ndarray:
        """Tank-frame body force per unit mass at t, in the model's co-ordinates."""
        return self.space.body_force(self.case.load, t)


def build_model(case: Case) -> Model:
    """Meshes, fuel solver with ALE motion, structure partner, interface and coupling scheme."""
    flat_mesh, shell_mesh = tank_meshes(case)
    fuel_mesh = initial_mesh(case, flat_mesh)  # with the initial free surface of the case
    wall = CoupledWall(len(fuel_mesh.points), fuel_mesh.dim)
    ale = motion_for_case(case, fuel_mesh)
    fuel = solver_for_case(case, fuel_mesh, ale, wall=wall)
    built = build_structure(case, fuel_mesh, shell_mesh)
    partner = StructurePartner(built.structure, built.integrator,
                               lambda t: fuel_mesh.space.body_force(case.load, t))
    n, space = case.numerics, fuel_mesh.space
    refresh, cost, depth = REFRESH_RULES[space.name]
    options = CouplingOptions(1.0 / case.fuel.bulk_modulus if case.fuel.compressible else 0.0,
                              n.newton_tolerance, n.newton_max_iterations,
                              refresh=refresh, factorization_cost=cost, acceleration=depth,
                              linear_solver=space.solver_choice("coupled", n.coupled_solver),
                              pressure_method=space.solver_choice("pressure", n.pressure_solver),
                              ordering=space.solver_choice("ordering", n.lu_ordering))
    scheme = SCHEMES[case.numerics.coupling](fuel, partner, built.interface, options)
    model = Model(case, fuel_mesh, shell_mesh, fuel, ale, partner, built.interface, wall,
                  scheme, built.structure, built.response)
    initialize(model)
    return model


def replace_fuel_mesh(model: Model, mesh: FuelMesh, kept: np.ndarray) -> None:
    """Everything built on the fuel mesh, built again on `mesh` (a remesh of the domain, D125):
    the ALE motion (continuing the volume target, D127), the fuel solver and its patterns, the
    wall levels, the wetted interface and the coupling scheme. New node i is old node kept[i]
    (-1: a new interior node); every wetted node is kept, so the structure partner, its state
    and the shell mesh's node-to-node pairs stay valid. The fuel state is the caller's."""
    case = model.case
    ale = motion_for_case(case, mesh)
    ale.continue_from(model.ale)
    wall = CoupledWall(len(mesh.points), mesh.dim)
    wall.levels = [(t, _kept_rows(v, kept)) for t, v in model.wall.levels]
    fuel = solver_for_case(case, mesh, ale, wall=wall)
    fuel.timings = model.fuel.timings
    interface = model.interface.remapped(kept)
    old = model.scheme
    scheme = type(old)(fuel, model.partner, interface, old.options)
    scheme.factorizations = getattr(old, "factorizations", 0)
    if hasattr(old, "refresh_log"):  # the semi-implicit scheme's record goes on
        scheme.refresh_log, scheme._steps = old.refresh_log, old._steps
    to_new = kept_inverse(kept, len(model.fuel_mesh.points))
    shell_mesh = dataclasses.replace(model.shell_mesh,
                                     fuel_nodes=to_new[model.shell_mesh.fuel_nodes])
    log = model.remeshing
    origin = np.arange(len(to_new)) if log.origin is None else log.origin
    log.origin = np.where(kept >= 0, origin[np.maximum(kept, 0)], -1)
    model.fuel_mesh, model.shell_mesh, model.ale, model.wall = mesh, shell_mesh, ale, wall
    model.fuel, model.interface, model.scheme = fuel, interface, scheme


def kept_inverse(kept: np.ndarray, n_old: int) -> np.ndarray:
    """Each old node's new node where it is kept (kept[i]: new node i's old node), else -1."""
    to_new = np.full(n_old, -1, dtype=np.int64)
    to_new[kept[kept >= 0]] = np.flatnonzero(kept >= 0)
    return to_new


def _kept_rows(values: np.ndarray, kept: np.ndarray) -> np.ndarray:
    """Nodal rows on the new nodes: a kept node's own, zero on new nodes (wall values)."""
    out = np.zeros((len(kept),) + values.shape[1:])
    out[kept >= 0] = values[kept[kept >= 0]]
    return out


def initialize(model: Model) -> None:
    """Pressure and structure acceleration in equilibrium at t = 0 (fuel at rest, the load
    just applied): `consistent_initial_state`. The prediction with v = 0 leaves the mesh."""
    pred = model.fuel.predict(model.case.numerics.max_dt)
    model.fuel.state.p = consistent_initial_state(model.fuel, model.partner, model.interface,
                                                  pred, model.case.fuel.compressible,
                                                  model.scheme.options)


def update_target_volume(model: Model) -> None:
    """Compressible fuel: the mass rho V is conserved, so Eq. (36) restores V0/(1 + p_mean/kappa)
    instead of V0 (p_mean: volume mean of p^{n-1/2})."""
    ale, st = model.ale, model.fuel.state
    p_cell = st.p[model.fuel_mesh.cells].mean(axis=1)
    volumes = model.fuel_mesh.cell_volumes(st.points)
    p_mean = float((p_cell * volumes).sum() / volumes.sum())
    ale.target_volume = ale.initial_volume / (1.0 + p_mean / model.case.fuel.bulk_modulus)


def model_state(model: Model) -> dict[str, np.ndarray]:
    """Everything the next steps depend on (checkpoint): the fuel's t, x, v^n, v^{n-1}, p;
    the structure's u, v, a; the wall velocities of the last two levels; after a remesh, the
    current fuel mesh and the remesh log (D125)."""
    st = model.fuel.state
    times, velocities = zip(*model.wall.levels)
    out = {"fuel_t": st.t, "fuel_points": st.points, "fuel_v": st.v, "fuel_v_prev": st.v_prev,
           "fuel_p": st.p, "wall_t": np.array(times), "wall_v": np.stack(velocities)}
    previous = getattr(model.fuel, "wall_velocity_prev", None)  # the remap's level n (D166)
    if previous is not None:
        out["fuel_v_wall_prev"] = previous
    return out | _remesh_state(model) | {f"structure_{k}": v
                                         for k, v in model.partner.snapshot().items()}


def _remesh_state(model: Model) -> dict[str, np.ndarray]:
    log, mesh = model.remeshing, model.fuel_mesh
    if not log.events:
        return {}
    out = {"remesh_events": json.dumps(log.events),
           "remesh_smoothing_since": log.smoothing_since,
           "remesh_reference_quality": log.reference_quality}
    if log.origin is not None:  # a remesh was accepted: the mesh is not the first one
        out |= {"remesh_origin": log.origin, "remesh_node_map": log.node_map,
                "remesh_points": mesh.points, "remesh_cells": mesh.cells,
                "remesh_facets": mesh.facets, "remesh_facet_tags": mesh.facet_tags}
    return out


def restore_state(model: Model, data: dict) -> None:
    """The state of `model_state` on a model built from its case (a restart): a remeshed
    fuel mesh is rebuilt first (`replace_fuel_mesh` from the first mesh)."""
    if "remesh_cells" in data:
        first = model.fuel_mesh
        mesh = FuelMesh(data["remesh_points"].copy(), data["remesh_cells"].copy(),
                        data["remesh_facets"].copy(), data["remesh_facet_tags"].copy(),
                        dict(first.tags), first.space)
        replace_fuel_mesh(model, mesh, data["remesh_origin"])
        model.remeshing.node_map = data["remesh_node_map"].copy()
    if "remesh_events" in data:
        log = model.remeshing
        log.events = json.loads(str(data["remesh_events"]))
        log.smoothing_since = int(data["remesh_smoothing_since"])
        log.reference_quality = float(data["remesh_reference_quality"])
    model.fuel.state = FuelState(float(data["fuel_t"]), data["fuel_points"].copy(),
                                 data["fuel_v"].copy(), data["fuel_v_prev"].copy(),
                                 data["fuel_p"].copy())
    if "fuel_v_wall_prev" in data:
        model.fuel.wall_velocity_prev = data["fuel_v_wall_prev"].copy()
    model.partner.restore({k[len("structure_"):]: v for k, v in data.items()
                           if k.startswith("structure_")})
    model.wall.levels = list(zip(data["wall_t"], data["wall_v"]))


def reset_caches(model: Model) -> None:
    """Forget cached factorizations (they only speed up the solves); done at every checkpoint
    so that a restarted run repeats the continuous one operation for operation."""
    model.scheme.reset()
    model.fuel.pressure_solver.reset()
