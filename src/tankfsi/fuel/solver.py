"""One time step of the fuel by the paper's C-fractional method (Section 3.1, Figure 3):

1. v* = v^{n+1/2} = (3 v^n - v^{n-1}) / 2                                   Eq. (23b)
2. mesh motion: x^{n+1} and v_hat^n (ALE remeshing, Section 3.2); s = v* - v_hat^n  Eq. (13)
3. operators on the new mesh x^{n+1}: cell geometry, F (lumped), H, and the pressure terms
4. pressure: H p^{n+1/2} = -(1/dt) G^T v^n - E v^{n+1/2} + Theta^{n+1/2} + b_P   Eq. (30)
   where the divergence of v^n is removed over max(dt, divergence_time) (decision D23)
5. velocity: F (v^{n+1} - v^n) / dt = -A v^n + G p - L v^{n+1/2}
             - (dt/2) (Q v^{n+1/2} + R p - S) + Gamma + b_V                  Eq. (31)
   then the nodal wall constraints with v_wall^{n+1} (Eq. (26a)).
6. after a smoothing event done as a remap (D166; `MeshUpdate.remap_points`): v^{n+1}, v^n and
   p^{n+1/2} transferred from the (S1) mesh the step ran on to the smoothed one (`remap`).

The steps are separate methods so that the coupling can solve step 4 together with the
structure: `predict` (1-3), `pressure_rhs` / `solve_pressure` (4) with a given wall
acceleration, `correct` (5).
"""

from __future__ import annotations

import time
from collections import defaultdict
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Callable

import numpy as np
import scipy.sparse as sp

from ..case import Fuel
from ..mesh.core import FuelMesh
from ..mesh.motion import MeshMotion, MeshUpdate
from .boundary import (BoundaryCondition, FacetQuadrature, facet_quadrature, gamma,
                       pressure_boundary, theta, velocity_constraints, wall_normal_matrix)
from .elements import CellGeometry, cell_geometry
from .operators import (F_lumped, H_element_matrices, PressureTerms, momentum_terms,
                        pressure_terms, vorticity)
from .pressure import PressureSolver, SolveInfo, pressure_rhs
from .sparsity import NodalPattern
from .transfer import interpolate_nodal, project_l2
from .wall_motion import WallMotion, wall_acceleration

REMAP_OUTSIDE = 0.1  # D166: a smoothed free-surface node may lie this far (reference
#   co-ordinates) outside the (S1) cells' straight edges (it is on the cubic curve, D30)
BodyForce = Callable[[float, np.ndarray], np.ndarray]  # (t, x_q (nc, nq, dim)) -> g (nc, nq, dim)


class StaticMesh:
    """Eulerian description: the mesh does not move (v_hat = 0)."""

    def step(self, points, v_star, dt) -> MeshUpdate:
        return MeshUpdate(points, np.zeros_like(points))


def uniform_body_force(g: Callable[[float], np.ndarray]) -> BodyForce:
    """Body force constant in space, e.g. `lambda t: load.body_force(case.load, t)`."""
    cache: dict = {}

    def at(t, x_q):
        value = np.asarray(g(t), dtype=float)
        key = (x_q.shape, value.tobytes())
        if key not in cache:
            cache.clear()
            cache[key] = np.ascontiguousarray(np.broadcast_to(value, x_q.shape))
        return cache[key]
    return at


@dataclass
class FuelState:
    t: float
    points: np.ndarray  # x^n
    v: np.ndarray  # v^n
    v_prev: np.ndarray  # v^{n-1}
    p: np.ndarray  # p^{n-1/2}, Pa


@dataclass
class Prediction:
    """Everything of a step before the pressure solve (steps 1-3)."""

    t: float
    dt: float
    v_star: np.ndarray
    s: np.ndarray
    mesh: MeshUpdate
    geom: CellGeometry
    F: np.ndarray
    g_q: np.ndarray
    terms: PressureTerms
    p_dirichlet: np.ndarray
    facets: FacetQuadrature  # all boundary facets of the new mesh


class RemapError(ValueError):
    """The remap of a smoothing event (D166) could not carry the state to the smoothed mesh."""


@dataclass
class Remap:
    """What the remap of a smoothing event (D166) started from: the (S1) mesh the step ran on
    and v^{n+1} on it (so that energy budgets can tell the remap from the step)."""

    points: np.ndarray
    v: np.ndarray


@dataclass
class StepReport:
    t: float
    dt: float
    pressure: SolveInfo
    mesh: MeshUpdate
    min_det: float
    volume: float


