"""Time-history figures from history.csv columns (the paper's Figures 7 and 12).

Plotting lives apart from the computation: these functions read history dictionaries
(`tankfsi.output.history.read_history`) and write PNG files. Several runs can share one figure
(e.g. the no-, one- and two-baffle cases of Figure 7).

Drawing cost (D82): figures are `matplotlib.figure.Figure` objects saved by the Agg canvas
(no pyplot: no figure manager, 0.1 s less at import), laid out with fixed margins in inches
instead of `tight_layout` (which draws every tick label twice to measure it) and saved at
100 dpi; the six figures of a run take ~0.5 s instead of ~1.5 s (`benchmarks/bench_overhead.py`).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.colors
import numpy as np
from matplotlib.cm import ScalarMappable
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure

from .runfolder import atomic_path

DPI = 100

History = dict[str, list[float]]

# column -> (axis label, scale to display units)
DISPLAY = {
    "displacement_m": ("relative displacement (mm)", 1e3),
    "effective_stress_Pa": ("effective stress (MPa)", 1e-6),
    "pressure_Pa": ("pressure (kPa)", 1e-3),
    "elevation_m": ("elevation (mm)", 1e3),
    "_N_m": ("moment (N m)", 1.0),
    "_N": ("force (N)", 1.0),
}


def _display(column: str) -> tuple[str, float]:
    for suffix, (label, scale) in DISPLAY.items():
        if column.endswith(suffix):
            return label, scale
    return column, 1.0


def plot_histories(runs: list[tuple[str, History]], columns: list[str], path: Path,
                   title: str = "") -> Path:
    """One panel per column, one line per run; time in ms."""
    fig, axes = _figure(7.5, 2.8 * len(columns), len(columns), 1, sharex=True)
    for ax, column in zip(axes[:, 0], columns):
        label, scale = _display(column)
        for name, history in runs:
            if column in history:
                ax.plot(np.asarray(history["time_s"]) * 1e3,
                        np.asarray(history[column]) * scale, label=name, lw=1.2)
        ax.set_ylabel(label)
        ax.set_title(column, fontsize=9, loc="left")
        ax.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time (ms)")
    if len(runs) > 1:
        axes[0, 0].legend(fontsize=8)
    _layout(fig, len(columns), 1, title, hspace=0.55)
    return save_figure(fig, path, title)


def baffle_columns(history: History, quantity: str) -> list[str]:
    """`baffle{k}_<quantity>` columns present in a history, k ascending."""
    names = [c for c in history if c.startswith("baffle") and c.endswith(quantity)]
    return sorted(names, key=lambda c: int(c[len("baffle"):].split("_")[0]))


def time_history_figures(history: History, out_dir: Path, label: str = "") -> list[Path]:
    """Figure 7 (bottom centre) and, with baffles, Figure 12 (baffle edge and 1/3 point)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    runs = [(label or "run", history)]
    paths = [plot_histories(runs, ["bottom_centre_displacement_m",
                                   "bottom_centre_effective_stress_Pa",
                                   "bottom_centre_pressure_Pa"],
                            out_dir / "bottom_centre_history.png",
                            "bottom centre (cf. the paper's Figure 7)")]
    edge = baffle_columns(history, "edge_displacement_m")
    if edge:
        stress = [c for c in baffle_columns(history, "effective_stress_Pa") if "_max_" not in c]
        paths.append(plot_histories(runs, edge + stress, out_dir / "baffle_history.png",
                                    "baffles (cf. the paper's Figure 12)"))
    return paths


def sloshing_history_figure(history: History, out_dir: Path, label: str = "") -> list[Path]:
    """3D runs: the free-surface elevation at the wall (load azimuth and opposite) and the
    fuel's force on the tank, against time; nothing for a history without those columns."""
    if "free_surface_wall_elevation_m" not in history:
        return []
    out_dir.mkdir(parents=True, exist_ok=True)
    columns = ["free_surface_wall_elevation_m", "free_surface_wall_opposite_elevation_m",
               "fuel_force_x_N", "fuel_force_y_N", "fuel_force_z_N"]
    return [plot_histories([(label or "run", history)], columns,
                           out_dir / "sloshing_history.png",
                           "free surface at the wall and the fuel's force on the tank")]


