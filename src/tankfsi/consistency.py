"""Cross-field checks of a case, run before any heavy work.

Each check returns (field, value, message) problems; the message says what would be valid.
"""

from __future__ import annotations

import importlib.util
import math
from typing import TYPE_CHECKING, Any

import numpy as np

from .geometry import baffle_list
from .space import SPACES

if TYPE_CHECKING:  # case.py imports this module to validate its cases
    from .case import Case

Problem = tuple[str, Any, str]

MAX_FUEL_CELLS = 2_000_000


def consistency_problems(case: Case) -> list[Problem]:
    problems: list[Problem] = []
    for check in (_heads, _tank_and_fill, _baffle_definition, _baffle_positions, _load, _numerics,
                  _output, _initial, _model):
        problems += check(case)
    return problems


def _heads(case: Case) -> list[Problem]:
    """Each end's parameters (D122); the two heads must leave a cylinder between them."""
    t, radius = case.tank, 0.5 * case.tank.diameter
    out = []
    for end in ("bottom", "top"):
        spec = getattr(t, end)
        if spec.shape == "torispherical":
            head = t.head(end)
            if not head.crown_radius > radius:
                out.append((f"tank.{end}.crown_radius", head.crown_radius,
                            f"must exceed the tank radius R = {radius:g} m (R_c = R is the "
                            "hemispherical head: use shape = 'hemispherical')"))
            if not head.knuckle_radius < radius:
                out.append((f"tank.{end}.knuckle_radius", head.knuckle_radius,
                            f"must be below the tank radius R = {radius:g} m"))
    if out:
        return out
    depths = t.head("bottom").depth + t.head("top").depth
    if depths >= t.height:
        out.append(("tank.height", t.height,
                    f"the two ends are {depths:g} m deep together and leave no cylinder: "
                    f"needs tank.height > {depths:g} m"))
    return out


def _tank_and_fill(case: Case) -> list[Problem]:
    t, f = case.tank, case.fuel
    out = []
    if _heads(case):
        return out
    top, bottom = t.height - t.head("top").depth, t.head("bottom").depth
    if f.fill_height >= top:
        where = ("tank.height" if top == t.height
                 else "the top head's junction with the wall")
        out.append(("fuel.fill_height", f.fill_height,
                    f"must be below {where} = {top:g} m (the free surface needs ullage in the "
                    f"cylinder); use a value in ({bottom:g}, {top:g})"))
    if bottom > 0 and f.fill_height <= bottom + case.numerics.element_size:
        out.append(("fuel.fill_height", f.fill_height,
                    f"the free surface must lie in the cylinder, more than one element above "
                    f"the bottom head's junction with the wall: needs fill_height > "
                    f"{bottom + case.numerics.element_size:g} m"))
    radius = 0.5 * t.diameter
    for name in ("wall_thickness", "bottom_thickness", "top_thickness"):
        value = getattr(t, name)
        if value >= 0.1 * radius:
            out.append((f"tank.{name}", value,
                        f"thin-shell model needs thickness < R/10 = {0.1 * radius:g} m"))
    return out


def _baffle_definition(case: Case) -> list[Problem]:
    b = case.baffles
    out = []
    if b.items is not None:
        fields_set = b.model_fields_set - {"items"}
        if fields_set - {"spacing"}:
            out.append(("baffles.items", "[...]",
                        f"give either `items` or {sorted(fields_set)}, not both"))
    elif b.heights is not None and len(b.heights) != b.count:
        out.append(("baffles.heights", b.heights,
                    f"has {len(b.heights)} entries but baffles.count = {b.count}; "
                    "give one height per baffle"))
    return out


def _baffle_positions(case: Case) -> list[Problem]:
    if _baffle_definition(case):
        return []
    out = []
    diameter, fill = case.tank.diameter, case.fuel.fill_height
    cell = case.numerics.element_size
    b = case.baffles
    if b.items is None and b.heights is None and b.count > 0:
        return _uniform_spacing(case)
    base = case.tank.head("bottom").depth if not _heads(case) else 0.0
    listed = baffle_list(b, fill, base)

    def field(j: int, key: str) -> str:
        if b.items is not None:
            return f"baffles.items[{j}].{key}"
        if key == "height":
            return "baffles.heights" if b.heights is not None else "baffles.count"
        return f"baffles.{key}"

    for j, baffle in enumerate(listed):
        if not 0 < baffle.hole_diameter < diameter:
            out.append((field(j, "hole_diameter"), baffle.hole_diameter,
                        f"must lie in (0, tank.diameter = {diameter} m)"))
        clear = baffle.thickness + cell
        if baffle.height <= base + clear:
            where = ("the bottom" if base == 0
                     else "the bottom head's junction (baffles sit in the cylinder)")
            out.append((field(j, "height"), baffle.height,
                        f"baffle at {baffle.height:g} m is too close to {where}: needs "
                        f"height > {'' if base == 0 else f'{base:g} m + '}t_B + one element = "
                        f"{base + clear:g} m"))
        out += _surface_clearance(case, baffle, field(j, "height"), clear)
    order = sorted(range(len(listed)), key=lambda j: listed[j].height)
    for lo, hi in zip(order, order[1:]):
        gap = listed[hi].height - listed[lo].height
        need = 0.5 * (listed[hi].thickness + listed[lo].thickness) + cell
        if gap <= need:
            out.append((field(hi, "height"), listed[hi].height,
                        f"baffles at {listed[lo].height:g} m and {listed[hi].height:g} m are "
                        f"{gap:g} m apart; they need more than {need:g} m (half thicknesses + "
                        "one element)"))
    return out


