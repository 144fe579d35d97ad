"""Per-step cost of a coupled run and its phase split (issue 14: the no-baffle paper case,
600 steps, <= 10 s wall warm, goal 5 s), this checkout against a baseline in the same run
(the machine is shared and noisy: compare ratios, not seconds from different days).

    python benchmarks/bench_coupled.py [CASE] [--steps N] [--baseline REF|PATH] [--rounds R]
                                       [--set key=value ...] [--cli]

Each measurement is a fresh subprocess of this interpreter with PYTHONPATH = the checkout's
`src` (the baseline runs its own code with the same packages). It runs the case in-process
(`analyses.run.run_analysis`, figures off) with timers around the phases of
`timeloop.advance`:

- ALE remeshing (`ale.step`) and the rest of the fuel prediction (operators on the new mesh);
- the coupled pressure + structure solve (`scheme.solve`), and inside it the factorizations
  of the block Jacobian (`coupling.linear.coupled_factorization`) and their solves;
- the fuel velocity update (`fuel.correct`);
- the rest of the loop (time step, records), and the Newton iterations and factorizations per
  step (history.csv's `newton_iterations`, the scheme's count), the factorizations by cause
  (`SemiImplicit.refresh_log`: no LU yet, at the start of a step or in it, by which rule) and
  the process's CPU time (less sensitive to the other jobs on the machine than the wall time).

--steps N ends the run at N * numerics.max_dt (the paper cases take max_dt steps). --baseline
REF is a git ref extracted with `git archive` into a temporary folder (e.g. HEAD~1), or PATH a
checkout (e.g. a git worktree of the previous commit). The first run of each checkout is
untimed (it fills the numba cache); the rounds alternate A B A B so that a change of load hits
both. --cli also times `tankfsi run CASE` as a user runs it (warm, figures as the case says),
once per round and checkout. Prints medians, ratios this / baseline, the machine, the load
before and after, and the largest difference of the two checkouts' history.csv columns relative
to each column's largest magnitude (results must agree within the Newton tolerance).
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from machine_info import extract, load, machine_line as machine

ROOT = Path(__file__).resolve().parents[1]

PHASES = r"""
import json, sys, time
from collections import Counter, defaultdict
from pathlib import Path
import tankfsi.analyses.run as runmod
import tankfsi.coupling.schemes as schemes
from tankfsi.case import load_case
from tankfsi.runfolder import RunFolder

clock, count = defaultdict(float), defaultdict(int)