class FuelSolver:
    def __init__(self, mesh: FuelMesh, fuel: Fuel, conditions: dict[str, BoundaryCondition],
                 wall: WallMotion, body_force: BodyForce, motion: MeshMotion | None = None,
                 points: np.ndarray | None = None, divergence_time: float = 0.0,
                 contact_line: str = "pinned", pressure_solver: str = "lu-cg",
                 ordering: str = "mmd"):
        """divergence_time: tau_D of decision D23 (0: the paper's 1/dt); for acoustic time
        steps pass `tankfsi.fuel.divergence_time(...)`. contact_line: D24. pressure_solver: a
        name of `fuel.pressure.PRECONDITIONERS` (D92); ordering: of its LU (D183)."""
        self.mesh, self.fuel, self.wall, self.body_force = mesh, fuel, wall, body_force
        self.motion = motion if motion is not None else StaticMesh()
        self.divergence_time = divergence_time
        self.nu = fuel.viscosity / fuel.density
        self.constraints = velocity_constraints(mesh, conditions, contact_line)
        self.pboundary = pressure_boundary(mesh, conditions)
        self.neumann = mesh.facets[self.pboundary.neumann_facets]
        self.axis_nodes = mesh.boundary_nodes("axis") if "axis" in mesh.tags else np.zeros(0, int)
        self.pressure_solver = PressureSolver(NodalPattern.of_cells(mesh.cells, len(mesh.points)),
                                              self.pboundary.dirichlet, method=pressure_solver,
                                              ordering=ordering)
        x0 = mesh.points if points is None else points
        zero = np.zeros_like(x0)
        self.state = FuelState(0.0, x0.copy(), zero.copy(), zero.copy(), np.zeros(len(x0)))
        self.timings: dict[str, float] = defaultdict(float)  # seconds per phase, cumulative
        self.remap_transfer = "l2"  # D166: 'l2' (project_l2) or 'nodal' (interpolate_nodal)
        self.last_remap: Remap | None = None  # of the last step, None if it had none
        # v_wall of the last step's constraints: level n for the remap of v^n (D166); kept in
        # checkpoints (`model.model_state`) so that a restart remaps as the run did
        self.wall_velocity_prev: np.ndarray | None = None

    @contextmanager
    def _phase(self, name: str):
        start = time.perf_counter()
        yield
        self.timings[name] += time.perf_counter() - start

    # -- steps 1-3 ------------------------------------------------------------------------
    def predict(self, dt: float) -> Prediction:
        st = self.state
        v_star = 1.5 * st.v - 0.5 * st.v_prev  # Eq. (23b)
        with self._phase("mesh motion"):
            move = self.motion.step(st.points, v_star, dt)
        with self._phase("assembly"):
            s = v_star - move.mesh_velocity  # Eq. (13)
            geom = cell_geometry(move.points, self.mesh.cells, self.mesh.space)
            g_q = self.body_force(st.t + 0.5 * dt, geom.points)
            self.pressure_solver.assemble(H_element_matrices(geom, self.fuel.density))
            F = F_lumped(self.mesh.cells, geom, len(move.points))
            omega = vorticity(self.mesh.cells, geom, v_star, F, self.axis_nodes)
            terms = pressure_terms(self.mesh.cells, geom, st.v, v_star, s, g_q, omega, self.nu)
            p_d = self.pboundary.dirichlet_values(st.t + 0.5 * dt, move.points)
            fq = facet_quadrature(move.points, self.mesh.facets, self.mesh.space)
        return Prediction(st.t, dt, v_star, s, move, geom, F, g_q, terms, p_d, fq)

    # -- step 4 ---------------------------------------------------------------------------
    def theta(self, pred: Prediction, a_wall: np.ndarray) -> np.ndarray:
        """Theta of Eq. (A9) on the new mesh for a wall acceleration (n_nodes, dim); zero
        without one (the coupled schemes' right-hand side b: the wall terms go through B)."""
        if not a_wall.any():
            return np.zeros(len(pred.mesh.points))
        fq = pred.facets.subset(self.pboundary.neumann_facets)
        return theta(self.neumann, fq, a_wall, len(pred.mesh.points))

    def wall_normal_matrix(self, pred: Prediction) -> sp.csr_matrix:
        """B with Theta = -B a_wall.ravel(); B^T p is the pressure load on the wall nodes."""
        fq = pred.facets.subset(self.pboundary.neumann_facets)
        return wall_normal_matrix(self.neumann, fq, len(pred.mesh.points))

    def pressure_rhs(self, pred: Prediction, a_wall: np.ndarray) -> np.ndarray:
        return pressure_rhs(pred.terms, self.theta(pred, a_wall), pred.dt, self.divergence_time)

    def solve_pressure(self, pred: Prediction, a_wall: np.ndarray
                       ) -> tuple[np.ndarray, SolveInfo]:
        with self._phase("pressure solve"):
            return self.pressure_solver.solve(self.pressure_rhs(pred, a_wall), pred.p_dirichlet)

    # -- step 5 ---------------------------------------------------------------------------
    def velocity_update(self, pred: Prediction, p: np.ndarray) -> np.ndarray:
        """v^{n+1} from Eq. (31) with lumped F, before the wall constraints."""
        st, dt = self.state, pred.dt
        m = momentum_terms(self.mesh.cells, pred.geom, st.v, pred.v_star, pred.s, p, pred.g_q,
                           self.nu, self.fuel.density)
        Gamma = gamma(self.mesh, pred.mesh.points, self.pboundary, st.t + 0.5 * dt)
        force = (-m.A_v + m.G_p - m.L_v - 0.5 * dt * (m.Q_v + m.R_p - m.S)
                 + Gamma / self.fuel.density + m.b_V)
        return st.v + dt * force / pred.F[:, None]

    def correct(self, pred: Prediction, p: np.ndarray) -> np.ndarray:
        with self._phase("velocity update"):
            v_new = self.velocity_update(pred, p)
            v_wall = self.wall.velocity(pred.t + pred.dt)
            self.constraints.apply(v_new, v_wall, pred.facets.normal)
        st = self.state
        self.state = FuelState(pred.t + pred.dt, pred.mesh.points, v_new, st.v, p)
        self.last_remap = None
        if pred.mesh.remap_points is not None:
            with self._phase("remap"):
                self.remap(pred.mesh.remap_points, v_wall, pred.t + 0.5 * pred.dt)
        self.wall_velocity_prev = np.array(v_wall, copy=True)
        return self.state.v

    def remap(self, target: np.ndarray, v_wall: np.ndarray, t_pressure: float) -> None:
        """The state moved to the mesh `target` (same cells) after a smoothing event (D166):
        v^{n+1} and v^n by the L2 projection (`project_l2`, its kinetic-energy error second
        order in the projection error) or the Q1 interpolant (`remap_transfer = 'nodal'`),
        nodes that do not move keeping their values (the wetted walls under no-slip, so the
        wall loads are untouched); p^{n+1/2} by the Q1 interpolant with the Dirichlet values
        at the Dirichlet nodes; then the wall constraints of each level on the new mesh."""
        st, cells, space = self.state, self.mesh.cells, self.mesh.space
        still = np.all(target == st.points, axis=1)
        kept = np.where(still, np.arange(len(target)), -1)
        node_cell = np.zeros(len(target), dtype=np.int64)  # a cell of each node, tried first
        node_cell[cells.ravel()] = np.repeat(np.arange(len(cells)), cells.shape[1])
        both = np.concatenate([st.v, st.v_prev], axis=1)  # one search for both levels
        try:
            if self.remap_transfer == "l2":
                both = project_l2(st.points, cells, both, target, cells, kept, space,
                                  outside=REMAP_OUTSIDE, same_cells=True)
            else:
                both = interpolate_nodal(st.points, cells, both, target, kept, REMAP_OUTSIDE,
                                         hint=node_cell)
            p = interpolate_nodal(st.points, cells, st.p, target, kept, REMAP_OUTSIDE,
                                  hint=node_cell)
        except ValueError as err:  # a smoothed node outside the mesh the step ran on (D148)
            raise RemapError(f"the smoothing event's remap found no cell of the mesh the step "
                             f"ran on for a node of the smoothed mesh ({err})") from None
        dim = st.v.shape[1]
        v, v_prev = np.ascontiguousarray(both[:, :dim]), np.ascontiguousarray(both[:, dim:])
        dirichlet = self.pboundary.dirichlet
        p[dirichlet] = self.pboundary.dirichlet_values(t_pressure, target)[dirichlet]
        normal = facet_quadrature(target, self.mesh.facets, space).normal
        self.constraints.apply(v, v_wall, normal)
        previous = self.wall_velocity_prev
        self.constraints.apply(v_prev, v_wall if previous is None else previous, normal)
        self.last_remap = Remap(st.points, st.v)
        self.state = FuelState(st.t, target.copy(), v, v_prev, p)

    def step(self, dt: float) -> StepReport:
        pred = self.predict(dt)
        p, info = self.solve_pressure(pred, wall_acceleration(self.wall, pred.t, dt))
        self.correct(pred, p)
        return StepReport(self.state.t, dt, info, pred.mesh, pred.geom.min_det,
                          float(pred.geom.weight.sum()))
