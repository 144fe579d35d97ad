"""`tankfsi paper`: the study definition, the comparison and conclusion logic on given numbers
(the paper's own Tables II / III satisfy the paper's statements about them), the Markdown / HTML
document, and the command end to end on the reduced quick study (7 coupled runs, 2 workers)."""

import math

import pandas as pd
import pytest
from typer.testing import CliRunner

from tankfsi.case import load_case
from tankfsi.cli import app
from tankfsi.report.comparison import table_II, table_III
from tankfsi.report.conclusions import CHECKS, verdicts
from tankfsi.report.document import Document, Figure, Heading, Paragraph, Table, to_html, \
    to_markdown
from tankfsi.report.numbers import StudyNumbers
from tankfsi.report.published import load_published
from tankfsi.report.study import StudyGrid, study_cases, study_spec

NAN = float("nan")
TABLE_STATEMENTS = ["baffles_lower_bottom", "displacement_min_at_2", "stress_min_at_2",
                    "not_monotonic_in_count", "frequency_below_no_baffle", "frequency_min_at_3",
                    "decrement_increases_with_count", "baffle_below_bottom",
                    "non_top_baffles_decrease", "largest_lowest_then_top"]


def _numbers(published, bottom=None, baffle=None, heights=(), ratios=(), stopped=None):
    return StudyNumbers(list(published.table_II_baffle_numbers),
                        {k: list(v) for k, v in published.table_II.items()},
                        {n: {k: list(v) for k, v in row.items()}
                         for n, row in published.table_III.items()},
                        list(heights), list(ratios), bottom or {}, baffle or {}, 1.0 / 0.9,
                        stopped or {})


def test_published_values_in_si_with_sources():
    p = load_published()
    assert p.table_II["max_displacement_m"][0] == pytest.approx(7.81e-3)
    assert p.table_II["max_effective_stress_Pa"][2] == pytest.approx(129.3e6)
    assert p.table_III[2]["max_edge_displacement_m"] == pytest.approx([1.81e-3, 3.12e-3])
    assert "Table II" in p.table_II_source and "Table III" in p.table_III_source
    assert set(p.statements) == set(CHECKS)  # every statement has its check and vice versa
    assert all(s.source and s.text for s in p.statements.values())


def test_study_is_the_papers_grid_on_the_paper_case(tmp_path, cases_dir):
    p = load_published()
    _, base_file, base = study_spec(tmp_path, quick=False)
    cases = study_cases(StudyGrid.paper(p), base)
    assert len(cases) == 24 and len({str(c.overrides) for c in cases}) == 24
    paper_case = load_case(cases_dir / "paper" / "no_baffle.toml")
    assert base.model_copy(update={"title": ""}) == paper_case.model_copy(update={"title": ""})
    one = [c for c in cases if c.group == "parametric"]
    assert {c.overrides["baffles.heights"][0] for c in one} == {0.1, 0.3, 0.5, 0.7, 0.8, 0.85}
    assert {c.overrides["baffles.hole_diameter"] for c in one} == {0.1, 0.2, 0.3}
    plotted = [c.baffle_count for c in cases if c.overrides.get("output.plots")]
    assert plotted == [0, 1, 2] and not any(c.overrides.get("output.plots") for c in one)
    from tankfsi.case import case_from_dict, read_raw, set_fields

    for c in cases:  # every case passes the consistency rules (H_B = 0.85 m under H_F = 0.9 m)
        case_from_dict(set_fields(read_raw(base_file), c.overrides))
    _, _, quick = study_spec(tmp_path / "q", quick=True)
    assert (quick.numerics.element_size, quick.numerics.end_time) == (0.025, 0.04)


def test_papers_own_tables_satisfy_its_statements():
    p = load_published()
    result = verdicts(_numbers(p), p.statements, TABLE_STATEMENTS)
    assert [v.word for v in result] == ["holds"] * len(TABLE_STATEMENTS), \
        [(v.statement.id, v.evidence) for v in result if not v.holds]
    by_id = {v.statement.id: v for v in result}
    assert "minimum at n = 2" in by_id["displacement_min_at_2"].evidence
    assert "6.65 mm" in by_id["displacement_min_at_2"].evidence


def test_checks_detect_contradictions_and_undefined_values():
    p = load_published()
    numbers = _numbers(p)
    numbers.table_II["max_displacement_m"][1] = 6.0e-3  # minimum now at n = 1
    numbers.table_II["log_decrement"][3] = 0.01  # no longer increasing
    numbers.table_II["response_frequency_Hz"][2] = NAN
    numbers.table_III[3]["max_edge_displacement_m"] = [3.0e-3, 1.0e-3, 1.0e-3]  # top largest
    got = {v.statement.id: v for v in verdicts(numbers, p.statements, TABLE_STATEMENTS)}
    assert got["displacement_min_at_2"].holds is False
    assert "minimum at n = 1" in got["displacement_min_at_2"].evidence
    assert got["decrement_increases_with_count"].holds is False
    assert got["frequency_min_at_3"].holds is None and got["frequency_min_at_3"].word == \
        "undetermined"
    assert got["largest_lowest_then_top"].holds is False
    assert got["stress_min_at_2"].holds is True


