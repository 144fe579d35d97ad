"""Energy balance of the 3D coupled run (issue 11: within 2% of the peak work over 60 ms, as in
the axisymmetric model), against the axisymmetric model on the same swept meridian mesh.

    python benchmarks/energy_3d.py [--element-size 0.025] [--edge-grading 0.5]
        [--end-time 0.06] [--models 3d axisymmetric]

Runs `cases/3d/paper_no_baffle.toml` (the paper's no-baffle tank, 10 g step, nonlinear shells,
semi-implicit coupling) with `numerics.resolution = 'element_size'` at the given element size
and edge grading, and after every step the balance of `tankfsi.energy`: the work W_g of the
frame acceleration on the fuel and the shells against K_F + K_S + U_S + D (fuel and shell
kinetic energy, strain energy, viscous dissipation). Prints one line per model and, as its
last line, one JSON object with the largest |stored - work| relative to the peak work, the
peak work, the mesh sizes, the wall and CPU times and the machine (shared: quote the load).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from machine_info import machine
from tankfsi.case import load_case
from tankfsi.energy_balance import balance_error, energy_history
from tankfsi.model import build_model

CASE = Path(__file__).resolve().parents[1] / "cases/3d/paper_no_baffle.toml"


def balance(model_name: str, element_size: float, grading: float, end_time: float) -> dict:
    case = load_case(CASE, [f"model='{model_name}'", "numerics.resolution='element_size'",
                            f"numerics.element_size={element_size}",
                            f"numerics.edge_grading={grading}",
                            f"numerics.end_time={end_time}", "output.snapshot_interval=0.0"])
    wall, cpu = time.perf_counter(), time.process_time()
    model = build_model(case)
    history = energy_history(model)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    peak, gap = balance_error(history)
    return {"model": model_name, "fuel_cells": len(model.fuel_mesh.cells),
            "shells": len(model.shell_mesh.elements),
            "steps": len(history["t"]) - 1, "peak_work_J": peak, "max_gap": gap,
            "final_gap": float((history["stored"] - history["work"])[-1] / peak),
            "dissipation": float(history["dissipation"][-1] / peak),
            "wall_s": wall, "cpu_s": cpu}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--element-size", type=float, default=0.025)
    parser.add_argument("--edge-grading", type=float, default=0.5)
    parser.add_argument("--end-time", type=float, default=0.06)
    parser.add_argument("--models", nargs="+", default=["3d", "axisymmetric"])
    args = parser.parse_args()
    rows = []
    for name in args.models:
        rows.append(balance(name, args.element_size, args.edge_grading, args.end_time))
        r = rows[-1]
        print(f"{name}: {r['fuel_cells']} fuel cells, {r['shells']} shells, {r['steps']} steps; "
              f"peak work {r['peak_work_J']:.3f} J, max |stored - work| {100 * r['max_gap']:.2f}% "
              f"of it (at the end {100 * r['final_gap']:+.2f}%), viscous {r['dissipation']:.1e}; "
              f"{r['wall_s']:.0f} s wall, {r['cpu_s']:.0f} s CPU", flush=True)
    print(json.dumps({"benchmark": "energy_3d", "case": "cases/3d/paper_no_baffle.toml",
                      "element_size_m": args.element_size, "edge_grading": args.edge_grading,
                      "end_time_s": args.end_time, "runs": rows, "machine": machine()}))


if __name__ == "__main__":
    main()
