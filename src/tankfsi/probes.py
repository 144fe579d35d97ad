"""Probes: the time-history columns of history.csv (the paper's Figures 7 and 12).

Sign and location conventions (decision D9):
- displacements are relative (tank frame) and positive *downward* (the paper's Figure 7(a));
- the bottom centre is the shell node on the axis at z = 0;
- baffle k (k = 1 nearest the free surface, Table III): its free inner edge node, and the
  stress at 1/3 of the baffle width from the free edge (Figure 12(b)), linearly interpolated;
- effective stress = von Mises at the more stressed of the two shell surfaces, nodal values
  recovered from the integration points (docs/shells.md); the integration-point maxima are
  kept for the summary.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .fuel.boundary import facet_quadrature
from .geometry import TankGeometry
from .load import lateral_direction
from .metrics import response_metrics
from .mesh.core import FuelMesh, ShellMesh
from .shells import ShellStructure
from .shells.build import bottom_centre, structure_stresses

def surface_von_mises(structure: ShellStructure, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(nodal, integration-point) von Mises stress, max over the inner and outer surface, Pa."""
    s = structure_stresses(structure, u)
    nodal = np.maximum(s.nodal_von_mises["inner"], s.nodal_von_mises["outer"])
    point = np.maximum(s.von_mises["inner"], s.von_mises["outer"])
    return nodal, point


@dataclass(frozen=True)
class BaffleProbe:
    k: int
    edge_node: int
    third_nodes: tuple[int, int]  # the shell nodes bracketing the 1/3-width point
    third_weight: float  # weight of the second node
    nodes: np.ndarray
    elements: np.ndarray


def _baffle_probe(shell: ShellMesh, k: int, baffle) -> BaffleProbe:
    nodes, _ = shell.meridian(f"baffle{k}")  # from the hole edge outward (azimuth 0 in 3D)
    r = shell.space.radius(shell.points[nodes])
    target = baffle.hole_radius + (r.max() - baffle.hole_radius) / 3.0
    j = int(np.clip(np.searchsorted(r, target) - 1, 0, len(r) - 2))
    w = (target - r[j]) / (r[j + 1] - r[j])
    return BaffleProbe(k, int(nodes[0]), (int(nodes[j]), int(nodes[j + 1])), float(w), nodes,
                       shell.part_elements(f"baffle{k}"))


def _node_at(points: np.ndarray, candidates: np.ndarray, where: np.ndarray) -> int:
    d = np.linalg.norm(points[candidates] - np.asarray(where), axis=1)
    return int(candidates[np.argmin(d)])


def _centre_nodes(geo: TankGeometry, fuel: FuelMesh) -> tuple[int, int]:
    """Fuel nodes on the axis at the bottom and at the (initial) free surface."""
    up = fuel.space.up()
    return (_node_at(fuel.points, fuel.boundary_nodes("bottom"), 0.0 * up),
            _node_at(fuel.points, fuel.boundary_nodes("free_surface"), geo.fill_height * up))


