"""Output writers: XDMF series that meshio (and so ParaView) reads, history CSV, checkpoints."""

import meshio
import numpy as np
import pytest

from tankfsi.case import case_from_dict
from tankfsi.mesh import tank_meshes
from tankfsi.output.checkpoint import load_checkpoint, save_checkpoint
from tankfsi.output.history import HistoryWriter, read_history, truncate_history
from tankfsi.output.xdmf import XdmfSeries


def test_xdmf_series_round_trip(tmp_path):
    fuel, shell = tank_meshes(case_from_dict({"baffles": {"count": 1},
                                              "numerics": {"element_size": 0.04}}))
    points = np.vstack([fuel.points, shell.points])
    blocks = [("quad", fuel.cells), ("line", shell.elements + len(fuel.points))]
    part = np.r_[np.zeros(len(fuel.cells), int), shell.element_part]
    series = XdmfSeries(tmp_path / "fields.xdmf", points, blocks, {"part": part})
    times = [0.0, 0.005, 0.01]
    for k, t in enumerate(times):
        series.write(t, {"displacement": np.full((len(points), 2), k * 1e-3),
                         "pressure": np.arange(len(points), dtype=float) * t})
    with meshio.xdmf.TimeSeriesReader(tmp_path / "fields.xdmf") as reader:
        read_points, cells = reader.read_points_cells()
        assert read_points.shape == (len(points), 3)
        assert [c.type for c in cells] == ["quad", "line"]
        assert len(cells[0].data) == len(fuel.cells) and len(cells[1].data) == len(shell.elements)
        assert reader.num_steps == 3
        for k in range(3):
            t, point_data, _ = reader.read_data(k)
            assert t == pytest.approx(times[k])
            assert np.allclose(point_data["displacement"][:, :2], k * 1e-3)
            assert np.allclose(point_data["displacement"][:, 2], 0)
    with pytest.raises(ValueError, match="values for"):
        series.write(0.02, {"pressure": np.zeros(3)})


def test_history_rows_survive_and_truncate(tmp_path):
    path = tmp_path / "history.csv"
    with HistoryWriter(path, ["time_s", "u_m"]) as h:
        for k in range(5):
            h.write({"time_s": k * 0.1, "u_m": k * 1e-3})
    # readable while or after writing; full precision
    data = read_history(path)
    assert data["time_s"] == [0.0, 0.1, 0.2, 0.30000000000000004, 0.4]
    truncate_history(path, 0.2)
    assert read_history(path)["u_m"] == [0.0, 0.001, 0.002]
    with HistoryWriter(path, ["time_s", "u_m"], append=True) as h:
        h.write({"time_s": 0.3, "u_m": 3e-3})
    assert len(read_history(path)["time_s"]) == 4
    with pytest.raises(KeyError):
        HistoryWriter(tmp_path / "h2.csv", ["a", "b"]).write({"a": 1.0})


def test_checkpoint_round_trip(tmp_path):
    state = {"u": np.random.default_rng(0).normal(size=(7, 3)), "time": 0.0125, "step": 42}
    path = save_checkpoint(tmp_path / "checkpoints" / "step_42.npz", state)
    back = load_checkpoint(path)
    assert np.array_equal(back["u"], state["u"]) and float(back["time"]) == 0.0125
    assert int(back["step"]) == 42
    assert not list((tmp_path / "checkpoints").glob("*.tmp"))
    with pytest.raises(FileNotFoundError):
        load_checkpoint(tmp_path / "missing.npz")
