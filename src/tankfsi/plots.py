"""Time-history figures from history.csv columns (the paper's Figures 7 and 12).

Plotting lives apart from the computation: these functions read history dictionaries
(`tankfsi.output.history.read_history`) and write PNG files. Several runs can share one figure
(e.g. the no-, one- and two-baffle cases of Figure 7).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

History = dict[str, list[float]]

# column -> (axis label, scale to display units)
DISPLAY = {
    "displacement_m": ("relative displacement (mm)", 1e3),
    "effective_stress_Pa": ("effective stress (MPa)", 1e-6),
    "pressure_Pa": ("pressure (kPa)", 1e-3),
}


def _display(column: str) -> tuple[str, float]:
    for suffix, (label, scale) in DISPLAY.items():
        if column.endswith(suffix):
            return label, scale
    return column, 1.0


def plot_histories(runs: list[tuple[str, History]], columns: list[str], path: Path,
                   title: str = "") -> Path:
    """One panel per column, one line per run; time in ms."""
    fig, axes = plt.subplots(len(columns), 1, figsize=(7.5, 2.8 * len(columns)), sharex=True,
                             squeeze=False)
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
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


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
