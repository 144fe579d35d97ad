"""The static analysis of the tank shell (`tankfsi static` and the sweeps' "static"): the
nonlinear (or linear) response to the hydrostatic fuel pressure of the accelerating frame,
p = rho_F a (H_F - z), on the bottom, the wall up to H_F and both faces of every baffle, plus
self-weight, by load stepping; summarised next to the linear clamped-plate formulas. Writes
`static.json`, the deformed shell as `static.vtu` (nodal displacement and the nodal von Mises
stress of each surface) and `static.png` (the deformed meridian; in 3D a cut-away view)."""

from __future__ import annotations

import json
import time

import numpy as np

from ..case import Case, resolved_toml
from ..mesh import tank_meshes
from ..runfolder import RunFolder
from ..shells import solve_static
from ..shells.build import (bottom_centre, case_structure, full_body_force, hydrostatic_load,
                            newton_options, structure_stresses)
from ..shells.vtu import write_shell_vtu
from . import check_model, register


def plate_rigidity(case: Case, t: float) -> float:
    """D = E t^3 / (12 (1 - nu^2))."""
    m = case.structure
    return m.youngs_modulus * t**3 / (12 * (1 - m.poisson_ratio**2))


@register("static")
def static_analysis(case: Case, folder: RunFolder, increments: int = 10) -> dict:
    """Solve, write `static.json` (and the resolved case) into the folder, return the summary."""
    check_model(case, "static")
    start = time.perf_counter()
    folder.write_text("case.resolved.toml", resolved_toml(case))
    fuel, mesh = tank_meshes(case)
    structure = case_structure(case, mesh)
    load = hydrostatic_load(case, structure, fuel)
    result = solve_static(structure, load, increments, newton_options(case))
    stresses = structure_stresses(structure, result.u)
    summary = static_summary(case, structure, result, stresses)
    summary |= equilibrium(case, structure, fuel, load, result.u)
    summary["figures"] = write_deformed_shape(structure, result.u, stresses, folder,
                                              case.title)
    summary["wall_time_s"] = time.perf_counter() - start
    folder.write_text("static.json", json.dumps(summary, indent=2))
    folder.log(f"static: {case.numerics.structure_model}, centre deflection "
               f"{summary['bottom_centre_deflection_m']:.6g} m")
    return summary


def static_summary(case, structure, result, stresses) -> dict:
    mesh = structure.mesh
    g_z = float(full_body_force(case, mesh)[mesh.space.vertical])
    p_bottom = case.fuel.density * (-g_z) * case.fuel.fill_height
    centre = bottom_centre(mesh)
    u = structure.translations(result.u)  # (n_nodes, dim)
    bottom = mesh.part_elements("bottom")
    surface = {k: float(v[bottom].max()) for k, v in stresses.element_nodal_von_mises.items()}
    return {
        "model": case.numerics.structure_model,
        "n_elements": int(len(mesh.elements)), "n_equations": structure.dofs.n_equations,
        "bottom_pressure_pa": p_bottom,
        "bottom_centre_deflection_m": float(u[centre, mesh.space.vertical]),
        "bottom_max_von_mises_pa": surface,
        "bottom_centre_von_mises_pa": {k: float(v[centre])
                                       for k, v in stresses.nodal_von_mises.items()},
        "max_von_mises_pa": {k: float(v.max()) for k, v in stresses.nodal_von_mises.items()},
        "max_von_mises_integration_points_pa": {k: float(v.max())
                                                for k, v in stresses.von_mises.items()},
        "parts_max_displacement_m": {
            name: float(np.linalg.norm(u[np.unique(mesh.elements[mesh.part_elements(name)])],
                                       axis=1).max())
            for name in mesh.parts if len(mesh.part_elements(name))},
        "load_factors": result.load_factors, "newton_iterations": result.iterations,
    } | analytic_references(case, -g_z)


