"""ALE mesh motion of the fuel: the remeshing of the paper's Section 3.2 (Figure 4).

One call of `ALEMotion.step` per time step:
(S1)   every node moves with v*, Eq. (33);
       smoothing is needed when the Courant step of the moved mesh falls to eps_T times the
       initial one, Eqs. (37)-(38) (and, decision D33, when the mesh quality falls too low);
(S2-1) boundary nodes: tangential averaging along their boundary curve, Eq. (34);
(S2-2) interior nodes: averaging, Eq. (35); (S2-1)/(S2-2) repeat until Eq. (39) (D31, D34);
       the free surface is shifted to restore the initial fuel volume, Eq. (36);
       mesh velocity v_hat = (x^F - x^c)/dt; the quality monitor refuses a mesh about to fold
       (D35) or with a cell collapsing without folding (D160).
With `event="remap"` (D166) a smoothing event is not an ALE step: the step runs on the
Lagrangian mesh x^0 of (S1) with v_hat = (x^0 - x^c)/dt, and the update carries the smoothed
x^F (`MeshUpdate.remap_points`) to which the fuel solver transfers its state afterwards, so
the convective velocity s = v* - v_hat of Eq. (13) never holds the jump x^F - x^0.
Decisions D30-D36, D160, D166 in docs/decisions.md.
"""

from __future__ import annotations

import dataclasses
import logging
from typing import NamedTuple

import numpy as np

from ..case import Fuel
from ..cells.measures import measures_for
from ..mesh.core import FuelMesh, quad_area_vectors
from ..mesh.motion import MeshUpdate
from .smoothing import make_smoother
from .topology import node_roles

log = logging.getLogger("tankfsi.ale")

DEFAULT_SOUND_SPEED = Fuel().sound_speed  # 1643 m/s (Table I)
VOLUME_TOLERANCE = 1e-12  # relative fuel-volume error left by the correction, Eq. (36)


class MeshInversionError(RuntimeError):
    """The next mesh would have a (nearly) folded cell. `last_good_points` is the mesh of the
    previous step (the input of the refused step), `attempted_points` the refused one."""

    def __init__(self, message, last_good_points, attempted_points, cell, scaled_jacobian):
        super().__init__(message)
        self.last_good_points = last_good_points
        self.attempted_points = attempted_points
        self.cell = cell
        self.scaled_jacobian = scaled_jacobian


class MeshMeasures(NamedTuple):
    min_scaled_jacobian: float
    worst_cell: int
    h_min: float  # h of Eq. (37), m
    volume: float  # axisymmetric, m^3


def boundary_normals(points: np.ndarray, facets: np.ndarray) -> np.ndarray:
    """Unit node normals (n_nodes, 3) averaged over the quadrilateral `facets` around each node,
    weighted by facet area (`mesh.core.quad_area_vectors`);
    zero rows for nodes on none of them."""
    area = quad_area_vectors(points, facets)
    n = np.zeros_like(points)
    np.add.at(n, facets.ravel(), np.repeat(area, facets.shape[1], axis=0))
    norm = np.linalg.norm(n, axis=1, keepdims=True)
    # a node whose faces' normals cancel (a slit's hole-edge node) has no normal move
    tiny = 1e-9 * np.linalg.norm(area, axis=1).max(initial=0.0)
    return np.divide(n, norm, out=np.zeros_like(n), where=norm > tiny)


def column_fractions(roles, z0: np.ndarray):
    """For every wall-column node strictly between its anchor and its contact node (D120): the
    node, its anchor, its contact node and its initial fraction of the column's height."""
    ptr, nodes = roles.column_ptr, roles.column_nodes
    sizes = np.diff(ptr)
    anchor = np.repeat(nodes[ptr[:-1]], sizes)
    contact = np.repeat(nodes[ptr[1:] - 1], sizes)
    inner = (nodes != anchor) & (nodes != contact)
    nodes, anchor, contact = nodes[inner], anchor[inner], contact[inner]
    return nodes, anchor, contact, (z0[nodes] - z0[anchor]) / (z0[contact] - z0[anchor])


