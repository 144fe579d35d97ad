"""Case files: one TOML file fully defines a run. SI units throughout (m, kg, s, Pa).

Reading a case is three steps, all before any heavy work:
1. TOML syntax (`tomllib`), plus ``--set a.b=value`` overrides on the raw table;
2. the pydantic schema below: types, ranges, defaults, unknown keys rejected;
3. cross-field consistency (`tankfsi.consistency`): fill height vs tank height, baffle clearances...
Any failure raises `CaseError`, whose message names the field, the value and what would be valid.
Defaults and sources (Table I of the paper) are listed in docs/case-files.md.
"""

from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path
from typing import Annotated, Any, Literal

import tomli_w
from pydantic import (BaseModel, BeforeValidator, ConfigDict, Field, ValidationError,
                      model_validator)

from . import heads
from .consistency import consistency_problems
from .geometry import TankGeometry, baffle_list, order_from_free_surface
from .load import read_acceleration_table
from .units import STANDARD_GRAVITY, parse_acceleration

Acceleration = Annotated[float, BeforeValidator(parse_acceleration)]
Positive = Annotated[float, Field(gt=0)]


class Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


def _head_shorthand(value: Any) -> Any:
    """`tank.bottom = "hemispherical"` stands for `[tank.bottom] shape = "hemispherical"`."""
    return {"shape": value} if isinstance(value, str) else value


class TankHead(Section):
    """One end of the tank (D122): a flat plate (the paper's) or a head that meets the wall
    tangentially."""

    shape: Literal["flat", "hemispherical", "ellipsoidal", "torispherical"] = Field(
        "flat", description="'flat' plate (paper), 'hemispherical' (depth R), 'ellipsoidal' "
        "(depth R / aspect_ratio), 'torispherical' (spherical crown + toroidal knuckle)")
    aspect_ratio: Positive = Field(
        2.0, description="ellipsoidal: R / depth, - (2 = the 2:1 head; > sqrt 2 puts the "
        "equator in hoop compression under internal pressure)")
    crown_radius: Positive | None = Field(
        None, description="torispherical: crown (dish) radius R_c > R, m; default the tank "
        "diameter D (the DIN 28011 'Kloepper' head)")
    knuckle_radius: Positive | None = Field(
        None, description="torispherical: knuckle radius r_k < R, m; default 0.1 D (Kloepper)")


Head = Annotated[TankHead, BeforeValidator(_head_shorthand)]


class Tank(Section):
    """Cylindrical tank (paper Figure 1, Table I) with flat or domed ends (D122)."""

    diameter: Positive = Field(0.4, description="inner diameter D, m")
    height: Positive = Field(1.0, description="overall height H, from the lowest point of the "
                             "bottom to the highest point of the top (flat ends: bottom plate "
                             "to top plate), m")
    bottom: Head = Field(TankHead(), description="bottom end: a shape name, or a table with "
                         "shape and its parameters")
    top: Head = Field(TankHead(), description="top end: a shape name, or a table with shape "
                      "and its parameters")
    wall_thickness: Positive = Field(0.0025, description="cylindrical wall thickness t, m")
    bottom_thickness: Positive = Field(0.0025, description="bottom plate thickness, m")
    top_thickness: Positive = Field(0.0025, description="top plate thickness, m")
    edge_support: Literal["clamped", "pinned"] = Field(
        "clamped",
        description="support of the two circumferential edges where the top and bottom ends "
        "meet the wall (for a domed end, its junction ring with the cylinder, D122): 'clamped' "
        "= all DOFs fixed (paper: fixed to the vehicle); 'pinned' = displacements fixed, "
        "rotation free (the end and the wall keep one rotation)",
    )

    def head(self, end: str) -> heads.Head:
        """The resolved geometry of the 'bottom' or 'top' end."""
        spec: TankHead = getattr(self, end)
        return heads.Head(spec.shape, 0.5 * self.diameter, spec.aspect_ratio,
                          spec.crown_radius or self.diameter,
                          spec.knuckle_radius or 0.1 * self.diameter)


