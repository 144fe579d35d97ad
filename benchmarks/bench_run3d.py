"""Cost of the 3D coupled run (issue 11): the no-baffle paper case in 3D
(`cases/3d/paper_no_baffle.toml`) at the paper resolution and at about 2x and 4x its cells.

    python benchmarks/bench_run3d.py [--steps 20] [--scales 1 2 4] [--coupled auto]
        [--pressure auto] [--ordering auto] [--json OUT.json]

For each scale s the element sizes of the paper preset (D113) are divided by s^(1/3) (about s
times the hexahedra and s^(2/3) times the shells). Each size runs in its own process (so that
its peak memory is its own): build (meshes, operators, initial state), then `--steps` coupled
steps of the semi-implicit scheme from rest, with the time per step split into the phases of
Figure 3: fuel prediction (v*, ALE mesh, operators), the coupled pressure-structure Newton,
the structure commit, the velocity correction. Reports the cost exponent k (per-step time ~
N^k, N = fuel nodes) between consecutive sizes and the 60 ms projection (600 steps at the
1e-4 s cap). Prints a table and, as its last line, one JSON object with every number, the
machine and the load average (the machine may be shared: compare runs made together).
"""

from __future__ import annotations

import argparse
import json
import math
import resource
import subprocess
import sys
import time
from pathlib import Path

from machine_info import machine

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "cases/3d/paper_no_baffle.toml"
PAPER = {"element_size": 0.0375, "structure_element_size": 0.1}  # the D113 preset
PHASES = ("predict", "coupled", "commit", "correct")  # "factor": the part of "coupled" in LUs


def overrides(scale: float, coupled: str, pressure: str, ordering: str = "auto") -> list[str]:
    f = scale ** (1.0 / 3.0)
    return ["numerics.resolution='element_size'", "numerics.edge_grading=0.75",
            f"numerics.element_size={PAPER['element_size'] / f}",
            f"numerics.structure_element_size={PAPER['structure_element_size'] / f}",
            f"numerics.coupled_solver='{coupled}'", f"numerics.pressure_solver='{pressure}'",
            f"numerics.lu_ordering='{ordering}'",
            "output.snapshot_interval=0.0"]


def _timed(times: dict, key: str, function):
    def wrapper(*args, **kwargs):
        start = time.perf_counter()
        out = function(*args, **kwargs)
        times[key] += time.perf_counter() - start
        return out
    return wrapper


def one_size(scale: float, steps: int, coupled: str, pressure: str, ordering: str) -> dict:
    from threadpoolctl import threadpool_limits

    from tankfsi.case import load_case
    from tankfsi.model import build_model
    from tankfsi.timeloop import advance, next_time_step

    threadpool_limits(limits=1, user_api="blas")  # as the run's time loop (D186)

    case = load_case(CASE, overrides(scale, coupled, pressure, ordering))
    start = time.perf_counter()
    model = build_model(case)
    build = time.perf_counter() - start
    times = dict.fromkeys(PHASES + ("factor",), 0.0)
    model.fuel.predict = _timed(times, "predict", model.fuel.predict)
    model.scheme.solve = _timed(times, "coupled", model.scheme.solve)
    model.partner.commit = _timed(times, "commit", model.partner.commit)
    model.fuel.correct = _timed(times, "correct", model.fuel.correct)
    model.scheme._factor = _timed(times, "factor", model.scheme._factor)
    advance(model, next_time_step(model, 1.0))  # warm-up: numba, first factorization
    times.update(dict.fromkeys(PHASES + ("factor",), 0.0))
    factorizations = model.scheme.factorizations
    iterations, start, cpu = 0, time.perf_counter(), time.process_time()
    for _ in range(steps):
        iterations += advance(model, next_time_step(model, 1.0)).iterations
    wall, cpu = time.perf_counter() - start, time.process_time() - cpu
    return {"scale": scale, "fuel_nodes": len(model.fuel_mesh.points),
            "hexahedra": len(model.fuel_mesh.cells), "shells": len(model.shell_mesh.elements),
            "structure_equations": int(model.structure.dofs.n_equations),
            "build_s": build, "steps": steps, "step_ms": 1e3 * wall / steps,
            "step_cpu_ms": 1e3 * cpu / steps,
            "phase_ms": {k: 1e3 * v / steps for k, v in times.items()},
            "newton_per_step": iterations / steps,
            "factorizations": model.scheme.factorizations - factorizations,
            "projected_60ms_s": build + 600 * wall / steps,
            "peak_memory_MiB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--scales", type=float, nargs="+", default=[1.0, 2.0, 4.0])
    parser.add_argument("--coupled", default="auto")
    parser.add_argument("--pressure", default="auto")
    parser.add_argument("--ordering", default="auto")
    parser.add_argument("--json", type=Path)
    parser.add_argument("--one", type=float, help=argparse.SUPPRESS)  # child process
    args = parser.parse_args()
    if args.one is not None:
        print(json.dumps(one_size(args.one, args.steps, args.coupled, args.pressure,
                                  args.ordering)))
        return
    rows = []
    for scale in args.scales:
        out = subprocess.run([sys.executable, __file__, "--one", str(scale), "--steps",
                              str(args.steps), "--coupled", args.coupled, "--pressure",
                              args.pressure, "--ordering", args.ordering],
                             capture_output=True, text=True)
        if out.returncode:
            sys.exit(f"x{scale:g} failed:\n{out.stderr[-2000:]}")
        rows.append(json.loads(out.stdout.strip().splitlines()[-1]))
        r = rows[-1]
        print(f"x{scale:g}: {r['hexahedra']} hexahedra, {r['shells']} shells, "
              f"{r['fuel_nodes']} fuel nodes, {r['structure_equations']} structure equations; "
              f"build {r['build_s']:.1f} s, {r['step_ms']:.0f} ms/step "
              f"({r['step_cpu_ms']:.0f} ms CPU; "
              + ", ".join(f"{k} {v:.0f}" for k, v in r["phase_ms"].items())
              + f"), {r['newton_per_step']:.1f} Newton/step, {r['factorizations']} factorizations, "
              f"60 ms ~ "
              f"{r['projected_60ms_s']:.0f} s, peak {r['peak_memory_MiB']:.0f} MiB", flush=True)
    def exponent(key):
        return [math.log(b[key] / a[key]) / math.log(b["fuel_nodes"] / a["fuel_nodes"])
                for a, b in zip(rows, rows[1:])]

    exponents, cpu_exponents = exponent("step_ms"), exponent("step_cpu_ms")
    print("cost exponent k (step time ~ N^k): " + ", ".join(f"{k:.2f}" for k in exponents)
          + "; of the CPU time: " + ", ".join(f"{k:.2f}" for k in cpu_exponents))
    result = {"benchmark": "bench_run3d", "case": "cases/3d/paper_no_baffle.toml",
              "coupled_solver": args.coupled, "pressure_solver": args.pressure,
              "lu_ordering": args.ordering,
              "sizes": rows, "exponents": exponents, "cpu_exponents": cpu_exponents,
              "machine": machine()}
    if args.json:
        args.json.write_text(json.dumps(result, indent=2))
    print(json.dumps(result))


if __name__ == "__main__":
    main()