def analytic_references(case: Case, a: float) -> dict:
    """The bottom's textbook reference under the 10 g fuel pressure at the bottom centre,
    q = rho_F a H_F (+ self-weight): the linear clamped plate (flat bottom), or the membrane
    stress at a domed bottom's apex, q R_1 / (2 t) with R_1 its radius of curvature there."""
    t, head = case.tank.bottom_thickness, case.tank.head("bottom")
    q = case.fuel.density * a * case.fuel.fill_height + case.structure.density * t * a
    if not head.flat:
        return {"membrane_apex_stress_pa": q * head.apex_radius / (2 * t)}
    a_r, D = 0.5 * case.tank.diameter, plate_rigidity(case, t)
    return {
        "linear_analytic_centre_deflection_m": -q * a_r**4 / (64 * D),
        "linear_analytic_edge_surface_stress_pa": 3 * q * a_r**2 / (4 * t**2),
        "linear_analytic_centre_surface_stress_pa": 3 * (1 + case.structure.poisson_ratio)
        * q * a_r**2 / (8 * t**2),
    }


def equilibrium(case: Case, structure, fuel, load, u: np.ndarray) -> dict:
    """The supports' total vertical reaction on the shell (from the internal forces at the
    supported DOFs; upward positive under the boost) next to the weights in the frame of the
    fuel (rho_F a V, V the fuel mesh's volume) and of the shell: their sum at equilibrium."""
    g = full_body_force(case, structure.mesh)
    vertical = structure.mesh.space.vertical
    residual = structure.internal_force_full(u) - load.force(structure, u)
    fixed = structure.dofs.equation < 0
    z = np.arange(structure.n_dofs) % structure.dofs.dofs_per_node == vertical
    unit = structure.uniform_translation(np.eye(len(g))[vertical])
    mass = float(unit @ (structure.full_mass() @ unit))
    return {"support_reaction_z_n": float(residual[fixed & z].sum()),
            "fuel_weight_in_frame_n": float(case.fuel.density * -g[vertical] * fuel.volume()),
            "shell_weight_in_frame_n": float(mass * -g[vertical])}


def write_deformed_shape(structure, u: np.ndarray, stresses, folder: RunFolder, title: str
                         ) -> list[str]:
    """`static.vtu` (displacement, von Mises per surface at the nodes) and `static.png`: the
    deformed shell, displacements magnified to 6% of the tank height, coloured by the inner
    (fuel-side) surface von Mises stress."""
    from matplotlib.figure import Figure

    from ..plots import save_figure

    mesh = structure.mesh
    d = structure.translations(u)
    fields = {"displacement": d} | {f"von_mises_{k}": v
                                    for k, v in stresses.nodal_von_mises.items()}
    vtu = write_shell_vtu(mesh, folder.file("static.vtu"), fields)
    X, vertical = mesh.points, mesh.space.vertical
    scale = 0.06 * float(np.ptp(X[:, vertical])) / max(float(np.abs(d).max()), 1e-300)
    stress = stresses.nodal_von_mises["inner"] / 1e6
    label = "inner-surface von Mises (MPa)"
    caption = f"{title}: deformed shell (displacements x {scale:.3g})"
    if mesh.space.dim == 3:
        from ..shells.quad.picture import draw_deformed

        fig = Figure(figsize=(8, 7))
        ax = fig.add_subplot(projection="3d")
        fig.colorbar(draw_deformed(ax, mesh, d, scale, stress), ax=ax, shrink=0.6,
                     label=label)
    else:
        from matplotlib.collections import LineCollection

        fig = Figure(figsize=(6, 7))
        ax = fig.subplots()
        ax.add_collection(LineCollection(X[mesh.elements], colors="0.7", linewidths=0.8))
        lines = LineCollection((X + scale * d)[mesh.elements], cmap="viridis", linewidths=2.0)
        lines.set_array(stress[mesh.elements].mean(axis=1))
        ax.add_collection(lines)
        fig.colorbar(lines, ax=ax, label=label)
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.set_xlabel("r (m)")
        ax.set_ylabel("z (m)")
    png = save_figure(fig, folder.file("static.png"), caption, dpi=110)
    return [vtu.name, png.name]