class StructureMaterial(Section):
    """Shell material, isotropic linear elastic (Table I: aluminium alloy)."""

    density: Positive = Field(2780.0, description="rho_S, kg/m^3")
    youngs_modulus: Positive = Field(7.24e10, description="E, Pa")
    poisson_ratio: float = Field(0.33, gt=-1.0, lt=0.5, description="nu, -")
    yield_strength: Positive = Field(
        4.85e8, description="sigma_Y, Pa (Table I prints 4.85e3, a typo: decision D1)"
    )
    rayleigh_mass: float = Field(0.0, ge=0, description="Rayleigh damping C = a M + b K: a, 1/s")
    rayleigh_stiffness: float = Field(0.0, ge=0, description="Rayleigh damping: b, s")


class Fuel(Section):
    """Liquid fuel (Table I)."""

    density: Positive = Field(815.0, description="rho_F, kg/m^3")
    bulk_modulus: Positive = Field(2.2e9, description="kappa, Pa (sound speed sqrt(kappa/rho))")
    viscosity: Positive = Field(
        8.15e-4, description="dynamic viscosity mu, Pa s (Table I calls it kinematic)"
    )
    fill_height: Positive = Field(0.9, description="fill height H_F above the lowest point of "
                                  "the bottom, m")
    compressible: bool = Field(
        False, description="weakly compressible fuel: pressure mass term from the bulk modulus "
        "(semi-implicit coupling only, D46)"
    )

    @property
    def sound_speed(self) -> float:
        """c = sqrt(kappa / rho_F), m/s (Eq. (37))."""
        return math.sqrt(self.bulk_modulus / self.density)


class BaffleItem(Section):
    """One explicitly placed baffle."""

    height: Positive = Field(description="H_B, height of the baffle mid-surface above the bottom, m")
    hole_diameter: Positive = Field(description="D_B, inner-hole diameter, m")
    thickness: Positive = Field(0.003, description="t_B, m")


class Baffles(Section):
    """Disc baffles: either `count` (+ `heights` or the spacing rule) with a common hole diameter
    and thickness, or an explicit `items` list. Zero baffles is allowed. A baffle above the free
    surface is a dry shell welded to the dry wall, loaded by the boost through its own mass
    (axisymmetric model, D141); no baffle may lie within t_B + one element of the surface."""

    count: int = Field(0, ge=0, le=20, description="number of baffles")
    hole_diameter: Positive = Field(0.2, description="D_B common to all baffles, m")
    thickness: Positive = Field(0.003, description="t_B common to all baffles, m")
    spacing: Literal["uniform"] = Field(
        "uniform", description="rule for heights when `heights` is not given: H_F j/(n+1)"
    )
    heights: list[Positive] | None = Field(
        None, description="explicit heights above the bottom (m), one per baffle"
    )
    items: list[BaffleItem] | None = Field(
        None, description="explicit list of baffles, each with height, hole_diameter, thickness"
    )


class Load(Section):
    """Acceleration of the tank frame (the vehicle boost)."""

    acceleration: Acceleration = Field(
        10 * STANDARD_GRAVITY, description="magnitude, m/s^2 or a string like '10 g' (g = 9.80665 m/s^2)"
    )
    direction: tuple[float, float, float] = Field(
        (0.0, 0.0, 1.0), description="direction of the frame acceleration (+z = upward boost)"
    )
    profile: Literal["step", "ramp", "half_sine", "table"] = Field(
        "step", description="time profile: step at t = 0, linear ramp, half-sine pulse "
        "a sin(pi t / duration) then 0, or table"
    )
    ramp_time: float = Field(0.0, ge=0, description="rise time of the 'ramp' profile, s")
    duration: float = Field(0.0, ge=0, description="length of the 'half_sine' pulse, s")
    table: list[tuple[float, Acceleration] | tuple[float, float, float, float]] | None = Field(
        None, description="for 'table': (t in s, a in m/s^2 or '10 g') pairs along direction, "
        "or (t, a_x, a_y, a_z) rows of the acceleration vector in m/s^2 (direction unused); "
        "linear in between"
    )
    table_file: str | None = Field(
        None, description="CSV file (relative to the case file) of the 'table' profile: header "
        "time_s and any of a_x_<unit>, a_y_<unit>, a_z_<unit> with unit m_s2 or g; read into "
        "`table` when the case is loaded"
    )
    gravity: bool = Field(False, description="add 1 g of gravity along -z to the frame load")


