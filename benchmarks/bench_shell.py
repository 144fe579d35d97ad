"""Benchmark: assembling and factoring the axisymmetric shell, and one Newton iteration.

    python benchmarks/bench_shell.py [n_elements]

Builds a clamped plate + wall + top meridian of about 1,000 DOFs (default 340 elements), loads
it with the follower hydrostatic-like pressure, and times (best of many repeats, after JIT
warm-up): assembling f_int and K_T, the sparse LU factorisation, and one full Newton iteration
(assembly + load + load stiffness + factor + solve), static and Newmark.
"""

from __future__ import annotations

import os
import platform
import sys

import numpy as np

from tankfsi.mesh.core import ShellMesh
from tankfsi.shells import (Newmark, PressureLoad, ShellLoad, ShellSection, ShellState,
                            ShellStructure, Supports)
from tankfsi.shells.newton import factorize
from tankfsi.shells.static import static_equilibrium
from tankfsi.shells.structure import THETA, U_R, U_Z
from machine_info import best_of


def tank_meridian(n_elements: int) -> ShellMesh:
    """Bottom (r 0 -> R), wall (z 0 -> H), top (r R -> 0): closed tank meridian."""
    R, H = 0.2, 1.0
    nb = n_elements // 6
    nw = n_elements - 2 * nb
    bottom = np.column_stack([np.linspace(0, R, nb + 1), np.zeros(nb + 1)])
    wall = np.column_stack([np.full(nw, R), np.linspace(0, H, nw + 1)[1:]])
    top = np.column_stack([np.linspace(R, 0, nb + 1)[1:], np.full(nb, H)])
    points = np.vstack([bottom, wall, top])
    n = len(points)
    elements = np.column_stack([np.arange(n - 1), np.arange(1, n)])
    part = np.concatenate([np.full(nb, 1), np.full(nw, 2), np.full(nb, 3)])
    supports = {"bottom_edge": np.array([nb]), "top_edge": np.array([nb + nw]),
                "axis": np.array([0, n - 1])}
    return ShellMesh(points, elements, part, np.full(n - 1, 0.0025),
                     {"bottom": 1, "wall": 2, "top": 3}, supports)




def main(n_elements: int = 340) -> None:
    mesh = tank_meridian(n_elements)
    edges = {int(mesh.supports["bottom_edge"][0]): (U_R, U_Z, THETA),
             int(mesh.supports["top_edge"][0]): (U_R, U_Z, THETA)}
    s = ShellStructure(mesh, ShellSection.uniform(0.0025, 7.24e10, 0.33, 2780.0,
                                                  len(mesh.elements)), Supports.of(edges))
    p = 815.0 * 98.0665 * np.clip(0.9 - mesh.points[:, 1], 0, None)
    load = ShellLoad(PressureLoad.on_shell_nodes(mesh, {"bottom": 0, "wall": 0}), p,
                     (0.0, -98.0665))
    u, _ = static_equilibrium(s, load.scaled(0.5), s.zeros())
    nm = Newmark(s)
    state = ShellState(0.0, u, np.zeros_like(u), np.zeros_like(u))
    K = s.tangent(u)

    def newton_iteration_static():
        f_int, Kt = s.internal_force_and_tangent(u)
        r = f_int - s.dofs.restrict(load.force(s, u))
        A = Kt - s.pattern.matrix(load.stiffness_data(s, u))
        return factorize(A).solve(-r)

    def newton_iteration_newmark():
        r, A, _ = nm.residual_and_tangent(u, state, load, 1e-5)
        return factorize(A).solve(-r)

    rows = [("assemble f_int + K_T", best_of(lambda: s.internal_force_and_tangent(u))),
            ("factor K_T (SuperLU)", best_of(lambda: factorize(K))),
            ("assemble + factor", best_of(lambda: factorize(s.tangent(u)))),
            ("Newton iteration, static", best_of(newton_iteration_static)),
            ("Newton iteration, Newmark", best_of(newton_iteration_newmark))]
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"{platform.system()} {platform.release()}, Python {platform.python_version()}")
    print(f"command: {' '.join([sys.executable] + sys.argv)}")
    print(f"structure: {len(mesh.elements)} elements, {s.n_dofs} DOFs, "
          f"{s.dofs.n_equations} equations, {K.nnz} non-zeros")
    for name, (best, median) in rows:
        print(f"  {name:28s} best {best:7.3f} ms   median {median:7.3f} ms")


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:]))