def _grid_numbers(p, decrement, displacement):
    heights, ratios = p.heights_over_H, p.hole_ratios
    stress = {r: [v * 2e10 for v in displacement[r]] for r in ratios}  # 7 mm ~ 140 MPa
    bottom = {"max_displacement_m": displacement, "max_effective_stress_Pa": stress,
              "response_frequency_Hz": {0.25: [40.0] * 6, 0.5: [30.0] * 6, 0.75: [35.0] * 6},
              "log_decrement": decrement}
    baffle = {"max_edge_displacement_m": {r: [0.02 - v for v in displacement[r]] for r in ratios},
              "max_effective_stress_Pa": {r: [4e8 - v * 2e10 for v in displacement[r]]
                                          for r in ratios}}
    return _numbers(p, bottom, baffle, heights, ratios)


def test_one_baffle_checks_on_a_grid_shaped_like_the_papers_figures():
    p = load_published()
    shape = [0.05, 0.06, 0.08, 0.10, 0.05, 0.045]  # peak at H_B/H = 0.7, then down
    decrement = {0.25: [v - 0.01 for v in shape], 0.5: shape, 0.75: [v - 0.02 for v in shape]}
    displacement = {0.25: [6.0e-3, 5.9e-3, 5.5e-3, 6.2e-3, 7.0e-3, 7.5e-3],
                    0.5: [6.5e-3, 6.4e-3, 6.3e-3, 6.6e-3, 7.2e-3, 7.6e-3],
                    0.75: [7.0e-3, 7.1e-3, 7.2e-3, 7.5e-3, 7.9e-3, 7.7e-3]}
    got = {v.statement.id: v for v in verdicts(_grid_numbers(p, decrement, displacement),
                                               p.statements)}
    for sid in ("smaller_hole_lower_bottom", "three_quarter_worse", "lowest_at_quarter_half",
                "baffle_contrary_to_bottom", "frequency_order_by_hole", "decrement_peak_at_07",
                "decrement_best_half", "decrement_above_no_baffle"):
        assert got[sid].holds is True, (sid, got[sid].evidence)
    # the best log decrement 0.122 (Table II, 5 baffles: top at 83% of H_F) beats every one-
    # baffle value here: conclusion 3 then does not hold, and the evidence says why
    assert got["best_damping_half_65_75"].holds is False
    assert "5 uniform baffles" in got["best_damping_half_65_75"].evidence
    decrement[0.75][3] = 0.2  # D_B/D = 3/4 at 0.7 now the best single value, still peak at 0.7
    got = {v.statement.id: v for v in verdicts(_grid_numbers(p, decrement, displacement),
                                               p.statements)}
    assert got["decrement_peak_at_07"].holds is True
    assert got["best_damping_half_65_75"].holds is False
    assert "D_B/D = 0.75" in got["best_damping_half_65_75"].evidence


def test_comparison_tables_give_relative_differences():
    p = load_published()
    numbers = _numbers(p)
    numbers.table_II["max_displacement_m"][0] = 7.81e-3 * 1.10
    numbers.table_III[1]["max_effective_stress_Pa"] = [NAN]
    rows = table_II(numbers, p).rows
    assert rows[0][:5] == ["max. displacement (mm)", "0", "8.59", "7.81", "+10%"]
    assert rows[1][-1] == "+0%"
    t3 = table_III(numbers, p).rows
    assert t3[0][:2] == ["1", "1"] and t3[0][5:] == ["n/a", "77.4", "n/a"]
    assert len(t3) == 15


def test_document_renders_markdown_and_html():
    doc = Document("Report")
    doc.add(Heading("Table"), Paragraph("**bold** and `code` & <tag>"),
            Table(["a", "b|c"], [["1", "2"]], "caption"), Figure("f.png", "Figure 1: x"))
    md, page = to_markdown(doc), to_html(doc)
    assert "| a | b\\|c |" in md and "![Figure 1: x](f.png)" in md and md.startswith("# Report")
    assert "<strong>bold</strong>" in page and "<code>code</code>" in page
    assert "&lt;tag&gt;" in page and '<img src="f.png"' in page and "<caption>" in page