class InitialState(Section):
    """Initial state of the fuel (default: at rest, flat surface)."""

    surface_amplitude: float = Field(
        0.0, description="amplitude of an initial free-surface perturbation at the axis, m"
    )
    surface_mode: int = Field(
        1, ge=1, le=5, description="radial order n of the axisymmetric mode J0(xi_n r/R)"
    )


# numerics.resolution = "paper" (D113): the sizes that give about the paper's 3D mesh of
# 10,002 hexahedra and 1,800 shells (Sec. 4, Figure 6) on its two-baffle tank.
PAPER_RESOLUTION = {"element_size": 0.0375, "edge_grading": 0.75,
                    "structure_element_size": 0.1}


class Numerics(Section):
    """Mesh resolution, time stepping, ALE smoothing, coupling and structural model."""

    resolution: Literal["element_size", "paper"] = Field(
        "element_size", description="'element_size' = the meshes follow element_size, "
        "edge_grading and structure_element_size; 'paper' = the preset sizes of the paper's "
        "3D mesh (about 10,000 hexahedra and 1,800 shells on its two-baffle tank, D113): "
        f"element_size = {PAPER_RESOLUTION['element_size']} m, edge_grading = "
        f"{PAPER_RESOLUTION['edge_grading']}, structure_element_size = "
        f"{PAPER_RESOLUTION['structure_element_size']} m, in place of the given ones",
    )
    element_size: Positive = Field(0.01, description="base fuel element size, m")
    edge_grading: float = Field(
        0.25, gt=0, le=1,
        description="smallest/base element size at baffle edges, baffles, bottom and wall",
    )
    surface_cell_min: float = Field(
        0.005, ge=0, description="least height of the fuel's top cell row, m: the wetted "
        "wall's top cell, where the sliding contact node lives, must be taller than the "
        "free surface's drop at the wall or the contact node reaches the wall node below "
        "it (D160; ~3.2 mm in the paper's one-baffle case); with element_size below it the "
        "cells under the fill height grow to it (D163; axisymmetric model; 0: as graded)",
    )
    structure_element_size: Positive | None = Field(
        None, description="shell element size on dry parts (wall above H_F, top), m; "
        "default element_size",
    )
    end_time: Positive = Field(0.06, description="observation time T, s (paper: 60 ms)")
    time_step: Literal["paper", "fixed", "adaptive"] = Field(
        "paper", description="'paper' = Eqs. (37)-(38); 'fixed' = dt; 'adaptive' = CFL rule"
    )
    dt: Positive | None = Field(None, description="time step for 'fixed', s")
    max_dt: Positive = Field(
        1e-4, description="upper bound of the time step of every rule, s (resolves the "
        "structural response: ~200 steps per period at 46 Hz)")
    courant_safety: float = Field(
        0.5, gt=0, le=1, description="safety factor of the 'adaptive' rule, -"
    )
    peak_flow_velocity: float = Field(
        10.0, ge=0, description="u in Eq. (37), m/s (paper: 10 m/s)"
    )
    eps_T: float = Field(0.4, gt=0, lt=1, description="Eq. (38) smoothing trigger, -")
    eps_S: float = Field(0.1, gt=0, lt=1, description="Eq. (39) smoothing tolerance, -")
    smoothing: Literal["courant", "every_step", "never"] = Field(
        "courant", description="when to smooth the ALE mesh ('courant' = paper, Eq. (38))"
    )
    smoothing_event: Literal["ale_step", "remap"] = Field(
        "ale_step", description="how a smoothing event moves the fuel state (D166): "
        "'ale_step' = the paper's, one ALE step with the mesh velocity of the whole jump; "
        "'remap' = the step on the Lagrangian mesh of (S1), then the state transferred to the "
        "smoothed mesh (L2 projection; axisymmetric model)")
    smoothing_courant_limit: float | None = Field(
        None, gt=0, description="largest node move of one smoothing event in local cells; "
        "the rest follows over the next steps (D36; None = the whole event at once)")
    remeshing: Literal["auto", "never"] = Field(
        "auto", description="when smoothing cannot keep the fuel mesh valid, mesh the fuel "
        "domain anew and transfer the solution (D125): 'auto' = when the min scaled Jacobian "
        "falls below remesh_quality or a step would fold the mesh (axisymmetric model; the "
        "3D model stops as before), 'never' = stop with the fold")
    remesh_quality: float = Field(
        0.4, gt=0, lt=1, description="min scaled Jacobian of the fuel mesh under which "
        "'auto' remeshes, - (D126)")
    remesh_every: int = Field(
        0, ge=0, description="also remesh after every N ALE smoothing events (0: off)")
    remesh_transfer: Literal["l2", "l2-projected"] = Field(
        "l2", description="how a remesh moves v and p to the new mesh (D128): 'l2' = the L2 "
        "projection onto the new Q1 space (the next step's pressure equation removes the "
        "divergence the transfer adds, as every step does); 'l2-projected' = then one "
        "projection with the pressure operator of Eq. (A9)")
    remesh_times: list[Annotated[float, Field(ge=0)]] = Field(
        [], description="remesh at the end of the first step reaching each of these times, s "
        "(forced remeshing: checks and diagnostics)")
    coupling: Literal["semi-implicit", "staggered"] = Field(
        "semi-implicit", description="FSI coupling; 'staggered' = the paper's Figure 3"
    )
    pressure_solver: Literal["auto", "lu-cg", "amg-cg", "cholesky"] = Field(
        "auto", description="linear solver of the pressure equation (30): sparse LU or "
        "algebraic multigrid (pyamg) preconditioned CG, or a sparse Cholesky (optional "
        "scikit-sparse); 'auto' = lu-cg (D92, D115)"
    )
    coupled_solver: Literal["auto", "block-lu", "schur", "schur-krylov"] = Field(
        "auto", description="linear solver of the semi-implicit pressure-structure Newton: LU "
        "of the whole block system (SuperLU's symmetric mode, D86); the Schur complement on "
        "the wetted structure equations, formed (schur) or by GMRES without forming it "
        "(schur-krylov), the pressure solves by numerics.pressure_solver; 'auto' = block-lu "
        "(D92, D115, D119)"
    )
    lu_ordering: Literal["auto", "mmd", "nested-dissection"] = Field(
        "auto", description="fill-reducing ordering of the sparse LU factorizations of the "
        "coupled block system and of the pressure equation: SuperLU's minimum degree (mmd) or "
        "METIS nested dissection; 'auto' = mmd in the axisymmetric model, nested-dissection "
        "in 3D (D183)"
    )
    structure_model: Literal["nonlinear", "linear", "elastic_piston", "rigid"] = Field(
        "nonlinear", description="geometrically nonlinear shells, the linear Eq. (16), the "
        "elastic-piston verification model (rigid tank, bottom = rigid disc on a spring), or "
        "'rigid' (every wall fixed in the tank frame: the fuel alone, for sloshing)"
    )
    wall_slip: bool = Field(
        False, description="slip (inviscid) wetted walls instead of no-slip, Eq. (8a); for "
        "verification against potential-flow theory")
    contact_line: Literal["slip", "pinned"] = Field(
        "slip", description="where the free surface meets a no-slip wall: 'slip' = the contact "
        "node slides along the wall, 'pinned' = it stays on its wall node (decision D43)")
    newton_tolerance: float = Field(1e-8, gt=0, lt=1, description="relative residual, -")
    newton_max_iterations: int = Field(25, ge=1, le=200)

    @model_validator(mode="before")
    @classmethod
    def _resolution_preset(cls, data: Any) -> Any:
        """resolution = 'paper' sets its sizes over the given ones (D113), so that `--set
        numerics.resolution=paper` works on a case that names its sizes."""
        if isinstance(data, dict) and data.get("resolution") == "paper":
            data = {**data, **PAPER_RESOLUTION}
        return data


