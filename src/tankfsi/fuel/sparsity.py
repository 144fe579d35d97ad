"""Fixed CSR sparsity of nodal operators (the connectivity never changes, only the values).

The pattern and the map (cell, a, b) -> position in the CSR data array are computed once; each
step a numba kernel adds the element matrices into the data array of that fixed pattern.
Dirichlet unknowns are removed by gathering the data of a reduced pattern (no re-indexing).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numba import njit


@dataclass(frozen=True)
class NodalPattern:
    """Node-node CSR pattern of a mesh and where each element-matrix entry goes."""

    indptr: np.ndarray
    indices: np.ndarray
    scatter: np.ndarray  # (n_cells, n_nodes_per_cell, n_nodes_per_cell) -> data index
    n: int

    @classmethod
    def of_cells(cls, cells: np.ndarray, n_nodes: int) -> "NodalPattern":
        nen = cells.shape[1]
        rows = np.repeat(cells, nen, axis=1).ravel()
        cols = np.tile(cells, (1, nen)).ravel()
        m = sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(n_nodes, n_nodes))
        m.sum_duplicates()
        m.sort_indices()
        keys = np.repeat(np.arange(n_nodes), np.diff(m.indptr)) * n_nodes + m.indices
        scatter = np.searchsorted(keys, rows * n_nodes + cols).reshape(-1, nen, nen)
        return cls(m.indptr.copy(), m.indices.copy(), scatter, n_nodes)

    def matrix(self, data: np.ndarray) -> sp.csr_matrix:
        return sp.csr_matrix((data, self.indices, self.indptr), shape=(self.n, self.n))

    def restricted(self, keep: np.ndarray) -> "RestrictedPattern":
        return RestrictedPattern.of(self, keep)


@dataclass(frozen=True)
class RestrictedPattern:
    """The sub-pattern of rows and columns `keep` (e.g. the pressure nodes off the free surface)."""

    indptr: np.ndarray
    indices: np.ndarray
    gather: np.ndarray  # positions in the full data array
    keep: np.ndarray

    @classmethod
    def of(cls, full: NodalPattern, keep: np.ndarray) -> "RestrictedPattern":
        number = np.full(full.n, -1)
        number[keep] = np.arange(len(keep))
        rows = np.repeat(np.arange(full.n), np.diff(full.indptr))
        inside = (number[rows] >= 0) & (number[full.indices] >= 0)
        counts = np.bincount(number[rows[inside]], minlength=len(keep))
        indptr = np.concatenate([[0], np.cumsum(counts)])
        return cls(indptr, number[full.indices[inside]], np.flatnonzero(inside), keep)

    def matrix(self, full_data: np.ndarray) -> sp.csr_matrix:
        n = len(self.keep)
        return sp.csr_matrix((full_data[self.gather], self.indices, self.indptr), shape=(n, n))


@njit(cache=True)
def add_element_matrices(data, scatter, element_matrices):
    """data[scatter[c, a, b]] += K_e[c, a, b] for every cell (data is zeroed first)."""
    data[:] = 0.0
    nc, nen, _ = element_matrices.shape
    for c in range(nc):
        for a in range(nen):
            for b in range(nen):
                data[scatter[c, a, b]] += element_matrices[c, a, b]
    return data
