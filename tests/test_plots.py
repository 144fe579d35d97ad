"""Time-history figures are written from history columns (a smoke test with a real PNG check)."""

import numpy as np

from tankfsi.plots import baffle_columns, time_history_figures


def test_time_history_figures(tmp_path):
    t = np.linspace(0, 0.06, 200)
    history = {"time_s": t, "bottom_centre_displacement_m": 5e-3 * (1 - np.cos(288 * t)),
               "bottom_centre_effective_stress_Pa": 1e8 * (1 - np.cos(288 * t)),
               "bottom_centre_pressure_Pa": 7e4 + 0 * t,
               "baffle2_edge_displacement_m": 1e-3 * np.sin(600 * t),
               "baffle1_edge_displacement_m": 2e-3 * np.sin(600 * t),
               "baffle1_effective_stress_Pa": 3e7 + 0 * t,
               "baffle1_max_effective_stress_Pa": 4e7 + 0 * t}
    assert baffle_columns(history, "edge_displacement_m") == [
        "baffle1_edge_displacement_m", "baffle2_edge_displacement_m"]
    paths = time_history_figures(history, tmp_path / "plots")
    assert [p.name for p in paths] == ["bottom_centre_history.png", "baffle_history.png"]
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 10_000
