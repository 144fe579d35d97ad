"""Sparse LU factorizations with a fill-reducing ordering chosen by name (decision D183;
`numerics.lu_ordering`, 'auto' = the space's default: `Space.default_solvers`).

- `mmd`: SuperLU's own minimum degree on A^T + A (`permc_spec = "MMD_AT_PLUS_A"`): the least
  fill on the axisymmetric meshes (D86), where METIS gives the same fill;
- `nested-dissection`: METIS's multilevel nested dissection (pymetis) of the graph of
  |A| + |A|^T, applied as a symmetric permutation P A P^T that SuperLU then factorizes in its
  natural column order. For the 3D meshes' matrices, whose separators are surfaces, it is the
  ordering of choice (George 1973; Lipton, Rose & Tarjan 1979: O(N^(4/3)) fill against the
  minimum degree's larger, mesh-dependent fill). Measured on the 3D no-baffle tank's coupled
  block Jacobian (paper resolution, 15,400 unknowns): 8.2 M factor entries against 12.8 M,
  factorization 0.51 s against 1.82 s, a solve 9.9 ms against 19.0 ms; at ~3.4x the
  hexahedra: 30.4 M against 59.3 M, 3.0 s against 15.4 s, 38 ms against 80 ms.

A factorization is kept as an object with `solve(b)` (b of shape (n,) or (n, k)). The
nested-dissection order of the last few sparsity patterns is kept (`ORDER_CACHE`): a run
refactors the coupled block Jacobian with new values in the same pattern, and METIS costs
about 40% of a factorization on the 3D paper tank (0.28 s of 0.99 s, measured).
"""

from __future__ import annotations

import hashlib
import importlib
from collections import OrderedDict

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .registry import registrar

ORDERINGS: dict = {}
ordering = registrar(ORDERINGS)
ORDER_CACHE: OrderedDict = OrderedDict()  # pattern key -> nested-dissection permutation
CACHED_PATTERNS = 4


@ordering("mmd")
def minimum_degree(matrix: sp.spmatrix) -> None:
    """None: SuperLU orders the columns itself (minimum degree on A^T + A)."""
    return None


@ordering("nested-dissection")
def nested_dissection(matrix: sp.spmatrix) -> np.ndarray:
    """METIS nested dissection of the graph of |A| + |A|^T: perm with P A P^T = A[perm][:, perm]
    (the first array METIS_NodeND returns); the same array for a pattern seen before."""
    csr = sp.csr_matrix(matrix)
    key = pattern_key(csr)
    if key in ORDER_CACHE:
        ORDER_CACHE.move_to_end(key)
        return ORDER_CACHE[key]
    perm = _metis_order(csr)
    ORDER_CACHE[key] = perm
    while len(ORDER_CACHE) > CACHED_PATTERNS:
        ORDER_CACHE.popitem(last=False)
    return perm


def pattern_key(csr: sp.csr_matrix) -> tuple:
    """The sparsity pattern of a CSR matrix as a hashable key (shape and a digest of its
    index arrays)."""
    digest = hashlib.blake2b(np.ascontiguousarray(csr.indptr).tobytes(), digest_size=16)
    digest.update(np.ascontiguousarray(csr.indices).tobytes())
    return csr.shape, csr.nnz, digest.hexdigest()


def _metis_order(csr: sp.csr_matrix) -> np.ndarray:
    pymetis = importlib.import_module("pymetis")  # here: only this ordering needs it
    pattern = csr.copy()
    pattern.data = np.ones_like(pattern.data)
    graph = (pattern + pattern.T).tocsr()
    graph.setdiag(0)
    graph.eliminate_zeros()
    graph.sort_indices()
    adjacency = pymetis.CSRAdjacency(graph.indptr.astype(np.int32),
                                     graph.indices.astype(np.int32))
    perm, _ = pymetis.nested_dissection(adjacency)
    return np.asarray(perm, dtype=np.int64)


class SparseLU:
    """SuperLU of a square sparse matrix in the ordering `name`. `symmetric_mode`: pivots on
    the diagonal and the ordering applied to rows and columns alike (D86, D106), for matrices
    whose every principal submatrix is non-singular (symmetric positive definite, or the
    coupled block Jacobian with its positive definite symmetric part); otherwise SuperLU's
    partial pivoting."""

    def __init__(self, matrix: sp.spmatrix, name: str = "mmd", symmetric_mode: bool = True):
        self.perm = ORDERINGS[name](matrix)
        options = dict(diag_pivot_thresh=0.0, options={"SymmetricMode": True}) \
            if symmetric_mode else {}
        if self.perm is None:
            self._lu = spla.splu(sp.csc_matrix(matrix), permc_spec="MMD_AT_PLUS_A", **options)
        else:
            permuted = sp.csr_matrix(matrix)[self.perm][:, self.perm]
            self._lu = spla.splu(permuted.tocsc(), permc_spec="NATURAL", **options)
        self.shape = matrix.shape

    @property
    def nnz(self) -> int:
        """Entries of L + U (the fill)."""
        return int(self._lu.L.nnz + self._lu.U.nnz)

    def solve(self, b: np.ndarray) -> np.ndarray:
        if self.perm is None:
            return self._lu.solve(b)
        x = np.empty_like(b, dtype=float)
        x[self.perm] = self._lu.solve(np.ascontiguousarray(b[self.perm], dtype=float))
        return x
