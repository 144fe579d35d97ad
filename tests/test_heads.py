"""Domed tank ends (D122-D124): head geometry, the fuel and shell meshes of a domed tank, the
shell's membrane and junction response on curved meridians, static equilibrium."""

from __future__ import annotations

import math

import numpy as np
import pytest

from shell_problems import E, RHO
from tankfsi.case import CaseError, case_from_dict
from tankfsi.cells.measures import min_scaled_jacobian
from tankfsi.heads import Head
from tankfsi.mesh.axisymmetric import tank_meshes
from tankfsi.shells import (PressureLoad, ShellLoad, ShellSection, ShellStructure, Supports,
                            shell_stresses, solve_static)
from tankfsi.shells.meridian import meridian_mesh
from tankfsi.shells.structure import U_Z

R = 0.2
KLOEPPER = Head("torispherical", R, crown_radius=0.4, knuckle_radius=0.04)


# -- geometry ----------------------------------------------------------------------------------


@pytest.mark.parametrize("head, depth, volume, length", [
    (Head("hemispherical", R), R, 2 / 3 * math.pi * R**3, 0.5 * math.pi * R),
    (Head("ellipsoidal", R, 2.0), R / 2, 2 / 3 * math.pi * R**2 * R / 2, None),
    (Head("flat", R), 0.0, 0.0, R),
])
def test_head_depth_volume_length_closed_forms(head, depth, volume, length):
    """Closed forms: sphere (2/3) pi R^3, spheroid (2/3) pi R^2 d; tolerance 1e-10."""
    assert head.depth == pytest.approx(depth, rel=1e-12, abs=1e-15)
    assert head.volume == pytest.approx(volume, rel=1e-10, abs=1e-15)
    if length is not None:
        assert head.length == pytest.approx(length, rel=1e-10)


def _pappus_volume(head: Head, n: int = 200_000) -> float:
    """Volume under a dense polyline of the meridian, by Pappus' centroid theorem applied to
    each trapezoid between the curve and the axis (independent of the head's quadrature)."""
    rw = head.points(np.linspace(0.0, head.length, n + 1))
    r, w = rw[:, 0], rw[:, 1]
    dw = w[:-1] - w[1:]
    return float(np.sum(math.pi * dw * (r[:-1] ** 2 + r[:-1] * r[1:] + r[1:] ** 2) / 3))


@pytest.mark.parametrize("head", [KLOEPPER, Head("ellipsoidal", R, 2.0),
                                  Head("ellipsoidal", R, 1.2)])
def test_head_volume_against_polyline(head):
    """Reference: the frustum sum of a 200,000-segment meridian (error ~1e-10). Tol 1e-8."""
    assert head.volume == pytest.approx(_pappus_volume(head), rel=1e-8)


@pytest.mark.parametrize("head", [Head("hemispherical", R), Head("ellipsoidal", R, 2.0),
                                  KLOEPPER])
def test_head_meets_the_wall_tangentially_and_the_axis_square(head):
    """The meridian ends at (R, 0) with a vertical tangent and starts at (0, depth) with a
    horizontal one (finite differences over 1e-6 m of arc: slope ds / rho = 2e-5 for the
    2:1 ellipse, whose radius of curvature there is 0.05 m; tolerance 1e-4)."""
    L, ds = head.length, 1e-6
    a, b = head.points([L - ds, L])
    assert b == pytest.approx([R, 0.0], abs=1e-14)
    assert abs(b[0] - a[0]) / ds < 1e-4
    a, b = head.points([0.0, ds])
    assert a == pytest.approx([0.0, head.depth], abs=1e-14)
    assert abs(b[1] - a[1]) / ds < 1e-4


def test_torispherical_depth_formula():
    """The two centres are R_c - r_k apart: depth = R_c - sqrt((R_c - r_k)^2 - (R - r_k)^2)
    (1e-12); the DIN 28011 Kloepper head (R_c = D, r_k = 0.1 D) is 0.1935 D deep (the
    standard's rounded value, 2e-3)."""
    rc, rk = KLOEPPER.crown_radius, KLOEPPER.knuckle_radius
    assert KLOEPPER.depth == pytest.approx(rc - math.sqrt((rc - rk) ** 2 - (R - rk) ** 2),
                                           rel=1e-12)
    assert KLOEPPER.depth == pytest.approx(0.1935 * 2 * R, rel=2e-3)


# -- meshes of a domed tank --------------------------------------------------------------------


def _case(**tank):
    return case_from_dict({"tank": tank, "fuel": {"fill_height": 0.7},
                           "numerics": {"element_size": 0.02}})


