"""3D tank meshes (model = '3d'): an all-hexahedral fuel mesh of the filled volume (gmsh) and
the quadrilateral shell mesh of bottom, wall, top and baffles that shares its wetted nodes.

Fuel (decision D110). The cross-section is an O-grid ("butterfly") disc: a central block of
q x q cells whose sides are arcs bulging outward (the three cells at each of its corners meet
at 120 degrees), then four ring blocks per radial segment out to the wall. The radial nodes of
the rings are those of the axisymmetric mesh (`grading.fuel_axes`: graded towards the hole
edges and the wall) from the square's corner radius outward, so the 3D mesh is the 2D meridian
mesh swept round the axis with the square replacing the cells near the axis (no degenerate
cells there). gmsh extrudes the disc through the z nodes of the 2D mesh (graded towards the
bottom and the baffle planes), one hexahedron layer per 2D row; q = `quarter_cells` keeps the
circumferential spacing at the wall at most `element_size` and is even, so the centre and
the planes x = 0 and y = 0 carry nodes.

Baffles (D4, D111). On each baffle plane the nodes outside the hole circle are duplicated
(one copy for the fuel above, one for the fuel below, the wall nodes included); the nodes on
the hole circle are shared, as the 2D mesh shares its hole-edge node. The faces outside the
hole are tagged `baffle{k}_upper` (fuel above, normal -z) and `baffle{k}_lower` (fuel below,
normal +z). Every fuel facet is ordered so that its right-hand normal (x1 - x0) x (x3 - x0)
points out of the fuel.

Shell (D112). The wetted shell nodes are the wetted fuel nodes merged by co-ordinates (the
two copies of a baffle node, and of a baffle-wall junction node, are one shell node on the
mid-surface); `fuel_nodes` lists every wetted fuel node once and `shell_nodes` its shell node,
so a shell node below a slit appears twice in `shell_nodes`. The dry wall above H_F is swept
from the wall nodes at H_F with `structure_element_size` layers; the top plate is its own
O-grid disc with uniform rings of that size, on the same q. Element normals follow the 2D
meridian convention n = e_theta x t: bottom, wall and top point out of the tank, baffles
down (-z). Supports: the rings `bottom_edge` and `top_edge` (plate-wall edges), the single
nodes `bottom_centre` and `top_centre` (on the axis: the 3D counterpart of the 2D 'axis'
support, which only probes need in 3D) and the hole-edge rings `baffle{k}_edge`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import gmsh
import numpy as np

from ..case import CaseError
from ..consistency import MAX_FUEL_CELLS
from ..geometry import TankGeometry
from ..space import CARTESIAN_3D
from .axisymmetric import gmsh_session
from .core import (BASE_PARTS, BASE_TAGS, BOTTOM, FREE_SURFACE, WALL, FuelMesh, ShellMesh,
                   baffle_face_tag, baffle_part_tag)
from . import dome
from .grading import Segment, dome_split, fuel_axes, head_fractions
from .parts import part_thicknesses

CORNER = 0.5  # corner radius of the central square / first ring radius (D110)
BULGE = math.radians(15.0)  # half-angle of the square's side arcs: 120-degree corners
TOL = 1e-9  # relative co-ordinate tolerance (of the tank size) of the face classification

# Outward faces of a positively oriented hexahedron in gmsh/VTK node order.
HEX_FACES = np.array([[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4],
                      [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]])
HEX_MIRROR = np.array([0, 3, 2, 1, 4, 7, 6, 5])  # reorders a negatively oriented hexahedron


def quarter_cells(radius: float, element_size: float) -> int:
    """Cells per quarter circle (= per side of the central square): even, with the
    circumferential spacing at the wall at most `element_size`."""
    return 2 * max(1, math.ceil(math.pi * radius / (4.0 * element_size) - 1e-9))


@dataclass(frozen=True)
class Disc:
    """O-grid disc: the central square's corner radius, the radial segments of the rings from
    there to the outer radius, and the cells per quarter circle."""

    corner: float
    rings: tuple[Segment, ...]
    quarter: int

    @property
    def cells(self) -> int:
        return self.quarter**2 + 4 * self.quarter * sum(s.cells for s in self.rings)


def fuel_disc(r_segs: list[Segment], quarter: int) -> Disc:
    """The disc of the fuel cross-section: the 2D radial segments, the first one cut at its
    node nearest to CORNER x its outer radius (a sub-progression keeps its ratio)."""
    first, rest = r_segs[0], list(r_segs[1:])
    if first.cells == 1:
        inner = Segment(CORNER * first.x1, first.x1, 1, 1.0)
    else:
        nodes = first.nodes()
        k = min(range(1, first.cells), key=lambda i: abs(nodes[i] - CORNER * first.x1))
        inner = Segment(nodes[k], first.x1, first.cells - k, first.ratio)
    return Disc(inner.x0, (inner, *rest), quarter)


def plate_disc(radius: float, size: float, quarter: int) -> Disc:
    """A dry plate's disc: uniform rings of `size` from CORNER x radius to the radius."""
    corner = CORNER * radius
    n = max(1, math.ceil((radius - corner) / size - 1e-9))
    return Disc(corner, (Segment(corner, radius, n, 1.0),), quarter)