class Piston(Section):
    """Elastic-piston verification model (numerics.structure_model = 'elastic_piston'): the
    tank is rigid except its bottom, a rigid disc of this mass on a spring of this stiffness."""

    mass: Positive = Field(1.0, description="disc mass m, kg")
    stiffness: Positive = Field(1.0e6, description="spring stiffness k, N/m")


class Probe(Section):
    """An extra probe: a fuel point or the shell point nearest to a position."""

    name: str = Field(pattern=r"^[A-Za-z][A-Za-z0-9_]*$", description="column name prefix")
    kind: Literal["fuel_pressure", "fuel_velocity", "shell_displacement", "shell_stress"]
    position: list[float] = Field(min_length=2, max_length=3, description="co-ordinates of "
                                  "the probe, m: (r, z) in the axisymmetric model, (x, y, z) "
                                  "in 3D")


class Output(Section):
    """What a run writes: field snapshots (fields.xdmf), history.csv cadence, extra probes,
    figures."""

    snapshot_interval: float = Field(
        0.005, ge=0, description="time between field snapshots, s (0: none)"
    )
    snapshot_times: list[Annotated[float, Field(ge=0)]] = Field(
        [], description="extra snapshot times, s (added to the interval's)"
    )
    fields: list[
        Literal["velocity", "pressure", "mesh_displacement", "shell_displacement",
                "effective_stress"]
    ] = Field(
        ["velocity", "pressure", "mesh_displacement", "shell_displacement", "effective_stress"],
        description="fields written to fields.xdmf",
    )
    history_every: int = Field(1, ge=1, description="write history.csv every N steps")
    probes: list[Probe] = Field([], description="extra probes (columns in history.csv)")
    plots: bool = Field(
        True, description="draw the run figures into plots/ at the end (time histories, "
        "distributions, flow profiles); sweeps set false unless the base case or the spec "
        "sets it (D81)"
    )


