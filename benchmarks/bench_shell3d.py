"""Benchmark: the 3D MITC4 shell (issue 10) - assembly, factorization, one Newton iteration,
memory.

    python benchmarks/bench_shell3d.py [n_axial n_circumferential]
    python benchmarks/bench_shell3d.py --baseline REF [--rounds N]

Builds a half cylinder (R = 0.2 m, L = 1 m, t = 2.5 mm, aluminium) of n_axial x
n_circumferential quadrilaterals (default 60 x 30 = 1,800, the paper's shell count), clamped
on all four edges, in a loaded nonlinear state (follower pressure 1 bar inside, self-weight),
and times, best and median of many repeats after the numba warm-up (wall time, and for the
assembly also the CPU time of the assembling thread, which other jobs on a loaded machine do not
add to): the internal force + tangent assembly (the issue's
target: <= 5 ms for 1,800 elements), the symmetric-mode LU (D106), one static Newton iteration
(assembly + load + load stiffness + factor + solve) and one Newmark iteration. Reports the
memory of the structure (its arrays and the process peak) and the machine and its load.

--baseline REF times the assembly of this checkout against git REF (extracted with `git
archive`; the repository is left as it is) in the same run: each measurement is a fresh
subprocess with PYTHONPATH = the checkout's `src`, alternating A B A B over the rounds so that a
change of the machine's load hits both; prints the best and median times, the ratios this /
REF, the load before and after, and whether both checkouts assemble the same f_int and K_T
(relative difference).

After editing a numba kernel, remove the checkout's numba caches (`src/**/__pycache__/*.nbi`,
`*.nbc`): numba checks only the source file of a cached function, so an `assemble_internal`
cached before an edit of `kinematics.py` keeps the old element kernel (D182).

Measured (2-core Intel Xeon VM, quiet: load average 0.7-1.4): f_int + K_T 4.58-4.73 ms best
wall, medians 4.71-4.90 ms, 4.59-4.66 ms thread CPU time, f_int alone 1.85-1.88 ms (three
runs); --baseline against the D181 kernel: ratio 0.92-0.94 (D185), f_int and K_T the same to
8e-14 / 6e-16 (docs/shells.md, D130-D132, D180-D182, D185).
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import statistics
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

import numpy as np

from tankfsi.shells import Newmark, ShellState, solve_static
from tankfsi.shells.quad import geometries
from tankfsi.shells.quad.loads import QuadPressureLoad, QuadShellLoad
from tankfsi.shells.quad.structure import quad_shell_structure
from machine_info import best_cpu_of, best_of, machine_line

TARGET_MS = 5.0




def structure_bytes(s) -> int:
    arrays = [s.reference_coordinates, s.directors, s.element_dofs, s.pattern.indptr,
              s.pattern.indices, s.pattern.element_positions, s.pattern.element_equations,
              s.dofs.equation, *getattr(s, "reference", ()),
              getattr(s, "split_positions", np.zeros(0)),
              getattr(s, "split_equations", np.zeros(0)), *getattr(s, "slots", ())]
    return sum(a.nbytes for a in arrays)


ROOT = Path(__file__).resolve().parents[1]


def loaded_cylinder(n_axial: int = 60, n_circumferential: int = 30):
    """(structure, load, u): the clamped half cylinder in its loaded nonlinear state."""
    mesh = geometries.cylinder_panel(0.2, 1.0, np.pi, n_axial, n_circumferential, 0.0025)
    mesh.parts = {"wall": 1}
    edges = {name: "clamped" for name in ("x0", "x1", "phi0", "phi1")}
    s = quad_shell_structure(mesh, 7.24e10, 0.33, 2780.0, edges)
    pressure = QuadPressureLoad.on_shell_nodes(mesh, {"wall": 1})  # on the inner face
    load = QuadShellLoad(pressure, np.full(len(mesh.points), 1.0e5), (0.0, 0.0, -98.0665))
    return s, load, solve_static(s, load, 4).u


def assembly_only(out: str) -> None:
    """One checkout's assembly timings and its f_int, K_T (the --baseline child process)."""
    s, _, u = loaded_cylinder()
    f, K = s.internal_force_and_tangent(u)
    best, median = best_of(lambda: s.internal_force_and_tangent(u), 100)
    cpu, _ = best_cpu_of(lambda: s.internal_force_and_tangent(u), 100)
    np.savez(out, f=f, data=K.data, best=best, median=median, cpu=cpu)


def extract(ref: str, into: Path) -> Path:
    """REF's tree (`git archive`) in `into`."""
    archive = into.with_suffix(".tar")
    with open(archive, "wb") as f:
        subprocess.run(["git", "-C", str(ROOT), "archive", ref], stdout=f, check=True)
    into.mkdir()
    with tarfile.open(archive) as tar:
        tar.extractall(into, filter="data")
    return into


