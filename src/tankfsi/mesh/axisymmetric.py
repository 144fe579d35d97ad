"""Axisymmetric tank meshes: a structured all-quad r-z fuel mesh (gmsh, transfinite blocks)
and the meridian shell mesh that shares its wetted nodes.

Baffles are zero-thickness slits in the fuel (decision D4): the nodes of the baffle plane from
the hole edge (exclusive) to the wall are duplicated, one copy for the fuel above, one for the
fuel below; the hole-edge node is shared, since the fuel flows round the free edge. Both faces
map node-to-node onto the baffle's shell nodes, which lie on its mid-surface.
"""

from __future__ import annotations

import math
from contextlib import contextmanager

import gmsh
import numpy as np

from ..geometry import TankGeometry
from ..space import AXISYMMETRIC
from .core import (BASE_PARTS, BASE_TAGS, BOTTOM, FREE_SURFACE, WALL, AXIS, FuelMesh, ShellMesh,
                   baffle_face_tag, baffle_part_tag)
from . import dome
from .grading import Segment, dome_split, fuel_axes, head_fractions
from .parts import part_thicknesses


@contextmanager
def gmsh_session():
    """A quiet gmsh session (initialised once per process, cleared per model)."""
    if not gmsh.isInitialized():
        gmsh.initialize(interruptible=False)
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.clear()
    try:
        yield
    finally:
        gmsh.clear()


def fuel_mesh(geo: TankGeometry, element_size: float, edge_grading: float,
              surface_cell: float = 0.0) -> FuelMesh:
    """Structured quad mesh of the fuel, graded towards baffle edges, baffles, bottom and wall,
    its top row at least `surface_cell` tall (D163)."""
    r_segs, z_segs = fuel_axes(geo, element_size, edge_grading, surface_cell)
    with gmsh_session():
        curves = _build_blocks(r_segs, z_segs)
        gmsh.model.geo.synchronize()
        gmsh.model.mesh.generate(2)
        points, cells, ids = _read_nodes_and_quads()
        lines = {key: _curve_lines(tag, ids) for key, tag in curves.items()}
    head = None
    if not geo.bottom.flat:
        points, cells, head = _domed_bottom(geo, r_segs, points, cells, lines, element_size,
                                            edge_grading)
    return _assemble(geo, r_segs, z_segs, points, cells, lines, head)


def _domed_bottom(geo, r_segs, points, cells, lines, element_size, edge_grading):
    """The fuel in the bottom head (D124) below the cylinder's bottom row, which becomes
    interior. Returns the points, all cells and the {tag: facets} of the head and the axis."""
    row = np.unique(np.concatenate([lines["h", i, 0].ravel() for i in range(len(r_segs))]))
    row = row[np.argsort(points[row, 0])]
    g = np.asarray(head_fractions(geo.bottom, element_size, edge_grading))
    points, dome_cells, head_facets, axis_facets = dome.attach(
        points, row, geo.bottom, dome_split(geo, element_size), g)
    return points, np.vstack([cells, dome_cells]), {BOTTOM: head_facets, AXIS: axis_facets}


def _build_blocks(r_segs: list[Segment], z_segs: list[Segment]) -> dict:
    """gmsh geometry: a grid of transfinite blocks. Returns {(kind, i, j): curve tag}."""
    geo = gmsh.model.geo
    rs = [r_segs[0].x0] + [s.x1 for s in r_segs]
    zs = [z_segs[0].x0] + [s.x1 for s in z_segs]
    pt = {(i, j): geo.addPoint(r, z, 0.0) for i, r in enumerate(rs) for j, z in enumerate(zs)}
    curves = {}
    for j in range(len(zs)):
        for i, seg in enumerate(r_segs):
            tag = geo.addLine(pt[i, j], pt[i + 1, j])
            geo.mesh.setTransfiniteCurve(tag, seg.cells + 1, "Progression", seg.ratio)
            curves["h", i, j] = tag
    for i in range(len(rs)):
        for j, seg in enumerate(z_segs):
            tag = geo.addLine(pt[i, j], pt[i, j + 1])
            geo.mesh.setTransfiniteCurve(tag, seg.cells + 1, "Progression", seg.ratio)
            curves["v", i, j] = tag
    for i in range(len(r_segs)):
        for j in range(len(z_segs)):
            loop = geo.addCurveLoop([curves["h", i, j], curves["v", i + 1, j],
                                     -curves["h", i, j + 1], -curves["v", i, j]])
            surf = geo.addPlaneSurface([loop])
            geo.mesh.setTransfiniteSurface(surf, "Left",
                                           [pt[i, j], pt[i + 1, j], pt[i + 1, j + 1], pt[i, j + 1]])
            geo.mesh.setRecombine(2, surf)
    return curves


def _read_nodes_and_quads():
    tags, coords, _ = gmsh.model.mesh.getNodes()
    ids = np.full(int(tags.max()) + 1, -1, dtype=np.int64)
    ids[tags.astype(np.int64)] = np.arange(len(tags))
    points = coords.reshape(-1, 3)[:, :2].copy()
    etypes, _, enodes = gmsh.model.mesh.getElements(2)
    quads = [ids[n.astype(np.int64)].reshape(-1, 4) for t, n in zip(etypes, enodes) if t == 3]
    return points, np.vstack(quads), ids