class Case(Section):
    """A complete run definition. Every field has a default taken from the paper."""

    title: str = Field("", description="free text")
    model: Literal["axisymmetric", "3d"] = Field("axisymmetric", description="spatial model")
    tank: Tank = Tank()
    structure: StructureMaterial = StructureMaterial()
    fuel: Fuel = Fuel()
    baffles: Baffles = Baffles()
    load: Load = Load()
    initial: InitialState = InitialState()
    numerics: Numerics = Numerics()
    piston: Piston = Piston()
    output: Output = Output()

    def geometry(self) -> TankGeometry:
        return TankGeometry(
            radius=0.5 * self.tank.diameter,
            height=self.tank.height,
            fill_height=self.fuel.fill_height,
            baffles=order_from_free_surface(baffle_list(self.baffles, self.fuel.fill_height,
                                                        self.tank.head("bottom").depth)),
            bottom=self.tank.head("bottom"),
            top=self.tank.head("top"),
        )


# ----------------------------------------------------------------------------------------------
# Errors


class CaseError(ValueError):
    """An invalid case. `problems` is a list of (field, value, message) triples."""

    def __init__(self, problems: list[tuple[str, Any, str]], source: str = "case"):
        self.problems = problems
        self.source = source
        super().__init__(self.render())

    def render(self) -> str:
        lines = [f"Invalid {self.source}:"]
        for field, value, message in self.problems:
            shown = "" if value is _MISSING else f" = {value!r}"
            lines.append(f"  field `{field}`{shown}: {message}")
        return "\n".join(lines)


_MISSING = object()


def _pydantic_problems(err: ValidationError) -> list[tuple[str, Any, str]]:
    problems = []
    for e in err.errors():
        field = ".".join(str(p) for p in e["loc"]) or "(top level)"
        if e["type"] == "extra_forbidden":
            message = _unknown_key_message(e["loc"])
            problems.append((field, _MISSING, message))
            continue
        msg = e["msg"]
        if e["type"] == "literal_error":
            msg = f"{msg} (got {e['input']!r})"
        problems.append((field, e.get("input", _MISSING) if e["type"] != "missing" else _MISSING,
                         msg))
    return problems


def _unknown_key_message(loc: tuple) -> str:
    model: type[BaseModel] = Case
    for part in loc[:-1]:
        info = model.model_fields.get(str(part)) if isinstance(part, str) else None
        ann = getattr(info, "annotation", None) if info else None
        if isinstance(ann, type) and issubclass(ann, BaseModel):
            model = ann
        else:
            return "unknown key; remove it (see docs/case-files.md for the valid keys)"
    valid = ", ".join(model.model_fields)
    return f"unknown key; valid keys here are: {valid}"


