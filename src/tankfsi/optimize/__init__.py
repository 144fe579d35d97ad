"""Baffle design optimisation (`tankfsi optimize`): the spec (`spec`), designs and their mass
(`design`), the grid + local refinement search on the sweep machinery (`search`) and the
outputs (`output`). Method and spec format: docs/optimize.md.

    OUT/sweep.json        the spec this folder belongs to (a rerun resumes)
    OUT/cases/<key>/      one folder per evaluated design (as `tankfsi sweep`)
    OUT/designs.csv       every evaluated design: round, origin, variables, mass, status,
                          objective, constraint violations, case key
    OUT/best_case.toml    the best feasible design as a complete case file
    OUT/optimize.json     objective, constraints, best design, counts
    OUT/optimize.png      the designs in (top height, D_B) and the convergence
"""

from __future__ import annotations

import json
from pathlib import Path

from ..sweeps import claim_sweep_folder, dask_client
from .output import write_outputs
from .search import OptimizeError, Problem, optimize
from .spec import OptimizeSpec, read_optimize_spec


def run_optimization(spec_file: Path, out_dir: Path, on_done=None, log=lambda text: None,
                     scheduler: str | None = None, workers: int | None = None,
                     processes: bool = True) -> dict:
    """Read the spec, run (or resume) the search in OUT on one Dask client (`scheduler`, or a
    local cluster of `workers`), write the outputs; returns the summary dict."""
    import os

    spec, base = read_optimize_spec(spec_file)
    identity = json.dumps({"optimize": spec.model_dump(mode="json"), "base": str(base)},
                          indent=1, sort_keys=True)
    claim_sweep_folder(out_dir, identity)
    with dask_client(scheduler, workers, os.cpu_count() or 1, processes) as client:
        problem = Problem(spec, base, out_dir / "cases", {"client": client})
        best = optimize(problem, on_done, log)
    return write_outputs(problem, best, out_dir)


__all__ = ["OptimizeError", "OptimizeSpec", "Problem", "optimize", "read_optimize_spec",
           "run_optimization"]
