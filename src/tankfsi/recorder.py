"""What a coupled run writes into its folder, as it goes (nothing is lost if it stops):

- `case.resolved.toml`, `mesh/` (VTU meshes + picture) at the start;
- `history.csv`: the probe columns (`tankfsi.probes`), flushed row by row;
- `fields.xdmf` (+ `fields_mesh.h5`, `fields_data/`): snapshots at the requested times, fuel and
  shell in one mesh: `displacement` (fuel mesh / shell, warp by vector), `velocity`,
  `pressure` (fuel), `effective_stress` (shell surface von Mises);
- `checkpoints/step_<n>.npz` every `checkpoint_every` steps (restart);
- after a remesh (D125): its line in run.log, a new mesh in fields.xdmf for the snapshots
  after it, the probes on the new nodes; the remeshes in `summary.json`;
- at the end (also after a divergence): `summary.json` and `plots/`: the time histories
  (Figures 7, 12) and, for shell runs, the distributions of `FigureData` (Figures 8, 9, 13)
  and the flow profiles at five stages (Figures 10, 11).
What belongs to the structure (its probes, stresses, summary block, figures) is the
structure model's response object (`tankfsi.responses`).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from .case import Case, resolved_toml
from .figure_data import at_any
from .mesh.io import write_meshes
from .model import Model, model_state, reset_caches, restore_state
from .output.checkpoint import load_checkpoint, save_checkpoint
from .output.history import HistoryWriter, read_history, truncate_history
from .output.xdmf import XdmfSeries
from .probes import ProbeSet, UserProbes, frame_probes, sloshing_summary
from .responses import response_for
from .runfolder import RunFolder

def snapshot_times(case: Case) -> list[float]:
    """Multiples of the interval up to the end time, plus the listed times."""
    o, end = case.output, case.numerics.end_time
    times = set(o.snapshot_times)
    if o.snapshot_interval > 0:
        n = int(math.floor(end / o.snapshot_interval + 1e-9))
        times |= {k * o.snapshot_interval for k in range(n + 1)}
    return sorted(times)


class Recorder:
    def __init__(self, case: Case, folder: RunFolder, model: Model, checkpoint_every: int = 0,
                 restart: Path | None = None):
        self.case, self.folder, self.model = case, folder, model
        self.checkpoint_every = checkpoint_every
        self.response = response_for(case, model)
        self.probes = ProbeSet(self.response.probes, UserProbes(
            case.output.probes, model.fuel_mesh, self.response.shell_mesh),
            frame_probes(case, model.fuel_mesh))
        self.snapshots = snapshot_times(case)
        self.steps, self.dts, self.iterations, self.smoothing = 0, [], 0, 0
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
        state = model_state(self.model) | {
            "rec_steps": self.steps, "rec_dts": np.asarray(self.dts),
            "rec_iterations": self.iterations, "rec_smoothing": self.smoothing}
        state |= {f"rec_{k}": v for k, v in self.response.state().items()}
        path = save_checkpoint(self.folder.file(f"checkpoints/step_{self.steps:07d}.npz"),
                               state)
        self.folder.log(f"checkpoint {path.name} at t = {self.model.fuel.state.t:.9g} s")
        reset_caches(self.model)  # a restart starts without cached factorizations: so do we

    def _resume(self, data: dict) -> None:
        restore_state(self.model, data)
        if self.model.remeshing.node_map is not None:  # the probes built on the first mesh
            self._follow(self.model.remeshing.node_map)
        reset_caches(self.model)
        t = self.model.fuel.state.t
        self.steps, self.dts = int(data["rec_steps"]), list(data["rec_dts"])
        self.iterations, self.smoothing = int(data["rec_iterations"]), int(data["rec_smoothing"])
        self.response.restore({k[len("rec_"):]: v for k, v in data.items()
                               if k.startswith("rec_")})
        truncate_history(self.folder.file("history.csv"), t)
        self.history = HistoryWriter(self.folder.file("history.csv"), self.probes.columns,
                                     append=True)
        self.series = self._series(resume_until=t)
        self.folder.log(f"restart from t = {t:.9g} s (step {self.steps})")

    # -- per step -------------------------------------------------------------------------------

    def stop_times(self) -> list[float]:
        """Snapshot times and the flow stages of the figures: the steps land on them."""
        return sorted(set(self.snapshots) | set(self.response.stop_times()))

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
        self.response.after_step()  # before a checkpoint: it holds the flow stages
        if self.checkpoint_every and self.steps % self.checkpoint_every == 0:
            self._checkpoint()
        if progress is not None:
            progress(info, self)

    def on_remesh(self, event, to_new) -> None:
        """A remesh between steps (`timeloop.run_steps`); to_new: each old node's new node,
        None if the new mesh was not kept."""
        self.folder.log(event.describe())
        if to_new is not None:
            self._follow(to_new)
            self.series.new_mesh(*self._series_mesh(), index=self.model.remeshing.count)

    def _follow(self, to_new) -> None:
        self.probes.remap_fuel(to_new)
        self.response.remap_fuel(to_new, self.model.fuel_mesh)

    def _record(self) -> None:
        self.history.write(self.response.sample(self.probes))
        if at_any(self.model.fuel.state.t, self.snapshots):
            self._snapshot()

    # -- fields ---------------------------------------------------------------------------------

    def _series_mesh(self):
        """Points, cell blocks and cell data of the fields' mesh: fuel and shell in one."""
        m = self.model
        fuel, shell, space = m.fuel_mesh, m.shell_mesh, m.space
        points = np.vstack([fuel.points, shell.points])
        blocks = [(space.cell_type, fuel.cells),
                  (space.facet_type, shell.elements + len(fuel.points))]
        part = np.r_[np.zeros(len(fuel.cells), np.int32), shell.element_part.astype(np.int32)]
        return points, blocks, {"part": part}

    def _series(self, resume_until: float | None = None) -> XdmfSeries:
        return XdmfSeries(self.folder.file("fields.xdmf"), *self._series_mesh(), resume_until,
                          mesh_index=self.model.remeshing.count)

    def _snapshot(self) -> None:
        m = self.model
        st, n_shell = m.fuel.state, len(m.shell_mesh.points)
        u, v, vm = self.response.shell_fields()
        wanted = set(self.case.output.fields)
        fields = {"displacement": np.vstack([st.points - m.fuel_mesh.points, u]),
                  "velocity": np.vstack([st.v, v]),
                  "pressure": np.r_[st.p, np.zeros(n_shell)],
                  "effective_stress": np.r_[np.zeros(len(st.p)), vm]}
        names = {"mesh_displacement": "displacement", "shell_displacement": "displacement"}
        keep = {names.get(f, f) for f in wanted}
        self.series.write(st.t, {k: fields[k] for k in fields if k in keep})

    # -- end ------------------------------------------------------------------------------------

    def _sloshing_figure(self, history: dict) -> None:
        if "free_surface_wall_elevation_m" in history:
            # matplotlib only to draw (0.45 s at import, D80)
            from .plots import sloshing_history_figure

            sloshing_history_figure(history, self.folder.folder("plots"), self.case.title)

    def finish(self, status: str, message: str, wall_time: float) -> dict:
        self.history.close()
        history = read_history(self.folder.file("history.csv"))
        summary = {"status": status, "message": message,
                   **self.response.summary(history), **sloshing_summary(history),
                   "run": {"steps": self.steps, "end_time_s": self.model.fuel.state.t,
                           "dt_min_s": min(self.dts, default=0.0),
                           "dt_max_s": max(self.dts, default=0.0),
                           "smoothing_events": self.smoothing,
                           "remeshes": self.model.remeshing.count,
                           "coupling_iterations": self.iterations,
                           "coupling": self.case.numerics.coupling,
                           "wall_time_s": wall_time}}
        if self.model.remeshing.events:
            summary["remeshing"] = self.model.remeshing.events
        self.folder.write_text("summary.json", json.dumps(summary, indent=1, default=float))
        if self.case.output.plots and len(history["time_s"]) > 2:
            self.response.figures(history, self.folder)
            self._sloshing_figure(history)
        self.folder.log(f"run {status} at t = {self.model.fuel.state.t:.6g} s after "
                        f"{self.steps} steps, {wall_time:.2f} s wall. {message}")
        return summary
