"""The published values of the paper's Section 4 (`tankfsi/data/paper_tables.json`), in SI units.

The data file keeps the paper's display units (mm, MPa) next to its source; this module converts
them once so that every comparison is made in SI units.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from importlib import resources

MM, MPA = 1e-3, 1e6


@dataclass(frozen=True)
class Statement:
    id: str
    source: str
    text: str


@dataclass(frozen=True)
class Published:
    source: str
    table_II_source: str
    table_III_source: str
    table_II_baffle_numbers: list[int]
    table_II: dict[str, list[float]]  # summary metric name (SI) -> values by baffle number
    table_III: dict[int, dict[str, list[float]]]  # n -> metric -> value per baffle k = 1..n
    heights_over_H: list[float]
    hole_ratios: list[float]
    statements: dict[str, Statement]


# Table II rows: data-file key, summary metric of tankfsi, scale to SI
TABLE_II_ROWS = {
    "max_displacement_mm": ("max_displacement_m", MM),
    "max_effective_stress_MPa": ("max_effective_stress_Pa", MPA),
    "response_frequency_Hz": ("response_frequency_Hz", 1.0),
    "log_decrement": ("log_decrement", 1.0),
}
TABLE_III_ROWS = {"displacement_mm": ("max_edge_displacement_m", MM),
                  "stress_MPa": ("max_effective_stress_Pa", MPA)}


def load_published() -> Published:
    data = json.loads(resources.files("tankfsi").joinpath("data/paper_tables.json").read_text())
    t2, t3, s42 = data["table_II"], data["table_III"], data["section_4_2"]
    table_II = {metric: [v * scale for v in t2[key]] for key, (metric, scale)
                in TABLE_II_ROWS.items()}
    table_III = {int(n): {metric: [v * scale for v in row[key]]
                          for key, (metric, scale) in TABLE_III_ROWS.items()}
                 for n, row in t3["by_baffle_number"].items()}
    statements = {s["id"]: Statement(**s) for s in data["statements"]["items"]}
    return Published(data["source"], t2["description"], t3["description"],
                     list(t2["baffle_number"]), table_II, table_III,
                     list(s42["baffle_heights_over_H"]), list(s42["hole_ratios"]), statements)
