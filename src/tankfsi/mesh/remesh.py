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
sometimes leaves a triangle or a poor quad: other algorithms are then tried (`ATTEMPTS`), and
if none gives a good mesh, a coarse mesh on every second boundary node split into quads
(`subdivided`, D143: all quads whatever gmsh's recombination does). Sizes from the old
mesh's interior cells (a gmsh size callback) were tried and dropped: they refine the mesh at
every remesh (1.2-1.3x the nodes each time) and make gmsh leave triangles far more often; the
boundary's spacing does not change much from remesh to remesh, so neither does the node
count. The slit nodes are then split again (the upper copy for the cells above the baffle's current mid-surface).
"""

from __future__ import annotations

from contextlib import contextmanager

import gmsh
import numpy as np
from scipy.spatial import cKDTree

from .axisymmetric import _counter_clockwise, _orient_facets, gmsh_session
from ..cells.measures import min_scaled_jacobian
from .core import FuelMesh
from .subdivided import ParityError, coarse_boundary, smoothed, split_into_quads


class RemeshError(RuntimeError):
    """gmsh could not make an all-quad mesh of the current domain."""


def remesh_fuel(mesh: FuelMesh, points: np.ndarray) -> tuple[FuelMesh, np.ndarray]:
    """The new mesh of the domain of `mesh` at node positions `points`, and for each of its
    nodes the node of `mesh` it is (-1 for a new interior node)."""
    new, kept, _ = remesh_fuel_with(mesh, points)
    return new, kept


def remesh_fuel_with(mesh: FuelMesh, points: np.ndarray, first: str = "direct"
                     ) -> tuple[FuelMesh, np.ndarray, str]:
    """`remesh_fuel` trying the `first` of MESHERS before the other (D146), and the mesher
    that made the new mesh."""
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
    new_x, cells, mesher = _mesh_with_fallback(x, loop, slits, size, corner_bound(x, loop),
                                               first)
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
                    mesh.space), kept, mesher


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


def corner_bound(x: np.ndarray, loop: np.ndarray) -> float:
    """An upper bound of the min scaled Jacobian of any quad mesh that keeps the boundary
    nodes of the closed loop (fuel on the left): at a boundary node whose interior angle
    theta is below 90 degrees every cell corner there is at most theta, so no mesh beats
    sin(theta) (D146); 1 where no corner is that sharp."""
    back, ahead = x[np.roll(loop, 1)] - x[loop], x[np.roll(loop, -1)] - x[loop]
    theta = np.mod(np.arctan2(ahead[:, 0] * back[:, 1] - ahead[:, 1] * back[:, 0],
                              np.einsum("ij,ij->i", ahead, back)), 2 * np.pi)
    sharp = theta < 0.5 * np.pi
    return float(np.sin(theta[sharp]).min()) if sharp.any() else 1.0


def _mesh_with_fallback(x, loop, slits, size, bound: float = 1.0, first: str = "direct"):
    """gmsh's recombination can leave a triangle or make a poor quad: ATTEMPTS (2D
    algorithms) are tried in turn until one gives a min scaled Jacobian of GOOD_QUALITY, or
    BOUND_SHARE of what the boundary's sharpest corner allows (`corner_bound`) where that is
    less; else the split coarse mesh (`subdivided`, D143) is tried too, and the best all-quad
    mesh is kept. `first` = 'split' tries the split meshes before gmsh's direct ones (D146).
    Returns the nodes, the quads and the mesher that made them ('direct' or 'split')."""
    best, failure = None, None
    good = min(GOOD_QUALITY, BOUND_SHARE * bound)

    def consider(mesher, attempt) -> float:
        nonlocal best, failure
        with gmsh_session():
            try:
                new_x, cells = attempt()
            except (RemeshError, ParityError) as err:
                failure = err
                return 0.0
        quality = min_scaled_jacobian("quad", new_x, _counter_clockwise(new_x, cells))[0]
        if best is None or quality > best[0]:
            best = (quality, new_x, cells, mesher)
        return quality

    direct = [lambda a=a: _all_quads(*_mesh_domain(x, loop, slits, size, a)) for a in ATTEMPTS]
    split = [lambda r=r: _split_mesh(x, loop, slits, r) for r in (True, False)]
    order = [("split", split), ("direct", direct)] if first == "split" else \
        [("direct", direct), ("split", split)]
    for mesher, attempts in order:
        for attempt in attempts:
            if consider(mesher, attempt) >= good:
                return best[1], best[2], best[3]
    if best is None:
        raise RemeshError(str(failure))
    return best[1], best[2], best[3]


# Frontal-Delaunay (6), Delaunay (5), MeshAdapt (1). (Point sizes x 0.9 and 1.1 were tried
# too: no-ops, gmsh extends the sizes of the two-node boundary lines, not the points', D143.)
ATTEMPTS = (6, 5, 1)
GOOD_QUALITY = 0.5  # what gmsh makes of these domains most of the time (D142)
BOUND_SHARE = 0.99  # of the boundary's own limit: no other attempt can do better (D146)
MESHERS = ("direct", "split")  # gmsh on the kept boundary nodes; the split coarse mesh (D143)
TRIANGLE_SIZE = 1.3  # three quads of area h^2 from a triangle of edge 1.32 x 2h (D143)


def _split_mesh(x, loop, slits, recombine: bool):
    """D143: gmsh's mesh on every second boundary node (Frontal-Delaunay, recombined into
    quads where Blossom can, or triangles), each cell split into quads (`subdivided`), the
    boundary midpoints at the skipped boundary nodes."""
    coarse, chains, midpoint = coarse_boundary(x, loop, slits)
    coarse_slits = [np.stack([c[:-1], c[1:]], axis=1) for c in chains]
    facets = np.concatenate([np.stack([coarse, np.roll(coarse, -1)], axis=1)] + coarse_slits)
    points, triangles, quads = _mesh_domain(x, coarse, coarse_slits, _node_spacing(x, facets),
                                            6, recombine, 1.0 if recombine else TRIANGLE_SIZE)
    at = {tuple(x[n]): int(n) for n in np.unique(facets)}
    node = np.array([at.get(tuple(p), -1) for p in points])
    if len(set(node[node >= 0])) != len(at):
        raise RemeshError("gmsh moved a coarse boundary node")
    row = {int(n): i for i, n in enumerate(node) if n >= 0}
    on_rows = {_key(row[a], row[b]): m for (a, b), m in midpoint.items()}
    points, cells, placed = split_into_quads(points, [triangles, quads], on_rows, x)
    cells = _counter_clockwise(points, cells)
    fixed = np.concatenate([np.flatnonzero(node >= 0), placed])
    return smoothed(points, cells, fixed,
                    lambda p: min_scaled_jacobian("quad", p, cells)[0]), cells


def _key(a, b):
    return (min(a, b), max(a, b))


def _mesh_domain(x, loop, slits, size, algorithm: int, recombine: bool = True,
                 interior_factor: float = 1.0):
    """gmsh: points at the boundary nodes, a two-node line per facet, the slits embedded.
    Returns the nodes, the triangles and the quads."""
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
    if recombine:
        gmsh.model.mesh.setRecombine(2, surface)
    options = MESH_OPTIONS | {"Mesh.Algorithm": algorithm, "Mesh.RecombineAll": recombine}
    if interior_factor != 1.0:  # the nearest boundary node's spacing, scaled (D143)
        nodes = np.unique(np.concatenate([loop] + [np.ravel(s) for s in slits]))
        nearest = cKDTree(x[nodes])
        gmsh.model.mesh.setSizeCallback(
            lambda dim, tag, px, py, pz, lc: interior_factor * float(
                size[nodes[nearest.query((px, py))[1]]]))
        options |= {"Mesh.MeshSizeExtendFromBoundary": 0}
    with _options(options):  # (the size callback goes with the session's gmsh.clear())
        gmsh.model.mesh.generate(2)
    tags, coords, _ = gmsh.model.mesh.getNodes()
    ids = np.full(int(tags.max()) + 1, -1, dtype=np.int64)
    ids[tags.astype(np.int64)] = np.arange(len(tags))
    cells = {3: np.zeros((0, 3), dtype=np.int64), 4: np.zeros((0, 4), dtype=np.int64)}
    kinds, _, nodes = gmsh.model.mesh.getElements(2)
    for kind, conn in zip(kinds, nodes):
        if kind not in (2, 3):
            raise RemeshError(f"gmsh made 2D elements of type {kind}")
        k = 3 if kind == 2 else 4
        cells[k] = np.vstack([cells[k], ids[conn.astype(np.int64)].reshape(-1, k)])
    return coords.reshape(-1, 3)[:, :2].copy(), cells[3], cells[4]


def _all_quads(points, triangles, quads):
    """The nodes and quads of a recombined mesh; an error naming where a triangle was left."""
    if len(triangles):
        first = points[triangles[0]].mean(axis=0)
        raise RemeshError(f"gmsh left {len(triangles)} triangles in the recombined fuel mesh, "
                          f"the first at (r, z) = ({first[0]:.4g}, {first[1]:.4g}) m")
    return points, quads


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
