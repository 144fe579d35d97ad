"""docs/case-files.md is generated from the schema and must be current."""

from pathlib import Path

from tankfsi.case_docs import render_case_reference


def test_case_reference_is_current():
    doc = Path(__file__).resolve().parents[1] / "docs" / "case-files.md"
    assert doc.read_text() == render_case_reference(), (
        "docs/case-files.md is stale: run `python -m tankfsi.case_docs > docs/case-files.md`")
