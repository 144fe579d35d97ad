"""Parameter sweeps: a base case plus a grid (and/or list) of field overrides, each case run
through the same analysis function as the CLI command, on Dask.

Spec file (TOML; paths relative to the spec file; SI units like every case):

    base = "../cases/paper/one_baffle.toml"
    analysis = "run"                      # any name of tankfsi.analyses
    [set]                                 # fixed overrides for every case
    "numerics.end_time" = 0.03
    [grid]                                # cartesian product of these values
    "baffles.heights" = [[0.1], [0.3], [0.5]]
    "baffles.hole_diameter" = [0.1, 0.2, 0.3]
    [[cases]]                             # optional explicit override tables, crossed with the grid
    "fuel.fill_height" = 0.8

Figures: a sweep's report is its results table, so its cases draw no run figures
(`output.plots = false`) unless the base case or an override sets `output.plots` (D81).

Safety: each case runs in `OUT/cases/.partial-<key>` and is renamed to `OUT/cases/<key>` when it
has finished (ok or failed), `key` = hash of the analysis and the resolved case. A rerun skips
finished cases and re-runs only those that never finished, so a killed sweep resumes with no
case lost or run twice. Invalid cases are recorded with their validation error. The results
table (`results.csv`, `results.parquet`) is rebuilt atomically after every finished case.
"""

from __future__ import annotations

import hashlib
import importlib
import itertools
import json
import os
import shutil
import time
import tomllib
import traceback
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field

from .analyses import get_analysis
from .case import CaseError, case_from_dict, read_raw, resolved_toml, set_fields
from .runfolder import MARKER, RunFolder, atomic_path, write_text_atomic

RECORD = "record.json"
PLOTS = "output.plots"
# a run's cost grows as (1 + baffles)^0.7 at a given mesh and step count (D173: fitted to the
# paper study's per-case times, 0-5 baffles; 2-core Xeon VM, quiet)
BAFFLE_COST_EXPONENT = 0.7


class SweepSpec(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    base: Path = Field(description="base case file, relative to the spec file")
    analysis: str = Field("run", description="analysis run for every case")
    options: dict[str, Any] = Field({}, description="keyword options of the analysis (e.g. "
                                    "modes: dry, wet, prestressed, count)")
    set: dict[str, Any] = Field({}, description="overrides applied to every case")
    grid: dict[str, list[Any]] = Field({}, description="cartesian product of field values")
    cases: list[dict[str, Any]] = Field([], description="explicit override tables")


@dataclass(frozen=True)
class SweepCase:
    key: str
    overrides: dict[str, Any]
    case_toml: str | None  # None when the case is invalid
    error: str | None = None


def read_spec(path: Path) -> tuple[SweepSpec, Path]:
    """The spec and the absolute base-case path."""
    path = Path(path)
    try:
        spec = SweepSpec.model_validate(tomllib.loads(path.read_text()))
    except FileNotFoundError:
        raise CaseError([("(file)", str(path), "no such sweep spec")], "sweep spec") from None
    except (tomllib.TOMLDecodeError, ValueError) as err:
        raise CaseError([("(spec)", str(path), str(err).replace("\n", " "))],
                        f"sweep spec {path}") from None
    return spec, (path.parent / spec.base).resolve()


def expand(spec: SweepSpec, base_file: Path) -> list[SweepCase]:
    """All cases of a sweep, validated; invalid ones carry their error."""
    raw = read_raw(base_file)
    output = raw.get("output", {})
    if isinstance(output, dict) and "plots" not in output:  # D81: a results table needs no
        raw = set_fields(raw, {PLOTS: False})  # run figures; the overrides may still ask
    names = list(spec.grid)
    points = [dict(zip(names, values)) for values in itertools.product(*spec.grid.values())]
    combos = [{**spec.set, **g, **c} for g in points for c in (spec.cases or [{}])]
    out = []
    for overrides in combos:
        try:
            case = case_from_dict(set_fields(raw, overrides), "sweep case")
        except CaseError as err:
            out.append(SweepCase(_hash("invalid", json.dumps(overrides, sort_keys=True)),
                                 overrides, None, str(err)))
            continue
        text = resolved_toml(case)
        out.append(SweepCase(_hash(spec.analysis, json.dumps(spec.options, sort_keys=True),
                                   text), overrides, text))
    return out


def _hash(*parts: str) -> str:
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()[:16]


# ----------------------------------------------------------------------------------------------
# Execution (the worker side)


def execute_case(analysis: str, case_toml: str, cases_dir: str, key: str,
                 overrides: dict, options: dict | None = None) -> dict:
    """Run one case into its partial folder, record the outcome, rename to the final folder."""
    final = Path(cases_dir) / key
    partial = Path(cases_dir) / f".partial-{key}"
    if partial.exists():
        shutil.rmtree(partial)
    folder = RunFolder(partial)
    folder.log(f"sweep case {key}: start ({analysis})")
    started = time.perf_counter()
    record = {"key": key, "analysis": analysis, "overrides": overrides,
              "process": os.getpid()}  # one worker process runs many cases (imports, numba)
    try:
        case = case_from_dict(tomllib.loads(case_toml))
        summary = get_analysis(analysis)(case, folder, **(options or {}))
        record.update(status="ok", summary=summary)
    except Exception as err:  # a failed case is a result of the sweep, not its end
        record.update(status="failed", error=f"{type(err).__name__}: {err}",
                      traceback=traceback.format_exc(limit=6))
        partial_summary = stopped_summary(partial)
        if partial_summary:
            record["partial_summary"] = partial_summary
    record["wall_time_s"] = time.perf_counter() - started
    folder.log(f"sweep case {key}: {record['status']} in {record['wall_time_s']:.3f} s")
    write_text_atomic(partial / RECORD, json.dumps(record, indent=1, default=float))
    partial.rename(final)
    return record


# ----------------------------------------------------------------------------------------------
# Driver


def stopped_summary(folder: Path) -> dict | None:
    """The summary.json a run that stopped early wrote up to its stop (status 'diverged'),
    or None (D145)."""
    path = folder / "summary.json"
    if not path.exists():
        return None
    try:
        summary = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError):
        return None
    return summary if summary.get("status") == "diverged" else None


