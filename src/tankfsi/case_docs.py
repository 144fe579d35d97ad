"""Generate docs/case-files.md from the case schema, so the reference never drifts from the code.

    python -m tankfsi.case_docs > docs/case-files.md     (a test checks the file is current)
"""

from __future__ import annotations

import json
import typing

from pydantic import BaseModel

from .case import Case

SOURCES = {
    "tank.diameter": "Table I", "tank.height": "Table I", "tank.wall_thickness": "Table I",
    "tank.bottom_thickness": "Table I", "tank.top_thickness": "Table I",
    "tank.edge_support": "Sec. 4, Fig. 6(a)",
    "structure.density": "Table I", "structure.youngs_modulus": "Table I",
    "structure.poisson_ratio": "Table I", "structure.yield_strength": "Table I (typo, D1)",
    "structure.rayleigh_mass": "Eq. (1) c; Sec. 4 (no damping)",
    "structure.rayleigh_stiffness": "Sec. 4 (no damping)",
    "fuel.density": "Table I", "fuel.bulk_modulus": "Table I (unit typo, D7)",
    "fuel.viscosity": "Table I (D6)", "fuel.fill_height": "Table I",
    "baffles.count": "Sec. 4.2, Table II", "baffles.hole_diameter": "Sec. 4.1 (D_B/D = 0.5)",
    "baffles.thickness": "Table I", "baffles.spacing": "Sec. 4.1 (D3)",
    "load.acceleration": "Sec. 4 (10 g)", "load.profile": "Sec. 4 (step)",
    "load.gravity": "D2", "numerics.end_time": "Sec. 4 (60 ms)",
    "numerics.time_step": "Eqs. (37)-(38)", "numerics.peak_flow_velocity": "Sec. 4 (10 m/s)",
    "numerics.eps_T": "Eq. (38), Sec. 4", "numerics.eps_S": "Eq. (39), Sec. 4",
    "numerics.smoothing": "Sec. 3.3", "numerics.smoothing_event": "D166",
    "numerics.smoothing_courant_limit": "D36", "numerics.coupling": "Fig. 3 / issue 5",
    "numerics.structure_model": "Eq. (16) / issue 3",
}

INTRO = """# Case files

A case file (TOML) fully defines a run. **Units are SI everywhere**: m, kg, s, Pa, N; the only
exception is that an acceleration may be written as a multiple of standard gravity, `"10 g"`
(g = 9.80665 m/s^2). Unknown keys are rejected; every field has a default (the paper's Table I
data), so a file only needs what differs. `tankfsi check CASE` prints the resolved case, and
every run saves it as `case.resolved.toml`. Any field can be overridden on the command line
with its dotted key: `--set fuel.fill_height=0.8 --set baffles.count=3` (values are TOML).

Baffles are given either by `baffles.count` (+ optional `baffles.heights`, else the uniform
spacing rule H_B,j = j H_F/(n+1) of decision D3) with a common `hole_diameter` and
`thickness`, or by an explicit list:

```toml
[[baffles.items]]
height = 0.63          # m above the tank bottom
hole_diameter = 0.2    # m
thickness = 0.003      # m
```

Baffle k = 1 is the one nearest the free surface (Table III numbering).

The tank ends are the paper's flat plates unless `tank.bottom` / `tank.top` name a head
(D122): `bottom = "hemispherical"`, or a table such as

```toml
[tank.bottom]
shape = "torispherical"
crown_radius = 0.4     # R_c, m (default D)
knuckle_radius = 0.04  # r_k, m (default 0.1 D)
```

Heights (`tank.height`, `fuel.fill_height`, baffle heights) are measured from the lowest point
of the bottom; the free surface and the baffles must lie in the cylindrical part.
Checks made before any work: fill height below the tank height (the top head's junction); every baffle inside the fuel
and clear of the bottom, the free surface and the other baffles by more than its thickness plus
one element; 0 < D_B < D; positive thicknesses and moduli; -1 < nu < 0.5; end time > 0; load
along the axis for an axisymmetric model; and so on (`src/tankfsi/consistency.py`).

This page is generated from the schema (`python -m tankfsi.case_docs`).
"""


def _type_name(annotation) -> str:
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if origin is typing.Literal:
        return " \\| ".join(f"`{a!r}`" for a in args).replace("'", '"')
    if origin in (typing.Union, getattr(__import__("types"), "UnionType", None)):
        return " or ".join(_type_name(a) for a in args if a is not type(None)) + " (optional)"
    if origin is typing.Annotated:
        return _type_name(args[0])
    if origin in (list, tuple):
        return f"{origin.__name__}"
    return getattr(annotation, "__name__", str(annotation))


def _default(info) -> str:
    if info.is_required():
        return "required"
    value = info.default
    if isinstance(value, BaseModel) or value is None:
        return "-" if value is None else ""
    return f"`{json.dumps(value)}`"


def _section(name: str, model: type[BaseModel]) -> list[str]:
    lines = [f"## `[{name}]`" if name else "## top level", ""]
    if model.__doc__ and name:
        lines += [" ".join(model.__doc__.split()), ""]
    lines += ["| field | type | default | meaning (unit) | source |", "|---|---|---|---|---|"]
    for key, info in model.model_fields.items():
        ann = info.annotation
        if isinstance(ann, type) and issubclass(ann, BaseModel):
            if name:  # a nested table (tank.bottom): its own section follows
                lines.append(f"| `{key}` | table | flat | {info.description or ''}; see "
                             f"`[{name}.{key}]` | |")
            continue
        dotted = f"{name}.{key}" if name else key
        lines.append(f"| `{key}` | {_type_name(ann)} | {_default(info)} | "
                     f"{info.description or ''} | {SOURCES.get(dotted, '')} |")
    return lines + [""]


def render_case_reference() -> str:
    out = [INTRO]
    out += _section("", Case)
    for key, info in Case.model_fields.items():
        ann = info.annotation
        if isinstance(ann, type) and issubclass(ann, BaseModel):
            out += _section(key, ann)
            for sub_key, sub in ann.model_fields.items():
                if isinstance(sub.annotation, type) and issubclass(sub.annotation, BaseModel):
                    out += _section(f"{key}.{sub_key}", sub.annotation)
                    continue
                inner = [a for a in typing.get_args(sub.annotation) if a is not type(None)]
                for a in inner:
                    for b in (typing.get_args(a) or (a,)):
                        if isinstance(b, type) and issubclass(b, BaseModel):
                            out += _section(f"{key}.{sub_key}[]", b)
    return "\n".join(out).rstrip() + "\n"


if __name__ == "__main__":
    print(render_case_reference(), end="")
