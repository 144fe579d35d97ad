"""The paper's qualitative statements (ids and texts in `data/paper_tables.json`, "statements"),
each checked on numbers: holds (True), does not hold (False) or cannot be decided (None, e.g. a
frequency that a short record does not define), with the numbers that decide it.

The checks take `StudyNumbers`, so they run on our results and, as a test of the checks
themselves, on the paper's own Table II / III values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..registry import registrar
from .display import shown, with_unit
from .numbers import StudyNumbers
from .published import Statement

DISP, STRESS = "max_displacement_m", "max_effective_stress_Pa"
FREQ, DECREMENT = "response_frequency_Hz", "log_decrement"
EDGE = "max_edge_displacement_m"
WORD = {DISP: "displacement", EDGE: "displacement", STRESS: "stress"}
NEAR_SURFACE = 0.7  # H_B/H above which the paper says the hole-size dependence fades
ALMOST_ALL = 0.8  # share of cases that "almost all" requires
BAND, BAND_TOLERANCE = (0.65, 0.75), 0.05  # conclusion 3: top baffle at 65-75% of H_F


@dataclass(frozen=True)
class Verdict:
    statement: Statement
    holds: bool | None
    evidence: str

    @property
    def word(self) -> str:
        return {True: "holds", False: "does not hold", None: "undetermined"}[self.holds]


Check = Callable[[StudyNumbers], tuple[bool | None, str]]
CHECKS: dict[str, Check] = {}


check = registrar(CHECKS)


def verdicts(numbers: StudyNumbers, statements: dict[str, Statement],
             ids: list[str] | None = None) -> list[Verdict]:
    """The verdict of every statement (or of `ids`), in the data file's order."""
    out = []
    for sid in ids or list(statements):
        holds, evidence = CHECKS[sid](numbers)
        out.append(Verdict(statements[sid], holds, evidence))
    return out


# ----------------------------------------------------------------------------------------------
# helpers


