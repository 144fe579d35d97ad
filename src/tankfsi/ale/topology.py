"""What each fuel node may do during the ALE mesh motion, computed once (connectivity is fixed).

- interior nodes: simple averaging over the other nodes of their supporting cells, Eq. (35),
  neighbour lists in CSR form;
- sliding boundary nodes: tangential averaging along their boundary curve, Eq. (34); they are
  grouped in *chains*, the node sequences of one boundary curve between two corners; the
  free-surface chains measure their spacing along their end-to-end chord (D140);
- fixed nodes: corners, and wetted structure nodes under no-slip (attached to their shell node,
  decision D30); they keep their (S1) position;
- ties: duplicated slit nodes (decision D4), which must coincide on both baffle faces;
- the free-surface nodes that the volume correction, Eq. (36), shifts.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from ..mesh.core import FuelMesh

ALWAYS_SLIDING = ("free_surface", "axis")  # D30: the axis is a symmetry line, the surface free


@dataclass(frozen=True)
class NodeRoles:
    interior: np.ndarray  # node ids smoothed by Eq. (35)
    indptr: np.ndarray  # CSR neighbour lists of every node (used for interior nodes)
    indices: np.ndarray
    chain_ptr: np.ndarray  # chain c is chain_nodes[chain_ptr[c]:chain_ptr[c + 1]], corners at ends
    chain_nodes: np.ndarray
    chain_projected: np.ndarray  # per chain: spacing measured along its end-to-end chord (D140)
    tie_from: np.ndarray  # representative copy of each duplicated slit node ...
    tie_to: np.ndarray  # ... and its twin
    axis: np.ndarray  # nodes on r = 0
    surface_shifted: np.ndarray  # free-surface nodes moved by the volume correction, Eq. (36)
    # 3D (D98): sliding boundary nodes move along their surface's normal only
    spine: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))  # free surface
    normal_only: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))  # slip walls
    facets: np.ndarray = field(default_factory=lambda: np.zeros((0, 4), np.int64))  # their faces
    # 3D slip walls (D120): vertical wall columns from an anchor (a bottom or baffle node) up
    # to the contact node; column c is column_nodes[column_ptr[c]:column_ptr[c + 1]]
    column_ptr: np.ndarray = field(default_factory=lambda: np.zeros(1, np.int64))
    column_nodes: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))


def node_roles(mesh: FuelMesh, wall_slip: bool) -> NodeRoles:
    """Roles of the nodes. 3D (D98): no boundary chains; a sliding boundary node moves only with
    the fuel velocity normal to its surface (the fuel flows past it tangentially): free-surface
    nodes on vertical spines (the kinematic condition of a height field), slip-wall nodes along
    their wall normal; the interior is smoothed as in 2D."""
    wetted = [name for name in mesh.tags if name not in ALWAYS_SLIDING]
    sliding = [n for n in ALWAYS_SLIDING if n in mesh.tags] + (wetted if wall_slip else [])
    chains, projected = [], []
    if mesh.dim == 2:
        corners = corner_nodes(mesh)
        for name in sliding:
            found = boundary_chains(mesh, name, corners)
            chains += found
            projected += [name == "free_surface"] * len(found)
    boundary = np.unique(mesh.facets)
    interior = np.setdiff1d(np.arange(len(mesh.points)), boundary)
    indptr, indices = cell_neighbours(mesh.cells, len(mesh.points))
    tie_from, tie_to = duplicated_nodes(mesh.points)
    surface = mesh.boundary_nodes("free_surface")
    pinned = np.concatenate([mesh.boundary_nodes(n) for n in wetted]) if not wall_slip else []
    return NodeRoles(
        interior=interior,
        indptr=indptr,
        indices=indices,
        chain_ptr=np.cumsum([0] + [len(c) for c in chains]).astype(np.int64),
        chain_nodes=np.concatenate(chains).astype(np.int64) if chains else np.zeros(0, np.int64),
        chain_projected=np.array(projected, dtype=np.bool_),
        tie_from=tie_from,
        tie_to=tie_to,
        axis=mesh.boundary_nodes("axis") if "axis" in mesh.tags else np.zeros(0, np.int64),
        surface_shifted=np.setdiff1d(surface, pinned),  # D32: pinned contact line, no-slip
        **(_surface_roles(mesh, sliding, pinned) if mesh.dim == 3 else {}),
    )


def _surface_roles(mesh: FuelMesh, sliding: list[str], pinned) -> dict:
    """3D sliding nodes (D98): the free-surface nodes not pinned to a no-slip wall move on
    vertical spines; the other sliding nodes (slip walls) move along their normal."""
    spine = np.setdiff1d(mesh.boundary_nodes("free_surface"), pinned)
    walls = [mesh.boundary_nodes(n) for n in sliding if n != "free_surface"]
    normal_only = np.setdiff1d(np.unique(np.concatenate(walls)) if walls else np.zeros(0, int),
                               spine)
    ids = np.isin(mesh.facet_tags, [mesh.tags[n] for n in sliding])
    columns = wall_columns(mesh, spine) if "wall" in sliding else []
    return {"spine": spine.astype(np.int64), "normal_only": normal_only.astype(np.int64),
            "facets": mesh.facets[ids].astype(np.int64),
            "column_ptr": np.cumsum([0] + [len(c) for c in columns]).astype(np.int64),
            "column_nodes": (np.concatenate(columns) if columns else np.zeros(0)).astype(np.int64)}


def wall_columns(mesh: FuelMesh, spine: np.ndarray) -> list[np.ndarray]:
    """The wall nodes under each contact node (a free-surface node on the wall) down to the
    first node that also lies on the bottom or a baffle face (the anchor), ordered upward: the
    nodes a rising or falling contact line stretches along the vertical wall (D120)."""
    wall = mesh.boundary_nodes("wall")
    others = [mesh.boundary_nodes(n) for n in mesh.tags if n not in ("wall", "free_surface")]
    anchored = np.unique(np.concatenate(others)) if others else np.zeros(0, int)
    x = mesh.points
    key = lambda nodes: [tuple(k) for k in np.round(x[nodes, :2], 9)]  # noqa: E731
    by_line: dict[tuple, list[int]] = {}
    for node, k in zip(wall, key(wall)):
        by_line.setdefault(k, []).append(int(node))
    columns = []
    for contact, k in zip(np.intersect1d(spine, wall), key(np.intersect1d(spine, wall))):
        line = np.array(sorted(by_line[k], key=lambda n: x[n, 2]))
        line = line[x[line, 2] <= x[contact, 2]]
        anchors = np.flatnonzero(np.isin(line, anchored))
        if len(anchors) and len(line) - anchors[-1] > 2:  # nodes between anchor and contact
            columns.append(line[anchors[-1]:])
    return columns


def cell_neighbours(cells: np.ndarray, n_nodes: int) -> tuple[np.ndarray, np.ndarray]:
    """CSR lists: for node A, all nodes but A of the cells supporting A (m_A of Eq. (35))."""
    k = cells.shape[1]
    rows = np.repeat(cells, k, axis=1).ravel()
    cols = np.tile(cells, (1, k)).ravel()
    keep = rows != cols
    graph = sp.csr_matrix((np.ones(keep.sum()), (rows[keep], cols[keep])),
                          shape=(n_nodes, n_nodes))
    graph.sum_duplicates()
    graph.sort_indices()
    return graph.indptr.astype(np.int64), graph.indices.astype(np.int64)


def corner_nodes(mesh: FuelMesh) -> set[int]:
    """Nodes where two boundary tags meet, or where a tag's facet path starts, ends or
    branches; the hole-edge tip of a slit is a corner (it bounds both baffle faces)."""
    tags_of: dict[int, set[int]] = {}
    degree: dict[tuple[int, int], int] = {}
    for (a, b), tag in zip(mesh.facets, mesh.facet_tags):
        for node in (int(a), int(b)):
            tags_of.setdefault(node, set()).add(int(tag))
            degree[node, int(tag)] = degree.get((node, int(tag)), 0) + 1
    corners = {n for n, tags in tags_of.items() if len(tags) > 1}
    corners |= {n for (n, _), deg in degree.items() if deg != 2}
    return corners


def boundary_chains(mesh: FuelMesh, name: str, corners: set[int]) -> list[np.ndarray]:
    """Ordered node sequences of boundary `name`, split at corners (each chain starts and ends
    at a corner). Facets are oriented with the fuel on the left, so they chain head to tail."""
    following = {int(a): int(b) for a, b in mesh.facets_of(name)}
    chains = []
    for start in sorted(n for n in following if n in corners):
        chain = [start]
        while True:
            chain.append(following[chain[-1]])
            if chain[-1] in corners or chain[-1] not in following:
                break
        chains.append(np.array(chain, dtype=np.int64))
    covered = sum(len(c) - 1 for c in chains)
    if covered != len(following):
        raise RuntimeError(f"boundary '{name}' is not a set of open paths between corners")
    return chains


def duplicated_nodes(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pairs of nodes with identical initial co-ordinates (the slit copies of decision D4):
    (representative = lower id, twin = higher id)."""
    _, first, inverse, counts = np.unique(points, axis=0, return_index=True,
                                          return_inverse=True, return_counts=True)
    if counts.max(initial=1) > 2:
        raise RuntimeError("more than two fuel nodes share a position (mesh construction bug)")
    twins = np.flatnonzero(counts[inverse.ravel()] == 2)
    twins = twins[twins != first[inverse.ravel()[twins]]]
    return first[inverse.ravel()[twins]].astype(np.int64), twins.astype(np.int64)
