"""The paper's Section 4 reproduced as a report (`tankfsi paper`): the study as a sweep
(`study`), the published values (`published`), our numbers in the tables' shapes (`numbers`),
comparisons (`comparison`), the qualitative conclusions checked (`conclusions`), figures
(`figures`) and the Markdown / HTML document (`document`, `build`)."""

from .build import paper_report, rebuild_report, write_report

__all__ = ["paper_report", "rebuild_report", "write_report"]
