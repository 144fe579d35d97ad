"""Timing of one ALE mesh-motion step (tankfsi.ale) on the paper's fuel meshes.

    python benchmarks/bench_ale.py [--repeats N]

Cases: a step without smoothing ((S1) + volume correction + quality monitor), a smoothing step
with the direct smoother (default) and with the paper's Gauss-Seidel iteration (to Eq. (39)).
The mesh is first distorted by a short prescribed sloshing motion so that smoothing has work to
do. Prints the machine, the command and the median / minimum times in ms.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from ale_fields import numerics, paper_mesh, sloshing_velocity  # noqa: E402

from tankfsi.ale import ALEMotion  # noqa: E402

R, H_F, G = 0.2, 0.9, 10 * 9.80665


def timed(call, repeats):
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        call()
        times.append(time.perf_counter() - start)
    return 1e3 * np.median(times), 1e3 * np.min(times)


def distorted(mesh, name):
    """Positions after 100 Lagrangian steps of sloshing, and the v* of the next step."""
    ale = ALEMotion(mesh, numerics(name, smoothing="never"), wall_slip=True)
    x, dt = mesh.points.copy(), 2e-4
    for n in range(100):
        x = ale.step(x, sloshing_velocity(x, n * dt, (0.02, 0.01), R, H_F, G), dt).points
    return x, sloshing_velocity(x, 100 * dt, (0.02, 0.01), R, H_F, G)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=200)
    args = parser.parse_args()
    print(f"machine: {platform.node()} {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cores, Python {platform.python_version()}, numpy {np.__version__}")
    print(f"command: {' '.join([Path(sys.executable).name] + sys.argv)}")
    print(f"{'mesh':<12} {'cells':>6} {'case':<28} {'median ms':>10} {'min ms':>8} {'iter':>5}")
    for name in ("no_baffle", "one_baffle", "two_baffles"):
        mesh = paper_mesh(name)
        x, v = distorted(mesh, name)
        cases = {
            "step, no smoothing": ALEMotion(mesh, numerics(name, smoothing="never"),
                                            wall_slip=True),
            "step + smoothing (direct)": ALEMotion(mesh, numerics(name, smoothing="every_step"),
                                                   wall_slip=True),
            "step + smoothing (G-S)": ALEMotion(mesh, numerics(name, smoothing="every_step"),
                                                wall_slip=True, smoother="gauss-seidel"),
        }
        for label, ale in cases.items():
            update = ale.step(x, v, 1e-6)  # compile / warm up
            repeats = args.repeats if ale.mode == "never" else max(10, args.repeats // 10)
            median, best = timed(lambda: ale.step(x, v, 1e-6), repeats)
            print(f"{name:<12} {len(mesh.cells):>6} {label:<28} {median:>10.3f} {best:>8.3f} "
                  f"{update.iterations:>5}")


if __name__ == "__main__":
    main()
