"""Display units of the report (SI inside, mm / MPa / Hz on paper) and number formatting."""

from __future__ import annotations

import math

# metric-name suffix -> (unit, scale from SI, format)
UNITS = {
    "displacement_m": ("mm", 1e3, "{:.2f}"),
    "stress_Pa": ("MPa", 1e-6, "{:.1f}"),
    "frequency_Hz": ("Hz", 1.0, "{:.1f}"),
    "log_decrement": ("-", 1.0, "{:.3f}"),
}
NAMES = {
    "max_displacement_m": "max. displacement",
    "max_edge_displacement_m": "peak edge displacement",
    "max_effective_stress_Pa": "max. effective stress",
    "response_frequency_Hz": "response frequency",
    "log_decrement": "log. decrement",
}


def unit_of(metric: str) -> tuple[str, float, str]:
    for suffix, spec in UNITS.items():
        if metric.endswith(suffix):
            return spec
    return "", 1.0, "{:.4g}"


def shown(metric: str, value: float) -> str:
    """`value` (SI) in display units, 'n/a' if undefined."""
    if value is None or not math.isfinite(value):
        return "n/a"
    _, scale, fmt = unit_of(metric)
    return fmt.format(value * scale)


def with_unit(metric: str, value: float) -> str:
    unit = unit_of(metric)[0]
    text = shown(metric, value)
    return text if text == "n/a" or unit == "-" else f"{text} {unit}"


def label(metric: str) -> str:
    unit = unit_of(metric)[0]
    return f"{NAMES.get(metric, metric)} ({unit})"


def relative_difference(ours: float, paper: float) -> float:
    """(ours - paper) / paper; NaN if either is undefined."""
    if not (math.isfinite(ours) and math.isfinite(paper)) or paper == 0:
        return float("nan")
    return (ours - paper) / paper


def percent(value: float) -> str:
    return "n/a" if not math.isfinite(value) else f"{100 * value:+.0f}%"
