"""Independent reference for the axisymmetric (n = 0) dry and wet (fuel-loaded) modes of a
clamped tank with a hemispherical or flat bottom (issue 15's wet-mode check; D155-D159).

Built on scikit-fem and gmsh only: it imports nothing of tankfsi, and uses no shell theory.

Structure (D155): every part (bottom plate or hemispherical dome, cylindrical wall, top plate)
is a thin axisymmetric elastic solid in the r-z plane: the region X(s) + eta n(s) about its
mid-surface meridian X(s) (R is the mid-surface radius), -t/2 <= eta <= t/2, meshed by
quadratic 9-node quadrilaterals (isoparametric, so the dome is curved) with `layers` >= 2
elements through the thickness. Linear axisymmetric elasticity with the r-weighted weak form,
strains (e_rr, e_zz, e_tt, g_rz) = (du_r/dr, du_z/dz, u_r/r, du_r/dz + du_z/dr); u_r = 0 on
the axis. A clamped junction ring fixes every displacement on the part's end cross-section
through the mid-surface junction point (displacements and rotation zero); the clamps separate
the parts, which are coupled only through the fuel. No torsion (u_theta decouples at n = 0).

Fuel (D156): incompressible, inviscid, linear: Laplace's equation for the pressure on the
axisymmetric fuel region bounded by the wetted mid-surfaces, the axis and the free surface
z = H_F (p = 0, no gravity waves), with dp/dn = -rho_f a_n on the wetted surfaces; quadratic
triangles (gmsh, order 2) whose wetted boundary nodes coincide with the structure's
mid-surface nodes, so that the structural displacement on the interface is exactly the P2
trace (the pressure loads the solid along its mid-surface line). With
K_f = int grad p . grad q r dA and G = int q (N . n) r ds the fuel gives the
added mass M_a = rho_f G^T K_f^-1 G on the wetted structural DOFs, applied as an operator
(never formed). Generalized eigenproblem K phi = omega^2 (M + M_a) phi, shift-invert at 0.

Checks (printed): (a) the dry clamped circular plate, a = 0.2 m, t = 2.5 mm, modes 1-4 against
Kirchhoff's lambda^2 (Leissa, NASA SP-160, Table 2.1) and its first-order Mindlin correction,
on the tank's meshes and on meshes graded toward the clamp; (b) the paper's flat-bottom tank,
dry and wet, against tankfsi's axisymmetric shell-and-fuel model (values quoted, not imported),
and the added mass of a rigid axial lift of the wetted parts against the fuel's mass (exact:
the pressure is then linear); (c) three meshes of the hemispherical-bottom tank (element length
and layer thickness halved each time, D157) with the observed order of convergence; (d) the
fuel bounded by the inner surfaces instead of the mid-surfaces (the size of that idealisation).
Modes are named by the part with the most kinetic energy (D158). The JSON (D159) holds the
finest-mesh modes of the hemispherical-bottom tank with their shapes.

Run: python benchmarks/wet_modes_reference.py [--quick] [--json PATH]
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import re
import time
from dataclasses import dataclass, replace
from pathlib import Path

import gmsh
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.spatial import cKDTree
from skfem import (Basis, BilinearForm, ElementQuad2, ElementTriP2, ElementVector, FacetBasis,
                   MeshQuad1, MeshQuad2, MeshTri2, asm)

ROOT = Path(__file__).resolve().parents[1]
JSON_OUT = ROOT / "tests" / "data" / "wet_modes_hemispherical_bottom.json"

# The paper's tank (Table I) and the hemispherical-bottom variant of issue 15, SI units.
R = 0.2            # mid-surface radius, m
T = 0.0025         # wall, dome and plate thickness, m
E = 7.24e10        # Pa
NU = 0.33
RHO_S = 2780.0     # kg/m^3
RHO_F = 815.0      # kg/m^3
H_F = 0.9          # fill height above the lowest point, m
TOP_Z = 1.0        # top plate mid-surface, m

# tankfsi 0.1.0, axisymmetric shell + fuel added mass, undeformed state, on the case's default
# mesh and on a finer one: `tankfsi modes cases/paper/no_baffle.toml --dry --wet --count 8
# -o OUT [--set numerics.element_size=0.005]` (docs/validation.md quotes the 3D model's wet
# (0,1) mode, 20.25 Hz). Quoted here, not imported: (frequency in Hz, the part tankfsi names).
TANKFSI_FLAT = {
    0.01: {"dry": [(158.60, "bottom"), (158.67, "top"), (618.33, "bottom"), (621.87, "top"),
                   (1389.88, "bottom"), (1410.10, "top"), (2480.65, "bottom"), (2488.09, "wall")],
           "wet": [(20.23, "bottom"), (158.67, "top"), (220.60, "bottom"), (410.27, "wall"),
                   (621.87, "top"), (634.75, "bottom"), (743.38, "wall"), (985.10, "wall")]},
    0.005: {"dry": [(158.53, "bottom"), (158.55, "top"), (616.91, "bottom"), (617.80, "top"),
                    (1381.55, "bottom"), (1386.54, "top"), (2451.76, "bottom"),
                    (2468.12, "top")],
            "wet": [(20.23, "bottom"), (158.55, "top"), (220.14, "bottom"), (410.16, "wall"),
                    (617.80, "top"), (631.81, "bottom"), (742.37, "wall"), (984.50, "wall")]},
}


def _machine_info():
    spec = importlib.util.spec_from_file_location("machine_info",
                                                  Path(__file__).with_name("machine_info.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# ---------------------------------------------------------------- geometry of the parts


@dataclass(frozen=True)
class Part:
    """A shell part by its mid-surface meridian X(s), 0 <= s <= length, with the unit normal
    n(s); `breaks` are arc lengths that must be element boundaries (the fill height on the
    wall), `axis_start`: s = 0 lies on the axis; both ends not on the axis are clamped;
    `wet`: (s0, s1) of the wetted stretch or None, `wet_eta`: the wetted side (0: the
    mid-surface, D156; +-t/2: a surface)."""
    name: str
    kind: str            # "plate", "dome", "wall"
    z0: float            # plate: height; dome: lowest point; wall: lower end
    length: float
    breaks: tuple = ()
    axis_start: bool = False
    wet: tuple | None = None
    wet_eta: float = 0.0

    def point(self, s, eta):
        if self.kind == "plate":
            return s, self.z0 + eta + 0 * s
        if self.kind == "wall":
            return R + eta + 0 * s, self.z0 + s
        theta = s / R                     # dome: sphere of radius R centred at (0, z0 + R)
        rho = R + eta
        return rho * np.sin(theta), self.z0 + R - rho * np.cos(theta)

    def normal(self, s):
        if self.kind == "plate":
            return np.zeros_like(s), np.ones_like(s)
        if self.kind == "wall":
            return np.ones_like(s), np.zeros_like(s)
        return np.sin(s / R), -np.cos(s / R)


def hemispherical_tank(wet_side: str = "mid") -> list[Part]:
    """Dome, wall, top plate. wet_side "mid": the fuel fills the mid-surfaces (as in a shell
    model); "inner": it fills the inner surfaces (the solid's true wetted boundary)."""
    eta = 0.0 if wet_side == "mid" else -0.5 * T
    quarter = 0.5 * np.pi * R
    dome = Part("dome", "dome", 0.0, quarter, axis_start=True, wet=(0.0, quarter), wet_eta=eta)
    wall = Part("wall", "wall", R, TOP_Z - R, breaks=(H_F - R,), wet=(0.0, H_F - R), wet_eta=eta)
    top = Part("top", "plate", TOP_Z, R, axis_start=True)
    return [dome, wall, top]


def flat_tank(wet_side: str = "mid") -> list[Part]:
    """Bottom plate, wall, top plate (the paper's tank); wet_side as hemispherical_tank."""
    if wet_side == "mid":
        bottom = Part("bottom", "plate", 0.0, R, axis_start=True, wet=(0.0, R))
        wall = Part("wall", "wall", 0.0, TOP_Z, breaks=(H_F,), wet=(0.0, H_F))
    else:
        half = 0.5 * T
        bottom = Part("bottom", "plate", 0.0, R, breaks=(R - half,), axis_start=True,
                      wet=(0.0, R - half), wet_eta=half)
        wall = Part("wall", "wall", 0.0, TOP_Z, breaks=(half, H_F), wet=(half, H_F),
                    wet_eta=-half)
    top = Part("top", "plate", TOP_Z, R, axis_start=True)
    return [bottom, wall, top]


def plate_alone(wet_side: str = "mid") -> list[Part]:
    return [Part("plate", "plate", 0.0, R, axis_start=True)]


def meridian_nodes(part: Part, h: float, graded: bool = False) -> np.ndarray:
    """Element boundaries along s: uniform within each stretch between breaks, <= h long;
    `graded` adds nodes at h/2, h/4, ..., h/1024 from every clamped end (dry checks only: the
    fuel mesh matches uniform stretches)."""
    cuts = [0.0, *part.breaks, part.length]
    pieces = [np.linspace(a, b, max(1, int(np.ceil((b - a) / h - 1e-9))) + 1)
              for a, b in zip(cuts[:-1], cuts[1:])]
    if graded:
        steps = h * 0.5 ** np.arange(1, 11)
        pieces.append(part.length - steps)
        if not part.axis_start:
            pieces.append(steps)
    return np.unique(np.concatenate(pieces))


# ---------------------------------------------------------------- structure (D155)


@dataclass
class SolidPart:
    part: Part
    basis: Basis
    K: sp.csr_matrix
    M: sp.csr_matrix
    s: np.ndarray        # meridian coordinate of every DOF
    eta: np.ndarray      # thickness coordinate of every DOF
    comp: np.ndarray     # 0: u_r, 1: u_z
    fixed: np.ndarray    # DOFs fixed by the clamps and the axis


LAM = E * NU / ((1 + NU) * (1 - 2 * NU))
MU = E / (2 * (1 + NU))


def _strains(u, r):
    g = u.grad
    return g[0][0], g[1][1], u.value[0] / r, g[0][1] + g[1][0]


@BilinearForm
def _stiffness(u, v, w):
    r = w.x[0]
    a, b, c, d = _strains(u, r)
    e, f, g, k = _strains(v, r)
    return (LAM * (a + b + c) * (e + f + g) + 2 * MU * (a * e + b * f + c * g) + MU * d * k) * r


@BilinearForm
def _mass(u, v, w):
    return RHO_S * (u.value[0] * v.value[0] + u.value[1] * v.value[1]) * w.x[0]


def solid_part(part: Part, h: float, layers: int, graded: bool = False) -> SolidPart:
    s_nodes = meridian_nodes(part, h, graded)
    eta_nodes = np.linspace(-0.5 * T, 0.5 * T, layers + 1)
    param = MeshQuad2.from_mesh(MeshQuad1.init_tensor(s_nodes, eta_nodes))
    r, z = part.point(param.doflocs[0], param.doflocs[1])
    mesh = replace(param, doflocs=np.vstack([r, z]))
    element = ElementVector(ElementQuad2())
    basis = Basis(mesh, element, intorder=5)
    pbasis = Basis(param, element, intorder=2)   # same DOF numbering, (s, eta) locations
    s, eta = pbasis.doflocs
    comp = np.zeros(basis.N, dtype=int)
    comp[basis.split_indices()[1]] = 1
    tol = 1e-9
    clamped = np.abs(s - part.length) < tol
    if part.axis_start:
        fixed = clamped | ((np.abs(s) < tol) & (comp == 0))
    else:
        fixed = clamped | (np.abs(s) < tol)
    return SolidPart(part, basis, asm(_stiffness, basis).tocsr(), asm(_mass, basis).tocsr(),
                     s, eta, comp, np.flatnonzero(fixed))


# ---------------------------------------------------------------- fuel (D156)


def fuel_mesh(parts: list[Part], h: float, h_inner: float) -> MeshTri2:
    """Quadratic triangles of the fuel region bounded by the wetted mid-surfaces, the free
    surface and the axis; the wetted curves carry the structure's meridian nodes."""
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.model.add("fuel")
    occ = gmsh.model.geo
    bottom, wall = [p for p in parts if p.wet is not None]
    r_b, z_b = bottom.point(np.array(bottom.wet), bottom.wet_eta)
    r_w, z_w = wall.point(np.array(wall.wet), wall.wet_eta)
    if abs(r_b[1] - r_w[0]) + abs(z_b[1] - z_w[0]) > 1e-12 or abs(z_w[1] - H_F) > 1e-12:
        raise ValueError("the wetted stretches of bottom and wall do not meet")
    pole = occ.addPoint(r_b[0], z_b[0], 0)
    corner = occ.addPoint(r_b[1], z_b[1], 0)
    top_wall = occ.addPoint(r_w[1], H_F, 0)
    top_axis = occ.addPoint(0.0, H_F, 0)
    if bottom.kind == "dome":
        centre = occ.addPoint(0.0, bottom.z0 + R, 0)
        c_bottom = occ.addCircleArc(pole, centre, corner)
    else:
        c_bottom = occ.addLine(pole, corner)
    c_wall = occ.addLine(corner, top_wall)
    c_surface = occ.addLine(top_wall, top_axis)
    c_axis = occ.addLine(top_axis, pole)
    loop = occ.addCurveLoop([c_bottom, c_wall, c_surface, c_axis])
    occ.addPlaneSurface([loop])
    for curve, part in ((c_bottom, bottom), (c_wall, wall)):
        nodes = meridian_nodes(part, h)
        inside = (nodes >= part.wet[0] - 1e-12) & (nodes <= part.wet[1] + 1e-12)
        occ.mesh.setTransfiniteCurve(curve, int(np.sum(inside)))
    occ.synchronize()
    field = gmsh.model.mesh.field
    dist = field.add("Distance")
    field.setNumbers(dist, "CurvesList", [c_bottom, c_wall])
    field.setNumber(dist, "Sampling", 400)
    thr = field.add("Threshold")
    field.setNumber(thr, "InField", dist)
    field.setNumber(thr, "SizeMin", h)
    field.setNumber(thr, "SizeMax", h_inner)
    field.setNumber(thr, "DistMin", h)
    field.setNumber(thr, "DistMax", 4 * h_inner)
    field.setAsBackgroundMesh(thr)
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    gmsh.option.setNumber("Mesh.ElementOrder", 2)
    gmsh.model.mesh.generate(2)
    tags, coords, _ = gmsh.model.mesh.getNodes()
    _, node_tags = gmsh.model.mesh.getElementsByType(9)      # 6-node triangles
    gmsh.finalize()
    index = np.zeros(int(tags.max()) + 1, dtype=np.int64)
    index[tags.astype(np.int64)] = np.arange(len(tags))
    t = index[node_tags.astype(np.int64)].reshape(-1, 6).T
    p = coords.reshape(-1, 3)[:, :2].T
    used = np.unique(t)
    renum = -np.ones(p.shape[1], dtype=np.int64)
    renum[used] = np.arange(len(used))
    return MeshTri2(np.ascontiguousarray(p[:, used]), np.ascontiguousarray(renum[t]))


@BilinearForm
def _laplace(p, q, w):
    return (p.grad[0] * q.grad[0] + p.grad[1] * q.grad[1]) * w.x[0]


@dataclass
class Fuel:
    lu: object           # LU of K_f on the DOFs off the free surface
    G: sp.csr_matrix     # (free fuel DOFs) x (global structural DOFs)

    def added_mass(self, x: np.ndarray) -> np.ndarray:
        return RHO_F * (self.G.T @ self.lu.solve(self.G @ x))


def fuel(parts: list[SolidPart], offsets: list[int], n_struct: int, h: float,
         h_inner: float) -> tuple[Fuel, int]:
    mesh = fuel_mesh([sp_.part for sp_ in parts], h, h_inner)
    basis = Basis(mesh, ElementTriP2(), intorder=4)
    x, z = mesh.p
    tol = 1e-9
    surface = mesh.facets_satisfying(lambda y: np.abs(y[1] - H_F) < tol)
    axis = mesh.facets_satisfying(lambda y: np.abs(y[0]) < tol)
    wetted = np.setdiff1d(mesh.boundary_facets(), np.concatenate([surface, axis]))
    fb = FacetBasis(mesh, ElementTriP2(), facets=wetted, intorder=5)
    Kf = asm(_laplace, basis).tocsr()
    dirichlet = basis.get_dofs(surface).all()
    free = np.setdiff1d(np.arange(basis.N), dirichlet)
    rows, cols, vals = [], [], []
    wet_dofs = np.unique(fb.get_dofs(wetted).all())
    locs = basis.doflocs[:, wet_dofs].T
    for c in (0, 1):
        Gc = asm(BilinearForm(lambda u, v, w, c=c: u * v * w.n[c] * w.x[0]), fb).tocsc()
        Gc = Gc[:, wet_dofs]
        # the structural DOF of component c at each wetted fuel node (mid-surface, wetted)
        target = np.full(len(wet_dofs), -1)
        for part, off in zip(parts, offsets):
            if part.part.wet is None:
                continue
            sel = np.flatnonzero((part.comp == c)
                                 & (np.abs(part.eta - part.part.wet_eta) < 1e-12))
            tree = cKDTree(part.basis.doflocs[:, sel].T)
            d, j = tree.query(locs)
            hit = d < 1e-8
            target[hit] = off + sel[j[hit]]
        if np.any(target < 0):
            raise RuntimeError(f"{np.sum(target < 0)} wetted fuel nodes match no structural node")
        coo = Gc.tocoo()
        rows.append(coo.row)
        cols.append(target[coo.col])
        vals.append(coo.data)
    G = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(basis.N, n_struct))[free]
    return Fuel(spla.splu(Kf[free][:, free].tocsc()), G), int(basis.N)