def _surface_clearance(case: Case, baffle, name: str, clear: float) -> list[Problem]:
    """A baffle is wet (below the free surface) or dry (above it, D141), never within
    t_B + one element of it; a dry one keeps that clearance from the top plate too and is an
    axisymmetric-model feature."""
    fill, z = case.fuel.fill_height, baffle.height
    top = case.tank.height - (case.tank.head("top").depth if not _heads(case) else 0.0)
    if abs(z - fill) <= clear:
        return [(name, z, f"baffle at {z:g} m is within t_B + one element of the free surface "
                 f"(H_F = {fill:g} m): the minimum clearance is {clear:g} m, so a baffle in "
                 f"the fuel needs height < {fill - clear:g} m and a dry baffle above it height "
                 f"> {fill + clear:g} m")]
    if z < fill:
        return []
    if z >= top - clear:
        end = ("tank.height" if top == case.tank.height
               else "the top head's junction with the wall")
        return [(name, z, f"dry baffle at {z:g} m is too close to the top: needs height "
                 f"< {end} - t_B - one element = {top - clear:g} m")]
    if case.model != "axisymmetric":
        return [(name, z, f"a baffle above the free surface (H_F = {fill:g} m) is a dry shell, "
                 f"which only model = 'axisymmetric' has; in model = '{case.model}' baffles "
                 f"must be below {fill - clear:g} m")]
    return []


def _uniform_spacing(case: Case) -> list[Problem]:
    """Spacing rule D3: one message for the whole set (all gaps are equal)."""
    b, fill, cell = case.baffles, case.fuel.fill_height, case.numerics.element_size
    out = []
    if not 0 < b.hole_diameter < case.tank.diameter:
        out.append(("baffles.hole_diameter", b.hole_diameter,
                    f"must lie in (0, tank.diameter = {case.tank.diameter} m)"))
    base = case.tank.head("bottom").depth if not _heads(case) else 0.0
    gap, need = (fill - base) / (b.count + 1), b.thickness + cell
    if gap <= need:
        fit = max(0, math.ceil((fill - base) / need) - 2)
        out.append(("baffles.count", b.count,
                    f"{b.count} uniformly spaced baffles are {gap:g} m apart; each needs more "
                    f"than t_B + one element = {need:g} m of clearance: use at most {fit} "
                    "baffles, a smaller numerics.element_size, or explicit baffles.heights"))
    return out


def _table(case: Case) -> list[Problem]:
    table = case.load.table
    if not table or len(table) < 2:
        return [("load.table", table, "profile 'table' needs at least two (t, a) pairs or "
                 "(t, a_x, a_y, a_z) rows")]
    if len({len(row) for row in table}) > 1:
        return [("load.table", "[...]", "mixes (t, a) pairs and (t, a_x, a_y, a_z) rows")]
    times = [row[0] for row in table]
    if times[0] != 0.0 or any(b <= a for a, b in zip(times, times[1:])):
        return [("load.table", times, "times must start at 0 s and increase strictly")]
    lateral = max(math.hypot(row[1], row[2]) for row in table) if len(table[0]) == 4 else 0.0
    if case.model == "axisymmetric" and lateral > 0:
        return [("load.table", "[...]", "an axisymmetric model takes only an axial load: "
                 "a_x = a_y = 0, or model = '3d'")]
    return []


def _load(case: Case) -> list[Problem]:
    load = case.load
    out = []
    norm = math.sqrt(sum(c * c for c in load.direction))
    if norm == 0:
        out.append(("load.direction", list(load.direction), "must be a non-zero vector"))
    elif case.model == "axisymmetric" and math.hypot(*load.direction[:2]) > 1e-12 * norm:
        out.append(("load.direction", list(load.direction),
                    "an axisymmetric model takes only an axial load: use [0, 0, 1] or "
                    "[0, 0, -1], or model = '3d'"))
    if load.profile == "ramp" and load.ramp_time <= 0:
        out.append(("load.ramp_time", load.ramp_time, "profile 'ramp' needs ramp_time > 0 s"))
    if load.profile == "half_sine" and load.duration <= 0:
        out.append(("load.duration", load.duration, "profile 'half_sine' needs duration > 0 s"))
    if load.profile == "table":
        out += _table(case)
    elif load.table is not None:
        out.append(("load.table", "[...]", f"a table is given but profile = {load.profile!r}; "
                    "set load.profile = 'table' or remove the table"))
    return out