def pending_cases(cases: list[SweepCase], cases_dir: Path, retry_failed: bool) -> list[SweepCase]:
    todo = []
    for case in cases:
        record_file = cases_dir / case.key / RECORD
        if record_file.exists():
            status = json.loads(record_file.read_text())["status"]
            if not (retry_failed and status == "failed"):
                continue
            shutil.rmtree(cases_dir / case.key)
        todo.append(case)
    return todo


def record_invalid(case: SweepCase, cases_dir: Path) -> None:
    folder = cases_dir / case.key
    folder.mkdir(parents=True, exist_ok=True)
    write_text_atomic(folder / RECORD, json.dumps(
        {"key": case.key, "analysis": None, "overrides": case.overrides, "status": "invalid",
         "error": case.error, "wall_time_s": 0.0}, indent=1))


class SweepFolderError(RuntimeError):
    """An output folder that cannot hold this sweep (foreign files, another sweep)."""


def claim_sweep_folder(output: Path, identity: str) -> None:
    """A sweep folder is resumable: reuse it only for the same sweep (`identity` text)."""
    marker = output / "sweep.json"
    if output.exists() and any(output.iterdir()):
        if not marker.exists():
            raise SweepFolderError(f"output folder {output} is not empty and holds no sweep; "
                                   "choose another -o/--output")
        if marker.read_text() != identity:
            raise SweepFolderError(f"output folder {output} holds a different sweep (spec or "
                                   "base case changed); choose another -o/--output")
        return
    output.mkdir(parents=True, exist_ok=True)
    (output / MARKER).write_text("written by tankfsi\n")
    write_text_atomic(marker, identity)


SWEEP_EXTRA = ("distributed", "pandas")  # what pip install 'tankfsi[sweep]' adds (pyproject)


class MissingExtraError(RuntimeError):
    """The optional `sweep` dependencies (Dask distributed, pandas) are not installed."""


def require_sweep_extra(what: str = "tankfsi.sweeps") -> None:
    """Import the `sweep` extra up front: a missing package is one clear error naming the
    install line (D84), not a ModuleNotFoundError traceback from inside a run."""
    for name in SWEEP_EXTRA:
        try:
            importlib.import_module(name)
        except ModuleNotFoundError as err:
            raise MissingExtraError(
                f"{what} uses the optional 'sweep' dependencies (Dask distributed, pandas, "
                f"pyarrow) and {err.name!r} is not installed; install them with: "
                "pip install 'tankfsi[sweep]'"
            ) from None


@contextmanager
def dask_client(scheduler: str | None = None, workers: int | None = None, tasks: int = 1,
                processes: bool = True):
    """A Dask client: on `scheduler` if given, else on a LocalCluster (one single-threaded
    worker per core, at most `tasks` workers, no dashboard, loopback only)."""
    require_sweep_extra()
    from distributed import Client, LocalCluster

    if scheduler:
        client, cluster = Client(scheduler), None
    else:
        import dask

        n = workers or max(1, min(os.cpu_count() or 1, tasks))
        network = {"host": "127.0.0.1"} if processes else {}  # threads: in-process transport
        # worker-saturation 1.0: a worker gets its next case when it finishes one, so the
        # cases start in the longest-first order of `run_cases` (D83)
        with dask.config.set({"distributed.scheduler.worker-saturation": 1.0}):
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=processes,
                                   dashboard_address=None, **network,
                                   # the scheduler's HTTP server on a free loopback port, not
                                   # 8787 (taken by any other Dask user of the machine)
                                   scheduler_kwargs={"dashboard_address": "127.0.0.1:0"})
        client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def run_cases(spec: SweepSpec, todo: list[SweepCase], cases_dir: Path, on_done,
              scheduler: str | None = None, workers: int | None = None,
              processes: bool = True, client=None) -> None:
    """Run the valid pending cases on Dask (`client`, or a cluster made for this call);
    `on_done(record)` after each one."""
    from distributed import as_completed

    runnable = [c for c in todo if c.case_toml is not None]
    if not runnable:
        return
    if client is None:
        with dask_client(scheduler, workers, len(runnable), processes) as own:
            run_cases(spec, runnable, cases_dir, on_done, client=own)
        return
    runnable = sorted(runnable, key=lambda c: -estimated_cost(c.case_toml))  # D83
    futures = [client.submit(execute_case, spec.analysis, c.case_toml, str(cases_dir),
                             c.key, c.overrides, spec.options, key=f"tankfsi-{c.key}",
                             pure=False, priority=len(runnable) - i)
               for i, c in enumerate(runnable)]
    for future in as_completed(futures):
        on_done(future.result())