# ---------------------------------------------------------------- eigenproblem


@dataclass
class Mode:
    f_hz: float
    dominant: str
    shares: dict         # structural kinetic energy share of each part
    fuel_share: float    # fuel share of the total kinetic energy
    peak_z: float        # height of the largest mid-surface normal displacement, m
    half_waves: int      # half-waves of the normal displacement along the dominant part
    profile: dict        # part -> (s, r, z, normal displacement / its largest magnitude)


def modes(kind: str, h: float, layers: int, wet: bool, count: int, wet_side: str = "mid",
          h_inner: float | None = None, graded: bool = False) -> tuple[list[Mode], dict]:
    if graded and wet:
        raise ValueError("graded meshes are for the dry checks (the fuel mesh needs uniform"
                         " stretches)")
    geometry = {"hemispherical": hemispherical_tank, "flat": flat_tank,
                "plate": plate_alone}[kind](wet_side)
    parts = [solid_part(p, h, layers, graded) for p in geometry]
    offsets = np.cumsum([0] + [p.basis.N for p in parts])
    n = int(offsets[-1])
    K = sp.block_diag([p.K for p in parts]).tocsr()
    M = sp.block_diag([p.M for p in parts]).tocsr()
    fixed = np.concatenate([off + p.fixed for p, off in zip(parts, offsets)])
    free = np.setdiff1d(np.arange(n), fixed)
    info = {"structural_dofs": int(len(free)), "fuel_dofs": 0}
    fluid = None
    if wet:
        fluid, info["fuel_dofs"] = fuel(parts, list(offsets[:-1]), n, h,
                                        h_inner or 4 * h)
    Kff, Mff = K[free][:, free].tocsc(), M[free][:, free].tocsr()
    lu = spla.splu(Kff)

    def mass(x):
        y = Mff @ x
        if fluid is not None:
            full = np.zeros(n)
            full[free] = x
            y = y + fluid.added_mass(full)[free]
        return y

    B = spla.LinearOperator(Kff.shape, matvec=mass, dtype=float)
    Op = spla.LinearOperator(Kff.shape, matvec=lu.solve, dtype=float)
    start = np.random.default_rng(0).standard_normal(Kff.shape[0])   # reproducible digits
    w2, vec = spla.eigsh(Kff, k=count, M=B, sigma=0.0, OPinv=Op, which="LM", tol=1e-12,
                         v0=start)
    order = np.argsort(w2)
    result = []
    for i in order:
        phi = np.zeros(n)
        phi[free] = vec[:, i]
        result.append(_describe(w2[i], phi, parts, offsets, fluid))
    return result, info


