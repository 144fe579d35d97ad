"""`tankfsi paper`: run (or resume) the Section 4 study and write the report folder

    OUT/paper_base_case.toml  the base case (Table I tank, numerics of cases/paper)
    OUT/runs/                 the sweep (one folder per case, results.csv)
    OUT/timing.json           wall time of every invocation
    OUT/report/               report.md, report.html, PNG figures, tables/*.md (self-contained)
"""

from __future__ import annotations

import shutil
from pathlib import Path

from ..sweeps import write_results
from . import comparison
from .conclusions import verdicts
from .display import NAMES
from .document import Document, Heading, Paragraph, Table, markdown_table, write_document
from .figures import figure_7, figure_12, figures_14_to_16, run_figures
from .numbers import BOTTOM_METRICS, StudyNumbers, study_numbers
from .published import Published, load_published
from .study import StudyGrid, StudyRun, load_study, run_study

WALL_TIME_LIMIT_S = 15 * 60  # the bound for the full study on the 2-core machine


def paper_report(out_dir: Path, quick: bool = False, reduced: bool = False, on_done=None,
                 retry_failed: bool = False, **cluster) -> Path:
    """Run the study (the paper's grid, or the 7-run reduced one) into OUT and write
    OUT/report; returns the report.md path."""
    published = load_published()
    grid = StudyGrid.reduced() if reduced else StudyGrid.paper(published)
    run = run_study(out_dir, grid, quick, on_done, retry_failed, **cluster)
    return report_from_runs(run, published, out_dir)


def report_from_runs(run: StudyRun, published: Published, out_dir: Path) -> Path:
    write_results(run.sweep_cases, out_dir / "runs")
    grid = run.grid
    numbers = study_numbers(run, list(grid.baffle_numbers), list(grid.heights_over_H),
                            list(grid.hole_ratios))
    return write_report(run, numbers, published, out_dir / "report")


def rebuild_report(out_dir: Path) -> Path:
    """The report of a finished study in OUT, from its runs as they are (nothing is run)."""
    return report_from_runs(load_study(out_dir), load_published(), out_dir)


def write_report(run: StudyRun, numbers: StudyNumbers, published: Published,
                 folder: Path) -> Path:
    if folder.exists():
        shutil.rmtree(folder)
    (folder / "tables").mkdir(parents=True)
    checks = verdicts(numbers, published.statements)
    tables = {"table_II": comparison.table_II_wide(numbers, published),
              "table_II_long": comparison.table_II(numbers, published),
              "table_III": comparison.table_III(numbers, published),
              "parametric": comparison.parametric_table(numbers),
              "conclusions": conclusions_table(checks)}
    for name, table in tables.items():
        (folder / "tables" / f"{name}.md").write_text(markdown_table(table) + "\n")
    doc = Document("tankfsi vs the paper's Section 4 (parametric baffle study)")
    doc.add(*setup_section(run, published))
    doc.add(Heading("Table II: bottom centre vs baffle number"), tables["table_II"])
    doc.add(Heading("Table III: peak response of each baffle"), tables["table_III"])
    doc.add(Heading("Section 4.1: time histories and distributions (0, 1, 2 baffles)"))
    doc.add(*[f for f in (figure_7(run, folder), figure_12(run, folder)) if f is not None])
    extra = run_figures(run, folder)
    doc.add(*(extra or [Paragraph("The runs wrote no distribution or flow-profile figures "
                                  "(Figures 8-11, 13) into their plots/ folders.")]))
    doc.add(Heading("Section 4.2: one baffle, height and hole size (Figures 14-16)"))
    doc.add(*figures_14_to_16(numbers, folder), tables["parametric"])
    doc.add(Heading("The paper's conclusions, checked on our numbers"), tables["conclusions"])
    doc.add(*failures_section(run))
    doc.add(*closing_section(numbers, published, checks))
    md, _ = write_document(doc, folder)
    return md


