"""The paper's Section 4 study as one sweep: Table II (0-5 uniformly spaced baffles, D_B/D = 0.5)
and the one-baffle grid of Figures 14-16 (H_B/H x D_B/D), run through `tankfsi.sweeps`.

The base case is the Table I tank (every `Case` default is a Table I value) with the numerics of
`cases/paper/*.toml` (adaptive time step, max_dt 1e-4 s, 60 ms). `--quick` coarsens the mesh and
shortens the end time. The no-baffle case is shared by Table II (n = 0) and the reference line of
Figures 14-16, so the full study is 6 + 18 = 24 coupled runs.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import tomli_w

from ..case import Case, case_from_dict, read_raw, set_fields
from ..runfolder import write_text_atomic
from ..sweeps import (SweepCase, SweepSpec, claim_sweep_folder, evaluate_cases, expand,
                      read_record)
from .published import Published

BASE_OVERRIDES = {  # what cases/paper/*.toml set beyond the Case defaults
    "title": "Paper Section 4 study",
    "numerics.time_step": "adaptive",
    "numerics.max_dt": 1e-4,
    "baffles.hole_diameter": 0.2,
    "baffles.thickness": 0.003,
}
CASE_LIST = "study_cases.json"
SECTION_41_COUNTS = (0, 1, 2)  # the cases of Figures 7-13: their runs draw plots/ (D81)
QUICK_OVERRIDES = {"numerics.element_size": 0.025, "numerics.edge_grading": 0.5,
                   "numerics.end_time": 0.04}


@dataclass(frozen=True)
class StudyCase:
    """One run of the study: which part of the paper it belongs to and its overrides."""

    group: str  # "table_II" or "parametric"
    baffle_count: int
    hole_ratio: float | None  # D_B/D (None: no baffle)
    height_over_H: float | None  # H_B/H of the single baffle (None: uniform spacing)
    overrides: dict

    @property
    def label(self) -> str:
        if self.baffle_count == 0:
            return "no baffle"
        if self.height_over_H is None:
            return f"{self.baffle_count} baffle{'s' * (self.baffle_count > 1)} (uniform)"
        return f"H_B/H = {self.height_over_H:g}, D_B/D = {self.hole_ratio:g}"


@dataclass(frozen=True)
class StudyGrid:
    """Which runs: Table II baffle numbers, and the one-baffle H_B/H x D_B/D grid."""

    baffle_numbers: tuple[int, ...]
    heights_over_H: tuple[float, ...]
    hole_ratios: tuple[float, ...]

    @classmethod
    def paper(cls, published: Published) -> "StudyGrid":
        return cls(tuple(published.table_II_baffle_numbers), tuple(published.heights_over_H),
                   tuple(published.hole_ratios))

    @classmethod
    def reduced(cls) -> "StudyGrid":
        """7 runs for CI: the Section 4.1 cases and a 2 x 2 one-baffle grid."""
        return cls((0, 1, 2), (0.3, 0.7), (0.25, 0.5))

    @classmethod
    def of_cases(cls, cases: list["StudyCase"]) -> "StudyGrid":
        def values(attr, group):
            return tuple(sorted({getattr(c, attr) for c in cases if c.group == group}))

        return cls(values("baffle_count", "table_II"), values("height_over_H", "parametric"),
                   values("hole_ratio", "parametric"))


def study_cases(grid: StudyGrid, tank: Case) -> list[StudyCase]:
    """Table II columns, then the Figures 14-16 grid (no duplicate runs)."""
    diameter, height = tank.tank.diameter, tank.tank.height
    table = [StudyCase("table_II", n, 0.5 if n else None, None,
                       {"baffles.count": n, "baffles.hole_diameter": 0.5 * diameter}
                       | ({"output.plots": True} if n in SECTION_41_COUNTS else {}))
             for n in grid.baffle_numbers]
    one_baffle = [StudyCase("parametric", 1, ratio, h,
                            {"baffles.count": 1, "baffles.heights": [round(h * height, 12)],
                             "baffles.hole_diameter": round(ratio * diameter, 12)})
                  for ratio in grid.hole_ratios for h in grid.heights_over_H]
    return table + one_baffle


@dataclass
class StudyRun:
    """The study's cases, their sweep cases and records, and where they live."""

    cases: list[StudyCase]
    sweep_cases: list[SweepCase]
    records: list[dict]
    cases_dir: Path
    base: Case
    quick: bool
    timing: dict

    @property
    def grid(self) -> StudyGrid:
        return StudyGrid.of_cases(self.cases)

    def folder(self, case: StudyCase) -> Path:
        return self.cases_dir / self.sweep_cases[self.cases.index(case)].key

    def record(self, case: StudyCase) -> dict:
        return self.records[self.cases.index(case)]

    def find(self, group: str, count: int, ratio=None, height=None) -> StudyCase | None:
        for case in self.cases:
            if (case.group, case.baffle_count) == (group, count) and (
                    ratio is None or abs(case.hole_ratio - ratio) < 1e-9) and (
                    height is None or abs(case.height_over_H - height) < 1e-9):
                return case
        return None