def rigid_lift_added_mass(kind: str, h: float, layers: int) -> tuple[float, float]:
    """u^T M_a u for u = a unit axial translation of the wetted parts, and the exact value:
    the fuel then moves as a rigid body (p = rho_f a (H_F - z), linear, so P2 holds it
    exactly), and u^T M_a u is the fuel's mass over 2 pi (the weak forms carry r, not 2 pi r)."""
    geometry = {"hemispherical": hemispherical_tank, "flat": flat_tank}[kind]()
    parts = [solid_part(p, h, layers) for p in geometry]
    offsets = np.cumsum([0] + [p.basis.N for p in parts])
    fluid, _ = fuel(parts, list(offsets[:-1]), int(offsets[-1]), h, 4 * h)
    u = np.zeros(int(offsets[-1]))
    for p, off in zip(parts, offsets):
        if p.part.wet is not None:
            u[off + np.flatnonzero(p.comp == 1)] = 1.0
    if kind == "flat":
        volume = R**2 / 2 * H_F
    else:
        volume = R**3 / 3 + R**2 / 2 * (H_F - R)
    return float(u @ fluid.added_mass(u)), RHO_F * volume


def matching(mode: Mode, others: list[Mode]) -> Mode:
    """The mode of `others` (another mesh) with the same dominant part nearest in frequency."""
    same = [m for m in others if m.dominant == mode.dominant] or others
    return min(same, key=lambda m: abs(m.f_hz - mode.f_hz))