def _curve_lines(tag: int, ids: np.ndarray) -> np.ndarray:
    etypes, _, enodes = gmsh.model.mesh.getElements(1, tag)
    return ids[enodes[0].astype(np.int64)].reshape(-1, 2)


def _assemble(geo, r_segs, z_segs, points, cells, lines, head=None) -> FuelMesh:
    cells = _counter_clockwise(points, cells)
    rs = [r_segs[0].x0] + [s.x1 for s in r_segs]
    zs = [z_segs[0].x0] + [s.x1 for s in z_segs]
    nr, nz = len(r_segs), len(z_segs)
    facets, ftags = [], []

    def add(curve_lines, tag):
        facets.append(curve_lines)
        ftags.append(np.full(len(curve_lines), tag))

    for j in range(nz):
        add(lines["v", 0, j], AXIS)
        add(lines["v", nr, j], WALL)
    for i in range(nr):
        if head is None:  # flat bottom; a domed one brings its own facets
            add(lines["h", i, 0], BOTTOM)
        add(lines["h", i, nz], FREE_SURFACE)
    for tag, head_facets in (head or {}).items():
        add(head_facets, tag)
    tags = dict(BASE_TAGS)
    for k, baffle in geo.wet_baffles():  # dry baffles (D141) are shells only
        j = zs.index(baffle.height)
        slit = np.vstack([lines["h", i, j] for i in range(nr) if rs[i] >= baffle.hole_radius])
        upper_copy, points, cells = _open_slit(points, cells, slit, baffle.height)
        add(slit, baffle_face_tag(k, "lower"))
        add(upper_copy[slit], baffle_face_tag(k, "upper"))
        # the wall node at the junction is duplicated too: its upper copy bounds the wall above
        tags[f"baffle{k}_upper"] = baffle_face_tag(k, "upper")
        tags[f"baffle{k}_lower"] = baffle_face_tag(k, "lower")
        _relink_wall_above(facets, ftags, upper_copy, points, baffle.height)
    facets, ftags = np.vstack(facets), np.concatenate(ftags)
    facets = _orient_facets(cells, facets)
    return FuelMesh(points, cells, facets, ftags, tags, AXISYMMETRIC)


def _open_slit(points, cells, slit, z_baffle):
    """Duplicate slit nodes (all but the hole-edge tip) for the cells above the baffle."""
    slit_nodes = np.unique(slit)
    tip = slit_nodes[np.argmin(points[slit_nodes, 0])]
    dup = slit_nodes[slit_nodes != tip]
    upper_copy = np.arange(len(points) + len(dup))
    upper_copy[dup] = len(points) + np.arange(len(dup))
    points = np.vstack([points, points[dup]])
    above = points[cells, 1].mean(axis=1) > z_baffle
    cells = cells.copy()
    cells[above] = upper_copy[cells[above]]
    return upper_copy, points, cells


def _relink_wall_above(facets, ftags, upper_copy, points, z_baffle):
    """Wall and axis facets above the baffle must use the upper copies of slit nodes."""
    for n, (f, t) in enumerate(zip(facets, ftags)):
        if t[0] in (WALL,):
            above = points[f, 1].mean(axis=1) > z_baffle
            f = f.copy()
            f[above] = upper_copy[f[above]]
            facets[n] = f


def _counter_clockwise(points, cells):
    xy = points[cells]
    x, y = xy[..., 0], xy[..., 1]
    area = 0.5 * (x * np.roll(y, -1, 1) - np.roll(x, -1, 1) * y).sum(axis=1)
    cells = cells.copy()
    cells[area < 0] = cells[area < 0][:, ::-1]
    return cells


def _orient_facets(cells, facets):
    """Order each facet as the edge appears in its (counter-clockwise) cell: fuel on the left."""
    edges = np.stack([cells, np.roll(cells, -1, axis=1)], axis=-1).reshape(-1, 2)
    n = int(max(cells.max(), facets.max())) + 1
    directed = set((edges[:, 0] * n + edges[:, 1]).tolist())
    forward = np.array([a * n + b in directed for a, b in facets])
    out = facets.copy()
    out[~forward] = out[~forward][:, ::-1]
    if not np.all(np.isin(out[:, 0] * n + out[:, 1], edges[:, 0] * n + edges[:, 1])):
        raise RuntimeError("boundary facet not on any fuel cell edge (mesh construction bug)")
    return out


# ----------------------------------------------------------------------------------------------
# Shell (structure) mesh