# ----------------------------------------------------------------------------------------------
# Distributions at chosen times (the paper's Figures 8, 9 and 13) and flow profiles (10, 11).
# `tankfsi.figure_data.FigureData` picks the times and passes plain arrays in SI
# units; the figures show mm, MPa and kPa.


def _curve_panel(ax, x: np.ndarray, curves: list[tuple[str, np.ndarray]], xlabel: str,
                 column: str, title: str) -> None:
    label, scale = _display(column)
    order = np.argsort(x)
    for name, y in curves:
        ax.plot(np.asarray(x)[order], np.asarray(y)[order] * scale, lw=1.4, label=name)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(label)
    ax.set_title(title, fontsize=9, loc="left")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)


def _figure(width: float, height: float, rows: int = 1, cols: int = 1, **subplots):
    """A figure of `width` x `height` inches and its (rows, cols) array of axes."""
    fig = Figure(figsize=(width, height))
    return fig, fig.subplots(rows, cols, squeeze=False, **subplots)


def _layout(fig, rows: int, cols: int, title: str, left: float = 0.85, right: float = 0.2,
            bottom: float = 0.55, top: float = 0.35, hspace: float = 0.45,
            wspace: float = 0.75) -> None:
    """Fixed margins and gaps in inches (room for tick and axis labels, panel titles and the
    figure title): the layout `tight_layout` would find, without measuring the text."""
    width, height = fig.get_size_inches()
    top += 0.35 if title else 0.0
    axis_h = (height - top - bottom - (rows - 1) * hspace) / rows
    axis_w = (width - left - right - (cols - 1) * wspace) / cols
    fig.subplots_adjust(left=left / width, right=1 - right / width, bottom=bottom / height,
                        top=1 - top / height, hspace=hspace / axis_h, wspace=wspace / axis_w)


def save_figure(fig: Figure, path: Path, title: str = "", dpi: int = DPI,
                tight: bool = False) -> Path:
    """The one way a PNG is written (every figure of the package): the title, an optional
    tight layout (for figures without fixed margins), and an atomic write (a reader never sees
    a half-written file)."""
    if title:
        fig.suptitle(title)
    if tight:
        fig.tight_layout()
    with atomic_path(Path(path)) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png")
    return Path(path)


def _time_label(kind: str, t: float) -> str:
    return f"{kind} at t = {t * 1e3:.2f} ms"


def bottom_wall_figure(bottom_r: np.ndarray, wall_z: np.ndarray,
                       states: list[tuple[str, float, np.ndarray, np.ndarray]], column: str,
                       path: Path, title: str = "", wall_title: str = "wall near the bottom"
                       ) -> Path:
    """Two panels: a quantity along the bottom plate (vs r) and along the wall near the
    bottom (vs z), one curve per state (label, t, bottom values, wall values). Figure 8 with
    column '..._effective_stress_Pa', Figure 9 with '..._pressure_Pa'."""
    fig, axes = _figure(10, 3.8, 1, 2)
    a, b = axes[0]
    _curve_panel(a, bottom_r, [(_time_label(k, t), yb) for k, t, yb, _ in states], "r (m)",
                 column, "bottom plate")
    _curve_panel(b, wall_z, [(_time_label(k, t), yw) for k, t, _, yw in states], "z (m)",
                 column, wall_title)
    _layout(fig, 1, 2, title, top=0.3)
    return save_figure(fig, path, title)