def hexahedron_count(geo: TankGeometry, element_size: float, edge_grading: float) -> int:
    """Number of fuel hexahedra of the 3D mesh, counted without meshing."""
    r_segs, z_segs = fuel_axes(geo, element_size, edge_grading)
    disc = fuel_disc(r_segs, quarter_cells(geo.radius, element_size))
    count = disc.cells * sum(s.cells for s in z_segs)
    if not geo.bottom.flat:  # the swept O-grid (D124): the rings outside r_C go m layers
        # down, the square and the rings inside it m + (rings outside) layers
        m = len(head_fractions(geo.bottom, element_size, edge_grading)) - 1
        r_c = dome_split(geo, element_size)
        outer = sum(s.cells for s in disc.rings if s.x0 >= r_c - TOL * geo.radius)
        inner = disc.cells - 4 * disc.quarter * outer
        count += inner * (m + outer) + 4 * disc.quarter * outer * m
    return count


# ----------------------------------------------------------------------------------------------
# gmsh geometry


def _angles() -> list[float]:
    return [math.pi / 4 + j * math.pi / 2 for j in range(4)]


def _add_disc(disc: Disc, z: float) -> list[int]:
    """The O-grid disc at height z as transfinite, recombined gmsh surfaces; their tags."""
    geo = gmsh.model.geo
    angles = _angles()
    radii = [disc.corner] + [s.x1 for s in disc.rings]
    pts = [[geo.addPoint(r * math.cos(a), r * math.sin(a), z) for a in angles] for r in radii]
    origin = geo.addPoint(0.0, 0.0, z)
    half_chord = disc.corner * math.sin(math.pi / 4)
    arc_radius = half_chord / math.sin(BULGE)
    offset = disc.corner * math.cos(math.pi / 4) - arc_radius * math.cos(BULGE)
    arcs = [[]]
    for j, a in enumerate(angles):  # the square's sides, centred across the axis
        c = geo.addPoint(offset * math.cos(a + math.pi / 4), offset * math.sin(a + math.pi / 4), z)
        arcs[0].append(geo.addCircleArc(pts[0][j], c, pts[0][(j + 1) % 4]))
    for i in range(1, len(radii)):
        arcs.append([geo.addCircleArc(pts[i][j], origin, pts[i][(j + 1) % 4]) for j in range(4)])
    for ring in arcs:
        for curve in ring:
            geo.mesh.setTransfiniteCurve(curve, disc.quarter + 1)
    rays = []
    for i, seg in enumerate(disc.rings):
        rays.append([geo.addLine(pts[i][j], pts[i + 1][j]) for j in range(4)])
        for curve in rays[-1]:
            geo.mesh.setTransfiniteCurve(curve, seg.cells + 1, "Progression", seg.ratio)
    surfaces = [_block(geo.addCurveLoop(arcs[0]), pts[0])]
    for i in range(len(disc.rings)):
        for j in range(4):
            k = (j + 1) % 4
            loop = geo.addCurveLoop([rays[i][j], arcs[i + 1][j], -rays[i][k], -arcs[i][j]])
            surfaces.append(_block(loop, [pts[i][j], pts[i + 1][j], pts[i + 1][k], pts[i][k]]))
    return surfaces


def _block(loop: int, corners: list[int]) -> int:
    geo = gmsh.model.geo
    surface = geo.addPlaneSurface([loop])
    geo.mesh.setTransfiniteSurface(surface, "Left", corners)
    geo.mesh.setRecombine(2, surface)
    return surface


