"""Pressure equation (30) / (A10): H p^{n+1/2} = -(1/dt) G^T v^n - E v^{n+1/2} + Theta + b_P,
with p = 0 (or a prescribed value) on Dirichlet boundaries, Eq. (28a).

H is assembled into its fixed CSR pattern each step (it changes with the mesh). The Dirichlet
rows and columns are removed by a gather into a reduced pattern. Solver (decision D25): a
preconditioner of the reduced H is kept while the mesh changes little and used for conjugate
gradients on the current H (warm-started from the linear extrapolation of the last two
pressures); it is rebuilt when H has drifted by more than `refactor_drift` (max-norm,
relative) or CG needed more iterations than the preconditioner's `refresh_iterations`.
Preconditioners are registered by name (`numerics.pressure_solver`, decision D92):

- `lu-cg`: a sparse LU (SuperLU, in the ordering of `numerics.lu_ordering`: D183); an exact
  solve whenever it is fresh (a fixed mesh: one direct solve per step);
- `amg-cg`: smoothed-aggregation algebraic multigrid (pyamg), whose cost grows ~ linearly with
  the number of unknowns (the default of the 3D model);
- `cholesky`: a sparse Cholesky factorization (CHOLMOD through scikit-sparse, optional: a
  clear error names the package when it is missing).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numba import njit

from ..registry import registrar
from ..sparse_lu import SparseLU as _LU
from .operators import PressureTerms
from .sparsity import NodalPattern, add_element_matrices


def pressure_rhs(terms: PressureTerms, theta: np.ndarray, dt: float,
                 divergence_time: float = 0.0) -> np.ndarray:
    """Right-hand side of Eq. (A10) with the viscous term of (A8) (before the Dirichlet rows
    are removed). The divergence of v^n is removed over max(dt, divergence_time) (D23)."""
    return (-terms.GT_v / max(dt, divergence_time) - terms.E_v + terms.V_v + theta
            + terms.b_P)


@dataclass
class SolveInfo:
    iterations: int  # CG iterations (0: direct solve with a fresh factorization)
    refactored: bool
    residual: float  # relative residual of the reduced system


PRECONDITIONERS: dict[str, type] = {}
preconditioner = registrar(PRECONDITIONERS, name_attribute="name")


@preconditioner("lu-cg")
class SparseLU:
    """SuperLU of the reduced H (MMD on A^T + A: the least fill on the axisymmetric meshes;
    nested dissection in 3D, D183), partial pivoting."""

    exact = True
    refresh_iterations = 8  # CG iterations with an old LU before it is refactored

    def __init__(self, A: sp.csr_matrix, ordering: str = "mmd"):
        self._lu = _LU(A, ordering, symmetric_mode=False)

    def solve(self, r: np.ndarray) -> np.ndarray:
        return self._lu.solve(r)


@preconditioner("amg-cg")
class AlgebraicMultigrid:
    """One V-cycle of smoothed-aggregation AMG (pyamg) on the symmetrically scaled matrix
    D A D, D = diag(A)^-1/2, as the CG preconditioner D M D of A. The 2 pi r weights make the
    rows near the axis orders of magnitude smaller; on the scaled matrix a V-cycle costs 2.4 ms
    instead of 16 ms (6,300 unknowns, 26 vs 25 CG iterations to 1e-10, measured)."""

    exact = False
    refresh_iterations = 40

    def __init__(self, A: sp.csr_matrix, ordering: str = "mmd"):  # no factorization
        # imported here: pyamg costs 0.15 s at import (measured) and only this solver needs it
        pyamg = importlib.import_module("pyamg")
        self._d = 1.0 / np.sqrt(A.diagonal())
        scaled = (sp.diags(self._d) @ A @ sp.diags(self._d)).tocsr()
        self._M = pyamg.smoothed_aggregation_solver(scaled, symmetry="symmetric",
                                                    max_coarse=500).aspreconditioner()

    def solve(self, r: np.ndarray) -> np.ndarray:
        return self._d * (self._M @ (self._d * r))


@preconditioner("cholesky")
class SparseCholesky:
    """CHOLMOD (scikit-sparse) Cholesky factorization of the reduced H (symmetric positive
    definite: the Dirichlet nodes of the free surface are removed)."""

    exact = True
    refresh_iterations = 8

    def __init__(self, A: sp.csr_matrix, ordering: str = "mmd"):  # CHOLMOD orders itself
        self._factor = cholmod().cholesky(A.tocsc())

    def solve(self, r: np.ndarray) -> np.ndarray:
        return self._factor(r)


def cholmod():
    """The optional CHOLMOD module, or a clear error naming what to install."""
    try:
        return importlib.import_module("sksparse.cholmod")
    except ImportError:
        raise RuntimeError("numerics.pressure_solver = 'cholesky' needs scikit-sparse (CHOLMOD): "
                           "apt-get install libsuitesparse-dev, then pip install scikit-sparse; "
                           "or use 'lu-cg' or 'amg-cg'") from None


class PressureSolver:
    def __init__(self, pattern: NodalPattern, dirichlet: np.ndarray, tolerance: float = 1e-10,
                 refactor_drift: float = 0.02, method: str = "lu-cg", ordering: str = "mmd"):
        self.method, self.ordering = PRECONDITIONERS[method], ordering
        self.pattern = pattern
        self.free = np.setdiff1d(np.arange(pattern.n), dirichlet)
        self.reduced = pattern.restricted(self.free)
        self.data = np.zeros(len(pattern.indices))
        self._A = self.reduced.matrix(self.data)  # values refreshed in place each solve
        self.tolerance, self.refactor_drift = tolerance, refactor_drift
        self._lu = None
        self._lu_data = None
        self._stale = True
        self._history: list[np.ndarray] = []  # last two reduced solutions (initial guess)

    def reset(self) -> None:
        """Forget the kept factorization: the next solve refactors (checkpoints, D45)."""
        self._stale = True

    def assemble(self, H_elements: np.ndarray) -> None:
        add_element_matrices(self.data, self.pattern.scatter, H_elements)

    @property
    def H(self) -> sp.csr_matrix:
        """The full Poisson matrix of Eq. (A9) (all nodes, no boundary conditions)."""
        return self.pattern.matrix(self.data)

    @property
    def reduced_H(self) -> sp.csr_matrix:
        """H restricted to the unknown pressures `free` (the Dirichlet nodes removed)."""
        return self.reduced.matrix(self.data)

    def reduced_rhs(self, rhs: np.ndarray, p_dirichlet: np.ndarray) -> np.ndarray:
        """rhs[free] - H[free, dirichlet] p_dirichlet: the right-hand side for `reduced_H`."""
        b = rhs - self.H @ p_dirichlet if np.any(p_dirichlet) else rhs
        return b[self.free]

    def solve(self, rhs: np.ndarray, p_dirichlet: np.ndarray) -> tuple[np.ndarray, SolveInfo]:
        """p with p = p_dirichlet on the Dirichlet nodes and H p = rhs on the others."""
        b = self.reduced_rhs(rhs, p_dirichlet)
        A = self._A
        A.data[:] = self.data[self.reduced.gather]
        drift = np.inf if self._stale else _relative_drift(A.data, self._lu_data)
        refactor = drift > self.refactor_drift
        if refactor:
            self._factorize(A)
        if self.method.exact and (drift == 0.0 or refactor):  # a factorization of this matrix
            x, iterations = self._lu.solve(b), 0
            res = float(np.linalg.norm(A @ x - b) / max(np.linalg.norm(b), 1e-300))
        else:
            x, iterations, res = self._pcg(A, b, self._initial_guess())
            self._stale = iterations > self.method.refresh_iterations
        self._history = [x] + self._history[:1]
        p = p_dirichlet.copy()
        p[self.free] = x
        return p, SolveInfo(iterations, refactor, res)

    def _initial_guess(self) -> np.ndarray:
        if len(self._history) == 2:
            return 2.0 * self._history[0] - self._history[1]
        return self._history[0] if self._history else np.zeros(len(self.free))

    def _factorize(self, A: sp.csr_matrix) -> None:
        self._lu = self.method(A, self.ordering)
        self._lu_data = A.data.copy()
        self._stale = False

    def _pcg(self, A, b, x):
        """Conjugate gradients preconditioned with the kept preconditioner; returns
        (x, iterations, relative residual)."""
        tol2 = (self.tolerance * self.tolerance) * max(b @ b, 1e-300)
        r = b - A @ x
        rr = r @ r
        if rr <= tol2:
            return x, 0, float(np.sqrt(rr / max(b @ b, 1e-300)))
        z = self._lu.solve(r)
        d, rz = z, r @ z
        for k in range(1, 200):
            Ad = A @ d
            alpha = rz / (d @ Ad)
            x, r = x + alpha * d, r - alpha * Ad
            rr = r @ r
            if rr <= tol2:
                return x, k, float(np.sqrt(rr / max(b @ b, 1e-300)))
            z = self._lu.solve(r)
            rz, rz_old = r @ z, rz
            d = z + (rz / rz_old) * d
        raise RuntimeError("pressure CG did not converge in 200 iterations")


@njit(cache=True)
def _relative_drift(data, reference):
    """max |data - reference| / max |reference|."""
    d = scale = 0.0
    for k in range(data.size):
        d = max(d, abs(data[k] - reference[k]))
        scale = max(scale, abs(reference[k]))
    return d / scale
