"""Figure data of a coupled run: what the distribution and flow figures (the paper's Figures
8, 9, 10/11 and 13) need, captured step by step by the recorder (a few hundred numbers per
recorded step; full velocity fields only at the flow stages), kept in checkpoints so that a
restarted run draws the same figures, and drawn at the end (`tankfsi.plots`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .case import Case
from .metrics import find_peaks

FLOW_STAGES = 5  # Figures 10 and 11


def at_any(t: float, times) -> bool:
    """t is one of `times` (the time loop lands on them up to round-off)."""
    return any(abs(t - ts) <= 1e-9 * max(ts, 1e-3) for ts in times)


def _meridian_nodes(fuel, boundary: str, key) -> np.ndarray:
    """Fuel nodes of a boundary on the azimuth-0 meridian, sorted by `key` of their points."""
    nodes = fuel.boundary_nodes(boundary)
    nodes = nodes[fuel.space.on_meridian(fuel.points[nodes])]
    return nodes[np.argsort(key(fuel.points[nodes]), kind="stable")]


class FigureData:
    """What the distribution and flow figures need, captured as the run goes:

    - per recorded step (cheap, a few hundred numbers): surface von Mises at the nodes of the
      bottom plate, of the wall up to z = D/2 and of every baffle, recovered per part (a
      junction node keeps each part's own value, not their average: the clamped-edge and
      baffle-root peaks of Figures 8 and 13); the fuel pressure on the wetted
      bottom and wall nodes (the state's p^{n-1/2}, plotted at the nodes' initial positions);
    - at the five flow stages t = T k/5, k = 1..5 (T = end time, fixed up front and added to
      the run's stop times so that the steps land on them): fuel node positions and velocity
      and the deformed shell.
    The figures' times are picked at the end: maximum bottom-centre stress, and the minimum
    after its first peak (Figure 8, 9); the peak of each baffle's maximum stress (Figure 13).
    The arrays go into the checkpoints, so a restarted run draws the same figures."""

    def __init__(self, case: Case, model, probes):
        shell, fuel, geo = model.shell_mesh, model.fuel_mesh, case.geometry()
        self.space = space = fuel.space
        self.structure, self.fuel_cells = model.structure, fuel.cells
        self.radius, self.fill_height = geo.radius, geo.fill_height
        self.title = case.title
        self.bottom, i_bottom = shell.meridian("bottom")  # [0] = bottom centre
        wall, i_wall = shell.meridian("wall")
        keep = space.height(shell.points[wall]) <= geo.radius
        self.wall, i_wall = wall[keep], i_wall[keep]
        chains = [(b.k, *shell.meridian(f"baffle{b.k}")) for b in probes.baffles]
        self.baffles = [(k, nodes) for k, nodes, _ in chains]
        self.stress_index = np.concatenate([i_bottom, i_wall] + [i for *_, i in chains])
        self.shell_r = space.radius(shell.points)
        self.shell_z = space.height(shell.points)
        self.fuel_bottom = _meridian_nodes(fuel, "bottom", space.radius)
        self.fuel_wall = _meridian_nodes(fuel, "wall", space.height)
        # where the pressures are drawn: the wetted nodes' initial positions
        self.fuel_bottom_r = space.radius(fuel.points[self.fuel_bottom])
        self.fuel_wall_z = space.height(fuel.points[self.fuel_wall])
        self.free_surface = fuel.facets_of("free_surface")
        self.shell_parts = {name: shell.element_part == tag for name, tag in shell.parts.items()}
        end = case.numerics.end_time
        self.flow_times = [end * k / FLOW_STAGES for k in range(1, FLOW_STAGES + 1)]
        self.t, self.stress, self.pressure = [], [], []
        # (t, fuel node positions, velocities, deformed shell, fuel cells of that mesh)
        self.flow: list[tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []

    def remap_fuel(self, to_new: np.ndarray, mesh) -> None:
        """After a remesh (D125): the wetted nodes' new numbers and the new cells (the flow
        stages recorded before keep the cells of their own mesh)."""
        self.fuel_bottom, self.fuel_wall = to_new[self.fuel_bottom], to_new[self.fuel_wall]
        self.free_surface, self.fuel_cells = to_new[self.free_surface], mesh.cells

    def record(self, model, stress: np.ndarray) -> None:
        """stress: the surface von Mises at the element corners `stress_index` (into the
        raveled (n_elements, corners) array), Pa."""
        st = model.fuel.state
        self.t.append(st.t)
        self.stress.append(np.asarray(stress, dtype=float))
        self.pressure.append(np.r_[st.p[self.fuel_bottom], st.p[self.fuel_wall]])

    def after_step(self, model) -> None:
        st = model.fuel.state
        if at_any(st.t, self.flow_times):
            shell = self.structure.deformed_coordinates(model.partner.state.u)
            self.flow.append((st.t, st.points.copy(), st.v.copy(), shell, self.fuel_cells))

    # -- checkpoints ----------------------------------------------------------------------------

    def state(self) -> dict[str, np.ndarray]:
        n_stress, n_pressure = len(self.stress_index), len(self.fuel_bottom) + len(self.fuel_wall)
        dim, n_shell = self.space.dim, self.structure.reference_coordinates.shape
        corners = self.fuel_cells.shape[1]

        def stack(arrays, shape):
            return np.stack(arrays) if arrays else np.zeros((0, *shape))

        def joined(k, shape):  # the stages' meshes may differ (remeshing): concatenated
            return np.concatenate([f[k] for f in self.flow]) if self.flow else np.zeros(shape)

        return {"fig_t": np.asarray(self.t), "fig_stress": stack(self.stress, (n_stress,)),
                "fig_pressure": stack(self.pressure, (n_pressure,)),
                "fig_flow_t": np.array([f[0] for f in self.flow], float),
                "fig_flow_nodes": np.array([len(f[1]) for f in self.flow], np.int64),
                "fig_flow_cell_counts": np.array([len(f[4]) for f in self.flow], np.int64),
                "fig_flow_points": joined(1, (0, dim)), "fig_flow_v": joined(2, (0, dim)),
                "fig_flow_shell": stack([f[3] for f in self.flow], n_shell),
                "fig_flow_cells": joined(4, (0, corners)).astype(np.int64)}

    def restore(self, data: dict) -> None:
        self.t = data["fig_t"].tolist()
        self.stress, self.pressure = list(data["fig_stress"]), list(data["fig_pressure"])
        nodes = np.cumsum(data["fig_flow_nodes"])[:-1]
        cells = np.cumsum(data["fig_flow_cell_counts"])[:-1]
        self.flow = list(zip(data["fig_flow_t"].tolist(),
                             np.split(data["fig_flow_points"], nodes),
                             np.split(data["fig_flow_v"], nodes), data["fig_flow_shell"],
                             np.split(data["fig_flow_cells"], cells)))

    # -- figures --------------------------------------------------------------------------------

    def extreme_steps(self) -> list[tuple[str, int]]:
        """('max', i) of the bottom-centre stress and ('min', j), j the minimum after the first
        peak (prominence 5% of the range, as `metrics`), if the record goes past a peak."""
        s = np.asarray(self.stress)[:, 0]
        i_max = int(np.argmax(s))
        peaks = find_peaks(s, 0.05 * float(np.ptp(s)))
        first = int(peaks[0]) if len(peaks) else i_max
        out = [("max", i_max)]
        if first < len(s) - 1:
            out.append(("min", first + 1 + int(np.argmin(s[first + 1:]))))
        return out

    def figures(self, out_dir: Path) -> list[Path]:
        # matplotlib is imported only to draw (0.45 s at import; runs with output.plots = false
        # and the recorder's data capture do not need it)
        from .plots import baffle_stress_figure, bottom_wall_figure

        if len(self.t) < 3:
            return []
        stress, pressure = np.asarray(self.stress), np.asarray(self.pressure)
        nb, nw, nf = len(self.bottom), len(self.wall), len(self.fuel_bottom)
        picks = [(kind, self.t[i], i) for kind, i in self.extreme_steps()]
        paths = [bottom_wall_figure(
            self.shell_r[self.bottom], self.shell_z[self.wall],
            [(k, t, stress[i, :nb], stress[i, nb:nb + nw]) for k, t, i in picks],
            "effective_stress_Pa", out_dir / "stress_distribution.png",
            "effective stress at max / min bottom-centre stress (cf. the paper's Figure 8)"),
            bottom_wall_figure(
            self.fuel_bottom_r, self.fuel_wall_z,
            [(k, t, pressure[i, :nf], pressure[i, nf:]) for k, t, i in picks],
            "pressure_Pa", out_dir / "pressure_distribution.png",
            "fuel pressure on the wetted bottom and wall (cf. the paper's Figure 9)",
            wall_title="wetted wall")]
        if self.baffles:
            paths.append(baffle_stress_figure(self._baffle_peaks(stress),
                                              out_dir / "baffle_stress_distribution.png",
                                              "baffles at their peak stress "
                                              "(cf. the paper's Figure 13)"))
        if self.flow:
            paths.append(self._flow_figure(out_dir))
        return paths

    def _flow_figure(self, out_dir: Path) -> Path:
        """Axisymmetric: the meridian flow at the stages (the paper's Figures 10, 11). 3D: the
        free surface and the deformed shells at the stages (`plots3d`)."""
        title = f"{self.title}: flow at {len(self.flow)} stages"
        if self.space.axisymmetric:
            from .plots import flow_stages_figure

            return flow_stages_figure(
                [(t, x, v, cells) for t, x, v, _, cells in self.flow],
                [shell for _, _, _, shell, _ in self.flow], self.radius,
                max(float(x[:, 1].max()) for _, x, *_ in self.flow),
                out_dir / "flow_profiles.png", title + " (cf. the paper's Figures 10, 11)")
        from .plots3d import surface_stages_figure

        return surface_stages_figure([(t, x) for t, x, *_ in self.flow], self.free_surface,
                                     self.fill_height, self.radius,
                                     out_dir / "free_surface_stages.png", title,
                                     [shell for _, _, _, shell, _ in self.flow],
                                     self.structure.reference_coordinates, self.shell_parts)

    def _baffle_peaks(self, stress: np.ndarray):
        out, start = [], len(self.bottom) + len(self.wall)
        for k, nodes in self.baffles:
            block = stress[:, start:start + len(nodes)]
            i = int(np.argmax(block.max(axis=1)))
            out.append((k, self.t[i], self.shell_r[nodes], block[i]))
            start += len(nodes)
        return out