def shell_mesh(geo: TankGeometry, fuel: FuelMesh, dry_element_size: float,
               thickness: dict[str, float]) -> ShellMesh:
    """Meridian line elements for bottom, wall, top and every baffle.

    Wetted shell nodes are copies of the wetted fuel nodes (exact coordinates); the dry wall
    above the fuel and the top plate are meshed uniformly with `dry_element_size`.
    `thickness` has keys 'bottom', 'wall', 'top' and 'baffle{k}'.
    """
    R, H = geo.radius, geo.height
    top_z = geo.top_junction
    bottom = _sorted_coords(fuel, ["bottom"], axis=0)
    wet_wall = _sorted_coords(fuel, ["wall"], axis=1)
    dry_wall = _dry_wall(geo, dry_element_size)
    chains = {"bottom": bottom, "wall": np.vstack([wet_wall, dry_wall]),
              "top": _top_chain(geo, dry_element_size)}
    chains |= _baffle_chains(geo, fuel, dry_element_size)
    points, index = _unique_points(np.vstack(list(chains.values())))
    elements, part, thick = [], [], []
    parts = dict(BASE_PARTS)
    for k in range(1, len(geo.baffles) + 1):
        parts[f"baffle{k}"] = baffle_part_tag(k)
    for name, chain in chains.items():
        ids = [index[tuple(p)] for p in chain]
        elements += list(zip(ids[:-1], ids[1:]))
        part += [parts[name]] * (len(ids) - 1)
        thick += [thickness[name]] * (len(ids) - 1)
    supports = {"bottom_edge": np.array([index[(R, geo.bottom_junction)]]),
                "top_edge": np.array([index[(R, top_z)]]),
                "axis": np.array([index[(0.0, 0.0)], index[(0.0, H)]])}
    wet_names = ["bottom", "wall"] + [f"baffle{k}_{f}" for k, _ in geo.wet_baffles()
                                      for f in ("upper", "lower")]
    fuel_ids = np.unique(np.concatenate([fuel.boundary_nodes(n) for n in wet_names]))
    shell_ids = np.array([index[tuple(fuel.points[i])] for i in fuel_ids])
    return ShellMesh(points, np.array(elements), np.array(part), np.array(thick), parts,
                     supports, fuel_ids, shell_ids)


def _top_chain(geo: TankGeometry, size: float) -> np.ndarray:
    """The dry top end from the wall junction (R, H - depth) to the apex (0, H): uniform
    elements of about `size` along its meridian (a flat plate's radius, a head's arc)."""
    head, top_z = geo.top, geo.top_junction
    n = max(1, math.ceil(head.length / size - 1e-9))
    rw = head.points(np.linspace(head.length, 0.0, n + 1))
    chain = np.column_stack([rw[:, 0], top_z + rw[:, 1]])
    chain[0] = (geo.radius, top_z)  # exactly the wall's last node
    chain[-1] = (0.0, geo.height)  # the apex on the axis
    return chain


def _dry_wall(geo: TankGeometry, size: float) -> np.ndarray:
    """Wall nodes above the fuel, (r, z) rows from just above H_F to the top junction: uniform
    of about `size` between H_F, the dry baffles' heights (D141, where they are welded) and
    the top end's junction (H for a flat top)."""
    breaks = sorted({geo.fill_height, geo.top_junction,
                     *(b.height for _, b in geo.dry_baffles())})
    z = [np.linspace(lo, hi, max(1, math.ceil((hi - lo) / size - 1e-9)) + 1)[1:]
         for lo, hi in zip(breaks[:-1], breaks[1:])]
    z = np.concatenate(z)
    return np.column_stack([np.full(len(z), geo.radius), z])


def _baffle_chains(geo: TankGeometry, fuel: FuelMesh, size: float) -> dict[str, np.ndarray]:
    """Meridian nodes of every baffle from the hole edge to the wall: a wet baffle's are the
    nodes of its fuel slit; a dry baffle's (D141) are uniform of about `size`."""
    chains = {f"baffle{k}": _sorted_coords(fuel, [f"baffle{k}_lower"], axis=0)
              for k, _ in geo.wet_baffles()}
    for k, b in geo.dry_baffles():
        n = max(1, math.ceil((geo.radius - b.hole_radius) / size - 1e-9))
        r = np.linspace(b.hole_radius, geo.radius, n + 1)
        chains[f"baffle{k}"] = np.column_stack([r, np.full(n + 1, b.height)])
    return dict(sorted(chains.items(), key=lambda kv: int(kv[0][6:])))


def _sorted_coords(fuel: FuelMesh, names: list[str], axis: int) -> np.ndarray:
    nodes = np.unique(np.concatenate([fuel.boundary_nodes(n) for n in names]))
    coords = np.unique(fuel.points[nodes], axis=0)  # merges the two copies at junctions
    return coords[np.argsort(coords[:, axis], kind="stable")]


def _unique_points(coords: np.ndarray):
    index: dict[tuple, int] = {}
    for p in map(tuple, coords):
        index.setdefault(p, len(index))
    return np.array(list(index), dtype=float), index


def tank_meshes(case) -> tuple[FuelMesh, ShellMesh]:
    """Fuel and shell meshes of a validated case (axisymmetric model)."""
    geo = case.geometry()
    n = case.numerics
    fuel = fuel_mesh(geo, n.element_size, n.edge_grading, n.surface_cell_min)
    shell = shell_mesh(geo, fuel, n.structure_element_size or n.element_size,
                       part_thicknesses(case))
    return fuel, shell