def _defined(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


def _series(numbers: StudyNumbers, metric: str) -> str:
    values = numbers.table_II[metric]
    return ", ".join(f"n={n}: {with_unit(metric, v)}" for n, v in zip(numbers.baffle_numbers,
                                                                       values))


def _undetermined(what: str, detail: str = "") -> tuple[None, str]:
    text = f"{what} is undefined in our results (failed run or too short a record)"
    return None, text + (f": {detail}" if detail else "")


def _missing(numbers: StudyNumbers, counts=(), ratios=(), heights=()) -> tuple[None, str] | None:
    """Undetermined when the study lacks a run the statement is about (a reduced grid)."""
    absent = [f"n = {n}" for n in counts if n not in numbers.baffle_numbers]
    absent += [f"D_B/D = {r:g}" for r in ratios if not _has(numbers.hole_ratios, r)]
    absent += [f"H_B/H = {h:g}" for h in heights if not _has(numbers.heights_over_H, h)]
    return (None, f"the study has no run with {', '.join(absent)}") if absent else None


def _has(values, value: float) -> bool:
    return any(abs(v - value) < 1e-9 for v in values)


def _minimum_at(numbers: StudyNumbers, metric: str, target: int) -> tuple[bool | None, str]:
    if missing := _missing(numbers, counts=(0, target, target + 1)):
        return missing
    values = numbers.table_II[metric]
    if not _defined(*values):
        return _undetermined(f"a {WORD.get(metric, metric.replace('_', ' '))}",
                             _series(numbers, metric))
    at = numbers.baffle_numbers[int(np.argmin(values))]
    return at == target, f"{_series(numbers, metric)}; minimum at n = {at}"


def _grid(numbers: StudyNumbers, table: dict, metric: str) -> np.ndarray:
    """(ratio, height) array of a one-baffle metric."""
    return np.array([table[metric][r] for r in numbers.hole_ratios])


def _argmin_design(numbers: StudyNumbers, values: np.ndarray) -> tuple[float, float]:
    i, j = np.unravel_index(int(np.nanargmin(values)), values.shape)
    return numbers.hole_ratios[i], numbers.heights_over_H[j]


# ----------------------------------------------------------------------------------------------
# Table II and III (baffle number, uniform spacing, D_B/D = 0.5)


@check("baffles_lower_bottom")
def _baffles_lower_bottom(numbers):
    ref = numbers.no_baffle
    pairs = [(numbers.table_II[m][i], ref[m]) for m in (DISP, STRESS)
             for i, n in enumerate(numbers.baffle_numbers) if n > 0]
    if not all(_defined(a, b) for a, b in pairs):
        return _undetermined("a bottom-centre maximum")
    return (all(a < b for a, b in pairs),
            f"displacement {_series(numbers, DISP)}; stress {_series(numbers, STRESS)}")


@check("displacement_min_at_2")
def _displacement_min_at_2(numbers):
    return _minimum_at(numbers, DISP, 2)


@check("stress_min_at_2")
def _stress_min_at_2(numbers):
    return _minimum_at(numbers, STRESS, 2)


@check("not_monotonic_in_count")
def _not_monotonic(numbers):
    if not all(_defined(*numbers.table_II[m]) for m in (DISP, STRESS)):
        return _undetermined("a bottom-centre maximum")
    ns = numbers.baffle_numbers
    rises = [f"{WORD[m]} rises from n={a} to n={b}" for m in (DISP, STRESS)
             for a, b, u, v in zip(ns, ns[1:], numbers.table_II[m], numbers.table_II[m][1:])
             if v > u]
    return bool(rises), ("; ".join(rises) if rises else "both decrease monotonically")


@check("frequency_below_no_baffle")
def _frequency_below(numbers):
    values, ref = numbers.table_II[FREQ], numbers.no_baffle[FREQ]
    if not _defined(*values):
        return _undetermined("a response frequency", _series(numbers, FREQ))
    return all(v < ref for n, v in zip(numbers.baffle_numbers, values) if n > 0), \
        _series(numbers, FREQ)


@check("frequency_min_at_3")
def _frequency_min_at_3(numbers):
    return _minimum_at(numbers, FREQ, 3)


@check("decrement_increases_with_count")
def _decrement_increases(numbers):
    values = numbers.table_II[DECREMENT]
    if not _defined(*values):
        return _undetermined("a log decrement", _series(numbers, DECREMENT))
    return bool(np.all(np.diff(values) > 0)), _series(numbers, DECREMENT)


@check("baffle_below_bottom")
def _baffle_below_bottom(numbers):
    parts, ok = [], True
    for n in (1, 2):
        if n not in numbers.table_III:
            return _undetermined(f"the {n}-baffle case")
        edge = max(numbers.table_III[n][EDGE])
        bottom = numbers.table_II[DISP][numbers.baffle_numbers.index(n)]
        if not _defined(edge, bottom):
            return _undetermined("a peak displacement")
        ok &= edge < bottom
        parts.append(f"n={n}: largest baffle edge {with_unit(DISP, edge)} vs bottom "
                     f"{with_unit(DISP, bottom)}")
    return ok, "; ".join(parts)


@check("non_top_baffles_decrease")
def _non_top_decrease(numbers):
    counts = sorted(n for n in numbers.table_III if n >= 2)
    if missing := _missing(numbers, counts=(2, 3)):
        return missing
    parts, ok = [], True
    for metric in (EDGE, STRESS):
        worst = [max(numbers.table_III[n][metric][1:]) for n in counts]
        if not _defined(*worst):
            return _undetermined("a baffle maximum")
        ok &= bool(np.all(np.diff(worst) < 0))
        parts.append(f"largest {'displacement' if metric == EDGE else 'stress'} of baffles "
                     "k >= 2: " + ", ".join(f"n={n}: {with_unit(metric, w)}"
                                             for n, w in zip(counts, worst)))
    return ok, "; ".join(parts)


@check("largest_lowest_then_top")
def _largest_lowest_then_top(numbers):
    if missing := _missing(numbers, counts=(2, 4)):
        return missing
    parts, ok = [], True
    for n in sorted(k for k in numbers.table_III if k >= 2):
        expected = n if n <= 3 else 1
        for metric in (EDGE, STRESS):
            values = numbers.table_III[n][metric]
            if not _defined(*values):
                return _undetermined("a baffle maximum")
            k = int(np.argmax(values)) + 1
            ok &= k == expected
        parts.append(f"n={n}: largest displacement at k = "
                     f"{int(np.argmax(numbers.table_III[n][EDGE])) + 1}, stress at k = "
                     f"{int(np.argmax(numbers.table_III[n][STRESS])) + 1} (paper: k = {expected})")
    return ok, "; ".join(parts) + " (k = 1 nearest the free surface, k = n the lowest)"


# ----------------------------------------------------------------------------------------------
# Figures 14-16 (one baffle, H_B/H x D_B/D)


@check("smaller_hole_lower_bottom")
def _smaller_hole_lower(numbers):
    rows, ordered = [], 0
    heights = [h for h in numbers.heights_over_H if h <= NEAR_SURFACE]
    for h in heights:
        j = numbers.heights_over_H.index(h)
        good = True
        for metric in (DISP, STRESS):
            values = [numbers.bottom[metric][r][j] for r in numbers.hole_ratios]
            if not _defined(*values):
                return _undetermined("a one-baffle bottom maximum")
            good &= bool(np.all(np.diff(values) > 0))
        ordered += good
        rows.append(f"H_B/H={h:g}: " + "/".join(shown(DISP, numbers.bottom[DISP][r][j])
                                                for r in numbers.hole_ratios) + " mm")
    return ordered == len(heights), (
        f"displacement and stress increase with D_B/D at {ordered} of {len(heights)} heights "
        f"H_B/H <= {NEAR_SURFACE:g}; displacement for D_B/D = "
        + "/".join(f"{r:g}" for r in numbers.hole_ratios) + ": " + "; ".join(rows))


@check("three_quarter_worse")
def _three_quarter_worse(numbers):
    if missing := _missing(numbers, ratios=(0.75,)):
        return missing
    ratio = 0.75
    ref = numbers.no_baffle
    worse = []
    for j, h in enumerate(numbers.heights_over_H):
        for metric in (DISP, STRESS):
            value = numbers.bottom[metric][ratio][j]
            if not _defined(value, ref[metric]):
                return _undetermined("a one-baffle bottom maximum")
            if value > ref[metric]:
                worse.append(f"H_B/H={h:g} {WORD[metric]} {with_unit(metric, value)}")
    return bool(worse), (f"no baffle: {with_unit(DISP, ref[DISP])}, "
                         f"{with_unit(STRESS, ref[STRESS])}; D_B/D = {ratio:g} worse at: "
                         + (", ".join(worse) if worse else "no height"))


@check("lowest_at_quarter_half")
def _lowest_at_quarter_half(numbers):
    if missing := _missing(numbers, ratios=(0.25, 0.5), heights=(0.5,)):
        return missing
    found = []
    for metric in (DISP, STRESS):
        values = _grid(numbers, numbers.bottom, metric)
        if not np.isfinite(values).any():
            return _undetermined("a one-baffle bottom maximum")
        r, h = _argmin_design(numbers, values)
        found.append((r, h, metric, float(np.nanmin(values))))
    ok = all(abs(r - 0.25) < 1e-9 and abs(h - 0.5) < 1e-9 for r, h, _, _ in found)
    return ok, "; ".join(f"lowest {WORD[m]} {with_unit(m, v)} at D_B/D = {r:g}, "
                         f"H_B/H = {h:g}" for r, h, m, v in found)


@check("baffle_contrary_to_bottom")
def _baffle_contrary(numbers):
    from scipy.stats import spearmanr

    parts, ok = [], True
    for bottom_metric, baffle_metric in ((DISP, EDGE), (STRESS, STRESS)):
        a = _grid(numbers, numbers.bottom, bottom_metric).ravel()
        b = _grid(numbers, numbers.baffle, baffle_metric).ravel()
        keep = np.isfinite(a) & np.isfinite(b)
        if keep.sum() < 3:
            return _undetermined("the one-baffle grid")
        rho = float(spearmanr(a[keep], b[keep]).statistic)
        ok &= rho < 0
        parts.append(f"rank correlation of bottom and baffle {WORD[bottom_metric]} "
                     f"over {int(keep.sum())} designs: {rho:+.2f}")
    return ok, "; ".join(parts) + " (contrary = negative)"


@check("frequency_order_by_hole")
def _frequency_order(numbers):
    if missing := _missing(numbers, ratios=(0.25, 0.5, 0.75)):
        return missing
    heights = [j for j in _complete_heights(numbers, FREQ)
               if numbers.heights_over_H[j] <= NEAR_SURFACE]
    if not heights:
        return _undetermined("a one-baffle response frequency")
    means = {r: float(np.mean([numbers.bottom[FREQ][r][j] for j in heights]))
             for r in numbers.hole_ratios}
    high, low = max(means, key=means.get), min(means, key=means.get)
    return (abs(high - 0.25) < 1e-9 and abs(low - 0.5) < 1e-9,
            f"mean over H_B/H <= {NEAR_SURFACE:g}: " + ", ".join(
                f"D_B/D = {r:g}: {with_unit(FREQ, v)}" for r, v in means.items())
            + f"; highest at {high:g}, lowest at {low:g}")


def _failed_note(numbers: StudyNumbers, metric: str) -> str:
    """Which one-baffle designs lack `metric` (failed runs): the checks use the others."""
    gaps = [f"D_B/D = {r:g}, H_B/H = {h:g}" for r in numbers.hole_ratios
            for h, v in zip(numbers.heights_over_H, numbers.bottom[metric][r])
            if not math.isfinite(v)]
    return f" (undefined, left out: {'; '.join(gaps)})" if gaps else ""


def _complete_heights(numbers: StudyNumbers, metric: str) -> list[int]:
    """Indices of the heights at which every D_B/D has a defined `metric`."""
    return [j for j in range(len(numbers.heights_over_H))
            if all(math.isfinite(numbers.bottom[metric][r][j]) for r in numbers.hole_ratios)]


@check("decrement_peak_at_07")
def _decrement_peak(numbers):
    if missing := _missing(numbers, heights=(NEAR_SURFACE, 0.85)):
        return missing
    parts, ok = [], True
    above = [h for h in numbers.heights_over_H if h > NEAR_SURFACE]
    for r in numbers.hole_ratios:
        values = dict(zip(numbers.heights_over_H, numbers.bottom[DECREMENT][r]))
        defined = {h: v for h, v in values.items() if math.isfinite(v)}
        if not _has(defined, NEAR_SURFACE) or not any(_has(defined, h) for h in above):
            return _undetermined(f"the log decrement at H_B/H = {NEAR_SURFACE:g} or above",
                                 f"D_B/D = {r:g}")
        h = max(defined, key=defined.get)
        ok &= abs(h - NEAR_SURFACE) < 1e-9
        parts.append(f"D_B/D = {r:g}: largest {shown(DECREMENT, defined[h])} at H_B/H = {h:g}")
    return ok, "; ".join(parts) + _failed_note(numbers, DECREMENT)


@check("decrement_best_half")
def _decrement_best_half(numbers):
    if missing := _missing(numbers, ratios=(0.25, 0.5, 0.75)):
        return missing
    heights = _complete_heights(numbers, DECREMENT)
    if not heights:
        return _undetermined("a one-baffle log decrement")
    means = {r: float(np.mean([numbers.bottom[DECREMENT][r][j] for j in heights]))
             for r in numbers.hole_ratios}
    best = max(means, key=means.get)
    return abs(best - 0.5) < 1e-9, (
        "mean over H_B/H = " + ", ".join(f"{numbers.heights_over_H[j]:g}" for j in heights)
        + ": " + ", ".join(f"D_B/D = {r:g}: {shown(DECREMENT, v)}" for r, v in means.items()))


@check("decrement_above_no_baffle")
def _decrement_above(numbers):
    values = _grid(numbers, numbers.bottom, DECREMENT).ravel()
    values = values[np.isfinite(values)]
    ref = numbers.no_baffle[DECREMENT]
    if not (len(values) and math.isfinite(ref)):
        return _undetermined("a log decrement")
    share = float(np.mean(values > ref))
    return share >= ALMOST_ALL, (f"{int(np.sum(values > ref))} of {len(values)} one-baffle cases "
                                 f"above the no-baffle {shown(DECREMENT, ref)} ('almost all' = "
                                 f">= {ALMOST_ALL:.0%})" + _failed_note(numbers, DECREMENT))


@check("best_damping_half_65_75")
def _best_damping(numbers):
    """The largest log decrement over every baffled run: D_B/D and top baffle height / H_F."""
    candidates = [(v, 0.5, n / (n + 1), f"{n} uniform baffles")
                  for n, v in zip(numbers.baffle_numbers, numbers.table_II[DECREMENT]) if n > 0]
    candidates += [(v, r, h * numbers.tank_over_fill, f"one baffle at H_B/H = {h:g}")
                   for r in numbers.hole_ratios
                   for h, v in zip(numbers.heights_over_H, numbers.bottom[DECREMENT][r])]
    candidates = [c for c in candidates if math.isfinite(c[0])]
    if not candidates:
        return _undetermined("every log decrement")
    value, ratio, top, what = max(candidates, key=lambda c: c[0])
    low, high = BAND[0] - BAND_TOLERANCE, BAND[1] + BAND_TOLERANCE
    ok = abs(ratio - 0.5) < 1e-9 and low <= top <= high
    return ok, (f"largest log decrement {shown(DECREMENT, value)}: {what}, D_B/D = {ratio:g}, "
                f"top baffle at {top:.0%} of H_F (band 65-75% +- {BAND_TOLERANCE:.0%}, the "
                "one-baffle grid has no height inside the band)")