class TankProbes:
    """Standard columns of history.csv for a tank with shells."""

    def __init__(self, geo: TankGeometry, fuel: FuelMesh, shell: ShellMesh):
        self.bottom_centre = bottom_centre(shell)
        self.fuel_bottom_centre, self.surface_centre = _centre_nodes(geo, fuel)
        self.vertical = fuel.space.vertical
        self.baffles = [_baffle_probe(shell, k, b) for k, b in enumerate(geo.baffles, start=1)]
        space = fuel.space  # 3D: the lateral displacement of the bottom centre (issue 11)
        self.lateral = [] if space.axisymmetric else [
            (c, name) for c, name in enumerate(space.coordinates) if c != space.vertical]

    def remap_fuel(self, to_new: np.ndarray) -> None:
        """After a remesh (D125): to_new[i] is old fuel node i's new node."""
        self.fuel_bottom_centre, self.surface_centre = (
            int(to_new[self.fuel_bottom_centre]), int(to_new[self.surface_centre]))

    @property
    def stress_nodes(self) -> np.ndarray:
        """The shell nodes whose nodal stress `sample` reads."""
        return np.unique(np.concatenate([[self.bottom_centre]] + [
            [*b.third_nodes, *b.nodes] for b in self.baffles]).astype(np.int64))

    @property
    def columns(self) -> list[str]:
        cols = ["time_s", "bottom_centre_displacement_m", "bottom_centre_effective_stress_Pa",
                "bottom_centre_pressure_Pa"]
        cols += [f"bottom_centre_displacement_{name}_m" for _, name in self.lateral]
        for b in self.baffles:
            cols += [f"baffle{b.k}_edge_displacement_m", f"baffle{b.k}_effective_stress_Pa",
                     f"baffle{b.k}_max_effective_stress_Pa"]
        return cols + ["fuel_volume_m3", "free_surface_centre_z_m"]

    def sample(self, model, vm_nodal: np.ndarray | None = None) -> dict[str, float]:
        """One history row of a coupled model (`tankfsi.timeloop.Model`); `vm_nodal`: the
        nodal surface von Mises stress if the caller has it already."""
        u = model.partner.state.u
        if vm_nodal is None:
            vm_nodal, _ = surface_von_mises(model.structure, u)
        down = -model.structure.translations(u)[:, self.vertical]  # D9: positive downward
        fuel = model.fuel.state
        row = {"time_s": fuel.t,
               "bottom_centre_displacement_m": down[self.bottom_centre],
               "bottom_centre_effective_stress_Pa": vm_nodal[self.bottom_centre],
               "bottom_centre_pressure_Pa": fuel.p[self.fuel_bottom_centre]}
        u_centre = model.structure.translations(u)[self.bottom_centre]
        row |= {f"bottom_centre_displacement_{name}_m": u_centre[c] for c, name in self.lateral}
        for b in self.baffles:
            a, c = b.third_nodes
            row[f"baffle{b.k}_edge_displacement_m"] = down[b.edge_node]
            row[f"baffle{b.k}_effective_stress_Pa"] = ((1 - b.third_weight) * vm_nodal[a]
                                                       + b.third_weight * vm_nodal[c])
            row[f"baffle{b.k}_max_effective_stress_Pa"] = float(vm_nodal[b.nodes].max())
        row["fuel_volume_m3"] = model.ale.volume(fuel.points)
        row["free_surface_centre_z_m"] = fuel.points[self.surface_centre, self.vertical]
        return row


class SloshProbes:
    """The 3D columns every model adds (issue 11): the free-surface elevation above the fill at
    the wall, at the azimuth of the load's lateral component (0 for an axial load) and opposite
    it, m; the resultant force of the fuel pressure on the tank, int p n dS over every wetted
    surface (n out of the fuel; both faces of each baffle), N, and its moment about the bottom
    centre, N m (tank frame, the viscous traction left out: D116)."""

    def __init__(self, geo: TankGeometry, fuel: FuelMesh, direction):
        e = np.asarray(direction, dtype=float)
        azimuth = float(np.arctan2(e[1], e[0])) if np.hypot(e[0], e[1]) > 1e-12 else 0.0
        surface = fuel.boundary_nodes("free_surface")
        on_wall = surface[np.abs(fuel.space.radius(fuel.points[surface]) - geo.radius)
                          < 1e-6 * geo.radius]
        self.wall_nodes = [_node_at(fuel.points, on_wall, geo.radius * np.array(
            [np.cos(a), np.sin(a), 0.0]) + geo.fill_height * fuel.space.up())
            for a in (azimuth, azimuth + np.pi)]
        self.fill_height, self.space = geo.fill_height, fuel.space
        wetted = [tag for name, tag in fuel.tags.items() if name != "free_surface"]
        self.facets = fuel.facets[np.isin(fuel.facet_tags, wetted)]
        self.baffles = []

    def remap_fuel(self, to_new: np.ndarray) -> None:
        self.wall_nodes, self.facets = list(to_new[self.wall_nodes]), to_new[self.facets]

    columns = (["free_surface_wall_elevation_m", "free_surface_wall_opposite_elevation_m"]
               + [f"fuel_force_{c}_N" for c in "xyz"] + [f"fuel_moment_{c}_N_m" for c in "xyz"])

    def sample(self, model, vm_nodal=None) -> dict[str, float]:
        st = model.fuel.state
        z = self.space.height(st.points[self.wall_nodes]) - self.fill_height
        fq = facet_quadrature(st.points, self.facets, self.space)
        p = np.einsum("qa,fa->fq", fq.phi, st.p[self.facets])  # (f, q)
        dF = (fq.weight * p)[..., None] * fq.normal[:, None, :]  # (f, q, 3)
        force = dF.sum(axis=(0, 1))
        moment = np.cross(fq.points, dF).sum(axis=(0, 1))
        values = [*z, *force, *moment]
        return dict(zip(self.columns, map(float, values)))