@pytest.mark.parametrize("shape", ["hemispherical", "ellipsoidal", "torispherical"])
def test_domed_tank_meshes(shape):
    """Fuel volume = head + cylinder to 0.5% (faceting); no cell worse than the O-grid's
    135-degree corner (scaled Jacobian >= 0.7); the wetted head nodes on the exact meridian;
    the shell's bottom = the fuel's wetted head, node to node, supported at the junction."""
    case = _case(bottom=shape, top=shape)
    geo = case.geometry()
    fuel, shell = tank_meshes(case)
    assert fuel.volume() == pytest.approx(geo.fuel_volume, rel=5e-3)
    assert min_scaled_jacobian(fuel.space.cell_type, fuel.points, fuel.cells)[0] > 0.7 - 1e-9
    head = geo.bottom
    nodes = fuel.points[fuel.boundary_nodes("bottom")]
    s = np.linspace(0, head.length, 20001)
    curve = head.points(s)
    curve[:, 1] = head.depth - curve[:, 1]
    gap = np.min(np.linalg.norm(nodes[:, None, :] - curve[None, ::1, :], axis=2), axis=1)
    assert gap.max() < head.length / 20000
    bottom_shell = shell.points[np.unique(shell.elements[shell.part_elements("bottom")])]
    assert len(bottom_shell) == len(nodes)
    assert shell.points[shell.supports["bottom_edge"][0]] == pytest.approx([R, head.depth])
    top = shell.points[np.unique(shell.elements[shell.part_elements("top")])]
    assert top[:, 1].max() == pytest.approx(case.tank.height)
    assert shell.points[shell.supports["top_edge"][0]] == pytest.approx(
        [R, case.tank.height - geo.top.depth])


def test_flat_ends_unchanged_by_the_head_keys():
    """`bottom = "flat"` is the paper's tank: the same meshes as giving no head at all."""
    a, sa = tank_meshes(_case())
    b, sb = tank_meshes(_case(bottom="flat", top={"shape": "flat"}))
    assert np.array_equal(a.points, b.points) and np.array_equal(a.cells, b.cells)
    assert np.array_equal(sa.points, sb.points)


# -- the shell on curved meridians: membrane states and the junction ---------------------------

T, P, NU = 0.001, 1.0e5, 0.3  # R/t = 1000 for the vessels below (radius 1 m)


def _vessel(head: Head, length: float, n_head: int, grading: float = 1.0):
    """Closed vessel: the head, a cylinder of `length`, the head mirrored; internal pressure P
    on the director (inner) face; linear model; u_z fixed at the bottom apex only (the load
    is self-equilibrated). Head nodes graded towards the junction by `grading`."""
    d = head.depth
    rw = head.points(head.length * _graded(n_head, grading))
    bottom = np.column_stack([rw[:, 0], d - rw[:, 1]])
    bottom[-1] = (head.radius, d)
    parts = [bottom]
    if length > 0:
        z = d + length * _both_ends(2 * n_head, grading)
        parts.append(np.column_stack([np.full(len(z) - 2, head.radius), z[1:-1]]))
    top = bottom[::-1].copy()
    top[:, 1] = 2 * d + length - top[:, 1]
    points = np.vstack(parts + [top[1:] if length == 0 else top])
    mesh = meridian_mesh(points, T, "shell")
    s = ShellStructure(mesh, ShellSection.uniform(T, E, NU, RHO, len(points) - 1),
                       Supports.of({0: (U_Z,)}), linear=True)
    load = ShellLoad(PressureLoad.on_shell_nodes(mesh, {"shell": 0}, follower=False),
                     np.full(len(points), P))
    u = solve_static(s, load, 1).u
    return s, u, 0.5 * (points[:-1] + points[1:]), points


def _graded(n, ratio):
    """n + 1 fractions on [0, 1], sizes shrinking geometrically by `ratio` towards 1."""
    if ratio == 1.0:
        return np.linspace(0.0, 1.0, n + 1)
    sizes = ratio ** (-np.arange(n) / (n - 1))
    return np.concatenate([[0.0], np.cumsum(sizes) / sizes.sum()])