def _describe(w2, phi, parts, offsets, fluid) -> Mode:
    energies, profile = {}, {}
    for p, off in zip(parts, offsets):
        u = phi[off:off + p.basis.N]
        energies[p.part.name] = float(u @ (p.M @ u))
        on_mid = np.abs(p.eta) < 1e-12
        ir = np.flatnonzero(on_mid & (p.comp == 0))
        iz = np.flatnonzero(on_mid & (p.comp == 1))
        ir, iz = ir[np.argsort(p.s[ir])], iz[np.argsort(p.s[iz])]   # the same nodes, by s
        nr, nz = p.part.normal(p.s[ir])
        profile[p.part.name] = (p.s[ir], *p.basis.doflocs[:, ir], u[ir] * nr + u[iz] * nz)
    peak_part = max(profile, key=lambda k: np.max(np.abs(profile[k][3])))
    un = profile[peak_part][3]
    j = int(np.argmax(np.abs(un)))
    scale = un[j]
    profile = {k: (s_, r_, z_, v / scale) for k, (s_, r_, z_, v) in profile.items()}
    structure = sum(energies.values())
    fuel_ke = float(phi @ fluid.added_mass(phi)) if fluid is not None else 0.0
    shares = {k: v / structure for k, v in energies.items()}
    dominant = max(shares, key=shares.get)
    return Mode(float(np.sqrt(w2) / (2 * np.pi)), dominant, shares,
                fuel_ke / (structure + fuel_ke), float(profile[peak_part][2][j]),
                _half_waves(profile[dominant][3]), profile)


