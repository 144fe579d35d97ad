"""What a run records of its structure, one class per kind of structure model (the recorder
holds one and never asks which): the standard history columns (`tankfsi.probes`), the
per-record extras (integration-point maxima, figure data), the structure's fields in the
snapshots, its block of `summary.json`, its figures and its share of a checkpoint.

- `ShellResponse`: a tank with shells (the paper's outputs, Figures 7-13);
- `PistonResponse`: the elastic-piston verification model (one displacement);
- `FuelResponse`: the rigid tank (the fuel alone).
Chosen by the structure model's `response` name (`structure_models`).
"""

from __future__ import annotations

import time

import numpy as np

from .figure_data import FLOW_STAGES, FigureData, at_any
from .metrics import response_metrics
from .probes import FuelProbes, PistonProbes, TankProbes, surface_von_mises
from .shells.build import structure_stresses
from .shells.quad.stress import StressSampler

SURFACES = ("inner", "outer")  # the more stressed surface, as `surface_von_mises`


class ShellResponse:
    def __init__(self, case, model):
        geo = case.geometry()
        self.case, self.model = case, model
        self.probes = TankProbes(geo, model.fuel_mesh, model.shell_mesh)
        self.shell_mesh = model.shell_mesh
        self.ip_max = {"bottom": 0.0} | {f"baffle{b.k}": 0.0 for b in self.probes.baffles}
        self.figure_data = FigureData(case, model, self.probes)
        self._sampler = None  # the 3D history rows' stresses (D137), built at the first row
        self._parts = {part: model.shell_mesh.part_elements(part) for part in self.ip_max}

    def stop_times(self) -> list[float]:
        return list(self.figure_data.flow_times)

    def sample(self, probe_set) -> dict[str, float]:
        """One history row; the shell stresses are recovered once for the row, the
        integration-point maxima and the figure data. The 3D shell evaluates only the values
        the row reads (`StressSampler`, D137; the full recovery stays for the fields)."""
        m = self.model
        if m.space.dim == 3:
            return self._sample_3d(probe_set)
        s = structure_stresses(m.structure, m.partner.state.u)
        nodal = np.maximum(s.nodal_von_mises["inner"], s.nodal_von_mises["outer"])
        point = np.max([s.von_mises[k] for k in SURFACES], axis=0)
        self._track_integration_point_max({part: point[elements] for part, elements
                                           in self._ip_elements().items()})
        corner = np.max([s.element_nodal_von_mises[k] for k in SURFACES], axis=0)
        self.figure_data.record(m, corner.ravel()[self.figure_data.stress_index])
        return probe_set.sample(m, nodal)

    def _ip_elements(self) -> dict[str, np.ndarray]:
        return self._parts  # looked up once: the shell mesh does not change

    def _sample_3d(self, probe_set) -> dict[str, float]:
        m = self.model
        if self._sampler is None:
            self._nodes = probe_set.stress_nodes
            parts = self._ip_elements()
            self._ip_parts = {part: np.searchsorted(np.unique(np.concatenate(list(
                parts.values()))), elements) for part, elements in parts.items()}
            self._sampler = StressSampler(m.structure, self._nodes,
                                          self.figure_data.stress_index,
                                          np.unique(np.concatenate(list(parts.values()))))
        at_nodes, corner, point = self._sampler(m.partner.state.u)
        self._track_integration_point_max({part: point[rows]
                                           for part, rows in self._ip_parts.items()})
        self.figure_data.record(m, corner)
        nodal = np.full(len(m.shell_mesh.points), np.nan)  # only the probes' nodes are read
        nodal[self._nodes] = at_nodes
        return probe_set.sample(m, nodal)

    def _track_integration_point_max(self, vm_point: dict[str, np.ndarray]) -> None:
        """vm_point: the Gauss-point von Mises of each part's elements."""
        for part in self.ip_max:
            self.ip_max[part] = max(self.ip_max[part], float(vm_point[part].max()))

    def after_step(self) -> None:
        self.figure_data.after_step(self.model)

    def remap_fuel(self, to_new: np.ndarray, mesh) -> None:
        """After a remesh (D125); the probes follow through the recorder's ProbeSet."""
        self.figure_data.remap_fuel(to_new, mesh)

    def shell_fields(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Shell node displacement and velocity (n, dim) and surface von Mises (n,)."""
        m = self.model
        u, v = m.partner.state.u, m.partner.state.v
        vm, _ = surface_von_mises(m.structure, u)
        return m.structure.translations(u), m.structure.translations(v), vm

    def summary(self, history: dict) -> dict:
        t = np.asarray(history["time_s"])
        bottom = response_metrics(t, history["bottom_centre_displacement_m"]).as_dict()
        out = {"bottom_centre": {
            "max_displacement_m": bottom["peak"], "peak_time_s": bottom["peak_time"],
            "max_effective_stress_Pa": max(history["bottom_centre_effective_stress_Pa"]),
            "max_effective_stress_plate_integration_point_Pa": self.ip_max["bottom"],
            "response_frequency_Hz": bottom["frequency"],
            "log_decrement": bottom["log_decrement"],
            "log_decrement_fit": bottom["log_decrement_fit"], "cycles": bottom["cycles"]}}
        out["baffles"] = {str(b.k): self._baffle_summary(t, history, b.k)
                          for b in self.probes.baffles}
        return out

    def _baffle_summary(self, t, history, k: int) -> dict:
        edge = response_metrics(t, history[f"baffle{k}_edge_displacement_m"]).as_dict()
        return {"max_edge_displacement_m": edge["peak"],
                "max_effective_stress_Pa": max(history[f"baffle{k}_max_effective_stress_Pa"]),
                "max_effective_stress_third_width_Pa": max(
                    history[f"baffle{k}_effective_stress_Pa"]),
                "max_effective_stress_integration_point_Pa": self.ip_max[f"baffle{k}"],
                "response_frequency_Hz": edge["frequency"],
                "log_decrement": edge["log_decrement"]}

    def figures(self, history: dict, folder) -> None:
        """`plots/` of the run folder: Figures 7, 12 and the FigureData figures; their drawing
        time goes to run.log."""
        # matplotlib is imported only to draw: 0.45 s at import (python -X importtime, 2-core
        # Xeon VM), which a run with output.plots = false does not pay
        from .plots import time_history_figures

        started = time.perf_counter()
        plots = folder.folder("plots")
        paths = time_history_figures(history, plots, self.case.title)
        paths += self.figure_data.figures(plots)
        folder.log(f"plots: {len(paths)} figures in {time.perf_counter() - started:.2f} s")

    def state(self) -> dict[str, np.ndarray]:
        return {"ip_parts": np.array(list(self.ip_max)),
                "ip_max": np.array(list(self.ip_max.values()))} | self.figure_data.state()

    def restore(self, data: dict) -> None:
        self.ip_max = dict(zip(data["ip_parts"].tolist(), data["ip_max"].tolist()))
        self.figure_data.restore({k: v for k, v in data.items() if k.startswith("fig_")})


class FuelResponse:
    """The rigid tank: the fuel's columns, no structure; in 3D the free surface at the five
    flow stages (`plots3d.surface_stages_figure`)."""

    shell_mesh = None  # no shell probes
    probe_class = FuelProbes

    def __init__(self, case, model):
        self.model, self.case = model, case
        self.probes = self.probe_class(case.geometry(), model.fuel_mesh)
        self.n_shell = len(model.shell_mesh.points)
        end = case.numerics.end_time
        self.stage_times = [] if model.space.axisymmetric else [
            end * k / FLOW_STAGES for k in range(1, FLOW_STAGES + 1)]
        self.stages: list[tuple[float, np.ndarray]] = []

    def stop_times(self) -> list[float]:
        return list(self.stage_times)

    def sample(self, probe_set) -> dict[str, float]:
        return probe_set.sample(self.model)

    def remap_fuel(self, to_new: np.ndarray, mesh) -> None:
        """Nothing to follow: the stages are 3D, which does not remesh (D125)."""

    def after_step(self) -> None:
        st = self.model.fuel.state
        if at_any(st.t, self.stage_times):
            self.stages.append((st.t, st.points.copy()))

    def shell_fields(self):
        zero = np.zeros((self.n_shell, self.model.space.dim))
        return zero, zero, np.zeros(self.n_shell)

    def summary(self, history: dict) -> dict:
        return {}

    def figures(self, history: dict, folder) -> None:
        if not self.stages:
            return
        from .plots3d import surface_stages_figure  # matplotlib only to draw (D80)

        geo = self.case.geometry()
        surface_stages_figure(self.stages, self.model.fuel_mesh.facets_of("free_surface"),
                              geo.fill_height, geo.radius,
                              folder.folder("plots") / "free_surface_stages.png",
                              f"{self.case.title}: free surface at {len(self.stages)} stages")

    def state(self) -> dict[str, np.ndarray]:
        points = self.model.fuel_mesh.points.shape
        return {"stage_t": np.array([t for t, _ in self.stages], float),
                "stage_points": np.stack([x for _, x in self.stages]) if self.stages
                else np.zeros((0, *points))}

    def restore(self, data: dict) -> None:
        if "stage_t" in data:
            self.stages = list(zip(data["stage_t"].tolist(), data["stage_points"]))


class PistonResponse(FuelResponse):
    probe_class = PistonProbes

    def summary(self, history: dict) -> dict:
        t = np.asarray(history["time_s"])
        return {"piston": response_metrics(t, history["piston_displacement_m"]).as_dict()}


RESPONSES = {"shell": ShellResponse, "piston": PistonResponse, "fuel": FuelResponse}


def response_for(case, model):
    return RESPONSES[model.response](case, model)