def setup_section(run: StudyRun, published: Published) -> list:
    n = run.base.numerics
    ok = sum(r["status"] == "ok" for r in run.records)
    timing = run.timing
    wall = timing["wall_time_s"]
    invocations = timing["invocations_that_ran"]
    bound = ("" if run.quick else f" (bound {WALL_TIME_LIMIT_S / 60:.0f} min: "
             f"{'met' if wall <= WALL_TIME_LIMIT_S else 'NOT met'})")
    return [Paragraph(
        f"**Mode:** {'quick (coarse mesh, short record)' if run.quick else 'full'}; "
        f"{len(run.records)} coupled runs ({ok} completed) through `tankfsi.sweeps` with the "
        f"analysis of `tankfsi run`. Base case: the Table I tank, element_size "
        f"{n.element_size} m, edge_grading {n.edge_grading}, end time {n.end_time * 1e3:g} ms, "
        f"time step '{n.time_step}' (max_dt {n.max_dt:g} s), coupling '{n.coupling}', "
        f"structure '{n.structure_model}'."),
        Paragraph(f"**Measured wall time:** {wall:.0f} s ({wall / 60:.1f} min) for the runs, "
                  f"in {invocations} invocation(s) that ran cases{bound}; sum of the per-case "
                  f"wall times {sum(r['wall_time_s'] for r in run.records):.0f} s"
                  f"{_load_note(timing)}."),
        Paragraph(f"**Published values:** `tankfsi/data/paper_tables.json` ({published.source}). "
                  "Differences are (ours - paper) / paper. Displacements are relative to the "
                  "tank (positive downward); stresses are surface von Mises; k = 1 is the "
                  "baffle nearest the free surface.")]


def _load_note(timing: dict) -> str:
    """The machine's load when the runs finished (other jobs sharing the cores slow them)."""
    loads = [h["load_average_15min"] for h in timing["invocations"]
             if h["cases_run"] and "load_average_15min" in h]
    cores = next((h["cores"] for h in timing["invocations"] if "cores" in h), None)
    if not loads:
        return ""
    return f"; {cores} cores, 15-min load average {max(loads):.1f} at the end of the runs"


def conclusions_table(checks) -> Table:
    rows = [[v.statement.source, v.statement.text, f"**{v.word}**", v.evidence] for v in checks]
    return Table(["source", "paper's statement", "in our results", "numbers"], rows)


def failures_section(run: StudyRun) -> list:
    bad = [(c, r) for c, r in zip(run.cases, run.records) if r["status"] != "ok"]
    if not bad:
        return []
    rows = [[c.label, r["status"], _stop_time(r), r.get("error", "")[:300]] for c, r in bad]
    return [Heading("Runs that did not complete"),
            Table(["case", "status", "record up to (ms)", "error"], rows)]


def _stop_time(record: dict) -> str:
    """The end of a stopped run's record (its partial summary, D145), or '-'."""
    end = record.get("partial_summary", {}).get("run", {}).get("end_time_s")
    return f"{1e3 * end:.1f}" if isinstance(end, (int, float)) else "-"


def closing_section(numbers: StudyNumbers, published: Published, checks) -> list:
    diffs = comparison.agreement_summary(numbers, published)
    parts = [f"{NAMES[name]} {comparison.mean_abs(diffs[name]):.0%}" for name in BOTTOM_METRICS]
    held = [v for v in checks if v.holds]
    failed = [v for v in checks if v.holds is False]
    undecided = [v for v in checks if v.holds is None]
    text = (f"Mean absolute difference from Table II: {', '.join(parts)}; Table III (baffles): "
            f"{comparison.mean_abs(diffs['table_III']):.0%}. Of the paper's "
            f"{len(checks)} qualitative statements checked, {len(held)} hold, {len(failed)} do "
            f"not hold and {len(undecided)} cannot be decided from our numbers.")
    items = [Paragraph(text)]
    if failed:
        items.append(Paragraph("Not reproduced: " + "; ".join(
            f"{v.statement.text} ({v.statement.source})" for v in failed) + "."))
    return [Heading("Closing note")] + items


__all__ = ["paper_report", "rebuild_report", "write_report"]