def sloshing_summary(history: dict) -> dict:
    """The `sloshing` block of summary.json for a run with the 3D columns (else empty): peak
    wall elevation, peak lateral and axial fuel force and moment, and the response metrics
    (peak, frequency, log decrement) of the antisymmetric wall elevation (opposite - at the
    load azimuth) / 2, the (1,1) mode's share of a lateral load."""
    if "free_surface_wall_elevation_m" not in history:
        return {}
    h = {k: np.asarray(v) for k, v in history.items()}
    lead, opposite = h["free_surface_wall_elevation_m"], h["free_surface_wall_opposite_elevation_m"]
    metrics = response_metrics(h["time_s"], 0.5 * (opposite - lead)).as_dict()
    return {"sloshing": {
        "max_wall_elevation_m": float(max(np.abs(lead).max(), np.abs(opposite).max())),
        "max_lateral_force_N": float(np.hypot(h["fuel_force_x_N"], h["fuel_force_y_N"]).max()),
        "max_axial_force_N": float(np.abs(h["fuel_force_z_N"]).max()),
        "max_moment_N_m": float(np.linalg.norm(np.c_[h["fuel_moment_x_N_m"],
                                                     h["fuel_moment_y_N_m"],
                                                     h["fuel_moment_z_N_m"]], axis=1).max()),
        "antisymmetric_wall_elevation": metrics}}


def frame_probes(case, fuel: FuelMesh) -> list[SloshProbes]:
    """The 3D columns of a model (none in the axisymmetric model)."""
    return [] if fuel.space.axisymmetric else [
        SloshProbes(case.geometry(), fuel, lateral_direction(case.load))]


class FuelProbes:
    """Columns of the fuel alone (the rigid tank)."""

    def __init__(self, geo: TankGeometry, fuel: FuelMesh):
        self.fuel_bottom_centre, self.surface_centre = _centre_nodes(geo, fuel)
        self.vertical = fuel.space.vertical
        self.baffles = []

    columns = ["time_s", "bottom_centre_pressure_Pa", "fuel_volume_m3", "free_surface_centre_z_m"]

    remap_fuel = TankProbes.remap_fuel

    def sample(self, model, vm_nodal=None) -> dict[str, float]:
        fuel = model.fuel.state
        return {"time_s": fuel.t, "bottom_centre_pressure_Pa": fuel.p[self.fuel_bottom_centre],
                "fuel_volume_m3": model.ale.volume(fuel.points),
                "free_surface_centre_z_m": fuel.points[self.surface_centre, self.vertical]}


class PistonProbes(FuelProbes):
    """Columns of the elastic-piston verification model."""

    columns = ["time_s", "piston_displacement_m", *FuelProbes.columns[1:]]

    def sample(self, model, vm_nodal=None) -> dict[str, float]:
        return {"piston_displacement_m": float(model.partner.state.u[0])} | super().sample(model)


