"""A new all-quad mesh of the current axisymmetric fuel domain that keeps every boundary node
(issue 13: remeshing when the ALE smoothing can no longer keep the mesh valid, D142).

The moved mesh's boundary is kept exactly: its nodes (positions, boundary tags, the two copies
of every baffle-slit node, decision D4) become nodes of the new mesh, and each boundary facet
is one edge of it, so the wetted nodes still map node-to-node onto the shell nodes and the new
cells tile the same polygon (the fuel volume is the same to round-off). gmsh meshes the
interior: the outer boundary (bottom, wall, free surface, axis) is one curve loop of straight
two-node lines, each baffle slit an embedded chain of two-node lines; Frontal-Delaunay
triangles with Blossom recombination into quads (all quads on the paper meshes; gmsh's
quad-frontal algorithm left triangles), node sizes from the boundary spacing. Recombination
sometimes leaves a triangle or a poor quad: other algorithms and sizes are then tried
(`ATTEMPTS`). Sizes from the old mesh's interior cells (a gmsh size callback) were tried and
dropped: they refine the mesh at every remesh (1.2-1.3x the nodes each time) and make gmsh
leave triangles far more often; the boundary's spacing does not change from remesh to remesh,
so neither does the node count. The slit nodes
are then split again (the upper copy for the cells above the baffle's current mid-surface).
"""

from __future__ import annotations

from contextlib import contextmanager

import gmsh
import numpy as np

from .axisymmetric import _counter_clockwise, _orient_facets, _read_nodes_and_quads, gmsh_session
from ..cells.measures import min_scaled_jacobian
from .core import FuelMesh


class RemeshError(RuntimeError):
    """gmsh could not make an all-quad mesh of the current domain."""


def remesh_fuel(mesh: FuelMesh, points: np.ndarray) -> tuple[FuelMesh, np.ndarray]:
    """The new mesh of the domain of `mesh` at node positions `points`, and for each of its
    nodes the node of `mesh` it is (-1 for a new interior node)."""
    if mesh.dim != 2:
        raise RemeshError("remeshing is written for the axisymmetric model only")
    x = np.asarray(points, dtype=float)
    rep = _representatives(x)
    slit_tags = {tag for name, tag in mesh.tags.items() if name.endswith("_lower")}
    upper_tags = {tag for name, tag in mesh.tags.items() if name.endswith("_upper")}
    outer = np.isin(mesh.facet_tags, sorted(slit_tags | upper_tags), invert=True)
    loop = _loop(rep[mesh.facets[outer]])
    slits = [rep[mesh.facets[mesh.facet_tags == tag]] for tag in sorted(slit_tags)]
    size = _node_spacing(x, mesh.facets)
    boundary = np.unique(np.concatenate([loop] + [s.ravel() for s in slits]))
    new_x, cells = _mesh_with_fallback(x, loop, slits, size)
    kept = _match_nodes(new_x, x, boundary)
    old_to_new = np.full(len(x), -1, dtype=np.int64)
    old_to_new[kept[kept >= 0]] = np.flatnonzero(kept >= 0)
    cells = _counter_clockwise(new_x, cells)
    new_x, cells, kept, old_to_new = _split_slits(mesh, x, rep, new_x, cells, kept, old_to_new)
    facets = old_to_new[mesh.facets]
    if (facets < 0).any():
        raise RemeshError("a boundary node was lost by the remeshing (mesh construction bug)")
    facets = _orient_facets(cells, facets)
    return FuelMesh(new_x, cells, facets, mesh.facet_tags.copy(), dict(mesh.tags),
                    mesh.space), kept


def _representatives(x: np.ndarray) -> np.ndarray:
    """For every node the lowest-numbered node at the same position (a slit node's lower copy;
    itself for every other node)."""
    _, first, inverse = np.unique(x, axis=0, return_index=True, return_inverse=True)
    return first[inverse.ravel()].astype(np.int64)


def _loop(facets: np.ndarray) -> np.ndarray:
    """The outer boundary as one closed node sequence (facets head to tail, fuel on the left)."""
    following = {int(a): int(b) for a, b in facets}
    if len(following) != len(facets):
        raise RemeshError("the outer fuel boundary is not a simple closed curve")
    start = int(facets[0, 0])
    loop = [start]
    while following[loop[-1]] != start:
        loop.append(following[loop[-1]])
        if len(loop) > len(facets):
            raise RemeshError("the outer fuel boundary is not one closed curve")
    if len(loop) != len(facets):
        raise RemeshError("the outer fuel boundary has more than one loop")
    return np.array(loop, dtype=np.int64)


def _node_spacing(x: np.ndarray, facets: np.ndarray) -> np.ndarray:
    """Mean length of the boundary facets at each node (the gmsh size at the boundary)."""
    length = np.linalg.norm(x[facets[:, 1]] - x[facets[:, 0]], axis=1)
    total, count = np.zeros(len(x)), np.zeros(len(x))
    np.add.at(total, facets.ravel(), np.repeat(length, 2))
    np.add.at(count, facets.ravel(), 1.0)
    return np.divide(total, count, out=np.zeros(len(x)), where=count > 0)


def _mesh_with_fallback(x, loop, slits, size):
    """gmsh's recombination can leave a triangle or make a poor quad: ATTEMPTS (2D algorithm,
    factor on the boundary sizes) are tried in turn until one gives a min scaled Jacobian of
    GOOD_QUALITY; else the best all-quad one."""
    best, failure = None, None
    for algorithm, factor in ATTEMPTS:
        with gmsh_session():
            try:
                new_x, cells, _ = _mesh_domain(x, loop, slits, factor * size, algorithm)
            except RemeshError as err:
                failure = err
                continue
        quality = min_scaled_jacobian("quad", new_x, _counter_clockwise(new_x, cells))[0]
        if best is None or quality > best[0]:
            best = (quality, new_x, cells)
        if quality >= GOOD_QUALITY:
            break
    if best is None:
        raise failure
    return best[1], best[2]