def timed(name, func):
    def wrapper(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return func(*args, **kwargs)
        finally:
            clock[name] += time.perf_counter() - t0
            count[name] += 1
    return wrapper

class TimedSolver:
    def __init__(self, solver):
        self.solver = solver
    def solve(self, rhs):
        return timed("linear solves", self.solver.solve)(rhs)

factor = schemes.coupled_factorization
def factorization(*args, **kwargs):
    return TimedSolver(timed("factorizations", factor)(*args, **kwargs))
schemes.coupled_factorization = factorization

models = []
build = runmod.build_model
def build_model(case):
    model = timed("setup (model, initial state)", build)(case)
    model.ale.step = timed("ALE remeshing", model.ale.step)
    model.fuel.predict = timed("prediction", model.fuel.predict)
    model.scheme.solve = timed("coupled solve", model.scheme.solve)
    model.fuel.correct = timed("velocity update", model.fuel.correct)
    models.append(model)
    return model
runmod.build_model = build_model

case = load_case(sys.argv[1], json.loads(sys.argv[3]))
clock.clear(); count.clear()
folder = RunFolder(Path(sys.argv[2]))
t0 = time.perf_counter()
summary = runmod.run_analysis(case, folder)
total = time.perf_counter() - t0
steps = summary["run"]["steps"]
for key in ("factorizations", "linear solves"):  # the initial state's solve is not a step's
    clock[key] = clock.get(key, 0.0)
log = getattr(models[0].scheme, "refresh_log", None)  # (step, iteration, cause) per refresh
causes = None if log is None else dict(Counter(cause for _, _, cause in log))
print(json.dumps({"total": total, "steps": steps, "cpu": time.process_time(),
                  "iterations": summary["run"]["coupling_iterations"], "clock": dict(clock), "count": dict(count),
                  "scheme_factorizations": getattr(models[0].scheme, "factorizations", None),
                  "causes": causes}))
"""


class Checkout:
    def __init__(self, name: str, root: Path):
        self.name, self.root = name, root
        self.env = os.environ | {"PYTHONPATH": str(root / "src"), "OMP_NUM_THREADS": "1"}
        self.rounds: list[dict] = []
        self.cli_times: list[float] = []

    def phases(self, case: str, out: Path, overrides: list[str]) -> dict:
        shutil.rmtree(out, ignore_errors=True)
        done = subprocess.run([sys.executable, "-c", PHASES, case, str(out),
                               json.dumps(overrides)], cwd=self.root, env=self.env,
                              check=True, capture_output=True, text=True)
        return json.loads(done.stdout.splitlines()[-1])

    def cli(self, case: str, out: Path, overrides: list[str]) -> float:
        shutil.rmtree(out, ignore_errors=True)
        cmd = [sys.executable, "-m", "tankfsi.cli", "run", case, "-o", str(out), "-q"]
        for o in overrides:
            cmd += ["--set", o]
        start = time.perf_counter()
        subprocess.run(cmd, cwd=self.root, env=self.env, check=True, capture_output=True)
        return time.perf_counter() - start


def per_step(result: dict) -> dict[str, float]:
    """ms per step of each phase; prediction without the ALE remeshing; the rest of the loop."""
    c, n = result["clock"], result["steps"]
    out = {"coupled solve": c["coupled solve"],
           "  factorizations": c["factorizations"],
           "  linear solves": c["linear solves"],
           "  rest of the solve": c["coupled solve"] - c["factorizations"] - c["linear solves"],
           "ALE remeshing": c["ALE remeshing"],
           "fuel operators": c["prediction"] - c["ALE remeshing"],
           "velocity update": c["velocity update"]}
    setup = c["setup (model, initial state)"]
    phases = c["coupled solve"] + c["prediction"] + c["velocity update"]
    out["loop rest (dt, records)"] = result["total"] - setup - phases
    out["time loop"] = result["total"] - setup
    return {k: 1e3 * v / n for k, v in out.items()}


def history_difference(a: Path, b: Path) -> tuple[float, str]:
    """max over columns of max |a - b| / max |b| (columns of both files; time-aligned rows)."""
    with open(a) as fa, open(b) as fb:
        ra, rb = list(csv.DictReader(fa)), list(csv.DictReader(fb))
    if len(ra) != len(rb):
        return float("inf"), f"{len(ra)} vs {len(rb)} rows"
    worst, name = 0.0, ""
    for col in ra[0]:
        if col not in rb[0]:
            continue
        try:
            x = [float(r[col]) for r in ra]
            y = [float(r[col]) for r in rb]
        except ValueError:
            continue
        scale = max(abs(v) for v in y)
        if scale == 0.0:
            continue
        d = max(abs(p - q) for p, q in zip(x, y)) / scale
        if d > worst:
            worst, name = d, col
    return worst, name


def report(checkouts: list[Checkout], scratch: Path) -> None:
    keys = list(per_step(checkouts[0].rounds[0]))
    print("ms per step, median (min) over the rounds")
    head = f"{'':26s}" + "".join(f"{c.name:>20s}" for c in checkouts)
    print(head + ("   ratio of medians (of mins)" if len(checkouts) == 2 else ""))
    for key in keys:
        rows = [[per_step(r)[key] for r in c.rounds] for c in checkouts]
        med, low = [statistics.median(r) for r in rows], [min(r) for r in rows]
        line = f"{key:26s}" + "".join(f"{m:11.2f} ({n:6.2f})" for m, n in zip(med, low))
        if len(checkouts) == 2 and med[1] > 0:
            line += f"   {med[0] / med[1]:10.2f} ({low[0] / low[1]:.2f})"
        print(line)
    for c in checkouts:
        r = c.rounds[-1]
        its = r["iterations"] / r["steps"]
        facts = r.get("scheme_factorizations")
        setup = statistics.median(x["clock"]["setup (model, initial state)"] for x in c.rounds)
        print(f"{c.name}: {r['steps']} steps, run {statistics.median(x['total'] for x in c.rounds):.2f} s "
              f"in-process (median; setup {setup:.2f} s), {its:.2f} Newton iterations per step, "
              f"{facts} factorizations of the block Jacobian, "
              f"{r['count'].get('linear solves', 0) / r['steps']:.2f} block solves per step")
        if r.get("causes"):
            print("  factorizations by cause: " + ", ".join(
                f"{k} {v}" for k, v in sorted(r["causes"].items(), key=lambda kv: -kv[1])))
        cpu = statistics.median(x["cpu"] for x in c.rounds if "cpu" in x) if "cpu" in r else None
        if cpu is not None:
            print(f"  process CPU time (median): {cpu:.2f} s")
        if c.cli_times:
            print(f"  tankfsi run (subprocess, warm): median {statistics.median(c.cli_times):.2f} s, "
                  f"min {min(c.cli_times):.2f} s")
    if len(checkouts) == 2:
        diff, col = history_difference(*(scratch / f"{c.name}-run" / "history.csv"
                                          for c in checkouts))
        print(f"history.csv: largest difference relative to the column's largest magnitude "
              f"{diff:.2e} (column {col})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("case", nargs="?", default="cases/paper/no_baffle.toml")
    parser.add_argument("--steps", type=int, help="end the run at N * numerics.max_dt")
    parser.add_argument("--baseline", help="git ref (e.g. HEAD~1) or path of a checkout")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--set", action="append", default=[], dest="overrides")
    parser.add_argument("--cli", action="store_true", help="also time `tankfsi run CASE`")
    args = parser.parse_args()
    case = str(Path(args.case).resolve())
    user = list(args.overrides)  # the --cli runs: figures as the case says
    if args.steps:
        sys.path.insert(0, str(ROOT / "src"))
        from tankfsi.case import load_case
        max_dt = load_case(case, args.overrides).numerics.max_dt
        user.append(f"numerics.end_time={args.steps * max_dt!r}")
    overrides = ["output.plots=false", *user]
    print(f"machine: {machine()}\ncommand: {' '.join(sys.argv)}\nbefore: {load()}")
    with tempfile.TemporaryDirectory(prefix="tankfsi-bench-") as tmp:
        scratch = Path(tmp)
        checkouts = [Checkout("this", ROOT)]
        if args.baseline:
            path = Path(args.baseline)
            root = path.resolve() if path.is_dir() else extract(args.baseline, scratch / "base")
            checkouts.append(Checkout(args.baseline if not path.is_dir() else "baseline", root))
        for c in checkouts:  # the numba cache (the first run compiles) and the imports
            c.phases(case, scratch / f"{c.name}-warm", overrides)
        for _ in range(args.rounds):
            for c in checkouts:
                c.rounds.append(c.phases(case, scratch / f"{c.name}-run", overrides))
                if args.cli:
                    c.cli_times.append(c.cli(case, scratch / f"{c.name}-cli", user))
        print(f"after: {load()}\n")
        report(checkouts, scratch)


if __name__ == "__main__":
    main()