def baffle_stress_figure(baffles: list[tuple[int, float, np.ndarray, np.ndarray]], path: Path,
                         title: str = "") -> Path:
    """Figure 13: effective stress along each baffle (k, t of its peak, r, nodal stress)."""
    fig, axes = _figure(6.5, 3.8)
    ax = axes[0, 0]
    for k, t, r, vm in baffles:
        order = np.argsort(r)
        ax.plot(r[order], vm[order] * 1e-6, lw=1.4, marker=".", ms=3,
                label=f"baffle {k}, peak at t = {t * 1e3:.2f} ms")
    ax.set_xlabel("r (m)")
    ax.set_ylabel("effective stress (MPa)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    _layout(fig, 1, 1, title, top=0.15)
    return save_figure(fig, path, title)


def _grid_velocity(points: np.ndarray, cells: np.ndarray, v: np.ndarray, radius: float,
                   height: float, n_r: int):
    """Fuel velocity interpolated (linear on the quads split in two triangles) to a regular
    grid of the half meridian; NaN outside the fuel."""
    import matplotlib.tri as mtri

    # the two wetted faces of a baffle are distinct nodes at one position: merge them (same
    # wall velocity) so that the triangulation is valid
    key = np.round(points / radius, 9)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    triangles = inverse.ravel()[np.vstack([cells[:, [0, 1, 2]], cells[:, [0, 2, 3]]])]
    points, v = points[first], v[first]
    tri = mtri.Triangulation(points[:, 0], points[:, 1], triangles)
    n_z = max(2, int(round(n_r * height / radius)))
    r, z = np.meshgrid(np.linspace(0.5 * radius / n_r, radius * (1 - 0.5 / n_r), n_r),
                       np.linspace(0.5 * height / n_z, height * (1 - 0.5 / n_z), n_z))
    comps = [mtri.LinearTriInterpolator(tri, v[:, c])(r, z).filled(np.nan) for c in range(2)]
    return r, z, comps[0], comps[1]


def flow_stages_figure(stages: list[tuple[float, np.ndarray, np.ndarray, np.ndarray]],
                       shell: list[np.ndarray], radius: float, height: float, path: Path,
                       title: str = "", n_r: int = 9) -> Path:
    """Figures 10/11: velocity vectors in the meridian, mirrored about the axis, one panel per
    stage (t, fuel node positions, fuel velocity, fuel cells of the stage's mesh), with the deformed shell segments of each
    stage (`shell[i]`: (n_elements, 2, 2) coordinates; baffles and walls) drawn. One arrow
    scale and colour scale for all panels (the flow slows down with time), set by the 98th
    percentile of the grid speeds so that the jets at baffle edges do not hide the bulk flow
    (faster arrows keep their direction but are clipped to that length; the colour saturates)."""
    grids = [_grid_velocity(x, cells, v, radius, height, n_r) for _, x, v, cells in stages]
    speeds = np.concatenate([np.hypot(vr, vz).ravel() for _, _, vr, vz in grids])
    speeds = speeds[np.isfinite(speeds)]
    speed_max = max(float(np.percentile(speeds, 98)) if len(speeds) else 0.0, 1e-12)
    fig, axes = _figure(2.3 * len(stages) + 1.2, 5.6, 1, len(stages), sharey=True)
    norm = matplotlib.colors.Normalize(0.0, speed_max)
    for ax, (t, *_), (r, z, vr, vz), segments in zip(axes[0], stages, grids, shell):
        speed = np.hypot(vr, vz)
        clip = np.minimum(1.0, speed_max / np.maximum(speed, 1e-300))
        # the meridian and its mirror image (a full-tank section), one artist each for the
        # arrows and the shell
        ax.quiver(np.r_[r, -r], np.r_[z, z], np.r_[vr * clip, -vr * clip],
                  np.r_[vz * clip, vz * clip], np.r_[speed, speed], norm=norm, cmap="viridis",
                  scale=speed_max * n_r, scale_units="width", width=0.012, pivot="middle")
        mirrored = np.array(segments, dtype=float).copy()
        mirrored[..., 0] *= -1.0
        ax.add_collection(LineCollection(np.concatenate([segments, mirrored]), colors="0.2",
                                         linewidths=1.6))
        ax.autoscale_view()
        ax.set_aspect("equal")
        ax.set_xlim(-1.08 * radius, 1.08 * radius)
        ax.set_xticks([-radius, 0.0, radius])  # 3 ticks, not 5 (tick artists are the cost)
        ax.set_title(f"t = {t * 1e3:.1f} ms", fontsize=9)
        ax.set_xlabel("r (m)")
    axes[0, 0].set_ylabel("z (m)")
    fig.colorbar(ScalarMappable(norm=norm, cmap="viridis"), ax=axes[0].tolist(),
                 label="fuel speed (m/s)", shrink=0.8, extend="max")
    return save_figure(fig, path, title)