def _half_waves(v: np.ndarray) -> int:
    """Lobes of v along the meridian: sign changes between values above 10% of its largest."""
    big = v[np.abs(v) > 0.1 * np.max(np.abs(v))]
    return int(np.sum(np.diff(np.sign(big)) != 0)) + 1


# ---------------------------------------------------------------- checks and report


# Clamped circular plate, axisymmetric modes: lambda^2 = omega a^2 sqrt(rho t / D)
# (Leissa, Vibration of Plates, NASA SP-160, 1969, Table 2.1).
PLATE_LAMBDA2 = np.array([10.2158, 39.771, 89.104, 158.183])


def plate_analytic() -> tuple[np.ndarray, np.ndarray]:
    """Kirchhoff frequencies of the clamped plate (a = R, thickness T) and the same with the
    first-order transverse-shear and rotary-inertia correction of a Mindlin plate,
    f (1 - (k t)^2 / 24 (1 + 2 / (kappa (1 - nu)))), k = lambda / a, kappa = 5/6 (an estimate:
    k is the wavenumber of the Kirchhoff mode's Bessel part)."""
    D = E * T**3 / (12 * (1 - NU**2))
    f = PLATE_LAMBDA2 / (2 * np.pi * R**2) * np.sqrt(D / (RHO_S * T))
    k2 = PLATE_LAMBDA2 / R**2
    return f, f * (1 - k2 * T**2 / 24 * (1 + 2 / (5 / 6 * (1 - NU))))


