"""Damping of the (1,1) sloshing mode by a ring baffle (issue 11), next to Miles' (1958) formula.

    python benchmarks/ring_baffle_sloshing.py [--element-size 0.025] [--edge-grading 0.5]
        [--end 2.0] [--depth 0.1] [--accel 0.05]

The 3D rigid tank (`numerics.structure_model = 'rigid'`, no-slip walls' layers left out: slip
walls), R = 0.2 m, half-filled (h = 0.5 m), 1 g gravity, a small lateral step a along x, with
and without one ring baffle (inner diameter 0.2 m, blocked area fraction alpha = 0.75) at
depth d below the free surface. From the antisymmetric wall elevation (opposite - at the load
azimuth)/2 of each run: the frequency and the logarithmic decrement of its oscillation about
the tilted equilibrium (`tankfsi.metrics.response_metrics`), the damping ratio
zeta = delta / (2 pi), and the baffle's share zeta_baffle = zeta - zeta_no_baffle (the
numerical and viscous damping of the same mesh without the ring). The peak-based decrement
is spoilt by the beat of the (1,2) mode over a few periods, so each record is also fitted, by
least squares (scipy.optimize.least_squares), with the tilted level plus two damped modes,
sum_k A_k exp(-zeta_k w_k t) cos(w_k sqrt(1 - zeta_k^2) t + phi_k), started from the
potential-theory frequencies of the (1,1) and (1,2) modes (xi = 1.8412, 5.3314; the ring's
frequency from the record's spectrum): `zeta_fit` is the (1,1) mode's.

Miles, J. W., "Ring damping of free surface oscillations in a circular tank", J. Appl. Mech.
25 (1958) 274-276, as quoted in Abramson (ed.), NASA SP-106 (1966), Sec. 4.2:

    zeta = 2.83 exp(-4.60 d / R) alpha^(3/2) (eta / R)^(1/2),

eta the wave amplitude at the wall. It rests on a narrow ring in an undisturbed potential
flow (the ring's drag from a plate in oscillating flow, Keulegan & Carpenter), d/R not small
and eta << d; a ring as wide as R/2 (alpha = 0.75) lowers the mode's frequency and is outside
it, which the printed frequency shows. Prints a table and, as its last line, one JSON object
with every number, the machine and the load average.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
from machine_info import machine

R, FILL, HOLE = 0.2, 0.5, 0.2


def run(element_size: float, end: float, depth: float | None, accel: float, out: Path,
        grading: float = 0.5) -> dict:
    from tankfsi.analyses.run import run_analysis
    from tankfsi.case import case_from_dict
    from tankfsi.metrics import response_metrics
    from tankfsi.output.history import read_history
    from tankfsi.runfolder import RunFolder

    baffles = {"count": 0} if depth is None else {"count": 1, "heights": [FILL - depth],
                                                   "hole_diameter": HOLE}
    case = case_from_dict({
        "title": "ring baffle sloshing", "model": "3d", "fuel": {"fill_height": FILL},
        "baffles": baffles,
        "load": {"acceleration": f"{accel} g", "direction": [1.0, 0.0, 0.0], "gravity": True},
        "numerics": {"structure_model": "rigid", "element_size": element_size,
                     "edge_grading": grading, "time_step": "adaptive", "max_dt": 5e-3,
                     "wall_slip": True, "end_time": end},
        "output": {"snapshot_interval": 0.0, "plots": False}})
    started = time.perf_counter()
    run_analysis(case, RunFolder(out))
    h = {k: np.asarray(v) for k, v in read_history(out / "history.csv").items()}
    eta = 0.5 * (h["free_surface_wall_opposite_elevation_m"] - h["free_surface_wall_elevation_m"])
    m = response_metrics(h["time_s"], eta)
    fit = two_mode_fit(h["time_s"], eta)
    return {"depth_m": depth, "frequency_Hz": m.frequency, "log_decrement": m.log_decrement,
            "zeta": m.log_decrement / (2 * math.pi), "cycles": m.cycles, **fit,
            "amplitude_m": 0.5 * float(eta.max() - eta.min()),  # about the tilted surface
            "wall_s": time.perf_counter() - started}


def theory_omega(xi: float) -> float:
    """Linear potential theory, upright cylinder: w^2 = (g xi / R) tanh(xi h / R)."""
    return math.sqrt(9.80665 * xi / R * math.tanh(xi * FILL / R))


def two_mode_fit(t: np.ndarray, eta: np.ndarray) -> dict:
    """Least-squares fit of eta(t) = c + sum_{k=1,2} A_k exp(-z_k w_k t) cos(w_k sqrt(1 - z_k^2)
    t + phi_k) from t = 0.1 s on (the step's start-up left out); the (1,1) frequency started
    at the spectrum's peak, the (1,2) one at potential theory."""
    from scipy.optimize import least_squares

    keep = t >= 0.1
    t, eta = t[keep], eta[keep]
    dt = float(np.median(np.diff(t)))
    grid = np.arange(t[0], t[-1], dt)
    sampled = np.interp(grid, t, eta) - eta.mean()
    spectrum = np.abs(np.fft.rfft(sampled * np.hanning(len(grid)), 8 * len(grid)))
    freqs = np.fft.rfftfreq(8 * len(grid), dt)
    band = (freqs > 0.5 * theory_omega(1.8412) / (2 * np.pi)) & (freqs < 3.0)
    w1 = 2 * np.pi * freqs[band][np.argmax(spectrum[band])]
    w2 = theory_omega(5.3314)
    amplitude = 0.5 * float(eta.max() - eta.min())

    def model(q):
        c, a1, z1, o1, p1, a2, z2, o2, p2 = q
        out = np.full_like(t, c)
        for a, z, o, ph in ((a1, z1, o1, p1), (a2, z2, o2, p2)):
            out += a * np.exp(-z * o * t) * np.cos(o * np.sqrt(max(1 - z * z, 1e-12)) * t + ph)
        return out

    q0 = [float(eta.mean()), amplitude, 0.01, w1, 0.0, 0.1 * amplitude, 0.01, w2, 0.0]
    lower = [-np.inf, 0, -0.2, 0.5 * w1, -np.inf, 0, -0.2, 0.7 * w2, -np.inf]
    upper = [np.inf, np.inf, 0.5, 1.5 * w1, np.inf, np.inf, 0.5, 1.3 * w2, np.inf]
    best = None
    for phase in np.linspace(-np.pi, np.pi, 8, endpoint=False):
        q0[4] = phase
        r = least_squares(lambda q: model(q) - eta, q0, bounds=(lower, upper))
        best = r if best is None or r.cost < best.cost else best
    q = best.x
    rms = float(np.sqrt(np.mean(best.fun**2)))
    return {"zeta_fit": float(q[2]), "frequency_fit_Hz": float(q[3] / (2 * np.pi)),
            "amplitude_fit_m": float(q[1]), "zeta_12_fit": float(q[6]),
            "frequency_12_fit_Hz": float(q[7] / (2 * np.pi)),
            "fit_rms_relative": rms / max(amplitude, 1e-300)}


def miles(depth: float, amplitude: float) -> float:
    alpha = 1.0 - (HOLE / (2 * R)) ** 2
    return 2.83 * math.exp(-4.60 * depth / R) * alpha**1.5 * math.sqrt(amplitude / R)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--element-size", type=float, default=0.025)
    parser.add_argument("--edge-grading", type=float, default=0.5)
    parser.add_argument("--end", type=float, default=2.0)
    parser.add_argument("--depth", type=float, default=0.1)
    parser.add_argument("--accel", type=float, default=0.05, help="lateral step, in g")
    parser.add_argument("--out", type=Path, default=Path("ring_baffle_runs"))
    args = parser.parse_args()
    rows = [run(args.element_size, args.end, d, args.accel, args.out / name, args.edge_grading)
            for d, name in ((None, "no_baffle"), (args.depth, "baffle"))]
    plain, ring = rows
    # the wall amplitude of the oscillation about the tilted surface: the static tilt a R / g
    amplitude = args.accel * R
    result = {"benchmark": "ring_baffle_sloshing", "element_size_m": args.element_size,
              "edge_grading": args.edge_grading,
              "end_s": args.end, "accel_g": args.accel, "no_baffle": plain, "baffle": ring,
              "zeta_baffle": ring["zeta"] - plain["zeta"],
              "zeta_fit_baffle": ring["zeta_fit"] - plain["zeta_fit"],
              "zeta_miles": miles(args.depth, amplitude), "miles_amplitude_m": amplitude,
              "theory_frequency_no_baffle_Hz": math.sqrt(9.80665 * 1.8412 / R * math.tanh(
                  1.8412 * FILL / R)) / (2 * math.pi), "machine": machine()}
    for name, r in (("no baffle", plain), (f"ring at d = {args.depth} m", ring)):
        print(f"{name}: f = {r['frequency_Hz']:.4f} Hz, log decrement {r['log_decrement']:.4f} "
              f"(zeta {r['zeta']:.4f}) over {r['cycles']} cycles; two-mode fit: f11 "
              f"{r['frequency_fit_Hz']:.4f} Hz, zeta11 {r['zeta_fit']:.4f}, f12 "
              f"{r['frequency_12_fit_Hz']:.3f} Hz, zeta12 {r['zeta_12_fit']:.4f}, rms "
              f"{100 * r['fit_rms_relative']:.1f}% of the amplitude; {r['wall_s']:.0f} s wall")
    print(f"baffle's zeta {result['zeta_baffle']:.4f} (fit {result['zeta_fit_baffle']:.4f}); "
          f"Miles (1958) {result['zeta_miles']:.4f} "
          f"at eta = {amplitude:.3g} m")
    json.dump(result, sys.stdout)
    print()


if __name__ == "__main__":
    main()