def study_spec(out_dir: Path, quick: bool) -> tuple[SweepSpec, Path, Case]:
    """Write the base case into OUT and return the sweep spec over it."""
    base_raw = set_fields({}, BASE_OVERRIDES | (QUICK_OVERRIDES if quick else {}))
    base = case_from_dict(base_raw, "paper study base case")
    base_file = out_dir / "paper_base_case.toml"
    base_file.parent.mkdir(parents=True, exist_ok=True)
    base_file.write_text("# The paper's Table I tank, the numerics of cases/paper (SI units).\n"
                         + tomli_w.dumps(base_raw))
    return SweepSpec(base=base_file.name, analysis="run"), base_file, base


def run_study(out_dir: Path, grid: StudyGrid, quick: bool = False, on_done=None,
              retry_failed: bool = False, **cluster) -> StudyRun:
    """Run (or resume) the study's sweep in OUT/runs; timing is appended to OUT/timing.json and
    the case list with its folder keys kept in OUT/runs/study_cases.json."""
    runs = out_dir / "runs"
    spec, base_file, base = study_spec(out_dir, quick)
    cases = study_cases(grid, base)
    spec = spec.model_copy(update={"cases": [c.overrides for c in cases]})
    identity = json.dumps({"paper_study": True, "quick": quick,
                           "spec": spec.model_dump(mode="json")}, indent=1, sort_keys=True)
    claim_sweep_folder(runs, identity)
    sweep_cases = expand(spec, base_file)
    before = sum((runs / "cases" / c.key / "record.json").exists() for c in sweep_cases)
    started = time.perf_counter()
    records = evaluate_cases(spec, sweep_cases, runs / "cases", on_done, retry_failed,
                             **cluster)
    timing = _append_timing(out_dir / "timing.json", time.perf_counter() - started,
                            len(sweep_cases) - before, len(sweep_cases))
    _write_case_list(runs / CASE_LIST, cases, sweep_cases, quick)
    return StudyRun(cases, sweep_cases, records, runs / "cases", base, quick, timing)


def load_study(out_dir: Path) -> StudyRun:
    """A finished study read back without running anything (`tankfsi paper --report-only`): the
    cases and folder keys as they were run, even if the case schema has changed since."""
    listed = json.loads((out_dir / "runs" / CASE_LIST).read_text())
    cases = [StudyCase(**item["case"]) for item in listed["cases"]]
    sweep_cases = [SweepCase(item["key"], item["case"]["overrides"], None)
                   for item in listed["cases"]]
    cases_dir = out_dir / "runs" / "cases"
    records = [read_record(cases_dir, c) for c in sweep_cases]
    base = case_from_dict(read_raw(out_dir / "paper_base_case.toml"), "paper study base case")
    timing = _append_timing(out_dir / "timing.json", 0.0, 0, len(cases))
    return StudyRun(cases, sweep_cases, records, cases_dir, base, listed["quick"], timing)


def _write_case_list(path: Path, cases: list[StudyCase], sweep_cases: list[SweepCase],
                     quick: bool) -> None:
    write_text_atomic(path, json.dumps({"quick": quick, "cases": [
        {"key": s.key, "case": asdict(c)} for c, s in zip(cases, sweep_cases)]}, indent=1))


def _append_timing(path: Path, wall: float, ran: int, total: int) -> dict:
    """Every invocation's wall time and how many cases it ran (a resumed study adds up)."""
    history = json.loads(path.read_text()) if path.exists() else []
    history.append({"wall_time_s": wall, "cases_run": ran, "cases_total": total,
                    "finished_utc": time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime()),
                    "cores": os.cpu_count(), "load_average_15min": os.getloadavg()[2]})
    write_text_atomic(path, json.dumps(history, indent=1))
    working = [h for h in history if h["cases_run"]]
    return {"invocations": history, "wall_time_s": sum(h["wall_time_s"] for h in working),
            "invocations_that_ran": len(working)}