def _row(cells, widths):
    return "  ".join(str(c).rjust(w) for c, w in zip(cells, widths))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="coarser meshes (a smoke run)")
    parser.add_argument("--count", type=int, default=10, help="modes per problem")
    parser.add_argument("--json", type=Path, default=JSON_OUT, help="output JSON")
    args = parser.parse_args()
    mi = _machine_info()
    print(f"machine: {mi.machine_line()}; {mi.load()}")
    # element length along the meridian and layers through the thickness, both halved (D157)
    meshes = [(0.016, 2), (0.008, 4), (0.004, 8)] if args.quick else \
        [(0.004, 2), (0.002, 4), (0.001, 8)]
    t_start = time.perf_counter()

    print("\n(a) dry clamped circular plate, a = 0.2 m, t = 2.5 mm (axisymmetric solid), modes"
          " 1-4 vs Kirchhoff (lambda^2 of Leissa) and its first-order Mindlin correction")
    kirchhoff, mindlin = plate_analytic()
    print("  Kirchhoff Hz: " + "  ".join(f"{f:9.2f}" for f in kirchhoff))
    print("  Mindlin est.: " + "  ".join(f"{f:9.2f}" for f in mindlin))
    plate = {}
    # the meshes of the tank, then the same element lengths with 2 layers, graded toward the
    # clamp (the order of the meridian's convergence without the clamp-corner singularity)
    for graded in (False, True):
        for h, layers in meshes:
            layers = 2 if graded else layers
            fs = [m.f_hz for m in modes("plate", h, layers, wet=False, count=4, graded=graded)[0]]
            plate[graded, h] = fs
            label = f"{1e3 * h:.0f} mm x {layers}" + (", graded" if graded else "")
            print(f"  {label:>21}: " + "  ".join(
                f"{f:9.3f} ({100 * (f / k - 1):+.3f}%)" for f, k in zip(fs, kirchhoff)))
        f1, f2, f3 = (plate[graded, h][0] for h, _ in meshes)
        print(f"  {'graded' if graded else 'uniform'} meshes: mode 1 observed order"
              f" {np.log2((f1 - f2) / (f2 - f3)):.2f}")

    print("\n(b) flat-bottom paper tank (D = 0.4 m, H = 1.0 m, H_F = 0.9 m), finest mesh,"
          " vs tankfsi's axisymmetric shell model")
    h, layers = meshes[-1]
    dry, _ = modes("flat", h, layers, wet=False, count=args.count + 2)
    wet, info = modes("flat", h, layers, wet=True, count=args.count)
    flat = {"dry_hz": [round(m.f_hz, 4) for m in dry], "wet_hz": [round(m.f_hz, 4) for m in wet],
            "tankfsi_hz": {f"element_size_{size}_m": {state: [f for f, _ in modes_]
                                                      for state, modes_ in lists.items()}
                           for size, lists in TANKFSI_FLAT.items()}}
    print("  each tankfsi mode against the reference's mode of the same part within 5%, else the"
          " nearest in frequency; part: tankfsi's / the reference's (most kinetic energy)")
    widths = (9, 5, 9, 9, 8, 15, 6)
    print(_row(("tankfsi h", "state", "tankfsi", "here", "diff", "part", "fuel"), widths))
    for size, lists in TANKFSI_FLAT.items():
        for state, ours in (("dry", dry), ("wet", wet)):
            for f, part in lists[state]:
                m = min(ours, key=lambda x: abs(x.f_hz - f))
                same = [x for x in ours if x.dominant == part and abs(x.f_hz / f - 1) < 0.05]
                m = min(same, key=lambda x: abs(x.f_hz - f)) if same else m
                print(_row((f"{size} m", state, f"{f:.2f}", f"{m.f_hz:.2f}",
                            f"{100 * (m.f_hz / f - 1):+.2f}%", f"{part} / {m.dominant}",
                            f"{100 * m.fuel_share:.0f}%"), widths))
    print(f"  ({info['structural_dofs']} structural, {info['fuel_dofs']} fuel DOFs)")
    print("  added mass of a rigid axial lift of the wetted parts against the fuel's mass / 2 pi:")
    for kind in ("flat", "hemispherical"):
        got, exact = rigid_lift_added_mass(kind, *meshes[0])
        print(f"    {kind}, {1e3 * meshes[0][0]:.0f} mm mesh: {got:.6f} vs {exact:.6f} kg/rad"
              f" ({got / exact - 1:+.1e})")

    print("\n(c) hemispherical-bottom tank: dome R = 0.2 m (lowest point z = 0, junction"
          " z = 0.2 m), wall to z = 1.0 m, flat top, H_F = 0.9 m")
    table = []
    for h, layers in meshes:
        t0 = time.perf_counter()
        dry, _ = modes("hemispherical", h, layers, wet=False, count=args.count)
        wet, info = modes("hemispherical", h, layers, wet=True, count=args.count)
        table.append((h, layers, dry, wet, info, time.perf_counter() - t0))
    print("  dry and wet modes sorted separately; part: most structural kinetic energy;"
          " fuel: fuel share of the kinetic energy;\n  lobes: half-waves of the wet mode's normal"
          " displacement along that part; peak z: height of its largest normal displacement (m)")
    widths = (4, 15, 9, 6, 9, 6, 5, 5, 7)
    print(_row(("mode", "mesh", "dry Hz", "part", "wet Hz", "part", "fuel", "lobes", "peak z"),
               widths))
    for i in range(args.count):
        for h, layers, dry, wet, info, _ in table:
            w = wet[i]
            print(_row((i + 1, f"{1e3 * h:.0f} mm x {layers}", f"{dry[i].f_hz:.2f}",
                        dry[i].dominant, f"{w.f_hz:.2f}", w.dominant,
                        f"{100 * w.fuel_share:.0f}%", w.half_waves, f"{w.peak_z:.3f}"), widths))
    convergence = []
    for label, key in (("dry", 2), ("wet", 3)):
        finest = table[-1][key]
        for i, m in enumerate(finest):
            f1, f2 = (matching(m, row[key]).f_hz for row in table[:2])
            f3 = m.f_hz
            ratio = (f1 - f2) / (f2 - f3) if f2 != f3 else np.inf
            p = float(np.log2(ratio)) if ratio > 0 else float("nan")
            convergence.append({"mode": i + 1, "state": label, "part": m.dominant,
                                "hz": [round(f1, 4), round(f2, 4), round(f3, 4)],
                                "spread_percent": round(100 * (max(f1, f2, f3) - min(f1, f2, f3))
                                                        / f3, 4),
                                "last_change_percent": round(100 * (f3 - f2) / f3, 4),
                                "order": round(p, 3)})
    print("\nconvergence over the three meshes (finest-mesh modes; on the coarser meshes the mode"
          " of the same dominant part nearest in frequency):")
    print("  state mode  part   spread  last change  observed order")
    for c in convergence:
        print(f"  {c['state']:>5} {c['mode']:4d} {c['part']:>5} {c['spread_percent']:7.3f}%"
              f" {c['last_change_percent']:+10.3f}%  {c['order']:6.2f}")
    for h, layers, _, _, info, secs in table:
        print(f"  h = {1e3 * h:.0f} mm x {layers} layers: {info['structural_dofs']} structural,"
              f" {info['fuel_dofs']} fuel DOFs, dry + wet {secs:.1f} s")

    h, layers = meshes[1]
    print(f"\n(d) the fuel bounded by the inner surfaces instead of the mid-surfaces (D156),"
          f" {1e3 * h:.0f} mm x {layers} mesh, wet")
    inner = {}
    for kind in ("flat", "hemispherical"):
        mid = modes(kind, h, layers, wet=True, count=args.count)[0]
        inn = modes(kind, h, layers, wet=True, count=args.count, wet_side="inner")[0]
        inner[kind] = {"mid_hz": [round(m.f_hz, 4) for m in mid],
                       "inner_hz": [round(m.f_hz, 4) for m in inn]}
        pairs = [(a, matching(a, inn)) for a in mid if a.fuel_share > 0.01]
        print(f"  {kind}: " + "  ".join(
            f"{a.f_hz:.2f} -> {b.f_hz:.2f} ({100 * (b.f_hz / a.f_hz - 1):+.2f}%)"
            for a, b in pairs))
    print(f"total {time.perf_counter() - t_start:.0f} s; {mi.load()}")

    h, layers, dry, wet, info, _ = table[-1]
    out = {
        "description": "Axisymmetric (n = 0) modes of a clamped tank with a hemispherical bottom,"
                       " independent reference (benchmarks/wet_modes_reference.py: axisymmetric"
                       " elastic solid walls, quadratic elements; incompressible inviscid fuel,"
                       " added mass, p = 0 on the free surface; scikit-fem and gmsh).",
        "geometry": {"mid_surface_radius_m": R, "thickness_m": T, "dome": "hemisphere of radius"
                     " R, lowest point z = 0, junction ring z = R", "wall_top_z_m": TOP_Z,
                     "top": "flat plate at z = 1.0 m", "fill_height_m": H_F,
                     "supports": "dome-wall and top-wall junction rings clamped"},
        "material": {"E_Pa": E, "nu": NU, "rho_s_kg_m3": RHO_S, "rho_f_kg_m3": RHO_F},
        "mesh": {"element_length_m": h, "layers": layers, **info},
        "convergence": convergence,
        "per_mesh": [{"element_length_m": m[0], "layers": m[1],
                      "dry_hz": [round(x.f_hz, 4) for x in m[2]],
                      "wet_hz": [round(x.f_hz, 4) for x in m[3]]} for m in table],
        "shape_convention": "normal_displacement: the mid-surface displacement along the"
                            " normal, outward from the fuel on dome and wall, +z on the top"
                            " plate, scaled to 1 at its largest magnitude over the tank; s_m:"
                            " arc length from the axis (dome, top) or from the lower end (wall)",
        "dry": [_mode_json(m) for m in dry],
        "wet": [_mode_json(m) for m in wet],
        "flat_bottom_check": flat,
        "inner_surface_sensitivity": {"mesh": {"element_length_m": meshes[1][0],
                                               "layers": meshes[1][1]}, **inner},
        "machine": f"{mi.machine_line()}; {mi.load()}",
    }
    if args.quick:
        print("(quick run: JSON not written)")
        return
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(_json_text(out))
    print(f"-> {args.json.relative_to(ROOT) if args.json.is_relative_to(ROOT) else args.json}")


