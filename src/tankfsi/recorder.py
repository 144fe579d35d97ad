"""What a coupled run writes into its folder, as it goes (nothing is lost if it stops):

- `case.resolved.toml`, `mesh/` (VTU meshes + picture) at the start;
- `history.csv`: the probe columns (`tankfsi.probes`), flushed row by row;
- `fields.xdmf` (+ `fields_mesh.h5`, `fields_data/`): snapshots at the requested times, fuel and
  shell in one mesh: `displacement` (fuel mesh / shell, warp by vector), `velocity`,
  `pressure` (fuel), `effective_stress` (shell surface von Mises);
- `checkpoints/step_<n>.npz` every `checkpoint_every` steps (restart);
- at the end (also after a divergence): `summary.json` and `plots/`: the time histories
  (Figures 7, 12) and, for shell runs, the distributions of `FigureData` (Figures 8, 9, 13)
  and the flow profiles at five stages (Figures 10, 11).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from .case import Case, resolved_toml
from .metrics import response_metrics
from .mesh.io import write_meshes
from .output.checkpoint import load_checkpoint, save_checkpoint
from .output.history import HistoryWriter, read_history, truncate_history
from .output.xdmf import XdmfSeries
from .plots import (baffle_stress_figure, bottom_wall_figure, flow_stages_figure,
                    time_history_figures)
from .probes import PistonProbes, ProbeSet, TankProbes, UserProbes, surface_von_mises
from .shells import shell_stresses
from .runfolder import RunFolder

FLOW_STAGES = 5  # Figures 10 and 11


def snapshot_times(case: Case) -> list[float]:
    """Multiples of the interval up to the end time, plus the listed times."""
    o, end = case.output, case.numerics.end_time
    times = set(o.snapshot_times)
    if o.snapshot_interval > 0:
        n = int(math.floor(end / o.snapshot_interval + 1e-9))
        times |= {k * o.snapshot_interval for k in range(n + 1)}
    return sorted(times)


def _at(t: float, times) -> bool:
    return any(abs(t - ts) <= 1e-9 * max(ts, 1e-3) for ts in times)


def _chain(shell, part: str) -> tuple[np.ndarray, np.ndarray]:
    """A part's nodes along its meridian chain and, for each, the flat index of its value in
    an (n_elements, 2) element-nodal array of that part."""
    elements = shell.part_elements(part)
    return shell.part_nodes(part), np.r_[2 * elements, 2 * elements[-1] + 1]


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
        self.structure, self.fuel_cells = model.structure, fuel.cells
        self.radius = geo.radius
        self.title = case.title
        bottom, i_bottom = _chain(shell, "bottom")
        order = np.argsort(shell.points[bottom, 0])
        self.bottom, i_bottom = bottom[order], i_bottom[order]  # [0] = bottom centre
        wall, i_wall = _chain(shell, "wall")
        order = np.argsort(shell.points[wall, 1])
        order = order[shell.points[wall[order], 1] <= geo.radius]
        self.wall, i_wall = wall[order], i_wall[order]
        chains = [(b.k, *_chain(shell, f"baffle{b.k}")) for b in probes.baffles]
        self.baffles = [(k, nodes) for k, nodes, _ in chains]
        self.stress_index = np.concatenate([i_bottom, i_wall] + [i for *_, i in chains])
        self.shell_points = shell.points
        f_bottom, f_wall = fuel.boundary_nodes("bottom"), fuel.boundary_nodes("wall")
        self.fuel_bottom = f_bottom[np.argsort(fuel.points[f_bottom, 0])]
        self.fuel_wall = f_wall[np.argsort(fuel.points[f_wall, 1])]
        self.fuel_points = fuel.points
        end = case.numerics.end_time
        self.flow_times = [end * k / FLOW_STAGES for k in range(1, FLOW_STAGES + 1)]
        self.t, self.stress, self.pressure = [], [], []
        self.flow: list[tuple[float, np.ndarray, np.ndarray, np.ndarray]] = []

    def record(self, model, vm_element_nodal: np.ndarray) -> None:
        """vm_element_nodal: (n_elements, 2) surface von Mises at the element ends."""
        st = model.fuel.state
        self.t.append(st.t)
        self.stress.append(vm_element_nodal.ravel()[self.stress_index])
        self.pressure.append(np.r_[st.p[self.fuel_bottom], st.p[self.fuel_wall]])

    def after_step(self, model) -> None:
        st = model.fuel.state
        if _at(st.t, self.flow_times):
            shell = self.structure.deformed_coordinates(model.partner.state.u)
            self.flow.append((st.t, st.points.copy(), st.v.copy(), shell))

    # -- checkpoints ----------------------------------------------------------------------------

    def state(self) -> dict[str, np.ndarray]:
        n_stress, n_pressure = len(self.stress_index), len(self.fuel_bottom) + len(self.fuel_wall)
        n_fuel, n_elements = self.fuel_points.shape, len(self.structure.mesh.elements)

        def stack(arrays, shape):
            return np.stack(arrays) if arrays else np.zeros((0, *shape))

        return {"fig_t": np.asarray(self.t), "fig_stress": stack(self.stress, (n_stress,)),
                "fig_pressure": stack(self.pressure, (n_pressure,)),
                "fig_flow_t": np.array([f[0] for f in self.flow], float),
                "fig_flow_points": stack([f[1] for f in self.flow], n_fuel),
                "fig_flow_v": stack([f[2] for f in self.flow], n_fuel),
                "fig_flow_shell": stack([f[3] for f in self.flow], (n_elements, 2, 2))}

    def restore(self, data: dict) -> None:
        self.t = data["fig_t"].tolist()
        self.stress, self.pressure = list(data["fig_stress"]), list(data["fig_pressure"])
        self.flow = list(zip(data["fig_flow_t"].tolist(), data["fig_flow_points"],
                             data["fig_flow_v"], data["fig_flow_shell"]))

    # -- figures --------------------------------------------------------------------------------

    def extreme_steps(self) -> list[tuple[str, int]]:
        """('max', i) of the bottom-centre stress and ('min', j), j the minimum after the first
        peak (prominence 5% of the range, as `metrics`), if the record goes past a peak."""
        from scipy.signal import find_peaks

        s = np.asarray(self.stress)[:, 0]
        i_max = int(np.argmax(s))
        peaks, _ = find_peaks(s, prominence=0.05 * float(np.ptp(s)))
        first = int(peaks[0]) if len(peaks) else i_max
        out = [("max", i_max)]
        if first < len(s) - 1:
            out.append(("min", first + 1 + int(np.argmin(s[first + 1:]))))
        return out

    def figures(self, out_dir: Path) -> list[Path]:
        if len(self.t) < 3:
            return []
        stress, pressure = np.asarray(self.stress), np.asarray(self.pressure)
        nb, nw, nf = len(self.bottom), len(self.wall), len(self.fuel_bottom)
        picks = [(kind, self.t[i], i) for kind, i in self.extreme_steps()]
        paths = [bottom_wall_figure(
            self.shell_points[self.bottom, 0], self.shell_points[self.wall, 1],
            [(k, t, stress[i, :nb], stress[i, nb:nb + nw]) for k, t, i in picks],
            "effective_stress_Pa", out_dir / "stress_distribution.png",
            "effective stress at max / min bottom-centre stress (cf. the paper's Figure 8)"),
            bottom_wall_figure(
            self.fuel_points[self.fuel_bottom, 0], self.fuel_points[self.fuel_wall, 1],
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
            paths.append(flow_stages_figure(
                [(t, x, v) for t, x, v, _ in self.flow], self.fuel_cells,
                [shell for *_, shell in self.flow], self.radius,
                max(float(x[:, 1].max()) for _, x, _, _ in self.flow),
                out_dir / "flow_profiles.png",
                f"{self.title}: flow at {len(self.flow)} stages (cf. the paper's Figures 10, 11)"))
        return paths

    def _baffle_peaks(self, stress: np.ndarray):
        out, start = [], len(self.bottom) + len(self.wall)
        for k, nodes in self.baffles:
            block = stress[:, start:start + len(nodes)]
            i = int(np.argmax(block.max(axis=1)))
            out.append((k, self.t[i], self.shell_points[nodes, 0], block[i]))
            start += len(nodes)
        return out


class Recorder:
    def __init__(self, case: Case, folder: RunFolder, model, checkpoint_every: int = 0,
                 restart: Path | None = None):
        self.case, self.folder, self.model = case, folder, model
        self.checkpoint_every = checkpoint_every
        geo = case.geometry()
        standard = (TankProbes(geo, model.fuel_mesh, model.shell_mesh)
                    if model.structure is not None else PistonProbes(geo, model.fuel_mesh))
        self.probes = ProbeSet(standard, UserProbes(
            case.output.probes, model.fuel_mesh,
            model.shell_mesh if model.structure is not None else None))
        self.snapshots = snapshot_times(case)
        self.steps, self.dts, self.iterations, self.smoothing = 0, [], 0, 0
        self.ip_max = {"bottom": 0.0} | {f"baffle{b.k}": 0.0 for b in self.probes.baffles}
        self.figure_data = (FigureData(case, model, self.probes) if model.structure is not None
                            else None)
        if restart is None:
            folder.write_text("case.resolved.toml", resolved_toml(case))
            write_meshes(model.fuel_mesh, model.shell_mesh, folder.folder("mesh"))
            self.history = HistoryWriter(folder.file("history.csv"), self.probes.columns)
            self.series = self._series()
            self._record()
        else:
            self._resume(load_checkpoint(restart))

    # -- checkpoints ----------------------------------------------------------------------------

    def _checkpoint(self) -> None:
        from .timeloop import model_state, reset_caches

        state = model_state(self.model) | {
            "rec_steps": self.steps, "rec_dts": np.asarray(self.dts),
            "rec_iterations": self.iterations, "rec_smoothing": self.smoothing,
            "rec_ip_parts": np.array(list(self.ip_max)), "rec_ip_max": np.array(
                list(self.ip_max.values()))}
        if self.figure_data is not None:
            state |= {f"rec_{k}": v for k, v in self.figure_data.state().items()}
        path = save_checkpoint(self.folder.file(f"checkpoints/step_{self.steps:07d}.npz"),
                               state)
        self.folder.log(f"checkpoint {path.name} at t = {self.model.fuel.state.t:.9g} s")
        reset_caches(self.model)  # a restart starts without cached factorizations: so do we

    def _resume(self, data: dict) -> None:
        from .timeloop import reset_caches, restore_state

        restore_state(self.model, data)
        reset_caches(self.model)
        t = self.model.fuel.state.t
        self.steps, self.dts = int(data["rec_steps"]), list(data["rec_dts"])
        self.iterations, self.smoothing = int(data["rec_iterations"]), int(data["rec_smoothing"])
        self.ip_max = dict(zip(data["rec_ip_parts"].tolist(), data["rec_ip_max"].tolist()))
        if self.figure_data is not None:
            self.figure_data.restore({k[len("rec_"):]: v for k, v in data.items()
                                      if k.startswith("rec_fig_")})
        truncate_history(self.folder.file("history.csv"), t)
        self.history = HistoryWriter(self.folder.file("history.csv"), self.probes.columns,
                                     append=True)
        self.series = self._series(resume_until=t)
        self.folder.log(f"restart from t = {t:.9g} s (step {self.steps})")

    # -- per step -------------------------------------------------------------------------------

    def stop_times(self) -> list[float]:
        """Snapshot times and the flow stages of the figures: the steps land on them."""
        flow = self.figure_data.flow_times if self.figure_data is not None else []
        return sorted(set(self.snapshots) | set(flow))

    def after_step(self, info, progress=None) -> None:
        self.steps += 1
        self.dts.append(info.dt)
        self.iterations += info.iterations
        self.smoothing += int(info.smoothed)
        if info.smoothed:
            self.folder.log(f"t = {info.t:.6g} s: ALE smoothing, {info.smoothing_iterations} "
                            f"iterations, volume change corrected {info.volume_correction:.3g} "
                            f"m^3, min scaled Jacobian {info.min_scaled_jacobian:.3f}")
        if self.steps % self.case.output.history_every == 0:
            self._record()
        if self.figure_data is not None:
            self.figure_data.after_step(self.model)  # before a checkpoint: it holds the stages
        if self.checkpoint_every and self.steps % self.checkpoint_every == 0:
            self._checkpoint()
        if progress is not None:
            progress(info, self)

    def _record(self) -> None:
        """One history row, the integration-point maxima and the figure data; the shell
        stresses are recovered once for all three."""
        if self.model.structure is None:
            self.history.write(self.probes.sample(self.model))
        else:
            s = shell_stresses(self.model.structure, self.model.partner.state.u)
            surface = ("inner", "outer")  # the more stressed surface, as `surface_von_mises`
            nodal = np.maximum(s.nodal_von_mises["inner"], s.nodal_von_mises["outer"])
            self.history.write(self.probes.sample(self.model, nodal))
            self._track_integration_point_max(np.max([s.von_mises[k] for k in surface], axis=0))
            self.figure_data.record(self.model, np.max(
                [s.element_nodal_von_mises[k] for k in surface], axis=0))
        if _at(self.model.fuel.state.t, self.snapshots):
            self._snapshot()

    def _track_integration_point_max(self, vm_point: np.ndarray) -> None:
        mesh = self.model.shell_mesh
        for part in self.ip_max:
            self.ip_max[part] = max(self.ip_max[part], float(vm_point[mesh.part_elements(part)]
                                                             .max()))

    # -- fields ---------------------------------------------------------------------------------

    def _series(self, resume_until: float | None = None) -> XdmfSeries:
        m = self.model
        fuel, shell = m.fuel_mesh, m.shell_mesh
        points = np.vstack([fuel.points, shell.points])
        blocks = [("quad", fuel.cells), ("line", shell.elements + len(fuel.points))]
        part = np.r_[np.zeros(len(fuel.cells), np.int32), shell.element_part.astype(np.int32)]
        return XdmfSeries(self.folder.file("fields.xdmf"), points, blocks, {"part": part},
                          resume_until)

    def _snapshot(self) -> None:
        m = self.model
        st, n_shell = m.fuel.state, len(m.shell_mesh.points)
        if m.structure is not None:
            u = m.partner.state.u.reshape(-1, 3)[:, :2]
            v = m.partner.state.v.reshape(-1, 3)[:, :2]
            vm, _ = surface_von_mises(m.structure, m.partner.state.u)
        else:
            u = v = np.zeros((n_shell, 2))
            vm = np.zeros(n_shell)
        wanted = set(self.case.output.fields)
        fields = {"displacement": np.vstack([st.points - m.fuel_mesh.points, u]),
                  "velocity": np.vstack([st.v, v]),
                  "pressure": np.r_[st.p, np.zeros(n_shell)],
                  "effective_stress": np.r_[np.zeros(len(st.p)), vm]}
        names = {"mesh_displacement": "displacement", "shell_displacement": "displacement"}
        keep = {names.get(f, f) for f in wanted}
        self.series.write(st.t, {k: fields[k] for k in fields if k in keep})

    # -- end ------------------------------------------------------------------------------------

    def finish(self, status: str, message: str, wall_time: float) -> dict:
        self.history.close()
        history = read_history(self.folder.file("history.csv"))
        summary = {"status": status, "message": message,
                   **self._response_summary(history),
                   "run": {"steps": self.steps, "end_time_s": self.model.fuel.state.t,
                           "dt_min_s": min(self.dts, default=0.0),
                           "dt_max_s": max(self.dts, default=0.0),
                           "smoothing_events": self.smoothing,
                           "coupling_iterations": self.iterations,
                           "coupling": self.case.numerics.coupling,
                           "wall_time_s": wall_time}}
        self.folder.write_text("summary.json", json.dumps(summary, indent=1, default=float))
        if len(history["time_s"]) > 2 and self.model.structure is not None:
            plots = self.folder.folder("plots")
            time_history_figures(history, plots, self.case.title)
            self.figure_data.figures(plots)
        self.folder.log(f"run {status} at t = {self.model.fuel.state.t:.6g} s after "
                        f"{self.steps} steps, {wall_time:.2f} s wall. {message}")
        return summary

    def _response_summary(self, history) -> dict:
        t = np.asarray(history["time_s"])
        if self.model.structure is None:
            return {"piston": response_metrics(t, history["piston_displacement_m"]).as_dict()}
        bottom = response_metrics(t, history["bottom_centre_displacement_m"]).as_dict()
        out = {"bottom_centre": {
            "max_displacement_m": bottom["peak"], "peak_time_s": bottom["peak_time"],
            "max_effective_stress_Pa": max(history["bottom_centre_effective_stress_Pa"]),
            "max_effective_stress_plate_integration_point_Pa": self.ip_max["bottom"],
            "response_frequency_Hz": bottom["frequency"],
            "log_decrement": bottom["log_decrement"],
            "log_decrement_fit": bottom["log_decrement_fit"], "cycles": bottom["cycles"]}}
        out["baffles"] = {}
        for b in self.probes.baffles:
            edge = response_metrics(t, history[f"baffle{b.k}_edge_displacement_m"]).as_dict()
            out["baffles"][str(b.k)] = {
                "max_edge_displacement_m": edge["peak"],
                "max_effective_stress_Pa": max(history[f"baffle{b.k}_max_effective_stress_Pa"]),
                "max_effective_stress_third_width_Pa": max(
                    history[f"baffle{b.k}_effective_stress_Pa"]),
                "max_effective_stress_integration_point_Pa": self.ip_max[f"baffle{b.k}"],
                "response_frequency_Hz": edge["frequency"],
                "log_decrement": edge["log_decrement"]}
        return out
