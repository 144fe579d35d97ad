"""Response metrics of a time history (the paper's Section 4.2): peak value, response
frequency and the logarithmic decrement of Eq. (40).

Definitions (decision D8 in docs/decisions.md):
- peaks are the local maxima and minima of the signal whose prominence exceeds
  `min_prominence` x (signal range) (higher-mode ripple is ignored);
- the oscillation amplitude of cycle i is half the rise from a trough to the next peak,
  A_i = (u_max,i - u_min,i)/2, so a step response u_s (1 - e^{-zeta w t} cos w t) that oscillates
  about its (unknown) static value is measured correctly; a record that starts at rest (zero
  initial slope, as every step response does) counts its start as the first trough;
- Eq. (40): zeta_d = ln|A_1 / A_{1+N}| / N with N the number of cycles available after the first
  (the paper's "first peak and the next available N-th peak");
- the response frequency is 1 / (mean interval between successive maxima).

The peaks are found by `find_peaks` below, the algorithm of `scipy.signal.find_peaks` with
its `prominence` condition (D170): importing scipy.signal costs 0.5-0.7 s (it loads
scipy.stats and builds its array-API wrappers; python -X importtime, 2-core Xeon VM), a third
of a small run's start-up; the NumPy version returns the same indices (tests/test_metrics.py
compares the two on noisy, plateaued and shipped-case signals).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np


@dataclass(frozen=True)
class Response:
    peak: float  # max |u|
    peak_time: float  # s
    frequency: float  # Hz (nan if fewer than two maxima)
    log_decrement: float  # Eq. (40), - (nan if fewer than two cycles)
    log_decrement_fit: float  # least-squares slope of -ln A_i over all cycles
    cycles: int  # N of Eq. (40)

    def as_dict(self) -> dict:
        return asdict(self)


def response_metrics(t: np.ndarray, u: np.ndarray, min_prominence: float = 0.05) -> Response:
    """Peak, frequency and logarithmic decrement of the history u(t)."""
    t, u = np.asarray(t, float), np.asarray(u, float)
    i_peak = int(np.argmax(np.abs(u)))
    span = float(u.max() - u.min()) if len(u) else 0.0
    nan = float("nan")
    if span == 0.0:
        return Response(float(abs(u[i_peak])) if len(u) else 0.0, float(t[i_peak]) if len(t)
                        else 0.0, nan, nan, nan, 0)
    sign = 1.0 if u[i_peak] >= 0 else -1.0  # measure the oscillation in the dominant direction
    maxima = find_peaks(sign * u, min_prominence * span)
    minima = find_peaks(-sign * u, min_prominence * span)
    t_max, u_max = _refine(t, sign * u, maxima)
    _, u_min = _refine(t, sign * u, minima)
    if _starts_at_rest(u):  # a step response from rest: the start is the first trough
        minima, u_min = np.r_[0, minima], np.r_[sign * u[0], u_min]
    amplitudes = _cycle_amplitudes(maxima, u_max, minima, u_min)
    frequency = 1.0 / float(np.mean(np.diff(t_max))) if len(maxima) >= 2 else nan
    cycles = max(len(amplitudes) - 1, 0)
    decrement = float(np.log(abs(amplitudes[0] / amplitudes[-1])) / cycles) if cycles else nan
    fit = (float(-np.polyfit(np.arange(len(amplitudes)), np.log(amplitudes), 1)[0])
           if cycles else nan)
    return Response(float(abs(u[i_peak])), float(t[i_peak]), frequency, decrement, fit, cycles)


def find_peaks(x: np.ndarray, prominence: float) -> np.ndarray:
    """Indices of the local maxima of x whose topographic prominence is >= `prominence`:
    `scipy.signal.find_peaks(x, prominence=prominence)[0]` (D170). A maximum is a run of
    equal samples [l, r] inside the record (0 < l, r < n - 1) with x[l-1] < x[l] and
    x[r+1] < x[r], placed at (l + r) // 2; its prominence is x[p] minus the higher of the
    lowest samples between p and the nearest sample higher than x[p] (or NaN, or the record's
    end) on each side."""
    x = np.asarray(x, dtype=float)
    n = len(x)
    if n < 3:
        return np.zeros(0, dtype=np.intp)
    start = np.flatnonzero(np.r_[True, x[1:] != x[:-1]])  # runs of equal samples
    end = np.r_[start[1:] - 1, n - 1]
    inside = (start > 0) & (end < n - 1)
    start, end = start[inside], end[inside]
    peak = (x[start - 1] < x[start]) & (x[end + 1] < x[end])
    peaks = (start[peak] + end[peak]) // 2
    keep = np.zeros(len(peaks), dtype=bool)
    for i, p in enumerate(peaks):
        higher = ~(x <= x[p])  # samples that end the search (NaN included, as SciPy's loop)
        left = np.flatnonzero(higher[:p])
        right = np.flatnonzero(higher[p + 1:])
        lo = left[-1] + 1 if len(left) else 0
        hi = p + 1 + right[0] if len(right) else n
        base = max(x[lo:p + 1].min(), x[p:hi].min())
        keep[i] = x[p] - base >= prominence
    return peaks[keep]


def _refine(t: np.ndarray, u: np.ndarray, idx: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Time and value of each extremum from the parabola through its three samples."""
    idx = idx[(idx > 0) & (idx < len(u) - 1)]
    if len(idx) == 0:
        return np.zeros(0), np.zeros(0)
    um, u0, up = u[idx - 1], u[idx], u[idx + 1]
    tm, t0, tp = t[idx - 1], t[idx], t[idx + 1]
    curvature = um - 2 * u0 + up
    shift = np.where(curvature != 0, 0.5 * (um - up) / np.where(curvature != 0, curvature, 1), 0)
    shift = np.clip(shift, -1, 1)  # offset in samples
    dt = np.where(shift >= 0, tp - t0, t0 - tm)
    return t0 + shift * dt, u0 - 0.25 * (um - up) * shift


def _starts_at_rest(u: np.ndarray) -> bool:
    slopes = np.abs(np.diff(u))
    return len(slopes) > 2 and slopes[0] < 0.05 * slopes.max()


def _cycle_amplitudes(maxima, u_max, minima, u_min) -> np.ndarray:
    """A_i = (u(max_i) - u(preceding min))/2 for each maximum that has a preceding minimum."""
    amplitudes = []
    for m, value in zip(maxima, u_max):
        before = np.flatnonzero(minima < m)
        if len(before):
            amplitudes.append(0.5 * (value - u_min[before[-1]]))
    return np.array([a for a in amplitudes if a > 0])
