"""Distribution and flow figures of a run (the paper's Figures 8-11 and 13): the plotting
functions on synthetic data, and a short coupled run that writes them, lands on the five flow
stages and keeps the figure data in its checkpoints (a restarted run draws the same figures)."""

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from conftest import restart_copy
from tankfsi.cli import app
from tankfsi.output.checkpoint import load_checkpoint
from tankfsi.plots import baffle_stress_figure, bottom_wall_figure, flow_stages_figure

PNG = b"\x89PNG\r\n\x1a\n"


def _is_png(path):
    return path.read_bytes()[:8] == PNG and path.stat().st_size > 10_000


def _mesh_with_a_baffle(n=6, radius=0.2, height=0.9):
    """Structured quads of the half meridian, cut along z = height/2 for r >= radius/2 (a
    baffle: duplicate nodes on its two faces, as in the tank meshes)."""
    r, z = np.meshgrid(np.linspace(0, radius, n + 1), np.linspace(0, height, 2 * n + 1))
    points = np.c_[r.ravel(), z.ravel()]
    ids = np.arange(len(points)).reshape(r.shape)
    upper = ids.copy()
    cut = [(n, j) for j in range(n // 2, n + 1)]  # row n is z = height/2
    extra = []
    for i, j in cut:
        upper[i, j] = len(points) + len(extra)
        extra.append(points[ids[i, j]])
    points = np.vstack([points, extra])
    cells = []
    for i in range(2 * n):
        for j in range(n):
            grid = upper if i == n else ids  # cells above the cut use the upper-face nodes
            cells.append([grid[i, j], grid[i, j + 1], ids[i + 1, j + 1], ids[i + 1, j]])
    return points, np.array(cells)


def test_distribution_figures(tmp_path):
    r, z = np.linspace(0, 0.2, 21), np.linspace(0, 0.2, 15)
    states = [("max", 0.011, 1e8 * (1 - (r / 0.2) ** 2), 5e7 * np.exp(-z / 0.02)),
              ("min", 0.024, 1e7 + 0 * r, 1e6 + 0 * z)]
    p1 = bottom_wall_figure(r, z, states, "effective_stress_Pa", tmp_path / "s.png")
    p2 = bottom_wall_figure(r, z, states, "pressure_Pa", tmp_path / "p.png")
    p3 = baffle_stress_figure([(1, 0.004, np.linspace(0.1, 0.2, 9), np.linspace(4e7, 1e7, 9)),
                               (2, 0.006, np.linspace(0.1, 0.2, 9), np.linspace(5e7, 1e7, 9))],
                              tmp_path / "b.png")
    assert all(_is_png(p) for p in (p1, p2, p3))


def test_flow_stages_figure_with_baffle_nodes(tmp_path):
    points, cells = _mesh_with_a_baffle()
    v = np.c_[-points[:, 0], 2 * points[:, 1] - 0.9]  # any smooth field
    stages = [(t, points, (k + 1) * v, cells) for k, t in enumerate([0.012, 0.024, 0.036])]
    shell = [np.array([[[0.1, 0.45], [0.2, 0.45]], [[0.2, 0.0], [0.2, 1.0]]])] * 3
    path = flow_stages_figure(stages, shell, 0.2, 0.9, tmp_path / "flow.png")
    assert _is_png(path)


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    from conftest import CASES

    out = tmp_path_factory.mktemp("plots") / "quick"
    result = CliRunner().invoke(app, ["run", str(CASES / "quick.toml"), "-o", str(out),
                                      "--set", "numerics.end_time=0.006", "--set",
                                      "output.snapshot_interval=0.0", "--checkpoint-every", "20",
                                      "--quiet"])
    assert result.exit_code == 0, result.output
    return out


def test_run_writes_the_distribution_and_flow_figures(short_run):
    for name in ("stress_distribution.png", "pressure_distribution.png",
                 "baffle_stress_distribution.png", "flow_profiles.png"):
        assert _is_png(short_run / "plots" / name), name
    last = load_checkpoint(short_run / "checkpoints" / "step_0000060.npz")
    # the steps land on the five flow stages T k/5 (here 1.2, 2.4, ... 6 ms)
    assert last["rec_fig_flow_t"] == pytest.approx([0.0012, 0.0024, 0.0036, 0.0048, 0.006],
                                                   rel=1e-12)
    steps = json.loads((short_run / "summary.json").read_text())["run"]["steps"]
    assert len(last["rec_fig_t"]) == steps + 1  # one record per step and t = 0
    assert last["rec_fig_stress"].shape[0] == last["rec_fig_pressure"].shape[0] == steps + 1


def test_restart_keeps_the_figure_data(short_run, tmp_path):
    copy = restart_copy(short_run, tmp_path, step=20, every=20)
    a = load_checkpoint(short_run / "checkpoints" / "step_0000060.npz")
    b = load_checkpoint(copy / "checkpoints" / "step_0000060.npz")
    for key in (k for k in a if k.startswith("rec_fig_")):
        assert np.array_equal(a[key], b[key]), key
    assert _is_png(copy / "plots" / "flow_profiles.png")
