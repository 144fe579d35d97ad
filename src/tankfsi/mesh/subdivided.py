"""The remesher's fallback when gmsh's recombination makes no valid quadrilateral mesh of the
domain (D143): a coarse mesh on every second boundary node, each of its cells split into quads
at its centroid and edge midpoints, the midpoint of each coarse boundary edge placed exactly
at the boundary node it skipped.

A triangle (a, b, c) with edge midpoints m_ab, m_bc, m_ca and centroid g becomes the quads
(a, m_ab, g, m_ca), (b, m_bc, g, m_ab), (c, m_ca, g, m_bc); a quad likewise becomes four. The
split makes every cell a quadrilateral whatever the coarse mesh holds, and a cell corner keeps
its coarse angle, so the quads in an acute boundary corner of angle alpha have a scaled
Jacobian of about sin(alpha) (0.44 at the 26-degree spike of the thin-layer study case) where
recombination leaves a triangle or a 180-degree quad (D129). Each coarse boundary edge is split
once, so every boundary chain must have an even number of facets: the outer loop is taken at
one parity of its nodes (the one whose skipped nodes turn the boundary least; a slit's wall
end must be a coarse node) and each slit from its loop end; an odd slit or loop is refused.
"""

from __future__ import annotations

import numpy as np

SMOOTHING_SWEEPS = 10  # Laplacian sweeps after the split, each kept only if it helps


class ParityError(ValueError):
    """The boundary cannot be taken at every second node (an odd chain)."""


def coarse_boundary(x: np.ndarray, loop: np.ndarray, slits: list[np.ndarray]):
    """Every second node of the outer loop and of each slit: the coarse loop, the coarse slit
    chains (node sequences) and, per coarse boundary edge (a, b) with a < b, the fine node
    that becomes its midpoint."""
    if len(loop) % 2:
        raise ParityError(f"the outer boundary has an odd number of facets ({len(loop)})")
    chains = [_chain(s) for s in slits]
    position = {int(n): i for i, n in enumerate(loop)}
    forced = set()
    for i, chain in enumerate(chains):
        if int(chain[-1]) in position:
            chains[i] = chain = chain[::-1]
        if len(chain) % 2 == 0:
            raise ParityError(f"a baffle slit has an odd number of facets ({len(chain) - 1})")
        if int(chain[0]) in position:
            forced.add(position[int(chain[0])] % 2)
    if len(forced) > 1:
        raise ParityError("the baffle slits meet the outer boundary at nodes of both parities")
    turn = np.abs(_turning_angles(x[loop]))
    parity = forced.pop() if forced else int(turn[0::2].max() < turn[1::2].max())
    coarse = np.roll(loop, -parity)[0::2]
    skipped = np.roll(loop, -parity)[1::2]
    midpoint = {_key(a, b): int(m) for a, b, m in zip(coarse, np.roll(coarse, -1), skipped)}
    coarse_chains = []
    for chain in chains:
        coarse_chains.append(chain[0::2])
        midpoint |= {_key(a, b): int(m) for a, b, m in zip(chain[0:-1:2], chain[2::2],
                                                           chain[1::2])}
    return coarse, coarse_chains, midpoint


def _chain(facets: np.ndarray) -> np.ndarray:
    """The nodes of an open chain of facets, from one end to the other."""
    nodes, count = np.unique(facets, return_counts=True)
    ends = nodes[count == 1]
    if len(ends) != 2 or (count > 2).any():
        raise ParityError("a baffle slit is not one open chain of facets")
    neighbours: dict[int, list[int]] = {}
    for a, b in facets.tolist():
        neighbours.setdefault(a, []).append(b)
        neighbours.setdefault(b, []).append(a)
    chain = [int(ends[0])]
    while len(chain) <= len(facets):
        step = [n for n in neighbours[chain[-1]] if len(chain) < 2 or n != chain[-2]]
        chain.append(step[0])
    return np.array(chain, dtype=np.int64)


def _turning_angles(p: np.ndarray) -> np.ndarray:
    """The angle (rad) the closed polyline p turns by at each of its nodes."""
    d_in, d_out = p - np.roll(p, 1, axis=0), np.roll(p, -1, axis=0) - p
    cross = d_in[:, 0] * d_out[:, 1] - d_in[:, 1] * d_out[:, 0]
    return np.arctan2(cross, (d_in * d_out).sum(axis=1))


def _key(a, b) -> tuple[int, int]:
    return (int(min(a, b)), int(max(a, b)))


def split_into_quads(points: np.ndarray, cells: list[np.ndarray], boundary_midpoint: dict,
                     fine_points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Split every cell (arrays of triangles and/or quads, indices into `points`) at its
    centroid and edge midpoints. `boundary_midpoint` maps an edge (a, b), a < b, of `points`
    to the row of `fine_points` its midpoint is placed at; other midpoints are the edges'
    midpoints. Returns the points (`points`, then the midpoints, then the centroids), the
    quads (each in the orientation of its cell) and the rows of the placed midpoints."""
    cells = [np.asarray(c, dtype=np.int64) for c in cells if len(c)]
    edges = np.sort(np.concatenate([np.stack([c, np.roll(c, -1, axis=1)], axis=-1)
                                    .reshape(-1, 2) for c in cells]), axis=1)
    unique, inverse = np.unique(edges, axis=0, return_inverse=True)
    inverse = inverse.ravel()
    middle = points[unique].mean(axis=1)
    placed = []
    for row, (a, b) in enumerate(unique.tolist()):
        fine = boundary_midpoint.get((a, b))
        if fine is not None:
            middle[row] = fine_points[fine]
            placed.append(len(points) + row)
    n_points, n_edges = len(points), len(unique)
    quads, centres, offset = [], [], 0
    for c in cells:
        k = c.shape[1]
        edge = n_points + inverse[offset:offset + len(c) * k].reshape(-1, k)
        offset += len(c) * k
        centre = n_points + n_edges + sum(len(q) for q in centres) + np.arange(len(c))
        centres.append(points[c].mean(axis=1))
        for j in range(k):  # the quad at corner j: corner, its outgoing midpoint, centre, incoming
            quads.append(np.stack([c[:, j], edge[:, j], centre, edge[:, j - 1]], axis=1))
    return (np.vstack([points, middle] + centres), np.vstack(quads),
            np.array(placed, dtype=np.int64))


def smoothed(points: np.ndarray, quads: np.ndarray, fixed: np.ndarray, quality,
             sweeps: int = SMOOTHING_SWEEPS) -> np.ndarray:
    """Laplacian smoothing of the nodes not `fixed` (each to the mean of its edge neighbours),
    a sweep kept only while it raises `quality(points)` (the min scaled Jacobian): the split
    leaves the midpoints and centroids of a graded coarse cell where they fall."""
    edges = np.stack([quads, np.roll(quads, -1, axis=1)], axis=-1).reshape(-1, 2)
    edges = np.unique(np.sort(edges, axis=1), axis=0)
    degree = np.bincount(edges.ravel(), minlength=len(points)).astype(float)
    free = np.ones(len(points), dtype=bool)
    free[fixed] = False
    best, best_quality = points, quality(points)
    for _ in range(sweeps):
        total = np.zeros_like(points)
        np.add.at(total, edges[:, 0], best[edges[:, 1]])
        np.add.at(total, edges[:, 1], best[edges[:, 0]])
        trial = best.copy()
        trial[free] = total[free] / degree[free, None]
        trial_quality = quality(trial)
        if trial_quality <= best_quality:
            break
        best, best_quality = trial, trial_quality
    return best