# ----------------------------------------------------------------------------------------------
# Reading, overriding, writing


def parse_override(text: str) -> tuple[list[str], Any]:
    """Split ``a.b=value`` into (["a", "b"], value); the value is read as TOML, else a string."""
    if "=" not in text:
        raise CaseError([(text, _MISSING, "an override must look like section.key=value")],
                        "override")
    key, raw = text.split("=", 1)
    path = [p.strip() for p in key.strip().split(".")]
    if not all(path):
        raise CaseError([(key, _MISSING, "empty part in the dotted key")], "override")
    try:
        value = tomllib.loads(f"v = {raw.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw.strip()
    return path, value


def apply_overrides(raw: dict, overrides: list[str]) -> dict:
    """Return a copy of the raw case table with ``--set a.b=value`` overrides applied."""
    return set_fields(raw, dict(_joined(parse_override(text)) for text in overrides))


def _joined(item: tuple[list[str], Any]) -> tuple[str, Any]:
    return ".".join(item[0]), item[1]


def set_fields(raw: dict, values: dict[str, Any]) -> dict:
    """Return a copy of the raw case table with dotted-key fields set (``{"fuel.fill_height":
    0.8}``); numeric parts index lists (``baffles.items.0.height``)."""
    data = copy.deepcopy(raw)
    for dotted, value in values.items():
        path = dotted.split(".")
        node = data
        for part in path[:-1]:
            if isinstance(node, list):
                node = node[int(part)]
                continue
            existing = node.setdefault(part, {})
            if not isinstance(existing, (dict, list)):
                raise CaseError([(dotted, _MISSING, f"`{part}` is a value, not a section")],
                                "override")
            node = existing
        if isinstance(node, list):
            node[int(path[-1])] = copy.deepcopy(value)
        else:
            node[path[-1]] = copy.deepcopy(value)
    return data


def case_from_dict(raw: dict, source: str = "case") -> Case:
    """Validate a raw table: schema, then cross-field consistency. Raises CaseError."""
    try:
        case = Case.model_validate(raw)
    except ValidationError as err:
        raise CaseError(_pydantic_problems(err), source) from None
    problems = consistency_problems(case)
    if problems:
        raise CaseError(problems, source)
    return case


def read_raw(path: str | Path) -> dict:
    path = Path(path)
    if not path.is_file():
        raise CaseError([("(file)", str(path), "no such case file")], f"case file {path}")
    try:
        return tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as err:
        raise CaseError([("(syntax)", _MISSING, f"TOML syntax error: {err}")],
                        f"case file {path}") from None


def load_case(path: str | Path, overrides: list[str] | None = None) -> Case:
    """Read, override and validate a case file (a `load.table_file` is read into
    `load.table`, so the resolved case is complete on its own)."""
    raw = apply_overrides(read_raw(path), overrides or [])
    source = f"case file {path}"
    return case_from_dict(inline_table_file(raw, Path(path).parent, source), source)


def inline_table_file(raw: dict, folder: Path, source: str = "case") -> dict:
    """The raw case with `load.table_file` (relative to `folder`) read into `load.table`."""
    name = raw.get("load", {}).get("table_file") if isinstance(raw.get("load"), dict) else None
    if name is None:
        return raw
    problem = None
    try:
        rows = read_acceleration_table(folder / name)
    except FileNotFoundError:
        problem = "no such file (the path is relative to the case file)"
    except ValueError as err:
        problem = str(err)
    if problem is None and raw["load"].get("table") is not None:
        problem = "give either load.table or load.table_file, not both"
    if problem:
        raise CaseError([("load.table_file", name, problem)], source)
    load = {k: v for k, v in raw["load"].items() if k != "table_file"} | {"table": rows}
    return raw | {"load": load}


def resolved_toml(case: Case) -> str:
    """The case with every default filled in, as TOML (saved with every run)."""
    header = "# tankfsi resolved case: all defaults filled in. SI units (m, kg, s, Pa).\n"
    return header + tomli_w.dumps(case.model_dump(mode="json", exclude_none=True))
