"""Degrees of freedom and assembly into a CSR pattern computed once.

The connectivity of the shell never changes, so the sparsity pattern of the free equations
(supported DOFs removed) and, for every element, the position of each of its local matrix
entries in the CSR data array are computed once. Assembly is then a numba loop that adds
element matrices into `data` in place; no sorting or COO conversion per Newton iteration.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import scipy.sparse as sp
from numba import njit


@dataclass(frozen=True)
class DofMap:
    """Node DOFs (dofs_per_node per node, node-major) and the equation number of each DOF
    (-1 for a supported, i.e. prescribed-zero, DOF)."""

    n_nodes: int
    dofs_per_node: int
    equation: np.ndarray  # (n_dofs,) equation id or -1

    @classmethod
    def with_fixed(cls, n_nodes: int, dofs_per_node: int, fixed: np.ndarray) -> "DofMap":
        free = np.ones(n_nodes * dofs_per_node, bool)
        free[np.asarray(fixed, dtype=np.int64)] = False
        equation = np.full(free.size, -1, np.int64)
        equation[free] = np.arange(free.sum())
        return cls(n_nodes, dofs_per_node, equation)

    @property
    def n_dofs(self) -> int:
        return self.equation.size

    @cached_property
    def n_equations(self) -> int:
        return int((self.equation >= 0).sum())

    @cached_property
    def free(self) -> np.ndarray:
        """The free DOFs in equation order, computed once (`restrict`/`expand` run several
        times per Newton iteration: 11,000 flatnonzero calls in a 600-step run)."""
        return np.flatnonzero(self.equation >= 0)

    def element_dofs(self, elements: np.ndarray) -> np.ndarray:
        """(n_elements, nodes_per_element * dofs_per_node) global DOF ids."""
        k = self.dofs_per_node
        return (elements[:, :, None] * k + np.arange(k)).reshape(len(elements), -1)

    def restrict(self, full: np.ndarray) -> np.ndarray:
        """Values on the free equations of a full DOF vector."""
        return full[self.free]

    def expand(self, reduced: np.ndarray) -> np.ndarray:
        """Full DOF vector (zeros on supported DOFs) from values on the free equations."""
        full = np.zeros(self.n_dofs)
        full[self.free] = reduced
        return full


@dataclass
class AssembledOperators:
    """A shell structure: its mesh, section, supports and model, the DOF map and CSR pattern
    its `__post_init__` builds, and the operators of a structure whose `_assemble(u, linear)`
    returns (f_int on the free equations, tangent data in `pattern`, strain energy): the
    axisymmetric and the quadrilateral shells share them (`coupling.protocols.Structure`)."""

    mesh: object  # ShellMesh
    section: object  # ShellSection
    supports: object  # the element family's supports
    linear: bool = False
    dofs: "DofMap" = field(init=False)
    pattern: "CsrPattern" = field(init=False)

    @property
    def n_dofs(self) -> int:
        return self.dofs.n_dofs

    def zeros(self) -> np.ndarray:
        return np.zeros(self.n_dofs)

    def internal_force_and_tangent(self, u: np.ndarray):
        """f_int(u) (free equations) and K_T(u) (CSR)."""
        f, data, _ = self._assemble(u, self.linear)
        return f, self.pattern.matrix(data)

    def internal_force(self, u: np.ndarray) -> np.ndarray:
        return self._assemble(u, self.linear)[0]

    def tangent(self, u: np.ndarray) -> sp.csr_matrix:
        return self.pattern.matrix(self._assemble(u, self.linear)[1])

    def strain_energy(self, u: np.ndarray) -> float:
        """W(u): the integrated 1/2 e . S of all elements."""
        return self._assemble(u, self.linear)[2]

    def linear_stiffness(self) -> sp.csr_matrix:
        """K of the linear model (tangent at u = 0; used for Rayleigh damping)."""
        return self.pattern.matrix(self._assemble(self.zeros(), True)[1])

    def element_displacements(self, u: np.ndarray) -> np.ndarray:
        """(n_elements, nodes x DOFs per node) element DOF values."""
        return np.ascontiguousarray(u[self.element_dofs])

    def deformed_coordinates(self, u: np.ndarray) -> np.ndarray:
        """(n_elements, nodes, dim) deformed element node coordinates x = X + u."""
        n_elements, nodes, dim = self.reference_coordinates.shape
        ue = u[self.element_dofs].reshape(n_elements, nodes, self.dofs.dofs_per_node)
        return np.ascontiguousarray(self.reference_coordinates + ue[:, :, :dim])


@dataclass(frozen=True)
class CsrPattern:
    """Fixed CSR pattern of the free equations and the scatter map of every element."""

    indptr: np.ndarray
    indices: np.ndarray
    element_positions: np.ndarray  # (n_elements, n_local, n_local) index into data, or -1
    element_equations: np.ndarray  # (n_elements, n_local) equation id, or -1

    @classmethod
    def build(cls, dofs: DofMap, elements: np.ndarray) -> "CsrPattern":
        eqs = dofs.equation[dofs.element_dofs(elements)]
        n = dofs.n_equations
        rows = np.repeat(eqs, eqs.shape[1], axis=1).ravel()
        cols = np.tile(eqs, (1, eqs.shape[1])).ravel()
        keep = (rows >= 0) & (cols >= 0)
        pattern = sp.csr_matrix((np.ones(keep.sum()), (rows[keep], cols[keep])), shape=(n, n))
        pattern.sum_duplicates()
        pattern.sort_indices()
        positions = np.full(rows.shape, -1, np.int64)
        positions[keep] = _csr_positions(pattern.indptr, pattern.indices, rows[keep], cols[keep])
        n_local = eqs.shape[1]
        # int32 indices: what scipy keeps, so that `matrix` wraps data without converting them
        return cls(pattern.indptr.astype(np.int32), pattern.indices.astype(np.int32),
                   positions.reshape(len(elements), n_local, n_local), eqs)

    @property
    def n_equations(self) -> int:
        return self.indptr.size - 1

    def new_data(self) -> np.ndarray:
        return np.zeros(self.indices.size)

    def matrix(self, data: np.ndarray) -> sp.csr_matrix:
        n = self.n_equations
        return sp.csr_matrix((data, self.indices, self.indptr), shape=(n, n))


def _csr_positions(indptr, indices, rows, cols):
    """Position in the CSR data array of each (row, col) entry (indices sorted per row)."""
    n = indptr.size - 1
    row_of_entry = np.repeat(np.arange(n, dtype=np.int64), np.diff(indptr))
    keys = row_of_entry * n + indices  # globally sorted because indices are sorted per row
    return np.searchsorted(keys, rows.astype(np.int64) * n + cols)


@njit(cache=True)
def scatter_matrix(positions, Ke, data):
    """data[positions[i, j]] += Ke[i, j] for the free entries of one element."""
    n = Ke.shape[0]
    for i in range(n):
        for j in range(n):
            p = positions[i, j]
            if p >= 0:
                data[p] += Ke[i, j]


@njit(cache=True)
def scatter_vector(equations, fe, vector):
    for i in range(fe.size):
        q = equations[i]
        if q >= 0:
            vector[q] += fe[i]
