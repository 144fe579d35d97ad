"""The modal analysis (`tankfsi modes`, sweeps' "modes"): natural frequencies and mode shapes
of the shell (`tankfsi.modal`), dry (the empty structure, about the undeformed and the
statically loaded state) and wet (the fuel-loaded structure: added mass of the incompressible
fuel, `coupling.added_mass`, about the undeformed state and, with `prestressed`, about the
nonlinear static state under the boost). Writes `modes.json`, PNG mode shapes and every mode
of a set as VTU; in 3D each mode carries its circumferential wave number (D107).
"""

from __future__ import annotations

import json
import math
import time
from contextlib import contextmanager

from ..case import Case, resolved_toml
from ..coupling.added_mass import tank_added_mass
from ..mesh import tank_meshes
from ..modal import mode_set, plot_mode_shapes, write_mode_shapes
from ..runfolder import RunFolder
from ..shells import solve_static
from ..shells.build import case_structure, hydrostatic_load, newton_options
from . import check_model, register
from .static import plate_rigidity


@register("modes")
def modes_analysis(case: Case, folder: RunFolder, dry: bool = False, wet: bool = True,
                   prestressed: bool = False, count: int = 6, increments: int = 10) -> dict:
    """Modes of the case's shell: `dry` (undeformed and prestressed), `wet` (undeformed and,
    with `prestressed`, prestressed); `count` modes per set. Returns the summary (modes.json)
    with the sets' mode summaries."""
    check_model(case, "modes")
    if not (dry or wet):
        raise ValueError("choose the modes: dry (empty structure) and/or wet (fuel-loaded; "
                         "prestressed adds the static state under the boost)")
    folder.write_text("case.resolved.toml", resolved_toml(case))
    start = time.perf_counter()
    timings: dict[str, float] = {}
    fuel, mesh = tank_meshes(case)
    structure = case_structure(case, mesh)
    boost = hydrostatic_load(case, structure, fuel)
    states = {"undeformed": None}
    if dry or prestressed:
        with _timed(timings, "static_s"):
            states["prestressed"] = solve_static(structure, boost, increments,
                                                 newton_options(case)).u
    added_mass = None
    if wet:
        with _timed(timings, "added_mass_s"):
            added_mass = tank_added_mass(case, fuel, mesh, structure.dofs)
    sets = []
    with _timed(timings, "eigen_s"):
        for kind, state in requested_sets(dry, wet, prestressed):
            sets.append(mode_set(structure, count, boost, states[state],
                                 added_mass if kind == "wet" else None))
    with _timed(timings, "figures_s"):
        figures = [plot_mode_shapes(s, structure, fuel, folder.file(
            f"modes_{s.kind}_{s.state}.png"), title=f"{case.title}: {s.kind} modes, "
            f"{s.state} state").name for s in sets]
        figures += [write_mode_shapes(s, structure, folder.file(
            f"modes_{s.kind}_{s.state}.vtu")).name for s in sets]
    summary = modes_summary(case, structure, added_mass, sets, figures)
    summary["timings_s"] = timings
    summary["wall_time_s"] = time.perf_counter() - start
    folder.write_text("modes.json", json.dumps(summary, indent=2))
    folder.log("modes: " + "; ".join(f"{s.kind} {s.state} f1 = {s.frequencies[0]:.4g} Hz"
                                     for s in sets))
    return summary


def requested_sets(dry: bool, wet: bool, prestressed: bool) -> list[tuple[str, str]]:
    """(kind, state) pairs: dry always in both states (the dry analysis of issue 3), wet
    undeformed and, with prestressed, prestressed."""
    sets = [("dry", "undeformed"), ("dry", "prestressed")] if dry else []
    if wet:
        sets += [("wet", "undeformed")] + ([("wet", "prestressed")] if prestressed else [])
    return sets


@contextmanager
def _timed(timings: dict, key: str):
    start = time.perf_counter()
    yield
    timings[key] = timings.get(key, 0.0) + time.perf_counter() - start


def modes_summary(case, structure, added_mass, sets, figures) -> dict:
    by = {(s.kind, s.state): s for s in sets}
    summary = {"model": case.numerics.structure_model,
               "n_equations": structure.dofs.n_equations}
    if case.tank.head("bottom").flat:  # the textbook reference of the paper's flat bottom
        summary["analytic_clamped_plate_f1_hz"] = clamped_plate_frequency(
            case, case.tank.bottom_thickness)
    if ("dry", "undeformed") in by:  # the keys of the dry analysis (issue 3)
        summary["undeformed_frequencies_hz"] = by["dry", "undeformed"].frequencies.tolist()
        summary["loaded_frequencies_hz"] = by["dry", "prestressed"].frequencies.tolist()
    for (kind, state), s in by.items():  # flat keys for sweep tables
        summary[f"{kind}_{state}_f1_hz"] = float(s.frequencies[0])
    if added_mass is not None:
        summary["wetted_equations"] = int(len(added_mass.wetted))
        summary["fuel_geometry"] = "undeformed (also for the prestressed state)"
    summary["sets"] = [s.to_json() for s in sets]
    summary["figures"] = figures
    return summary


def clamped_plate_frequency(case: Case, t: float) -> float:
    """f1 = 10.2158 / (2 pi a^2) sqrt(D / (rho t)) of a clamped circular plate (dry)."""
    a = 0.5 * case.tank.diameter
    return 10.2158 / (2 * math.pi * a**2) * math.sqrt(plate_rigidity(case, t)
                                                       / (case.structure.density * t))
