"""Our numbers of the study, in the shapes of the paper's tables (SI units; NaN where a run
failed or a metric is undefined, e.g. a frequency from a record shorter than two periods).
A one-baffle run that stopped early keeps, apart from the grid, the maxima of its record up to
the stop: lower bounds of the study's maxima, shown but not used by the checks (D145)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .study import StudyRun

NAN = float("nan")
BOTTOM_METRICS = ("max_displacement_m", "max_effective_stress_Pa", "response_frequency_Hz",
                  "log_decrement")
BAFFLE_METRICS = ("max_edge_displacement_m", "max_effective_stress_Pa")
PEAK_METRICS = ("max_displacement_m", "max_effective_stress_Pa")  # bottom maxima (D145)


@dataclass
class StoppedRun:
    """A run that stopped before the study's end time: its record's end and the maxima up to
    it (bottom centre: PEAK_METRICS; the baffle: BAFFLE_METRICS), lower bounds (D145)."""

    stopped_at_s: float
    bottom: dict[str, float]
    baffle: dict[str, float]

    @classmethod
    def of(cls, record: dict) -> "StoppedRun | None":
        summary = record.get("partial_summary") if record.get("status") == "failed" else None
        if not summary:
            return None
        bottom, baffle = summary.get("bottom_centre", {}), summary.get("baffles", {}).get("1", {})
        return cls(_value(summary.get("run", {}), "end_time_s"),
                   {m: _value(bottom, m) for m in PEAK_METRICS},
                   {m: _value(baffle, m) for m in BAFFLE_METRICS})


@dataclass
class StudyNumbers:
    baffle_numbers: list[int]
    table_II: dict[str, list[float]]  # bottom-centre metric -> value per baffle number
    table_III: dict[int, dict[str, list[float]]]  # n -> baffle metric -> value per k = 1..n
    heights_over_H: list[float]
    hole_ratios: list[float]
    bottom: dict[str, dict[float, list[float]]]  # one baffle: metric -> D_B/D -> per H_B/H
    baffle: dict[str, dict[float, list[float]]]  # one baffle: baffle metric -> D_B/D -> per H_B/H
    tank_over_fill: float  # H / H_F: H_B/H x this = the baffle height as a share of H_F
    stopped: dict[tuple[float, float], StoppedRun]  # one baffle: (D_B/D, H_B/H) -> early stop

    @property
    def no_baffle(self) -> dict[str, float]:
        i = self.baffle_numbers.index(0)
        return {metric: values[i] for metric, values in self.table_II.items()}


def study_numbers(run: StudyRun, baffle_numbers: list[int], heights: list[float],
                  ratios: list[float]) -> StudyNumbers:
    def summary(case) -> dict:
        record = run.record(case) if case is not None else {}
        return record.get("summary", {}) if record.get("status") == "ok" else {}

    table = [summary(run.find("table_II", n)) for n in baffle_numbers]
    table_II = {m: [_value(s.get("bottom_centre", {}), m) for s in table] for m in BOTTOM_METRICS}
    table_III = {n: {m: [_value(s.get("baffles", {}).get(str(k), {}), m) for k in range(1, n + 1)]
                     for m in BAFFLE_METRICS}
                 for n, s in zip(baffle_numbers, table) if n > 0}
    grid = {r: [summary(run.find("parametric", 1, r, h)) for h in heights] for r in ratios}
    bottom = {m: {r: [_value(s.get("bottom_centre", {}), m) for s in grid[r]] for r in ratios}
              for m in BOTTOM_METRICS}
    baffle = {m: {r: [_value(s.get("baffles", {}).get("1", {}), m) for s in grid[r]]
                  for r in ratios} for m in BAFFLE_METRICS}
    stopped = {}
    for r in ratios:
        for h in heights:
            case = run.find("parametric", 1, r, h)
            early = StoppedRun.of(run.record(case)) if case is not None else None
            if early is not None:
                stopped[(r, h)] = early
    return StudyNumbers(list(baffle_numbers), table_II, table_III, list(heights), list(ratios),
                        bottom, baffle, run.base.tank.height / run.base.fuel.fill_height,
                        stopped)


def _value(section: dict, metric: str) -> float:
    value = section.get(metric)
    return float(value) if isinstance(value, (int, float)) and math.isfinite(value) else NAN
