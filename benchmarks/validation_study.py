"""Validation study of the coupled analysis (issue 5, docs/validation.md).

Runs, with the semi-implicit scheme, to 60 ms (`RUNS`):
- the three paper cases (cases/paper/*.toml) at their shipped resolution;
- a mesh study of the no-baffle case: element_size 0.02 / 0.01 / 0.005 m, same edge_grading
  (plus the finest mesh with max_dt 5e-5 s and with edge_grading 0.5: the graded 0.005 m mesh
  folds at the contact line, docs/validation.md);
- a time-step study of the no-baffle case: max_dt 2e-4 / 1e-4 / 5e-5 s;
- the one-baffle case at h = 0.02 / 0.005 m and at max_dt 5e-5 s (is its damping numerical?);
and prints the machine, the bottom-centre and baffle results next to the paper's Tables II/III,
observed orders of convergence (with first-cycle values, comparable for runs stopped early),
wall and CPU times with the load average. Every run writes a normal run folder (history,
summary, plots) under --out. Printed too: the hand estimates quoted in docs/validation.md
(linear plate, wet frequency, Stokes-layer damping); with --stress the bottom-centre and baffle
stress by definition (surface, mid-surface, through-thickness Gauss points); with --energy the
energy balance of the three paper cases (tankfsi.energy).

    OMP_NUM_THREADS=1 python benchmarks/validation_study.py [--out DIR]
        [--only NAME ...] [--reuse] [--stress] [--energy] [--end-time T]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from tankfsi.case import load_case
from tankfsi.runfolder import RunFolder
from tankfsi.analyses.run import run_analysis
from tankfsi.timeloop import RunDiverged

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "cases" / "paper"

# Table II (bottom centre): max displacement mm, max effective stress MPa, frequency Hz, log dec.
TABLE_II = {"no_baffle": (7.81, 151.2, 45.9, 0.024), "one_baffle": (7.21, 137.5, 38.5, 0.067),
            "two_baffles": (6.65, 129.3, 33.9, 0.071)}
# Table III (baffle k from the free surface): peak edge displacement mm (max effective stress MPa).
TABLE_III = {"one_baffle": {"1": (4.37, 77.4)},
             "two_baffles": {"1": (1.81, 31.4), "2": (3.12, 53.5)}}

RUNS = {  # name -> (case file, overrides)
    "no_baffle": ("no_baffle", []),
    "one_baffle": ("one_baffle", []),
    "two_baffles": ("two_baffles", []),
    "h0.02": ("no_baffle", ["numerics.element_size=0.02"]),
    "h0.005": ("no_baffle", ["numerics.element_size=0.005"]),
    "dt2e-4": ("no_baffle", ["numerics.max_dt=2e-4"]),
    "dt5e-5": ("no_baffle", ["numerics.max_dt=5e-5"]),
    # attempts to take the finest mesh past the contact-line fold at t ~ 33 ms
    "h0.005-dt5e-5": ("no_baffle", ["numerics.element_size=0.005", "numerics.max_dt=5e-5"]),
    "h0.005-g0.5": ("no_baffle", ["numerics.element_size=0.005", "numerics.edge_grading=0.5"]),
    # is the baffled cases' damping mesh dependent (numerical)?
    "one-h0.02": ("one_baffle", ["numerics.element_size=0.02"]),
    "one-h0.005": ("one_baffle", ["numerics.element_size=0.005"]),
    "one-dt5e-5": ("one_baffle", ["numerics.max_dt=5e-5"]),  # ... or time-step dependent?
}
FIRST_CYCLE = 0.025  # s: the first response cycle (period ~ 22 ms), before any early stop
MESH_STUDY = ["h0.02", "no_baffle", "h0.005"]  # h = 0.02, 0.01, 0.005
BAFFLE_MESH_STUDY = ["one-h0.02", "one_baffle", "one-h0.005"]
DT_STUDY = ["dt2e-4", "no_baffle", "dt5e-5"]  # max_dt = 2e-4, 1e-4, 5e-5


def machine() -> str:
    try:
        commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                                capture_output=True, text=True).stdout.strip()
        dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--",
                                "src"], capture_output=True, text=True).stdout.strip()
        commit += f" ({len(dirty.splitlines())} modified files under src/)" if dirty else ""
    except OSError:
        commit = "?"
    import numba
    import scipy

    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (f"machine: {cpu}, {os.cpu_count()} cores; Python {platform.python_version()}, "
            f"numpy {np.__version__}, scipy {scipy.__version__}, numba {numba.__version__}; "
            f"OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', 'unset')}; git {commit}; "
            f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}\n"
            f"command: {' '.join([sys.executable] + sys.argv)}")


def run(name: str, out: Path, end_time: float | None) -> dict:
    stem, overrides = RUNS[name]
    if end_time is not None:
        overrides = overrides + [f"numerics.end_time={end_time}"]
    case = load_case(PAPER / f"{stem}.toml", overrides)
    folder = RunFolder(out / name, overwrite=True)
    start, cpu, load = time.perf_counter(), time.process_time(), os.getloadavg()[0]
    try:
        summary = run_analysis(case, folder)
    except RunDiverged:  # reported as such; the folder keeps everything written so far
        summary = json.loads((out / name / "summary.json").read_text())
    summary["study"] = {"wall_s": time.perf_counter() - start,
                        "cpu_s": time.process_time() - cpu,
                        "load": (load + os.getloadavg()[0]) / 2, "case": stem,
                        "overrides": overrides, "element_size": case.numerics.element_size,
                        "max_dt": case.numerics.max_dt}
    summary["study"]["first_cycle"] = first_cycle(out / name)
    (out / f"{name}.json").write_text(json.dumps(summary, indent=1, default=float))
    return summary


def first_cycle(folder: Path) -> dict:
    """Bottom-centre maxima over t <= FIRST_CYCLE (comparable also for runs stopped early)."""
    from tankfsi.output.history import read_history

    h = read_history(folder / "history.csv")
    t = np.asarray(h["time_s"])
    keep = t <= FIRST_CYCLE + 1e-12

    def peak(column):
        return float(np.max(np.asarray(h[column])[keep]))

    return {"max_displacement_m": peak("bottom_centre_displacement_m"),
            "max_effective_stress_Pa": peak("bottom_centre_effective_stress_Pa"),
            "end_time_s": float(t[-1])}


def bottom_row(name: str, s: dict) -> str:
    b, r, st = s["bottom_centre"], s["run"], s["study"]
    c = st["first_cycle"]
    return (f"{name:13s} {r['end_time_s'] * 1e3:5.1f} {st['element_size']:6.3f} "
            f"{st['max_dt']:8.1e} {r['steps']:6d} {st['wall_s']:7.1f} {st['cpu_s']:7.1f} "
            f"{st['load']:4.1f} {b['max_displacement_m'] * 1e3:8.3f} "
            f"{b['max_effective_stress_Pa'] * 1e-6:8.1f} "
            f"{b['max_effective_stress_plate_integration_point_Pa'] * 1e-6:8.1f} "
            f"{b['response_frequency_Hz']:7.2f} {b['log_decrement']:9.4f} "
            f"{b['log_decrement_fit']:9.4f} {b['cycles']:3d} {c['max_displacement_m'] * 1e3:7.3f} "
            f"{c['max_effective_stress_Pa'] * 1e-6:7.1f}")


BOTTOM_HEADER = ("run            T(ms)  h (m)   max_dt  steps  wall(s)  cpu(s) load  w (mm) "
                 "sig_s(MPa) sig_ip   f(Hz)   log dec   (fit)   N  w1(mm) sig1(MPa)")


def observed_order(values: list[float], ratio: float = 2.0) -> tuple[float, float]:
    """Order p = log(|q1 - q2| / |q2 - q3|) / log(ratio) of three values on a sequence refined
    by `ratio`, and the Richardson extrapolation q3 + (q3 - q2)/(ratio^p - 1)."""
    q1, q2, q3 = values
    d12, d23 = q1 - q2, q2 - q3
    if d23 == 0 or d12 == 0 or d12 * d23 < 0:
        return float("nan"), float("nan")
    p = math.log(abs(d12 / d23)) / math.log(ratio)
    return p, q3 + (q3 - q2) / (ratio**p - 1)


def study_rows(names: list[str], results: dict) -> list[str]:
    if not all(n in results for n in names):
        return []
    keys = [("w (mm)", lambda b: b["max_displacement_m"] * 1e3),
            ("w1 (mm)", lambda b: b["first_cycle"]["max_displacement_m"] * 1e3),
            ("sig1 (MPa)", lambda b: b["first_cycle"]["max_effective_stress_Pa"] * 1e-6),
            ("sig_s (MPa)", lambda b: b["max_effective_stress_Pa"] * 1e-6),
            ("sig_ip (MPa)", lambda b: b["max_effective_stress_plate_integration_point_Pa"]
             * 1e-6),
            ("f (Hz)", lambda b: b["response_frequency_Hz"]),
            ("log dec", lambda b: b["log_decrement"])]
    rows = []
    for label, get in keys:
        vals = [get(results[n]["bottom_centre"] | {"first_cycle": results[n]["study"]
                                                    ["first_cycle"]})
                if results[n]["status"] == "completed" or label.startswith(("w1", "sig1"))
                else float("nan") for n in names]  # a stopped run: first-cycle values only
        p, extrapolated = observed_order(vals)
        rows.append(f"  {label:13s} " + "  ".join(f"{v:9.4f}" for v in vals)
                    + f"   order p = {p:5.2f}   extrapolated {extrapolated:9.4f}")
    return rows


def hand_estimates() -> list[str]:
    """Linear clamped plate, nonlinear static deflection, wet frequency, Stokes-layer damping
    (validation-references.md)."""
    rho_f, nu_f, h_f, a, t = 815.0, 8.15e-4 / 815.0, 0.9, 0.2, 0.0025
    E, nu, rho_s, accel = 7.24e10, 0.33, 2780.0, 10 * 9.80665
    q = rho_f * accel * h_f
    D = E * t**3 / (12 * (1 - nu**2))
    w_lin = q * a**4 / (64 * D)
    f_dry = 10.2158 / (2 * math.pi * a**2) * math.sqrt(D / (rho_s * t))
    beta = 2.5121  # H/a = 4.5, validation-references.md
    f_wet = f_dry / math.sqrt(1 + beta * rho_f * a / (rho_s * t))
    Q = q * a**4 / (D * t)
    omega = 2 * math.pi * 45.0
    stokes = math.sqrt(nu_f / omega)
    # plug flow of the column along the wall and the bottom: log dec = pi sqrt(2 nu/w) (H+a/2)/(a H)
    dec_wall = math.pi * math.sqrt(2) * stokes / a
    return [f"  q = rho_F a H_F = {q / 1e3:.2f} kPa, D = {D:.2f} N m, Q = q a^4/(D t) = {Q:.1f}",
            f"  linear clamped plate: static w0 = {w_lin * 1e3:.2f} mm, step response peak "
            f"2 w0 = {2 * w_lin * 1e3:.1f} mm",
            f"  dry fundamental {f_dry:.1f} Hz, wet (beta = {beta}) {f_wet:.1f} Hz",
            f"  Stokes layer sqrt(nu/omega) at 45 Hz = {stokes * 1e6:.1f} um; plug-flow wall "
            f"damping log dec ~ pi sqrt(2) sqrt(nu/omega)/a = {dec_wall:.2e}"]


ENERGY_RUNS = ["no_baffle", "one_baffle", "two_baffles"]


def energy_balance(name: str, end_time: float | None) -> dict:
    """W_g vs K_F + K_S + U_S + D (tankfsi.energy) over the run of a paper case."""
    from tankfsi.energy_balance import balance_error, energy_history
    from tankfsi.model import build_model

    stem, overrides = RUNS[name]
    if end_time is not None:
        overrides = overrides + [f"numerics.end_time={end_time}"]
    h = energy_history(build_model(load_case(PAPER / f"{stem}.toml", overrides)))
    peak, gap = balance_error(h)
    return {"peak_work_J": peak, "final_gap": float((h["stored"] - h["work"])[-1] / peak),
            "max_gap": gap, "dissipation": float(h["dissipation"][-1] / peak),
            "t": float(h["t"][-1])}


GAUSS = 0.5 / math.sqrt(3.0)  # zeta/t of the 2-point Gauss rule through the thickness


def stress_definitions(name: str) -> dict:
    """Max over the first cycle of the effective stress at the bottom-centre element and over
    each baffle's elements, by definition: surface (zeta = -+t/2, as history.csv), mid-surface,
    and the through-thickness Gauss points zeta = -+t/(2 sqrt 3) of a degenerated shell."""
    from tankfsi.shells import shell_stresses
    from tankfsi.shells.stress import surface_stress, von_mises
    from tankfsi.model import build_model
    from tankfsi.timeloop import run_steps

    stem, overrides = RUNS[name]
    case = load_case(PAPER / f"{stem}.toml", overrides + [f"numerics.end_time={FIRST_CYCLE}"])
    model = build_model(case)
    shell = model.shell_mesh
    centre = int(shell.supports["axis"][0])
    parts = {"bottom centre": [e for e in shell.part_elements("bottom")
                               if centre in shell.elements[e]][:1]}
    parts |= {f"baffle {k}": shell.part_elements(f"baffle{k}")
              for k in range(1, len(case.geometry().baffles) + 1)}
    t = model.structure.section.thickness
    best = {part: {"surface": 0.0, "mid": 0.0, "gauss": 0.0} for part in parts}

    def update(_info):
        S = shell_stresses(model.structure, model.partner.state.u).resultants
        for label, zetas in (("surface", (0.5, -0.5)), ("mid", (0.0,)),
                             ("gauss", (GAUSS, -GAUSS))):
            vm = np.max([von_mises(surface_stress(S[:, 0], S[:, 2], t, z),
                                   surface_stress(S[:, 3], S[:, 4], t, z)) for z in zetas],
                        axis=0)
            for part, elements in parts.items():
                best[part][label] = max(best[part][label], float(vm[elements].max()))

    run_steps(model, case.numerics.end_time, [], update)
    return best


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("validation-study"),
                        help="folder of the run folders (default: ./validation-study)")
    parser.add_argument("--only", nargs="*", choices=list(RUNS), default=list(RUNS))
    parser.add_argument("--end-time", type=float, default=None, help="override (quick check)")
    parser.add_argument("--reuse", action="store_true", help="read finished runs' JSON")
    parser.add_argument("--stress", action="store_true",
                        help="also the stress by definition (surface, mid, Gauss points)")
    parser.add_argument("--energy", action="store_true",
                        help="also the energy balance of the three paper cases")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    print(machine(), flush=True)
    results = {}
    for name in args.only:
        cached = args.out / f"{name}.json"
        if args.reuse and cached.exists():
            results[name] = json.loads(cached.read_text())
        else:
            results[name] = run(name, args.out, args.end_time)
        st = results[name]["study"]
        print(f"  done {name}: {st['wall_s']:.1f} s wall, {st['cpu_s']:.1f} s CPU, load "
              f"{st['load']:.1f}", flush=True)
    report(results)
    if args.stress:
        print(f"\nMax effective stress over t <= {FIRST_CYCLE * 1e3:.0f} ms at the element "
              "integration points (MPa): surface (zeta = -+t/2), mid-surface, through-thickness"
              " Gauss points (zeta = -+t/(2 sqrt 3)):")
        for name in TABLE_II:
            for part, v in stress_definitions(name).items():
                print(f"  {name:12s} {part:14s} surface {v['surface'] * 1e-6:6.1f}  mid "
                      f"{v['mid'] * 1e-6:6.1f}  Gauss {v['gauss'] * 1e-6:6.1f}", flush=True)
    if args.energy:
        print("\nEnergy balance (W_g = K_F + K_S + U_S + D; gaps relative to the peak work):")
        for name in ENERGY_RUNS:
            e = energy_balance(name, args.end_time)
            print(f"  {name:12s} T = {e['t'] * 1e3:4.0f} ms  peak work {e['peak_work_J']:6.2f} J"
                  f"  stored - work at T {e['final_gap']:+.3%}  max |gap| {e['max_gap']:.3%}"
                  f"  viscous dissipation D {e['dissipation']:.2e}", flush=True)


def report(results: dict) -> None:
    print("\nBottom centre (semi-implicit), every run:")
    print(BOTTOM_HEADER)
    for name, s in results.items():
        print(bottom_row(name, s))
    print("\nPaper cases vs Table II (ours / paper):")
    for name, (w, sig, f, dec) in TABLE_II.items():
        if name not in results:
            continue
        b = results[name]["bottom_centre"]
        print(f"  {name:12s} w {b['max_displacement_m'] * 1e3:6.2f} / {w:5.2f} mm   "
              f"sigma {b['max_effective_stress_Pa'] * 1e-6:6.1f} (ip "
              f"{b['max_effective_stress_plate_integration_point_Pa'] * 1e-6:6.1f}) / {sig:6.1f}"
              f" MPa   f {b['response_frequency_Hz']:5.1f} / {f:4.1f} Hz   log dec "
              f"{b['log_decrement']:7.4f} / {dec:5.3f}")
    print("\nBaffles vs Table III (k = 1 nearest the free surface; ours / paper):")
    for name, table in TABLE_III.items():
        if name not in results:
            continue
        for k, (w, sig) in table.items():
            bk = results[name]["baffles"][k]
            print(f"  {name:12s} baffle {k}: edge w {bk['max_edge_displacement_m'] * 1e3:5.2f}"
                  f" / {w:4.2f} mm   max sigma {bk['max_effective_stress_Pa'] * 1e-6:6.1f} (ip "
                  f"{bk['max_effective_stress_integration_point_Pa'] * 1e-6:6.1f}, 1/3 width "
                  f"{bk['max_effective_stress_third_width_Pa'] * 1e-6:6.1f}) / {sig:5.1f} MPa"
                  f"   f {bk['response_frequency_Hz']:6.1f} Hz")
    for title, names in (("Mesh study (h = 0.02, 0.01, 0.005 m; max_dt 1e-4 s)", MESH_STUDY),
                         ("Time-step study (max_dt = 2e-4, 1e-4, 5e-5 s; h = 0.01 m)",
                          DT_STUDY),
                         ("One-baffle mesh study (h = 0.02, 0.01, 0.005 m)", BAFFLE_MESH_STUDY)):
        rows = study_rows(names, results)
        if rows:
            print(f"\n{title}: values, observed order, Richardson extrapolation"
                      " (w, sig, f, log dec over the whole run; w1, sig1 first cycle):")
            print("\n".join(rows))
    print("\nHand estimates:")
    print("\n".join(hand_estimates()))


if __name__ == "__main__":
    main()