def estimated_cost(case_toml: str) -> float:
    """Relative cost of a run (D83, D173): fuel quads x time steps x (1 + baffles)^0.7, the
    steps end_time / dt with dt the fixed step or max_dt (the bound of the other rules), the
    quads counted from the graded mesh axes without meshing; the baffle factor is the measured
    cost of a baffle's shell (fitted when D89's rules refreshed the coupled LU about every step
    of a baffled run; with D188 the baffled runs cost less, the order is kept)."""
    from .mesh.grading import fuel_axes

    case = case_from_dict(tomllib.loads(case_toml))
    n = case.numerics
    surface_cell = n.surface_cell_min if case.model == "axisymmetric" else 0.0
    r_segs, z_segs = fuel_axes(case.geometry(), n.element_size, n.edge_grading, surface_cell)
    cells = sum(s.cells for s in r_segs) * sum(s.cells for s in z_segs)
    dt = n.dt if n.time_step == "fixed" and n.dt else n.max_dt
    return cells * n.end_time / dt * (1 + case.baffles.count) ** BAFFLE_COST_EXPONENT


def evaluate_cases(spec: SweepSpec, cases: list[SweepCase], cases_dir: Path, on_done=None,
                   retry_failed: bool = False, **cluster) -> list[dict]:
    """Records of all `cases` (in order): finished ones are read back, invalid ones recorded,
    the rest run on Dask (`cluster`: scheduler, workers, processes, client)."""
    todo = cases_to_run(cases, cases_dir, retry_failed)
    run_cases(spec, todo, cases_dir, on_done or (lambda record: None), **cluster)
    return [read_record(cases_dir, case) for case in cases]


def cases_to_run(cases: list[SweepCase], cases_dir: Path, retry_failed: bool = False
                 ) -> list[SweepCase]:
    """Record the invalid cases, and return the valid pending ones, each distinct case once."""
    cases_dir.mkdir(parents=True, exist_ok=True)
    for case in cases:
        if case.case_toml is None and not (cases_dir / case.key).exists():
            record_invalid(case, cases_dir)
    todo = [c for c in pending_cases(cases, cases_dir, retry_failed) if c.case_toml]
    return list({c.key: c for c in todo}.values())  # equal cases run once


def read_record(cases_dir: Path, case: SweepCase) -> dict:
    return json.loads((cases_dir / case.key / RECORD).read_text())


def results_table(cases: list[SweepCase], cases_dir: Path):
    """One row per case: key, status, error, the overrides, every summary metric (flattened)."""
    import pandas as pd

    rows = []
    for case in cases:
        record_file = cases_dir / case.key / RECORD
        if not record_file.exists():
            rows.append({"key": case.key, "status": "pending",
                         **flatten(case.overrides, "set")})
            continue
        record = json.loads(record_file.read_text())
        row = {"key": case.key, "status": record["status"], "error": record.get("error", ""),
               "wall_time_s": record["wall_time_s"], **flatten(case.overrides, "set")}
        metrics = flatten(record.get("summary", {}), "")
        row.update({f"summary.{k}" if k in row else k: v for k, v in metrics.items()})
        partial = {k: v for k, v in record.get("partial_summary", {}).items()
                   if k in ("bottom_centre", "baffles", "run")}  # up to the stop (D145)
        row.update(flatten(partial, "partial"))
        rows.append(row)
    return pd.DataFrame(rows)


def flatten(data: dict, prefix: str) -> dict:
    out = {}
    for key, value in data.items():
        name = f"{prefix}.{key}" if prefix else key
        if isinstance(value, dict):
            out.update(flatten(value, name))
        elif isinstance(value, (list, tuple)):
            out[name] = json.dumps(value)
        else:
            out[name] = value
    return out


def write_results(cases: list[SweepCase], out_dir: Path) -> Path:
    table = results_table(cases, out_dir / "cases")
    csv_path = out_dir / "results.csv"
    write_text_atomic(csv_path, table.to_csv(index=False))
    try:
        with atomic_path(out_dir / "results.parquet") as tmp:
            table.astype({c: str for c in table.columns if table[c].dtype == object}).to_parquet(
                tmp, index=False)
    except ImportError:  # pyarrow missing: CSV only
        pass
    return csv_path