def nearest_neighbour_distance(points: np.ndarray, roles) -> np.ndarray:
    """For each node, the distance to the nearest other node of its cells (initial mesh)."""
    rows = np.repeat(np.arange(len(points)), np.diff(roles.indptr))
    gap = np.sqrt(((points[roles.indices] - points[rows]) ** 2).sum(axis=1))
    return np.minimum.reduceat(gap, roles.indptr[:-1])


def surface_spacing_roles(roles, surface_spacing: str):
    """The node roles with the free-surface chains' spacing rule of D140 ('chord') or the
    arc length along the surface ('arc_length')."""
    if surface_spacing not in ("chord", "arc_length"):
        raise ValueError(f"surface_spacing must be 'chord' or 'arc_length', got "
                         f"{surface_spacing!r}")
    if surface_spacing == "chord":
        return roles
    return dataclasses.replace(roles, chain_projected=np.zeros_like(roles.chain_projected))


class ALEMotion:
    """Mesh motion of one fuel mesh. Connectivity, node roles and neighbour lists are built
    once; `step` is allocation-light and runs in numba kernels.

    numerics: the case's `numerics` section (eps_T, eps_S, smoothing, peak_flow_velocity).
    wall_slip: wetted walls slide (inviscid checks) instead of staying attached (D30).
    sound_speed: c of Eq. (37), m/s (default sqrt(kappa/rho_F) of Table I).
    smoother: 'direct' (converged limit, default) or 'gauss-seidel' (the paper's iteration to
        Eq. (39), at most max_iterations sweeps), decision D34.
    smoothing_form: 'displacement' averages node displacements from the initial mesh (D31,
        keeps the designed grading); 'position' averages positions literally.
    weighting: 'inverse_distance' (1/|X_A - X_M|^2, D31) or 'simple' (the paper's).
    boundary_curve: the curve through the (S1) boundary nodes on which (S2-1) places them:
        'cubic' (C1 Hermite, parabolic tangents) or 'linear' (D30).
    surface_spacing: how (S2-1) measures the spacing of the free-surface nodes: 'chord'
        (default, D140: along the surface's end-to-end chord, so each node keeps its fraction
        of the axis-to-contact-node distance and the node beside the contact node keeps its
        distance from the wall) or 'arc_length' (along the surface curve, the rule before D140).
    max_smoothing_courant: if set, a smoothing event moves no node by more than this many
        local cell sizes (the rest follows at the next steps, D36); None = the paper's.
    event: 'ale_step' (the paper's: the event's jump is in the step's mesh velocity) or
        'remap' (D166: the step on the (S1) mesh, the state then remapped to x^F; an event
        whose (S1) mesh is at the inversion limit falls back to 'ale_step').
    quality_trigger: also smooth when the min scaled Jacobian falls below this fraction of its
        initial value (1 for our rectangular cells) (D33; 0 = off).
    inversion_limit: refuse a mesh whose min scaled Jacobian is at or below it (D35).
    collapse_limit: refuse a mesh whose h of Eq. (37) (smallest distance between two nodes of
        a cell) is at or below this fraction of the initial mesh's, after smoothing (D160): a
        cell squeezed between two nodes that the smoothing does not move (the 2D sliding
        contact node reaching the wall node below it, D43) keeps its shape and its scaled
        Jacobian while its height, and with it the adaptive time step, goes to zero.
    max_iterations: cap of the Gauss-Seidel iterations (D34).
    """

    def __init__(self, mesh: FuelMesh, numerics, wall_slip: bool = False,
                 sound_speed: float = DEFAULT_SOUND_SPEED, *, smoother: str = "direct",
                 smoothing_form: str = "displacement", weighting: str = "inverse_distance",
                 quality_trigger: float = 0.6, inversion_limit: float = 0.05,
                 collapse_limit: float = 0.05, max_iterations: int = 50,
                 boundary_curve: str = "cubic",
                 max_smoothing_courant: float | None = None, surface_spacing: str = "chord",
                 event: str = "ale_step"):
        if event not in ("ale_step", "remap"):
            raise ValueError(f"event must be 'ale_step' or 'remap', got {event!r}")
        if event == "remap" and mesh.space.cell_type != "quad":
            raise ValueError("smoothing_event = 'remap' (D166) has the axisymmetric (quad) "
                             "transfer only")
        self.measures = measures_for(mesh.space.cell_type)
        self.vertical = mesh.space.vertical
        self.cells = np.ascontiguousarray(mesh.cells, dtype=np.int64)
        self.roles = surface_spacing_roles(node_roles(mesh, wall_slip), surface_spacing)
        self.mode = numerics.smoothing
        self.signal_speed = sound_speed + numerics.peak_flow_velocity  # c + u of Eq. (37)
        self.quality_trigger = quality_trigger
        self.inversion_limit = inversion_limit
        self.collapse_limit = collapse_limit
        self.max_smoothing_courant = max_smoothing_courant
        self.event = event
        initial = np.ascontiguousarray(mesh.points, dtype=float)
        self._columns = column_fractions(self.roles, initial[:, self.vertical])
        self.initial_volume = self.measures.volume(initial, self.cells)
        self.target_volume = self.initial_volume  # Eq. (36); compressible fuel: V0/(1 + p/kappa)
        self.initial_time_step = self.critical_time_step(initial)  # (dt)_ini
        start = self.measure(initial)
        self.initial_quality, self.initial_h_min = start.min_scaled_jacobian, start.h_min
        self.preset_time_step = numerics.eps_T * self.initial_time_step  # Eq. (38)
        self.smoother = make_smoother(smoother, self.roles, initial, smoothing_form, weighting,
                                      numerics.eps_S, max_iterations, boundary_curve)
        self.node_size = nearest_neighbour_distance(initial, self.roles)
        self._shifted = np.zeros(len(initial), dtype=np.bool_)
        self._shifted[self.roles.surface_shifted] = True
        self.smoothing_events = 0
        self.rejections = 0  # smoothing results refused by D35

    def continue_from(self, previous: "ALEMotion") -> None:
        """The motion of a remeshed domain (D127): the fuel volume target (Eq. (36)), the
        quality the smoothing keeps (its D33 trigger, a fraction of the first mesh's quality)
        and the count of smoothing events go on from the previous mesh's motion, so that the
        volume does not drift and the smoothing works before the next remesh is due (an
        unstructured mesh starts near 0.5, and 0.6 of that is below the remesh floor); the
        reference of the smoothing (Eq. (35)) and of the Eq. (38) trigger is the new mesh."""
        self.initial_volume, self.target_volume = previous.initial_volume, previous.target_volume
        self.initial_quality = previous.initial_quality
        self.initial_h_min = previous.initial_h_min  # D160's collapse limit: of the first mesh
        self.smoothing_events = previous.smoothing_events

    # ------------------------------------------------------------------------------------------

    def critical_time_step(self, points: np.ndarray) -> float:
        """(dt)_crit = h/(c + u), Eq. (37), h = smallest distance between nodes of one cell."""
        return self.measures.min_node_distance(points, self.cells) / self.signal_speed

    def volume(self, points: np.ndarray) -> float:
        return self.measures.volume(points, self.cells)

    def measure(self, x) -> MeshMeasures:
        return MeshMeasures(*self.measures.mesh_measures(x, self.cells))

    def step(self, points: np.ndarray, v_star: np.ndarray, dt: float) -> MeshUpdate:
        """One remeshing step from the current positions x^c with the extrapolated v*.
        The free surface is corrected (Eq. (36)) before the smoothing decision too, so that a
        step without smoothing measures its mesh once."""
        x = self.lagrangian_move(points, v_star, dt)  # (S1)
        dv, now = self.correct_volume(x)
        trigger = self.smoothing_trigger(now)
        iterations, shift, courant, smoothed, rejected = 0, 0.0, 0.0, False, False
        step_points, remap = x, None  # remap: the smoothed x^F of a D166 event
        if trigger:
            moved, unsmoothed = x.copy(), now
            iterations, shift, courant = self.smooth(x)  # (S2)
            dv_smoothing, now = self.correct_volume(x)
            smoothed = True
            if now.min_scaled_jacobian <= self.inversion_limit < unsmoothed.min_scaled_jacobian:
                self.rejections += 1
                if self.rejections in (1, 10) or self.rejections % 100 == 0:  # not every step
                    log.warning("ALE smoothing (%s) would fold cell %d (scaled Jacobian "
                                "%.3g); the step keeps the unsmoothed mesh (D35; %d times so "
                                "far)", trigger, now.worst_cell, now.min_scaled_jacobian,
                                self.rejections)
                x, now, shift, courant, smoothed, rejected = moved, unsmoothed, 0.0, 0.0, False, True
            else:
                dv += dv_smoothing
                self.smoothing_events += 1
                if self.event == "remap" and unsmoothed.min_scaled_jacobian > self.inversion_limit:
                    step_points, remap = moved, x  # D166: step on x^0, then remap to x^F
        if now.min_scaled_jacobian <= self.inversion_limit:
            raise self._inversion_error(points, x, now, trigger)
        if now.h_min <= self.collapse_limit * self.initial_h_min:
            raise self._collapse_error(points, x, now, trigger)
        if smoothed:
            log.info("ALE smoothing (%s): %d iterations, largest shift %.3g m (%.2f local "
                     "cells), volume change corrected %.3g m^3, min scaled Jacobian %.3f",
                     trigger, iterations, shift, courant, dv, now.min_scaled_jacobian)
        if remap is None:
            step_points = x  # the final mesh (smoothed, or the (S1) one kept by D35)
        return MeshUpdate(points=step_points, mesh_velocity=(step_points - points) / dt,
                         smoothed=smoothed, remap_points=remap,
                         iterations=iterations, volume_correction=dv,
                         min_scaled_jacobian=now.min_scaled_jacobian, trigger=trigger,
                         critical_time_step=now.h_min / self.signal_speed,
                         max_smoothing_shift=shift, smoothing_courant=courant,
                         smoothing_rejected=rejected)

    def lagrangian_move(self, points, v_star, dt) -> np.ndarray:
        """(S1), Eq. (33): x^0 = x^c + v* dt, then the exact constraints: r = 0 on the axis and
        the two copies of a slit node at their common mean (they are one shell node)."""
        x = points + dt * v_star
        if len(self.roles.spine) or len(self.roles.normal_only):
            self._surface_move(x, points, v_star, dt)
        x[self.roles.axis, 0] = 0.0
        pair = 0.5 * (x[self.roles.tie_from] + x[self.roles.tie_to])
        x[self.roles.tie_from] = pair
        x[self.roles.tie_to] = pair
        return x

    def _surface_move(self, x, points, v_star, dt) -> None:
        """3D sliding nodes (D98): x = x^c + dt (v* . n) n on slip walls; on the free surface
        the vertical move dt (v* . n) / n_z that keeps the node on its spine (the height-field
        form of the kinematic condition, dz/dt = w - u . grad eta)."""
        n = boundary_normals(points, self.roles.facets)
        r = self.roles
        vn = np.einsum("kd,kd->k", v_star[r.normal_only], n[r.normal_only])
        x[r.normal_only] = points[r.normal_only] + dt * vn[:, None] * n[r.normal_only]
        ns = n[r.spine]
        x[r.spine] = points[r.spine]
        x[r.spine, self.vertical] += dt * np.einsum("kd,kd->k", v_star[r.spine], ns) / ns[:,
                                                                                  self.vertical]
        self._stretch_columns(x)

    def _stretch_columns(self, x) -> None:
        """Slip-wall nodes between an anchor and the contact node keep their initial fraction
        of the column's height as the contact node rises or falls (D120): the wall cells under
        the contact line stretch instead of the top one alone."""
        nodes, anchor, contact, fraction = self._columns
        z = self.vertical
        x[nodes, z] = x[anchor, z] + fraction * (x[contact, z] - x[anchor, z])

    def smoothing_trigger(self, now: MeshMeasures) -> str:
        """'' or the reason to smooth: Eq. (38) (dt)_crit <= eps_T (dt)_ini, or quality (D33)."""
        if self.mode == "never":
            return ""
        if self.mode == "every_step":
            return "every_step"
        if now.h_min / self.signal_speed <= self.preset_time_step:
            return "courant"
        if now.min_scaled_jacobian < self.quality_trigger * self.initial_quality:
            return "quality"
        return ""

    def smooth(self, x) -> tuple[int, float, float]:
        """(S2) in place; returns (iterations, largest node shift |x^F - x^0| in m, largest
        shift in units of the node's smallest initial cell distance)."""
        x0 = x.copy()
        iterations = self.smoother.smooth(x)
        shift = np.sqrt(((x - x0) ** 2).sum(axis=1))
        courant = (shift / self.node_size).max()
        limit = self.max_smoothing_courant
        if limit is not None and courant > limit:  # D36: spread the event over several steps
            self.smoother.relax(x, x0, limit / courant)
            shift = np.sqrt(((x - x0) ** 2).sum(axis=1))
            courant = (shift / self.node_size).max()
        return iterations, float(shift.max()), float(courant)

    def correct_volume(self, x) -> tuple[float, MeshMeasures]:
        """Eq. (36): shift the free surface vertically by -Delta V / Area so that the fuel keeps
        its initial volume. The volume is linear in the z co-ordinates, so with Area =
        dV/d(shift) (= pi R^2 for a whole flat surface) one shift is exact up to round-off,
        which the measures of the corrected mesh verify (a further shift if needed).
        Returns (volume change corrected in m^3, measures of the corrected mesh)."""
        change = self.measures.volume(x, self.cells) - self.target_volume
        corrected = 0.0
        for _ in range(3):
            if abs(change) > VOLUME_TOLERANCE * self.target_volume:
                area = self.measures.volume_dz(x, self.cells, self._shifted)
                x[self.roles.surface_shifted, self.vertical] -= change / area
                corrected += change
            now = self.measure(x)
            change = now.volume - self.target_volume
            if abs(change) <= VOLUME_TOLERANCE * self.target_volume:
                break
        return corrected, now

    def _inversion_error(self, points, x, now, trigger) -> MeshInversionError:
        cell, quality = now.worst_cell, now.min_scaled_jacobian
        centre = x[self.cells[cell]].mean(axis=0)
        how = f"after smoothing ({trigger})" if trigger else f"without smoothing (mode {self.mode})"
        return MeshInversionError(
            f"ALE mesh about to fold: cell {cell} near (r, z) = ({centre[0]:.4g}, "
            f"{centre[1]:.4g}) m has scaled Jacobian {quality:.3g} <= {self.inversion_limit} "
            f"{how}. The last good mesh is kept (.last_good_points); reduce the time step, "
            f"enable smoothing or refine the mesh.",
            points.copy(), x, cell, quality)


    def _collapse_error(self, points, x, now, trigger) -> MeshInversionError:
        c = x[self.cells]
        k = c.shape[1]
        d = np.stack([np.linalg.norm(c[:, i] - c[:, j], axis=1)
                      for i in range(k) for j in range(i + 1, k)], axis=1).min(axis=1)
        cell = int(np.argmin(d))
        quality = float(self.measures.mesh_measures(x, self.cells[cell:cell + 1])[0])
        centre = c[cell].mean(axis=0)
        how = f"after smoothing ({trigger})" if trigger else f"without smoothing (mode {self.mode})"
        where = ", ".join(f"{v:.4g}" for v in centre)
        return MeshInversionError(
            f"ALE mesh cell {cell} near ({where}) m is collapsing {how}: its shortest node "
            f"distance is {now.h_min:.3g} m, <= {self.collapse_limit} x the initial mesh's "
            f"{self.initial_h_min:.3g} m (scaled Jacobian {quality:.3g}); the smoothing does "
            "not move its nodes apart (e.g. the sliding contact node on the wall node below "
            "it, D43, D160: make the wall cell under the free surface taller than the surface "
            "drop, numerics.surface_cell_min, D163). The last good mesh is kept "
            "(.last_good_points).",
            points.copy(), x, cell, quality)


def motion_for_case(case, mesh: FuelMesh, wall_slip: bool | None = None) -> ALEMotion:
    """The ALE motion of a validated case (Section 3.2) with the case's sound speed;
    wall_slip defaults to `numerics.wall_slip`."""
    n = case.numerics
    return ALEMotion(mesh, n, wall_slip=n.wall_slip if wall_slip is None else wall_slip,
                     sound_speed=case.fuel.sound_speed,
                     max_smoothing_courant=n.smoothing_courant_limit, event=n.smoothing_event)