# Frontal-Delaunay (6), Delaunay (5), MeshAdapt (1); sizes x 1, 0.9, 1.1 of the boundary's
ATTEMPTS = ((6, 1.0), (5, 1.0), (6, 0.9), (5, 0.9), (6, 1.1), (5, 1.1), (1, 1.0))
GOOD_QUALITY = 0.5  # what gmsh makes of these domains most of the time (D142)


def _mesh_domain(x, loop, slits, size, algorithm: int):
    """gmsh: points at the boundary nodes, a two-node line per facet, the slits embedded."""
    geo = gmsh.model.geo
    point = {}

    def at(node: int) -> int:
        if node not in point:
            point[node] = geo.addPoint(x[node, 0], x[node, 1], 0.0, size[node])
        return point[node]

    def line(a: int, b: int) -> int:
        tag = geo.addLine(at(a), at(b))
        geo.mesh.setTransfiniteCurve(tag, 2)
        return tag

    boundary = [line(a, b) for a, b in zip(loop, np.roll(loop, -1))]
    surface = geo.addPlaneSurface([geo.addCurveLoop(boundary)])
    embedded = [line(int(a), int(b)) for slit in slits for a, b in slit]
    geo.synchronize()
    if embedded:
        gmsh.model.mesh.embed(1, embedded, 2, surface)
    gmsh.model.mesh.setRecombine(2, surface)
    with _options(MESH_OPTIONS | {"Mesh.Algorithm": algorithm}):
        gmsh.model.mesh.generate(2)
    types, _, nodes = gmsh.model.mesh.getElements(2)
    if any(t != 3 for t in types):
        tags, coords, _ = gmsh.model.mesh.getNodes()
        xyz = dict(zip(tags.tolist(), coords.reshape(-1, 3)[:, :2].tolist()))
        corners = [np.mean([xyz[n] for n in tri], axis=0) for t, conn in zip(types, nodes)
                   if t == 2 for tri in conn.reshape(-1, 3).tolist()]
        raise RemeshError(f"gmsh (2D algorithm {algorithm}) left {len(corners)} triangles in "
                          f"the recombined fuel mesh, the first at (r, z) = "
                          f"({corners[0][0]:.4g}, {corners[0][1]:.4g}) m")
    new_x, cells, _ = _read_nodes_and_quads()
    return new_x, cells, point


MESH_OPTIONS = {"Mesh.Algorithm": 6, "Mesh.RecombineAll": 1, "Mesh.RecombinationAlgorithm": 1,
                "Mesh.MeshSizeFromPoints": 1, "Mesh.MeshSizeExtendFromBoundary": 1,
                "Mesh.Smoothing": 5}


@contextmanager
def _options(values: dict[str, float]):
    """gmsh options set for one meshing and restored after it (they are process-global: the
    structured meshers of the same process must not inherit them)."""
    before = {name: gmsh.option.getNumber(name) for name in values}
    try:
        for name, value in values.items():
            gmsh.option.setNumber(name, value)
        yield
    finally:
        for name, value in before.items():
            gmsh.option.setNumber(name, value)


def _match_nodes(new_x, x, boundary) -> np.ndarray:
    """For each new node the old boundary node at the same position, or -1."""
    index = {tuple(x[n]): int(n) for n in boundary}
    kept = np.array([index.get(tuple(p), -1) for p in new_x], dtype=np.int64)
    if len(set(kept[kept >= 0])) != len(boundary):
        raise RemeshError("gmsh moved a boundary node (the remeshed boundary is not the old one)")
    return kept


def _split_slits(mesh, x, rep, new_x, cells, kept, old_to_new):
    """Give the cells above each baffle slit the upper copies of its nodes (all but the
    hole-edge tip, D4): a new node per upper copy, at the same position. A cell is above when
    its centroid lies above the slit's current polyline at the centroid's radius."""
    new_x, cells, kept = list(new_x), cells.copy(), list(kept)
    for name, tag in mesh.tags.items():
        if not name.endswith("_upper"):
            continue
        upper = np.unique(mesh.facets[mesh.facet_tags == tag])
        lower_name = name[:-len("_upper")] + "_lower"
        slit = mesh.facets[mesh.facet_tags == mesh.tags[lower_name]]
        nodes = np.unique(slit)
        order = nodes[np.argsort(x[nodes, 0])]
        copies = upper[rep[upper] != upper]  # the duplicated nodes' upper copies
        new_of = {int(old_to_new[rep[c]]): c for c in copies}
        touching = np.flatnonzero(np.isin(cells, list(new_of)).any(axis=1))
        centre = np.asarray(new_x)[cells[touching]].mean(axis=1)
        z_slit = np.interp(centre[:, 0], x[order, 0], x[order, 1])
        above = touching[centre[:, 1] > z_slit]
        for c_new, c_old in new_of.items():
            copy = len(new_x)
            new_x.append(new_x[c_new])
            kept.append(int(c_old))
            old_to_new[c_old] = copy
            rows = above[(cells[above] == c_new).any(axis=1)]
            cells[rows] = np.where(cells[rows] == c_new, copy, cells[rows])
    return np.array(new_x), cells, np.array(kept, dtype=np.int64), old_to_new