class UserProbes:
    """`output.probes` of the case: extra history columns at user points (decision D47).

    A fuel probe follows the fuel mesh node nearest to its position at t = 0 (an ALE node that
    moves little: the mesh follows the fuel; after a remesh the new node nearest to it); a
    shell probe reads the shell node nearest to its
    position. Columns (c: the space's co-ordinates, r and z in the axisymmetric model):
    `<name>_pressure_Pa`, `<name>_velocity_<c>_m_s`, `<name>_displacement_<c>_m`,
    `<name>_effective_stress_Pa`.
    """

    def __init__(self, probes, fuel: FuelMesh, shell: ShellMesh | None):
        c = fuel.space.coordinates
        self.suffixes = {"fuel_pressure": ["pressure_Pa"],
                         "fuel_velocity": [f"velocity_{x}_m_s" for x in c],
                         "shell_displacement": [f"displacement_{x}_m" for x in c],
                         "shell_stress": ["effective_stress_Pa"]}
        self.probes = []
        for probe in probes:
            if probe.kind.startswith("shell") and shell is None:
                raise ValueError(f"probe {probe.name!r}: the elastic-piston model has no shell")
            points = fuel.points if probe.kind.startswith("fuel") else shell.points
            node = int(np.argmin(np.linalg.norm(points - np.asarray(probe.position), axis=1)))
            self.probes.append((probe, node))

    @property
    def columns(self) -> list[str]:
        return [f"{p.name}_{s}" for p, _ in self.probes for s in self.suffixes[p.kind]]

    def remap_fuel(self, to_new: np.ndarray) -> None:
        self.probes = [(p, int(to_new[node]) if p.kind.startswith("fuel") else node)
                       for p, node in self.probes]

    @property
    def stress_nodes(self) -> np.ndarray:
        return np.array([node for p, node in self.probes if p.kind == "shell_stress"],
                        dtype=np.int64)

    def sample(self, model, vm_nodal: np.ndarray | None = None) -> dict[str, float]:
        row, fuel = {}, model.fuel.state
        for probe, node in self.probes:
            names = [f"{probe.name}_{s}" for s in self.suffixes[probe.kind]]
            if probe.kind == "fuel_pressure":
                values = [fuel.p[node]]
            elif probe.kind == "fuel_velocity":
                values = list(fuel.v[node])
            elif probe.kind == "shell_displacement":
                values = list(model.structure.translations(model.partner.state.u)[node])
            else:
                if vm_nodal is None:
                    vm_nodal, _ = surface_von_mises(model.structure, model.partner.state.u)
                values = [vm_nodal[node]]
            row.update(zip(names, map(float, values)))
        return row


class ProbeSet:
    """The standard probes of the model, the 3D columns (`SloshProbes`, 3D models only: the
    axisymmetric model has no lateral motion) and the case's `output.probes`."""

    def __init__(self, standard, user: UserProbes, extra=()):
        self.parts = [standard, *extra, user]
        self.baffles = standard.baffles

    @property
    def columns(self) -> list[str]:
        return [c for part in self.parts for c in part.columns]

    def remap_fuel(self, to_new: np.ndarray) -> None:
        """After a remesh (D125): every part's fuel nodes follow to the new mesh."""
        for part in self.parts:
            part.remap_fuel(to_new)

    @property
    def stress_nodes(self) -> np.ndarray:
        """The shell nodes whose nodal stress a row reads (D137)."""
        return np.unique(np.concatenate([np.zeros(0, np.int64)] + [
            part.stress_nodes for part in self.parts if hasattr(part, "stress_nodes")]))

    def sample(self, model, vm_nodal: np.ndarray | None = None) -> dict[str, float]:
        row = {}
        for part in self.parts:
            row |= part.sample(model, vm_nodal)
        return row