def _json_text(data: dict) -> str:
    """Indented JSON with every list of numbers on one line."""
    text = json.dumps(data, indent=1)
    return re.sub(r"\[\s+([-+0-9.eE,\s]+?)\s+\]",
                  lambda m: "[" + " ".join(m.group(1).split()) + "]", text) + "\n"


def _mode_json(m: Mode, spacing: float = 0.01) -> dict:
    """A mode for the JSON; the shape as the mid-surface normal displacement (outward from
    the fuel on dome and wall, +z on the top plate), scaled to 1 at its largest magnitude,
    at the nodes nearest to every `spacing` m of arc length of each part."""
    shape = {}
    for part, (s, r, z, un) in m.profile.items():
        marks = np.searchsorted(s, np.arange(0.0, s[-1] + 1e-12, spacing))
        keep = np.union1d(marks.clip(0, len(s) - 1), [len(s) - 1])
        shape[part] = {"s_m": np.round(s[keep], 5).tolist(), "r_m": np.round(r[keep], 5).tolist(),
                       "z_m": np.round(z[keep], 5).tolist(),
                       "normal_displacement": np.round(un[keep], 4).tolist()}
    return {"f_hz": round(m.f_hz, 4), "dominant_part": m.dominant,
            "half_waves_along_dominant_part": m.half_waves,
            "kinetic_energy_share": {k: round(v, 4) for k, v in m.shares.items()},
            "fuel_kinetic_energy_share": round(m.fuel_share, 4),
            "peak_normal_displacement_z_m": round(m.peak_z, 4), "shape": shape}


if __name__ == "__main__":
    main()