def compare(ref: str, rounds: int) -> None:
    """This checkout against `ref` in the same run (module docstring)."""
    print(f"machine: {machine_line()}; load average before "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    with tempfile.TemporaryDirectory(prefix="tankfsi-bench-") as tmp:
        checkouts = {"this": ROOT, ref: extract(ref, Path(tmp) / "base")}
        results = {name: [] for name in checkouts}
        for k in range(rounds + 1):  # round 0 warms the numba caches (the first run compiles)
            for name, root in checkouts.items():
                out = Path(tmp) / f"{len(results[name])}-{k}.npz"
                env = dict(os.environ, PYTHONPATH=str(root / "src"))
                subprocess.run([sys.executable, __file__, "--assembly-only", str(out)],
                               env=env, check=True, cwd=root)
                if k:
                    results[name].append(dict(np.load(out)))
    print(f"load average after {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"f_int + K_T assembly, 1,800 elements, {rounds} rounds (best of 100 each), ms:")
    stats = {}
    for name, runs in results.items():
        best = min(float(r["best"]) for r in runs)
        median = statistics.median(float(r["median"]) for r in runs)
        cpu = min(float(r["cpu"]) if "cpu" in r else np.nan for r in runs)
        stats[name] = best, median, cpu
        print(f"  {name:12s} best {best:7.3f}   median of medians {median:7.3f}   "
              f"best thread CPU time {cpu:7.3f}")
    (b0, m0, c0), (b1, m1, c1) = stats.values()
    print(f"  ratio this / {ref}: best {b0 / b1:.3f}, median {m0 / m1:.3f}, CPU time "
          f"{c0 / c1:.3f}; target <= {TARGET_MS} ms: {'met' if b0 <= TARGET_MS else 'NOT met'} "
          "(best wall)")
    a, b = (results[name][0] for name in checkouts)
    df = np.abs(a["f"] - b["f"]).max() / np.abs(b["f"]).max()
    dk = np.abs(a["data"] - b["data"]).max() / np.abs(b["data"]).max()
    print(f"  same f_int and K_T as {ref}: relative max difference {df:.1e} / {dk:.1e}")


def main(n_axial: int = 60, n_circumferential: int = 30) -> None:
    s, load, u = loaded_cylinder(n_axial, n_circumferential)
    mesh = s.mesh
    state = ShellState(0.0, u, np.zeros_like(u), np.zeros_like(u))
    nm = Newmark(s)
    K = s.tangent(u)

    def newton_iteration_static():
        f_int, Kt = s.internal_force_and_tangent(u)
        r = f_int - s.dofs.restrict(load.force(s, u))
        A = Kt - s.pattern.matrix(load.stiffness_data(s, u))
        return s.factorize(A).solve(-r)

    def newton_iteration_newmark():
        r, A, _ = nm.residual_and_tangent(u, state, load, 1e-5)
        return s.factorize(A).solve(-r)

    cpu = {"assemble f_int + K_T": best_cpu_of(lambda: s.internal_force_and_tangent(u), 100),
           "assemble f_int only": best_cpu_of(lambda: s.internal_force(u), 100)}
    rows = [("assemble f_int + K_T", best_of(lambda: s.internal_force_and_tangent(u))),
            ("assemble f_int only", best_of(lambda: s.internal_force(u))),
            ("factor K_T (symmetric-mode LU)", best_of(lambda: s.factorize(K), 20)),
            ("Newton iteration, static", best_of(newton_iteration_static, 20)),
            ("Newton iteration, Newmark", best_of(newton_iteration_newmark, 20))]
    lu = s.factorize(K)
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"{platform.system()} {platform.release()}, Python {platform.python_version()}; "
          f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"structure: {len(mesh.elements)} MITC4 elements, {s.n_dofs} DOFs, "
          f"{s.dofs.n_equations} equations, {K.nnz} non-zeros, LU fill {lu.L.nnz + lu.U.nnz}")
    for name, (best, median) in rows:
        extra = (f"   thread CPU time best {cpu[name][0]:7.3f} ms" if name in cpu else "")
        print(f"  {name:32s} best {best:8.3f} ms   median {median:8.3f} ms{extra}")
    best = rows[0][1][0]
    print(f"  assembly target <= {TARGET_MS} ms for 1,800 elements: "
          f"{'met' if best * 1800 / len(mesh.elements) <= TARGET_MS else 'NOT met'} "
          f"({best * 1800 / len(mesh.elements):.2f} ms per 1,800 elements, best)")
    print(f"memory: structure arrays {structure_bytes(s) / 2**20:.1f} MiB, tangent "
          f"{(K.data.nbytes + K.indices.nbytes + K.indptr.nbytes) / 2**20:.1f} MiB, "
          f"process peak {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**10:.0f} MiB")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("size", nargs="*", type=int, help="n_axial n_circumferential")
    parser.add_argument("--baseline", help="git ref to compare the assembly with")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--assembly-only", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.assembly_only:
        assembly_only(args.assembly_only)
    elif args.baseline:
        compare(args.baseline, args.rounds)
    else:
        main(*args.size)