def _extrude(surfaces: list[int], z_nodes: np.ndarray, breaks: list[float]) -> None:
    """Extrude the disc through the z nodes, one hexahedron layer per node interval, one gmsh
    extrusion per interval between breakpoints (bottom, baffle planes, free surface)."""
    base = [(2, s) for s in surfaces]
    for z0, z1 in zip(breaks, breaks[1:]):
        inside = z_nodes[(z_nodes > z0) & (z_nodes <= z1)]
        heights = ((inside - z0) / (z1 - z0)).tolist()
        heights[-1] = 1.0
        out = gmsh.model.geo.extrude(base, 0.0, 0.0, z1 - z0, [1] * len(heights), heights,
                                     recombine=True)
        base = [out[i] for i in range(len(out) - 1) if out[i + 1][0] == 3]


def _read_mesh(dim: int, element_type: int, n_nodes: int):
    """Nodes used by the elements of `dim` (type `element_type`) and the elements, compacted."""
    tags, coords, _ = gmsh.model.mesh.getNodes()
    ids = np.full(int(tags.max()) + 1, -1, dtype=np.int64)
    ids[tags.astype(np.int64)] = np.arange(len(tags))
    etypes, _, enodes = gmsh.model.mesh.getElements(dim)
    elements = np.vstack([ids[n.astype(np.int64)].reshape(-1, n_nodes)
                          for t, n in zip(etypes, enodes) if t == element_type])
    used, elements = np.unique(elements, return_inverse=True)
    points = coords.reshape(-1, 3)[used]
    return points, elements.reshape(-1, n_nodes)


def _snap(points: np.ndarray, scale: float, z_nodes: np.ndarray | None = None) -> np.ndarray:
    """Co-ordinates within rounding of 0 set to 0 (nodes on the planes x = 0, y = 0 and the
    axis), heights to the exact 2D z nodes they were extruded to."""
    points = points.copy()
    points[np.abs(points) < TOL * scale] = 0.0
    if z_nodes is not None:
        j = np.clip(np.searchsorted(z_nodes, points[:, 2]), 1, len(z_nodes) - 1)
        nearest = np.where(np.abs(z_nodes[j] - points[:, 2]) < np.abs(z_nodes[j - 1] -
                           points[:, 2]), z_nodes[j], z_nodes[j - 1])
        if np.abs(nearest - points[:, 2]).max() > TOL * scale:
            raise RuntimeError("extruded node off the z nodes (mesh construction bug)")
        points[:, 2] = nearest
    return points


# ----------------------------------------------------------------------------------------------
# Fuel mesh


def fuel_mesh(geo: TankGeometry, element_size: float, edge_grading: float) -> FuelMesh:
    """Hexahedral fuel mesh, graded as the axisymmetric mesh, slit along every baffle."""
    r_segs, z_segs = fuel_axes(geo, element_size, edge_grading)
    disc = fuel_disc(r_segs, quarter_cells(geo.radius, element_size))
    z_nodes = np.array([z_segs[0].x0] + [z for s in z_segs for z in s.nodes()[1:]])
    breaks = sorted({geo.bottom_junction, geo.fill_height, *(b.height for b in geo.baffles)})
    with gmsh_session():
        surfaces = _add_disc(disc, geo.bottom_junction)
        _extrude(surfaces, z_nodes, breaks)
        gmsh.model.geo.synchronize()
        gmsh.model.mesh.generate(3)
        points, cells = _read_mesh(3, 5, 8)
    scale = max(geo.radius, geo.fill_height)
    points = _snap(points, scale, z_nodes)
    if not geo.bottom.flat:
        points, cells = _domed_bottom(geo, disc, points, cells, element_size, edge_grading,
                                      scale)
    cells = _positive(points, cells)
    for baffle in geo.baffles:
        points, cells = _open_slit(points, cells, baffle, scale)
    facets, owners = boundary_faces(cells)
    tags, facet_tags = _classify(geo, points, cells, facets, owners, scale)
    return FuelMesh(points, cells, facets, facet_tags, tags, CARTESIAN_3D)