def test_paper_quick_reduced_end_to_end(tmp_path):
    out = tmp_path / "paper"
    result = CliRunner().invoke(app, ["paper", "-o", str(out), "--quick", "--reduced",
                                      "--workers", "2", "-q"])
    assert result.exit_code == 0, result.output
    report = out / "report"
    md = (report / "report.md").read_text()
    for text in ("Table II", "Table III", "Figure 7", "Figure 12", "Figure 14", "Figure 16",
                 "Measured wall time", "holds", "Closing note"):
        assert text in md, text
    assert (report / "report.html").read_text().count("<img") >= 5
    for png in ("figure_07_bottom_centre.png", "figure_12_baffles.png",
                "figure_14_bottom_centre.png", "figure_15_baffle.png", "figure_16_damping.png"):
        assert (report / png).stat().st_size > 1000, png
    for name in ("table_II", "table_III", "parametric", "conclusions"):
        assert (report / "tables" / f"{name}.md").exists()
    results = pd.read_csv(out / "runs" / "results.csv")
    assert len(results) == 7 and set(results.status) == {"ok"}
    # only the 0/1/2-baffle runs draw their figures (D81): the report shows those alone
    plotted = [d for d in (out / "runs" / "cases").iterdir() if (d / "plots").is_dir()]
    assert len(plotted) == 3
    assert (report / "run_2_baffles_flow_profiles.png").stat().st_size > 1000
    # Table II, n = 0: our 7.8 mm against the paper's 7.81 mm (coarse mesh: within 10%)
    no_baffle = results[results["set.baffles.count"] == 0]
    assert math.isclose(float(no_baffle["bottom_centre.max_displacement_m"].iloc[0]), 7.81e-3,
                        rel_tol=0.1)
    # a rerun resumes (nothing to run) and --report-only rebuilds from the runs as they are
    again = CliRunner().invoke(app, ["paper", "-o", str(out), "--quick", "--reduced", "-q"])
    assert again.exit_code == 0, again.output
    timing = (out / "timing.json").read_text()
    assert '"cases_run": 7' in timing and '"cases_run": 0' in timing
    rebuilt = CliRunner().invoke(app, ["paper", "-o", str(out), "--report-only", "-q"])
    assert rebuilt.exit_code == 0 and (report / "report.md").read_text().count("Table II") >= 1
    other = CliRunner().invoke(app, ["paper", "-o", str(out), "--reduced", "-q"])
    assert other.exit_code == 2 and "different sweep" in other.output


def test_report_only_needs_a_study(tmp_path):
    result = CliRunner().invoke(app, ["paper", "-o", str(tmp_path), "--report-only"])
    assert result.exit_code == 2 and "no finished paper study" in result.output


def test_a_stopped_run_shows_its_maxima_as_lower_bounds():
    """D145: a one-baffle run that stopped early (its record's partial summary) shows the
    maxima up to the stop as '>=' values with its stop time in the caption; its frequency and
    decrement stay undefined, and the grid the checks use keeps NaN."""
    from tankfsi.report.comparison import parametric_table
    from tankfsi.report.numbers import StoppedRun

    p = load_published()
    metrics = ("max_displacement_m", "max_effective_stress_Pa", "response_frequency_Hz",
               "log_decrement")
    bottom = {m: {0.25: [7e-3 if m == "max_displacement_m" else 1.0, NAN]} for m in metrics}
    baffle = {m: {0.25: [5e-3, NAN]} for m in ("max_edge_displacement_m",
                                               "max_effective_stress_Pa")}
    record = {"status": "failed", "partial_summary": {
        "status": "diverged", "run": {"end_time_s": 0.0381},
        "bottom_centre": {"max_displacement_m": 6.46e-3, "max_effective_stress_Pa": 1.289e8,
                          "response_frequency_Hz": 63.7, "log_decrement": 1.02},
        "baffles": {"1": {"max_edge_displacement_m": 5.03e-3,
                          "max_effective_stress_Pa": 1.326e8}}}}
    early = StoppedRun.of(record)
    assert early.stopped_at_s == 0.0381 and "log_decrement" not in early.bottom
    assert StoppedRun.of({"status": "ok", "partial_summary": record["partial_summary"]}) is None
    numbers = _numbers(p, bottom, baffle, heights=(0.8, 0.85), ratios=(0.25,),
                       stopped={(0.25, 0.85): early})
    table = parametric_table(numbers)
    row = table.rows[1]
    assert row[:2] == ["0.25", "0.85"]
    assert row[2:] == [">= 6.46", ">= 128.9", "n/a", "n/a", ">= 5.03", ">= 132.6"]
    assert table.rows[0][2] == "7.00"
    assert "D_B/D = 0.25, H_B/H = 0.85 at 38.1 ms" in table.caption
    assert math.isnan(numbers.bottom["max_displacement_m"][0.25][1])
