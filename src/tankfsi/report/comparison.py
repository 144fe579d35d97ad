"""Our numbers next to the published ones: Tables II and III with relative differences, and the
one-baffle grid of Figures 14-16 (published only as plots, so ours alone)."""

from __future__ import annotations

import math

import numpy as np

from .display import label, percent, relative_difference, shown
from .document import Table
from .numbers import BAFFLE_METRICS, BOTTOM_METRICS, StudyNumbers
from .published import Published


def table_II(ours: StudyNumbers, paper: Published) -> Table:
    """One row per (quantity, baffle number): ours, paper, relative difference."""
    header = ["quantity", "baffles n", "ours", "paper", "difference"]
    rows = []
    for metric in BOTTOM_METRICS:
        for i, n in enumerate(paper.table_II_baffle_numbers):
            mine = _at(ours.table_II[metric], ours.baffle_numbers, n)
            theirs = paper.table_II[metric][i]
            rows.append([label(metric), str(n), shown(metric, mine), shown(metric, theirs),
                         percent(relative_difference(mine, theirs))])
    return Table(header, rows, paper.table_II_source + ". Difference = (ours - paper) / paper.")


def table_II_wide(ours: StudyNumbers, paper: Published) -> Table:
    """The layout of the paper's Table II: quantities as rows, baffle numbers as columns, each
    cell 'ours (paper, difference)'."""
    ns = paper.table_II_baffle_numbers
    rows = []
    for metric in BOTTOM_METRICS:
        cells = []
        for i, n in enumerate(ns):
            mine, theirs = _at(ours.table_II[metric], ours.baffle_numbers, n), \
                paper.table_II[metric][i]
            cells.append(f"{shown(metric, mine)} ({shown(metric, theirs)}, "
                         f"{percent(relative_difference(mine, theirs))})")
        rows.append([label(metric)] + cells)
    return Table(["quantity"] + [f"n = {n}" for n in ns], rows,
                 "Table II, ours (paper, difference), bottom centre, D_B/D = 0.5")


def table_III(ours: StudyNumbers, paper: Published) -> Table:
    header = ["baffles n", "baffle k", "edge displacement ours (mm)", "paper", "difference",
              "max. effective stress ours (MPa)", "paper", "difference"]
    rows = []
    for n, published in sorted(paper.table_III.items()):
        for k in range(1, n + 1):
            row = [str(n), str(k)]
            for metric in BAFFLE_METRICS:
                mine = ours.table_III.get(n, {}).get(metric, [math.nan] * n)[k - 1]
                theirs = published[metric][k - 1]
                row += [shown(metric, mine), shown(metric, theirs),
                        percent(relative_difference(mine, theirs))]
            rows.append(row)
    return Table(header, rows, paper.table_III_source + ". Difference = (ours - paper) / paper.")


def parametric_table(ours: StudyNumbers) -> Table:
    """The one-baffle grid: bottom-centre and baffle metrics per (D_B/D, H_B/H); a run that
    stopped early shows the maxima of its record as lower bounds (D145)."""
    columns = [("bottom", m) for m in BOTTOM_METRICS] + [("baffle", m) for m in BAFFLE_METRICS]
    header = ["D_B/D", "H_B/H"] + [f"{part} {label(m)}" for part, m in columns]
    rows = []
    for r in ours.hole_ratios:
        for j, h in enumerate(ours.heights_over_H):
            early = ours.stopped.get((r, h))
            cells = []
            for part, m in columns:
                value = (ours.bottom if part == "bottom" else ours.baffle)[m][r][j]
                bound = (early.bottom if part == "bottom" else early.baffle).get(m, math.nan) \
                    if early is not None else math.nan
                cells.append(shown(m, value) if math.isfinite(value) or not math.isfinite(bound)
                             else f">= {shown(m, bound)}")
            rows.append([f"{r:g}", f"{h:g}"] + cells)
    reference = ["no baffle", "-"] + [shown(m, ours.no_baffle[m]) for m in BOTTOM_METRICS] + \
        ["-"] * len(BAFFLE_METRICS)
    caption = "One baffle (Figures 14-16): ours; the paper publishes these only as plots"
    if ours.stopped:
        stops = "; ".join(f"D_B/D = {r:g}, H_B/H = {h:g} at {1e3 * e.stopped_at_s:.1f} ms"
                          for (r, h), e in sorted(ours.stopped.items()))
        caption += (f". '>=': the maximum of a run that stopped before the end time ({stops}; "
                    "see 'Runs that did not complete'), over its record up to the stop: a lower "
                    "bound, not used by the checks")
    return Table(header, rows + [reference], caption)


def agreement_summary(ours: StudyNumbers, paper: Published) -> dict[str, list[float]]:
    """Relative differences of Table II per quantity (for the closing note)."""
    out = {}
    for metric in BOTTOM_METRICS:
        diffs = [relative_difference(_at(ours.table_II[metric], ours.baffle_numbers, n),
                                     paper.table_II[metric][i])
                 for i, n in enumerate(paper.table_II_baffle_numbers)]
        out[metric] = [d for d in diffs if math.isfinite(d)]
    out["table_III"] = [relative_difference(ours.table_III.get(n, {}).get(m, [math.nan] * n)[k],
                                            row[m][k])
                        for n, row in paper.table_III.items() for m in BAFFLE_METRICS
                        for k in range(n)]
    out["table_III"] = [d for d in out["table_III"] if math.isfinite(d)]
    return out


def mean_abs(values: list[float]) -> float:
    return float(np.mean(np.abs(values))) if values else math.nan


def _at(values: list[float], numbers: list[int], n: int) -> float:
    return values[numbers.index(n)] if n in numbers else math.nan
