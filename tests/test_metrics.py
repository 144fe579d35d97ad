"""Response metrics (Eq. (40)) on synthetic signals with known frequency and damping.

Reference: a damped oscillator with damping ratio zeta and natural frequency w has damped
frequency w_d = w sqrt(1 - zeta^2) and logarithmic decrement delta = 2 pi zeta/sqrt(1 - zeta^2)
(e.g. Clough & Penzien, Dynamics of Structures, Sec. 2-4). Tolerances: frequency 0.5%,
decrement 2% (sampled signals, 2-7 cycles)."""

from pathlib import Path

import numpy as np
import pytest

from tankfsi.metrics import find_peaks, response_metrics


def _step_response(zeta, f, t, u_static=5e-3):
    w = 2 * np.pi * f
    wd = w * np.sqrt(1 - zeta**2)
    return u_static * (1 - np.exp(-zeta * w * t) * (np.cos(wd * t)
                                                    + zeta * w / wd * np.sin(wd * t)))


@pytest.mark.parametrize("zeta, f, dt", [(0.0038, 45.9, 1e-5), (0.011, 38.5, 1e-4),
                                         (0.02, 33.9, 5e-5), (0.05, 120.0, 2e-5)])
def test_step_response(zeta, f, dt):
    t = np.arange(0, 0.06, dt)
    r = response_metrics(t, _step_response(zeta, f, t))
    delta = 2 * np.pi * zeta / np.sqrt(1 - zeta**2)
    assert r.frequency == pytest.approx(f * np.sqrt(1 - zeta**2), rel=5e-3)
    assert r.log_decrement == pytest.approx(delta, rel=2e-2)
    assert r.log_decrement_fit == pytest.approx(delta, rel=2e-2)
    assert r.cycles >= 1
    assert r.peak == pytest.approx(np.abs(_step_response(zeta, f, t)).max())


def test_free_vibration_negative_direction_with_ripple():
    """Downward-dominant free vibration plus a 2% higher-mode ripple at 460 Hz."""
    t = np.arange(0, 0.2, 2e-5)
    zeta, f = 0.01, 40.0
    w = 2 * np.pi * f
    u = -np.exp(-zeta * w * t) * np.sin(w * t) + 0.02 * np.sin(2 * np.pi * 460 * t)
    r = response_metrics(t, u)
    assert r.frequency == pytest.approx(f, rel=5e-3)
    assert r.log_decrement == pytest.approx(2 * np.pi * zeta, rel=5e-2)


def test_undamped_and_degenerate_signals():
    t = np.linspace(0, 0.1, 2001)
    r = response_metrics(t, np.sin(2 * np.pi * 50 * t))
    assert r.frequency == pytest.approx(50, rel=1e-3)
    assert abs(r.log_decrement) < 1e-3
    flat = response_metrics(t, np.zeros_like(t))
    assert flat.peak == 0 and np.isnan(flat.frequency)
    ramp = response_metrics(t, t)  # no oscillation at all
    assert ramp.peak == pytest.approx(0.1) and np.isnan(ramp.log_decrement)


def _peak_signals():
    """Noisy, plateaued (quantized), NaN-holding and short signals, and the shipped paper
    cases' peak-finder inputs (tests/data/paper_histories.npz: history columns of
    cases/paper/*.toml whose peaks the run summary and figures look for)."""
    rng = np.random.default_rng(14)
    t = np.linspace(0, 0.06, 601)
    signals = [rng.normal(size=n) for n in (0, 1, 2, 3, 4, 50, 2000)]
    signals += [np.round(_step_response(0.02, 40.0, t) * 3e3), np.ones(10),
                np.r_[0, 1, 1, 1, 0, 2, 2, 3, 3, 1, 1, 0], np.r_[0, 1, 1], np.r_[1, 1, 0]]
    noisy = _step_response(0.01, 45.0, t) + 1e-5 * rng.normal(size=len(t))
    noisy[[100, 250]] = np.nan
    signals.append(noisy)
    data = np.load(Path(__file__).parent / "data" / "paper_histories.npz")
    signals += [data[k] for k in data.files]
    return signals


def test_find_peaks_equals_scipy():
    """metrics.find_peaks returns the indices of scipy.signal.find_peaks(x, prominence=...)
    on every signal and sign, at the prominences the metrics (5%) and others use (D170)."""
    from scipy.signal import find_peaks as scipy_find_peaks

    count = 0
    for x in _peak_signals():
        span = float(np.nanmax(x) - np.nanmin(x)) if len(x) else 0.0
        for sign in (1.0, -1.0):
            for fraction in (0.0, 0.01, 0.05, 0.3):
                expected, _ = scipy_find_peaks(sign * x, prominence=fraction * span)
                got = find_peaks(sign * x, fraction * span)
                np.testing.assert_array_equal(got, expected)
                count += len(expected)
    assert count > 100  # the signals do have peaks