def _domed_bottom(geo, disc, points, cells, element_size, edge_grading, scale):
    """The fuel in the bottom head (D124, swept): hexahedra under the cylinder's bottom disc,
    which becomes interior."""
    faces, _ = boundary_faces(cells)
    d = geo.bottom_junction
    bottom = faces[np.all(np.abs(points[faces, 2] - d) < TOL * scale, axis=1)]
    r_split = dome_split(geo, element_size)
    ring_nodes = np.concatenate([[seg.x0] + seg.nodes()[1:] for seg in disc.rings])
    radii = np.unique(ring_nodes[ring_nodes >= r_split - TOL * scale])
    g = np.asarray(head_fractions(geo.bottom, element_size, edge_grading))
    layout = dome.Layout(geo.bottom, float(radii[0]))
    points, head_cells = dome.attach_3d(points, bottom, layout, radii, g, TOL * scale)
    return points, np.vstack([cells, head_cells])


def _positive(points: np.ndarray, cells: np.ndarray) -> np.ndarray:
    """Cells reordered where their Jacobian at the centre is negative (mirror image)."""
    x = points[cells]
    jac = np.stack([(x[:, [1, 2, 5, 6]] - x[:, [0, 3, 4, 7]]).sum(1),
                    (x[:, [3, 2, 7, 6]] - x[:, [0, 1, 4, 5]]).sum(1),
                    (x[:, 4:] - x[:, :4]).sum(1)], axis=1)
    flip = np.linalg.det(jac) < 0
    cells = cells.copy()
    cells[flip] = cells[flip][:, HEX_MIRROR]
    return cells


def _open_slit(points, cells, baffle, scale):
    """Duplicate the baffle-plane nodes outside the hole circle for the cells above (D111)."""
    r = np.hypot(points[:, 0], points[:, 1])
    on = (np.abs(points[:, 2] - baffle.height) < TOL * scale) & (
        r > baffle.hole_radius + TOL * scale)
    dup = np.flatnonzero(on)
    copy = np.arange(len(points) + len(dup))
    copy[dup] = len(points) + np.arange(len(dup))
    points = np.vstack([points, points[dup]])
    above = points[cells, 2].mean(axis=1) > baffle.height
    cells = cells.copy()
    cells[above] = copy[cells[above]]
    return points, cells