def _numerics(case: Case) -> list[Problem]:
    n = case.numerics
    out = []
    radius, fill = 0.5 * case.tank.diameter, case.fuel.fill_height
    if n.time_step == "fixed" and n.dt is None:
        out.append(("numerics.dt", None, "time_step = 'fixed' needs dt (s)"))
    if n.dt is not None and n.dt >= n.end_time:
        out.append(("numerics.dt", n.dt, f"must be below end_time = {n.end_time} s"))
    if n.element_size > min(radius, fill) / 4:
        out.append(("numerics.element_size", n.element_size,
                    f"too coarse: needs at most min(R, H_F)/4 = {min(radius, fill) / 4:g} m"))
    cells = (radius / (n.element_size * n.edge_grading)) * (fill / (n.element_size * n.edge_grading))
    if cells > MAX_FUEL_CELLS:
        out.append(("numerics.element_size", n.element_size,
                    f"would give up to ~{cells:.3g} fuel cells (limit {MAX_FUEL_CELLS}); "
                    "increase element_size or edge_grading"))
    if n.pressure_solver == "cholesky" and importlib.util.find_spec("sksparse") is None:
        out.append(("numerics.pressure_solver", "cholesky", "needs the optional scikit-sparse "
                    "package (CHOLMOD): apt-get install libsuitesparse-dev, then pip install "
                    "scikit-sparse; or use 'auto', 'lu-cg' or 'amg-cg'"))
    return out + _remeshing(case)


def _remeshing(case: Case) -> list[Problem]:
    """Forced remeshing needs the axisymmetric remesher (D125) and times inside the run."""
    n, out = case.numerics, []
    forced = [("numerics.remesh_every", n.remesh_every)] if n.remesh_every else []
    forced += [("numerics.remesh_times", n.remesh_times)] if n.remesh_times else []
    if case.model == "3d":
        out += [(name, value, "remeshing is written for the axisymmetric model only (D125): "
                 "remove it or set model = 'axisymmetric'") for name, value in forced]
    if n.remeshing == "never":
        out += [(name, value, "remeshing = 'never' forbids it: set numerics.remeshing = "
                 "'auto' or remove it") for name, value in forced]
    out += [("numerics.remesh_times", t, f"must lie in (0, end_time = {n.end_time} s)")
            for t in n.remesh_times if not 0 < t < n.end_time]
    return out


def _output(case: Case) -> list[Problem]:
    o, end = case.output, case.numerics.end_time
    out = []
    for t in o.snapshot_times:
        if t > end:
            out.append(("output.snapshot_times", t, f"must lie in [0, end_time = {end} s]"))
    names = [p.name for p in o.probes]
    for name in {n for n in names if names.count(n) > 1}:
        out.append(("output.probes", name, "probe names must be unique"))
    radius, fill = 0.5 * case.tank.diameter, case.fuel.fill_height
    space = SPACES.get(case.model)
    for j, probe in enumerate(o.probes):
        if space is not None and len(probe.position) != space.dim:
            out.append((f"output.probes[{j}].position", list(probe.position),
                        f"give {space.dim} co-ordinates ({', '.join(space.coordinates)}) for "
                        f"model = {case.model!r}"))
            continue
        x = np.asarray(probe.position, float)
        z = float(x[-1])
        r = float(np.hypot(*x[:-1])) if len(x) == 3 else float(x[0])
        if not ((len(x) == 3 or r >= 0) and r <= radius and 0 <= z <= case.tank.height):
            out.append((f"output.probes[{j}].position", list(probe.position),
                        f"must lie in the tank: 0 <= r <= {radius} m (r: distance from the "
                        f"axis), 0 <= z <= "
                        f"{case.tank.height} m"))
        elif probe.kind.startswith("fuel") and z > fill:
            out.append((f"output.probes[{j}].position", list(probe.position),
                        f"a fuel probe must be below the fill height {fill} m"))
    return out


def _initial(case: Case) -> list[Problem]:
    amp, fill = case.initial.surface_amplitude, case.fuel.fill_height
    if abs(amp) >= 0.1 * fill:
        return [("initial.surface_amplitude", amp,
                 f"must be smaller than H_F/10 = {0.1 * fill:g} m (small-amplitude mode)")]
    return []


def _model(case: Case) -> list[Problem]:
    if case.fuel.compressible and case.numerics.coupling != "semi-implicit":
        return [("fuel.compressible", True, "the weakly compressible fuel is solved by the "
                 "semi-implicit coupling only: set numerics.coupling = 'semi-implicit' or "
                 "fuel.compressible = false")]
    return []
