"""Cost of one axisymmetric fuel time step on a ~5,000-cell mesh, by phase (issue 4: < 5 ms).

The paper's tank (R = 0.2 m, H_F = 0.9 m, one baffle at H_B = 0.45 m) under 10 g, with the (0,1)
sloshing mode as initial state so the ALE mesh moves every step (the pressure matrix changes
every step: the kept-factorization + CG path is measured, not only the fixed-mesh direct
solve). Time step: the paper's Eq. (37). Prints machine, command and ms/step per phase.

    python benchmarks/bench_fuel.py [--steps N] [--element-size H]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import platform
import sys
import time

import numpy as np

from tankfsi.ale import ALEMotion
from tankfsi.case import Case
from tankfsi.fuel import (FuelSolver, RigidTank, TimeStepContext, divergence_time,
                          tank_conditions, time_step, uniform_body_force)
from tankfsi.fuel.initial import perturbed_points
from tankfsi.space import AXISYMMETRIC
from tankfsi.mesh.axisymmetric import fuel_mesh


def build(element_size: float):
    case = Case.model_validate({"baffles": {"count": 1},
                                "initial": {"surface_amplitude": 0.005}})
    geo = case.geometry()
    flat = fuel_mesh(geo, element_size, 0.5)
    mesh = dataclasses.replace(flat, points=perturbed_points(flat, geo, 0.005, 1))
    ctx = TimeStepContext(mesh.min_node_distance(), 0.0,
                          case.load.acceleration, 2, case.fuel, case.numerics)
    solver = FuelSolver(mesh, case.fuel, tank_conditions(mesh), RigidTank(mesh),
                        uniform_body_force(lambda t: AXISYMMETRIC.body_force(case.load, t)),
                        ALEMotion(mesh, case.numerics), divergence_time=divergence_time(ctx))
    return mesh, solver, time_step(ctx)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--element-size", type=float, default=0.0085)
    args = ap.parse_args()
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    mesh, solver, dt = build(args.element_size)
    for _ in range(20):  # JIT warm-up and first factorization
        solver.step(dt)
    solver.timings.clear()
    iterations = refactors = 0
    start = time.perf_counter()
    for _ in range(args.steps):
        report = solver.step(dt)
        iterations += report.pressure.iterations
        refactors += report.pressure.refactored
    total = (time.perf_counter() - start) / args.steps * 1e3
    print(f"machine: {platform.node()} {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cpus, python {platform.python_version()}, numpy {np.__version__}")
    print(f"command: {' '.join([sys.executable] + sys.argv)}")
    print(f"mesh: {len(mesh.cells)} cells, {len(mesh.points)} nodes; dt = {dt:.3g} s (Eq. (37)); "
          f"{args.steps} steps")
    for name, seconds in solver.timings.items():
        print(f"  {name:16s} {seconds / args.steps * 1e3:7.3f} ms/step")
    print(f"  {'total':16s} {total:7.3f} ms/step")
    print(f"pressure: {iterations / args.steps:.2f} CG iterations/step, {refactors} refactorizations")
    ps = solver.pressure_solver
    start = time.perf_counter()
    ps._factorize(ps._A)
    print(f"one refactorization of H (sparse LU, when the mesh has drifted): "
          f"{(time.perf_counter() - start) * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