def _both_ends(n, ratio):
    half = 0.5 * _graded(n // 2, 1.0 / ratio)
    return np.concatenate([half, 1.0 - half[::-1][1:]])


def _membrane_resultants(head: Head, mid: np.ndarray):
    """N_phi = p R2 / 2, N_theta = p R2 (1 - R2 / (2 R1)) of a spheroid with semi-axes
    a = R (radial) and b = depth (Flugge; validation-references.md, membrane theory)."""
    a, b = head.radius, head.depth
    r, z = mid[:, 0], mid[:, 1] - b
    nr, nz = r / a**2, z / b**2
    r2 = r * np.hypot(nr, nz) / nr
    r1 = a**2 * b**2 * (r**2 / a**4 + z**2 / b**4) ** 1.5
    return P * r2 / 2, P * r2 * (1 - r2 / (2 * r1))


@pytest.mark.parametrize("aspect", [1.0, 2.0, 1.2])
def test_closed_spheroid_membrane_stresses(aspect):
    """A sphere (aspect 1) and oblate spheroids (a/b = 2: hoop compression -p a / t at the
    equator; a/b = 1.2: tension) under internal pressure: mid-surface stresses against the
    membrane solution within 1% on every element but the two at each apex (the axis element
    converges at second order, 0.6% at 200 elements), on three meshes (200, 400, 800
    elements per half), and the same at the equator on all three to 1%: no membrane locking
    on the curved meridian."""
    R1 = 1.0
    head = Head("hemispherical", R1) if aspect == 1.0 else Head("ellipsoidal", R1, aspect)
    equator = []
    for n in (200, 400, 800):
        s, u, mid, _ = _vessel(head, 0.0, n)
        st = shell_stresses(s, u)
        n_phi, n_theta = _membrane_resultants(head, mid)
        inner = slice(2, len(mid) - 2)
        assert st.meridional["mid"][inner] * T == pytest.approx(n_phi[inner], rel=1e-2)
        assert np.abs(st.hoop["mid"][inner] * T - n_theta[inner]).max() < 1e-2 * n_phi.max()
        k = int(np.argmin(np.abs(mid[:, 1] - head.depth)))
        equator.append(st.hoop["mid"][k] * T / (P * R1))
    expected = 1 - aspect**2 / 2
    assert equator == pytest.approx([expected] * 3, rel=1e-2)


def test_hemisphere_cylinder_junction_against_the_edge_solution():
    """Hemispherical head on a cylinder, equal thickness, internal pressure. Reference: the
    classical edge solution (Timoshenko & Woinowsky-Krieger, Theory of Plates and Shells,
    hemispherical head; Geckeler's approximation, error ~1/(beta R) = 2.5% of the
    discontinuity terms at R/t = 1000): the free expansions p R^2/(E t) (1 - nu/2) and
    p R^2/(2 E t)(1 - nu) are reconciled by Q0 = p / (8 beta), M0 = 0, so the junction moves
    by their mean and the cylinder's meridional moment peaks at beta x = pi/4 with
    0.3224 Q0 / beta. Tolerance 3% on three meshes (graded towards the junction)."""
    head = Head("hemispherical", 1.0)
    beta = (3 * (1 - NU**2) / T**2) ** 0.25
    Q0 = P / (8 * beta)
    free_cylinder = P / (E * T) * (1 - NU / 2)
    free_sphere = P / (2 * E * T) * (1 - NU)
    for n in (200, 400, 800):
        s, u, mid, points = _vessel(head, 2.0, n, grading=20.0)
        j = int(np.argmin(np.hypot(points[:, 0] - 1.0, points[:, 1] - head.depth)))
        assert u[3 * j] == pytest.approx(0.5 * (free_cylinder + free_sphere), rel=3e-2)
        st = shell_stresses(s, u)
        cylinder = (mid[:, 1] > head.depth) & (mid[:, 1] < head.depth + 1.0)
        moment = np.abs(st.resultants[cylinder, 2])
        assert moment.max() == pytest.approx(0.3224 * Q0 / beta, rel=3e-2)
        x_peak = mid[cylinder][np.argmax(moment), 1] - head.depth
        assert beta * x_peak == pytest.approx(math.pi / 4, abs=0.15)
        axial = max(st.meridional["inner"][cylinder].max(), st.meridional["outer"][cylinder].max())
        classical = P / (2 * T) + 6 * 0.3224 * Q0 / beta / T**2
        assert axial == pytest.approx(classical, rel=3e-2)


# -- static equilibrium of a domed tank --------------------------------------------------------


@pytest.mark.parametrize("model, tol", [("linear", 1e-6), ("nonlinear", 2e-4)])
def test_domed_tank_hydrostatic_reaction(tmp_path, model, tol):
    """10 g hydrostatic fuel load on a hemispherical-bottom tank: the supports' vertical
    reaction (internal forces at the supported DOFs) equals the weight in the frame of the
    fuel (rho a V of the fuel mesh) and of the shell: 1e-6 for the linear model; the follower
    load of the nonlinear model acts on the deformed tank, whose wetted volume is larger by
    ~5e-5 (wall bulge: measured 4.5e-5), so 2e-4 there."""
    from tankfsi.analyses.static import static_analysis
    from tankfsi.runfolder import RunFolder

    case = case_from_dict({"tank": {"bottom": "hemispherical"},
                           "numerics": {"element_size": 0.02, "structure_model": model}})
    s = static_analysis(case, RunFolder(tmp_path / "static"))
    weight = s["fuel_weight_in_frame_n"] + s["shell_weight_in_frame_n"]
    assert s["support_reaction_z_n"] == pytest.approx(weight, rel=tol)
    assert s["fuel_weight_in_frame_n"] == pytest.approx(
        case.fuel.density * 10 * 9.80665 * case.geometry().fuel_volume, rel=5e-3)
    assert "membrane_apex_stress_pa" in s and "linear_analytic_centre_deflection_m" not in s


# -- case errors -------------------------------------------------------------------------------


@pytest.mark.parametrize("raw, field, words", [
    ({"tank": {"bottom": {"shape": "torispherical", "knuckle_radius": 0.25}}},
     "tank.bottom.knuckle_radius", "below the tank radius"),
    ({"tank": {"top": {"shape": "torispherical", "crown_radius": 0.15}}},
     "tank.top.crown_radius", "must exceed the tank radius"),
    ({"tank": {"bottom": "hemispherical", "top": "hemispherical", "height": 0.4}},
     "tank.height", "leave no cylinder"),
    ({"tank": {"top": "hemispherical"}}, "fuel.fill_height", "top head's junction"),
    ({"tank": {"bottom": "hemispherical"}, "fuel": {"fill_height": 0.205}},
     "fuel.fill_height", "bottom head's junction"),
    ({"tank": {"bottom": "hemispherical"}, "baffles": {"count": 1, "heights": [0.15]}},
     "baffles.heights", "bottom head's junction"),
    ({"tank": {"bottom": "conical"}}, "tank.bottom.shape", "hemispherical"),
])
def test_head_errors_name_the_field(raw, field, words):
    with pytest.raises(CaseError) as err:
        case_from_dict(raw)
    fields = [p[0] for p in err.value.problems]
    assert field in fields, err.value.render()
    assert words in err.value.render()


def test_uniform_baffles_start_at_the_bottom_junction():
    """D123: above a domed bottom the spacing rule divides the cylinder's fuel column."""
    case = case_from_dict({"tank": {"bottom": "hemispherical"}, "baffles": {"count": 2}})
    heights = sorted(b.height for b in case.geometry().baffles)
    assert heights == pytest.approx([0.2 + 0.7 / 3, 0.2 + 1.4 / 3])


# -- the 3D model --------------------------------------------------------------------------------


@pytest.mark.parametrize("shape", ["hemispherical", "torispherical"])
def test_domed_3d_meshes(shape):
    """The swept O-grid (D124): fuel volume within 1.5% at h = 0.04 m (the flat bottom's
    polygonal cross-section alone is -0.64% there), no cell worse than the 135-degree corner,
    every face below the junction plane tagged bottom, the shell's junction ring and apex; the
    cell count known before meshing (the size limit and the sweeps' cost ranking use it)."""
    from tankfsi.mesh.cartesian3d import hexahedron_count
    from tankfsi.mesh.cartesian3d import tank_meshes as meshes_3d

    case = case_from_dict({"model": "3d", "tank": {"bottom": shape, "top": shape},
                           "fuel": {"fill_height": 0.5},
                           "numerics": {"element_size": 0.04, "edge_grading": 0.5}})
    geo = case.geometry()
    fuel, shell = meshes_3d(case)
    assert hexahedron_count(geo, 0.04, 0.5) == len(fuel.cells)  # counted without meshing
    assert fuel.volume() == pytest.approx(geo.fuel_volume, rel=1.5e-2)
    assert min_scaled_jacobian(fuel.space.cell_type, fuel.points, fuel.cells)[0] > 0.69
    head = fuel.points[fuel.boundary_nodes("bottom")]
    r = np.hypot(head[:, 0], head[:, 1])
    assert head[:, 2].min() == pytest.approx(0.0, abs=1e-12)
    assert head[:, 2].max() == pytest.approx(geo.bottom_junction, abs=1e-12)
    if shape == "hemispherical":  # every head node on the sphere about (0, 0, R)
        assert np.hypot(r, head[:, 2] - R) == pytest.approx(R, rel=1e-9)
    for ring, z in (("bottom_edge", geo.bottom_junction), ("top_edge", geo.top_junction)):
        x = shell.points[shell.supports[ring]]
        assert len(x) > 0 and np.allclose(x[:, 2], z)
    assert shell.points[shell.supports["top_centre"][0]] == pytest.approx([0, 0, 1.0])


def test_domed_3d_static_against_the_axisymmetric_model(tmp_path):
    """Hemispherical-bottom paper tank, 10 g hydrostatic load: the 3D model on a coarse mesh
    (h = 0.04 m) against the axisymmetric one on a fine mesh (h = 0.005 m). Apex deflection
    within 3% (measured -1.3%; the axisymmetric apex converges at second order from above:
    -9.7 / -8.5 / -8.0 micrometres at h = 0.02 / 0.01 / 0.005), the apex mid-surface stress
    within 1% (measured -0.15%), the wall's and the top plate's largest displacements within 1%
    (+0.2%, +0.5%). The surface stresses at the apex are not compared: both meshes bend
    spuriously there (+-7%, the faceted apex), with opposite signs."""
    from tankfsi.analyses.static import static_analysis
    from tankfsi.runfolder import RunFolder

    raw = {"tank": {"bottom": "hemispherical"},
           "numerics": {"edge_grading": 0.5, "structure_element_size": 0.05}}
    out = {}
    for model, h in (("3d", 0.04), ("axisymmetric", 0.005)):
        case = case_from_dict(raw | {"model": model, "numerics": raw["numerics"]
                                     | {"element_size": h}})
        out[model] = static_analysis(case, RunFolder(tmp_path / model))
    a, b = out["3d"], out["axisymmetric"]
    for s in (a, b):  # the follower load on the bulged wall: ~5e-5 (see above)
        assert s["support_reaction_z_n"] == pytest.approx(
            s["fuel_weight_in_frame_n"] + s["shell_weight_in_frame_n"], rel=2e-4)
    assert a["bottom_centre_deflection_m"] == pytest.approx(b["bottom_centre_deflection_m"],
                                                            rel=3e-2)
    assert a["bottom_centre_von_mises_pa"]["mid"] == pytest.approx(
        b["bottom_centre_von_mises_pa"]["mid"], rel=1e-2)
    for part in ("wall", "top"):
        assert a["parts_max_displacement_m"][part] == pytest.approx(
            b["parts_max_displacement_m"][part], rel=1e-2)


# -- wet modes against an independent reference ----------------------------------------------------


def test_hemispherical_bottom_wet_modes_against_an_independent_reference(tmp_path):
    """The shipped hemispherical-bottom case (clamped junction rings, fill 0.9 m, h = 0.01 m):
    the first seven wet axisymmetric modes against an independent model (scikit-fem: the
    walls as axisymmetric elastic solids, quadratic elements, 8 layers through the
    thickness, 1 mm long; incompressible fuel by a P2 pressure added mass;
    benchmarks/wet_modes_reference.py, converged to 0.1%). Tolerance 3% (issue 15); the fuel's
    share of the kinetic energy within 0.02; the same dominant part (dome = bottom) where the
    reference's structural kinetic energy is clearly in one part (> 75%: ours counts the fuel
    a part carries with it, so the dome-wall modes near 55/45 split differently)."""
    import json
    from pathlib import Path

    from tankfsi.analyses.modes import modes_analysis
    from tankfsi.case import load_case
    from tankfsi.runfolder import RunFolder

    root = Path(__file__).resolve().parents[1]
    reference = json.loads((root / "tests/data/wet_modes_hemispherical_bottom.json").read_text())
    wet = reference["wet"][:7]
    case = load_case(root / "cases/domes/hemispherical_bottom.toml")
    summary = modes_analysis(case, RunFolder(tmp_path / "modes"), wet=True, count=7)
    modes = summary["sets"][0]["modes"]
    for ours, ref in zip(modes, wet):
        assert ours["frequency_hz"] == pytest.approx(ref["f_hz"], rel=3e-2)
        assert ours["fuel_energy_share"] == pytest.approx(ref["fuel_kinetic_energy_share"],
                                                          abs=0.02)
        if max(ref["kinetic_energy_share"].values()) > 0.75:
            part = ref["dominant_part"]
            assert ours["dominant_part"] == {"dome": "bottom"}.get(part, part)