def boundary_faces(cells: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Faces of exactly one cell, in outward order, and that cell. Raises if a face is shared
    by more than two cells (a non-conforming mesh)."""
    faces = cells[:, HEX_FACES].reshape(-1, 4)
    key = np.sort(faces, axis=1)
    order = np.lexsort(key.T[::-1])
    key = key[order]
    new = np.r_[True, np.any(key[1:] != key[:-1], axis=1)]
    start = np.flatnonzero(new)
    count = np.diff(np.r_[start, len(key)])
    if count.max() > 2:
        raise RuntimeError("a face shared by more than two cells (mesh construction bug)")
    single = order[start[count == 1]]
    return faces[single], single // 6


def _classify(geo, points, cells, facets, owners, scale):
    """Tags of the boundary faces by position: bottom, free surface, wall, baffle faces."""
    x = points[facets]  # (nf, 4, 3)
    tol = TOL * scale
    tags = {k: v for k, v in BASE_TAGS.items() if k != "axis"}
    facet_tags = np.zeros(len(facets), dtype=np.int64)
    plane = lambda z: np.all(np.abs(x[..., 2] - z) < tol, axis=1)  # noqa: E731
    if geo.bottom.flat:
        facet_tags[plane(0.0)] = BOTTOM
    else:  # every boundary face below the junction plane is on the head
        facet_tags[x[..., 2].mean(axis=1) < geo.bottom_junction - tol] = BOTTOM
    facet_tags[plane(geo.fill_height)] = FREE_SURFACE
    facet_tags[np.all(np.abs(np.hypot(x[..., 0], x[..., 1]) - geo.radius) < tol, axis=1)] = WALL
    centre_z = points[cells[owners], 2].mean(axis=1)
    for k, baffle in enumerate(geo.baffles, start=1):
        on = plane(baffle.height)
        tags[f"baffle{k}_upper"] = baffle_face_tag(k, "upper")
        tags[f"baffle{k}_lower"] = baffle_face_tag(k, "lower")
        facet_tags[on & (centre_z > baffle.height)] = baffle_face_tag(k, "upper")
        facet_tags[on & (centre_z < baffle.height)] = baffle_face_tag(k, "lower")
    if np.any(facet_tags == 0):
        raise RuntimeError(f"{np.sum(facet_tags == 0)} boundary faces off every tagged surface "
                           "(mesh construction bug)")
    return tags, facet_tags


# ----------------------------------------------------------------------------------------------
# Shell mesh


def shell_mesh(geo: TankGeometry, fuel: FuelMesh, dry_element_size: float,
               thickness: dict[str, float]) -> ShellMesh:
    """Quadrilateral shells of bottom, wall, top and every baffle (D112); the wetted ones are
    the wetted fuel facets on the same (merged) nodes. `thickness` has keys 'bottom', 'wall',
    'top' and 'baffle{k}'."""
    n_baffles = len(geo.baffles)
    wet_names = ["bottom", "wall"] + [f"baffle{k}_{f}" for k in range(1, n_baffles + 1)
                                      for f in ("upper", "lower")]
    fuel_ids = np.unique(np.concatenate([fuel.boundary_nodes(n) for n in wet_names]))
    points, inverse = np.unique(fuel.points[fuel_ids], axis=0, return_inverse=True)
    to_shell = np.full(len(fuel.points), -1, dtype=np.int64)
    to_shell[fuel_ids] = inverse.ravel()
    chains = {"bottom": to_shell[fuel.facets_of("bottom")],
              "wall": to_shell[fuel.facets_of("wall")]}
    for k in range(1, n_baffles + 1):
        chains[f"baffle{k}"] = to_shell[fuel.facets_of(f"baffle{k}_lower")]
    points, dry_wall, top = _dry_parts(geo, fuel, points, to_shell, dry_element_size)
    chains["wall"] = np.vstack([chains["wall"], dry_wall])
    chains["top"] = top
    parts = dict(BASE_PARTS)
    for k in range(1, n_baffles + 1):
        parts[f"baffle{k}"] = baffle_part_tag(k)
    names = ["bottom", "wall", "top"] + [f"baffle{k}" for k in range(1, n_baffles + 1)]
    elements = np.vstack([_oriented(points, chains[n], n, geo) for n in names])
    part = np.concatenate([np.full(len(chains[n]), parts[n]) for n in names])
    thick = np.concatenate([np.full(len(chains[n]), thickness[n]) for n in names])
    supports = _supports(geo, points)
    return ShellMesh(points, elements, part, thick, parts, supports, fuel_ids,
                     to_shell[fuel_ids], CARTESIAN_3D)


def _dry_parts(geo, fuel, points, to_shell, size):
    """Append the dry wall rings above H_F and the top plate; their elements."""
    R, H, HF = geo.radius, geo.top_junction, geo.fill_height
    scale = max(R, geo.height)
    wall = fuel.boundary_nodes("wall")
    ring = wall[np.abs(fuel.points[wall, 2] - HF) < TOL * scale]
    ring = ring[np.argsort(np.arctan2(fuel.points[ring, 1], fuel.points[ring, 0]))]
    n_ring, n_dry = len(ring), max(1, math.ceil((H - HF) / size - 1e-9))
    levels = np.linspace(HF, H, n_dry + 1)[1:]
    rings = [to_shell[ring]]
    new = []
    for j, z in enumerate(levels):
        new.append(np.column_stack([fuel.points[ring, :2], np.full(n_ring, z)]))
        rings.append(len(points) + j * n_ring + np.arange(n_ring))
    points = np.vstack([points, *new])
    dry = np.vstack([np.column_stack([a, np.roll(a, -1), np.roll(b, -1), b])
                     for a, b in zip(rings, rings[1:])])
    top_points, top_quads = _plate(plate_disc(R, size, n_ring // 4), H)
    if not geo.top.flat:
        top_points = _onto_head(top_points, geo.top, H)
    # the top plate's edge nodes are the wall's top ring
    edge = np.flatnonzero(np.abs(np.hypot(top_points[:, 0], top_points[:, 1]) - R) < TOL * scale)
    # imported here: scipy.spatial (qhull, distance) costs ~0.15 s at the start of every run,
    # axisymmetric ones included, for one query of a 3D mesh (python -X importtime, 2-core VM)
    from scipy.spatial import cKDTree

    distance, nearest = cKDTree(points[rings[-1]]).query(top_points[edge])
    if len(edge) != n_ring or distance.max() > TOL * scale:
        raise RuntimeError("top plate and wall do not match (mesh construction bug)")
    ids = np.full(len(top_points), -1, dtype=np.int64)
    ids[edge] = rings[-1][nearest]
    inner = np.flatnonzero(ids < 0)
    ids[inner] = len(points) + np.arange(len(inner))
    points = np.vstack([points, top_points[inner]])
    return points, dry, ids[top_quads]


def _onto_head(points: np.ndarray, head, junction: float) -> np.ndarray:
    """A flat disc's nodes moved onto a top head: radius rho -> the meridian point at arc
    length L rho / R from the apex, azimuth kept (the junction ring stays in place)."""
    rho = np.hypot(points[:, 0], points[:, 1])
    rw = head.points(head.length * np.minimum(rho / head.radius, 1.0))
    scale = np.divide(rw[:, 0], rho, out=np.zeros_like(rho), where=rho > 0)
    out = np.column_stack([points[:, 0] * scale, points[:, 1] * scale, junction + rw[:, 1]])
    out[np.abs(rho - head.radius) < TOL * head.radius, 2] = junction
    return out


def _plate(disc: Disc, z: float) -> tuple[np.ndarray, np.ndarray]:
    with gmsh_session():
        _add_disc(disc, z)
        gmsh.model.geo.synchronize()
        gmsh.model.mesh.generate(2)
        points, quads = _read_mesh(2, 3, 4)
    return _snap(points, disc.rings[-1].x1), quads


def _oriented(points: np.ndarray, quads: np.ndarray, part: str, geo: TankGeometry
              ) -> np.ndarray:
    """Quads ordered so that their normal follows the part's convention (D112): out of the
    tank (a head's: away from the centre of its junction plane, the head being convex)."""
    x = points[quads]
    normal = np.cross(x[:, 2] - x[:, 0], x[:, 3] - x[:, 1])
    head = {"bottom": (geo.bottom, geo.bottom_junction), "top": (geo.top, geo.top_junction)}
    if part == "wall":
        want = x.mean(axis=1) * np.array([1.0, 1.0, 0.0])
    elif part in head and not head[part][0].flat:
        want = x.mean(axis=1) - np.array([0.0, 0.0, head[part][1]])
    else:
        want = np.array([0.0, 0.0, 1.0 if part == "top" else -1.0])
    flip = (normal * want).sum(axis=-1) < 0
    quads = quads.copy()
    quads[flip] = quads[flip][:, ::-1]
    return quads


def _supports(geo: TankGeometry, points: np.ndarray) -> dict[str, np.ndarray]:
    R, H = geo.radius, geo.height
    tol = TOL * max(R, H)
    r = np.hypot(points[:, 0], points[:, 1])
    z = points[:, 2]
    def ring(height):
        return np.flatnonzero((np.abs(z - height) < tol) & (np.abs(r - R) < tol))

    supports = {"bottom_edge": ring(geo.bottom_junction), "top_edge": ring(geo.top_junction),
                "bottom_centre": np.flatnonzero((np.abs(z) < tol) & (r < tol)),
                "top_centre": np.flatnonzero((np.abs(z - H) < tol) & (r < tol))}
    for k, baffle in enumerate(geo.baffles, start=1):
        supports[f"baffle{k}_edge"] = np.flatnonzero(
            (np.abs(z - baffle.height) < tol) & (np.abs(r - baffle.hole_radius) < tol))
    return supports


def tank_meshes(case) -> tuple[FuelMesh, ShellMesh]:
    """Fuel and shell meshes of a validated case (3D model). A mesh of more than
    MAX_FUEL_CELLS hexahedra (~1.3 GB of memory per million while meshing) is refused before
    gmsh starts, with a CaseError naming numerics.element_size."""
    geo = case.geometry()
    n = case.numerics
    count = hexahedron_count(geo, n.element_size, n.edge_grading)
    if count > MAX_FUEL_CELLS:
        raise CaseError([("numerics.element_size", n.element_size,
                          f"the 3D fuel mesh would have {count:,} hexahedra (limit "
                          f"{MAX_FUEL_CELLS:,}); increase element_size or edge_grading, or "
                          "use numerics.resolution = 'paper'")])
    fuel = fuel_mesh(geo, n.element_size, n.edge_grading)
    shell = shell_mesh(geo, fuel, n.structure_element_size or n.element_size,
                       part_thicknesses(case))
    return fuel, shell
