"""`tankfsi static` and `tankfsi modes`: structure-only analyses of the tank shell.

static: nonlinear (or linear) static response to the hydrostatic fuel pressure of the
accelerating frame, p = rho_F a (H_F - z), on the bottom, the wall up to H_F and both faces of
every baffle, plus self-weight; load stepping. modes: natural frequencies and mode shapes
(`tankfsi.modal`), --dry of the empty structure about the undeformed and the statically loaded
state, --wet of the fuel-loaded structure (added mass: `coupling.added_mass`) about the
undeformed state and, with --prestressed, about the static state. The analyses themselves are
`tankfsi.analyses.static` and `tankfsi.analyses.modes` (the sweeps run the same functions).
"""

from __future__ import annotations

from typing import Annotated

import typer

from .common import (EXIT_DIVERGED, CaseArg, OutputOpt, OverwriteOpt, QuietOpt, SetOpt, fail,
                     open_folder, out, read_case, require_model)

# The analyses and the shell errors are imported inside the commands: at the top of this
# module they pulled numba and scipy.sparse into every `tankfsi` start, 0.50 of the 0.74 s of
# `import tankfsi.cli` (python -X importtime; `tankfsi --help` 1.0 s -> 0.3 s, 2-core Xeon VM).

IncrementsOpt = Annotated[int, typer.Option(min=1, help="load increments (load stepping)")]


def static(case_file: CaseArg, output: OutputOpt, set_: SetOpt = None,
           overwrite: OverwriteOpt = False, quiet: QuietOpt = False,
           increments: IncrementsOpt = 10) -> None:
    """Static shell response to the hydrostatic fuel pressure of the boost (+ self-weight)."""
    from ..analyses.static import static_analysis

    case = read_case(case_file, set_)
    require_model(case, "static")
    folder = open_folder(output, overwrite)
    with _shell_errors():
        summary = static_analysis(case, folder, increments)
    if not quiet:
        _print_static(summary, folder.file("static.json"))


WetOpt = Annotated[bool, typer.Option("--wet", help="modes of the fuel-loaded structure (added "
                                      "mass of the incompressible fuel, p = 0 on the free "
                                      "surface)")]
PrestressedOpt = Annotated[bool, typer.Option(
    "--prestressed", help="also the modes about the nonlinear static state under the boost "
    "(--dry always includes it)")]


def modes(case_file: CaseArg, output: OutputOpt,
          dry: Annotated[bool, typer.Option("--dry", help="modes of the empty structure")] = False,
          wet: WetOpt = False, prestressed: PrestressedOpt = False,
          count: Annotated[int, typer.Option(min=1, help="number of modes")] = 6,
          set_: SetOpt = None, overwrite: OverwriteOpt = False, quiet: QuietOpt = False,
          increments: IncrementsOpt = 10) -> None:
    """Natural frequencies and mode shapes of the shell, dry (--dry: about the undeformed and
    the statically loaded state) and fuel-loaded (--wet, with --prestressed also about the
    static state); table, modes.json and PNG figures of the first mode shapes."""
    from ..analyses.modes import modes_analysis

    if not (dry or wet):
        fail("choose the modes: --dry (empty structure) and/or --wet (fuel-loaded; "
             "--prestressed adds the static state under the boost)")
    case = read_case(case_file, set_)
    require_model(case, "modes")
    folder = open_folder(output, overwrite)
    with _shell_errors():
        summary = modes_analysis(case, folder, dry, wet, prestressed, count, increments)
    if not quiet:
        _print_modes(summary, folder.file("modes.json"))


def _print_modes(summary: dict, path) -> None:
    for s in summary["sets"]:
        wet = s["kind"] == "wet"
        _say(f"{s['kind']} modes, {s['state']} state ({summary['model']} shell, "
             f"{summary['n_equations']} equations"
             + (f", fuel added mass on {summary['wetted_equations']} wetted equations)"
                if wet else ")"))
        three_d = any(m.get("wave_part") for m in s["modes"])  # classified by (n, m), D107
        _say("  mode    f (Hz)  dominant part     fuel KE  bottom-centre u_z  boost share"
             + ("  (n, m)  pair" if three_d else ""))
        for k, m in enumerate(s["modes"], 1):
            fuel = f"{100 * m['fuel_energy_share']:6.1f}%" if wet else "      -"
            wave = (f"  ({m['wave_number']}, {m['meridional_count']})".ljust(10)
                    + (f"{m['pair_mode']}" if m["pair_mode"] else "-")) if three_d else ""
            _say(f"  {k:4d} {m['frequency_hz']:9.2f}  {m['dominant_part']:16s}  {fuel}  "
                 f"{m['bottom_centre_uz']:17.3f}  {100 * m['boost_compliance_share']:10.1f}%"
                 + wave)
    if "analytic_clamped_plate_f1_hz" in summary:
        _say(f"  analytic clamped bottom plate (dry) f1 = 10.2158/(2 pi a^2) sqrt(D/(rho t)) = "
             f"{summary['analytic_clamped_plate_f1_hz']:.2f} Hz")
    _say(f"-> {path} ({', '.join(summary['figures'])}), {summary['wall_time_s']:.1f} s")


def _say(text: str) -> None:
    out.print(text, highlight=False, soft_wrap=True)


class _shell_errors:
    """Turn shell errors into clean CLI errors (no traceback)."""

    def __enter__(self):
        return self

    def __exit__(self, kind, err, tb):
        from ..shells import ConvergenceError, ShellError

        if isinstance(err, ConvergenceError):
            fail(f"no convergence: {err}", EXIT_DIVERGED)
        if isinstance(err, ShellError):
            fail(str(err))
        return False


def _print_static(s: dict, path) -> None:
    _say(f"static ({s['model']} shell, {s['n_elements']} elements, {s['n_equations']} "
              f"equations), bottom pressure {s['bottom_pressure_pa'] / 1e3:.2f} kPa")
    plate = "linear_analytic_centre_deflection_m" in s
    reference = (f"   (linear analytic q a^4/(64 D): "
                 f"{s['linear_analytic_centre_deflection_m'] * 1e3:.3f} mm)" if plate else "")
    _say(f"  bottom centre deflection   {s['bottom_centre_deflection_m'] * 1e3:9.3f} mm{reference}")
    vm = s["bottom_max_von_mises_pa"]
    reference = (f"linear analytic edge 3qa^2/(4t^2): "
                 f"{s['linear_analytic_edge_surface_stress_pa'] / 1e6:.1f} MPa" if plate else
                 f"membrane at the apex q R_1/(2t): {s['membrane_apex_stress_pa'] / 1e6:.2f} MPa")
    _say(f"  bottom max von Mises       inner {vm['inner'] / 1e6:.1f} MPa, outer "
         f"{vm['outer'] / 1e6:.1f} MPa, mid {vm['mid'] / 1e6:.1f} MPa   ({reference})")
    if "support_reaction_z_n" in s:
        weight = s["fuel_weight_in_frame_n"] + s["shell_weight_in_frame_n"]
        _say(f"  support reaction           {s['support_reaction_z_n']:.6g} N   (fuel + shell "
             f"weight in the frame: {weight:.6g} N)")
    for name, d in s["parts_max_displacement_m"].items():
        _say(f"  {name:10s} max |u| {d * 1e3:9.4f} mm")
    _say(f"  Newton iterations per increment: {s['newton_iterations']} -> {path}")
