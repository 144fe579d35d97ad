"""Linear solvers of the coupled pressure-structure system, registered by name
(`numerics.coupled_solver`, decision D92). The semi-implicit Newton (`coupling.schemes`) and
the consistent initial state solve

    [[A,      c B],   [dp]   [r_f]        A = H_ff (+ the compressible pressure mass),
     [-B^T,   S  ]] . [dx] = [r_s]        B = (B T)_f, S = the structure block (K_eff or M)

- `block-lu`: one sparse LU of the whole block matrix with diagonal pivots, in the ordering of
  `numerics.lu_ordering` (`tankfsi.sparse_lu`): minimum degree on J + J^T in the axisymmetric
  model (D86: a third less fill than COLAMD with partial pivoting, solves 3x faster on the
  paper's meshes), METIS nested dissection in 3D (D183: a third less fill again, the
  factorization 3.6-5x faster);
- `schur`: eliminate dp, dp = A^-1 (r_f - c B dx), and solve the Schur complement
  (S + c B^T A^-1 B) dx = r_s + B^T A^-1 r_f. B^T A^-1 B is the added mass M_A
  (`coupling.added_mass`), dense on the wetted structure equations only; A is solved by the
  pressure solver of `numerics.pressure_solver` (a factorization, or AMG-preconditioned CG), so
  no factorization of the whole block system is formed: what the 3D model needs.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..fuel.pressure import PRECONDITIONERS
from ..registry import registrar
from ..sparse_lu import SparseLU

COUPLED_SOLVERS: dict[str, type] = {}
coupled_solver = registrar(COUPLED_SOLVERS, name_attribute="name")


@coupled_solver("block-lu")
class BlockLU:
    """SuperLU of the block matrix in its symmetric mode: a fill-reducing ordering of J + J^T
    (minimum degree, or nested dissection in 3D: D183) and pivots on the diagonal (D86). Safe without row pivoting: with the structure
    rows scaled by c, the symmetric part of J is diag(A, c S), positive definite, so every
    principal submatrix is non-singular and the LU of any symmetric permutation exists.
    Measured on the no-baffle paper case (7,000 unknowns): 376 k entries in L + U and a solve
    of 0.53 ms against 577 k and 1.9 ms with COLAMD and partial pivoting; the factorization
    20 ms against 44 ms."""

    def __init__(self, A, BT_f, S, coefficient: float, pressure_method: str = "lu-cg",
                 ordering: str = "mmd"):
        self._lu = SparseLU(block_matrix(A, BT_f, S, coefficient), ordering)

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        return self._lu.solve(rhs)


def block_matrix(A, BT_f, S, coefficient: float) -> sp.csc_matrix:
    """[[A, c B], [-B^T, S]] in CSC: the same matrix as `sp.bmat`, built from two CSR column
    blocks (stacked without a COO round trip), half the time of bmat (1.3 ms against 2.5 ms on
    the no-baffle paper case)."""
    left = sp.vstack([sp.csr_matrix(A), sp.csr_matrix(-BT_f.T)], format="csr").tocsc()
    right = sp.vstack([sp.csr_matrix(coefficient * BT_f), sp.csr_matrix(S)], format="csr")
    return sp.hstack([left, right.tocsc()], format="csc")


class InnerSolve:
    """x = A^-1 b with a pressure preconditioner: directly if it is a factorization, else by
    preconditioned CG to a relative residual of 1e-12."""

    def __init__(self, A: sp.csr_matrix, method: str, ordering: str = "mmd"):
        self.A, self.P = A.tocsr(), PRECONDITIONERS[method](A.tocsr(), ordering)
        self.exact = self.P.exact
        self.iterations = 0
        self._op = spla.LinearOperator(A.shape, matvec=self.P.solve)

    def solve(self, b: np.ndarray) -> np.ndarray:
        if self.exact:
            return self.P.solve(b)
        x, info = spla.cg(self.A, b, rtol=1e-12, atol=0.0, M=self._op, maxiter=500,
                          callback=self._count)
        if info != 0:
            raise RuntimeError(f"pressure CG of the Schur path did not converge ({info})")
        return x

    def _count(self, _x) -> None:
        self.iterations += 1


def added_mass_block(solve, BT_f: sp.spmatrix) -> tuple[sp.csr_matrix, np.ndarray]:
    """M_A = B^T A^-1 B (n_s x n_s, dense on the wetted equations, zero elsewhere) with one
    solve per wetted column (SuperLU's multi-column solve is ~20x slower here, measured), and
    the wetted equations."""
    B = sp.csc_matrix(BT_f)
    wetted = np.flatnonzero(np.diff(B.indptr))  # structure equations on the wall
    block = B[:, wetted].toarray()
    solved = np.column_stack([solve(column) for column in block.T])
    dense = block.T @ solved
    rows, cols = np.meshgrid(wetted, wetted, indexing="ij")
    n = B.shape[1]
    return sp.csr_matrix((dense.ravel(), (rows.ravel(), cols.ravel())), shape=(n, n)), wetted


@coupled_solver("schur")
class SchurComplement:
    def __init__(self, A, BT_f, S, coefficient: float, pressure_method: str = "lu-cg",
                 ordering: str = "mmd"):
        self.inner = InnerSolve(A, pressure_method, ordering)
        self.B, self.c, self.n_f = sp.csr_matrix(BT_f), coefficient, A.shape[0]
        M_A, _ = added_mass_block(self.inner.solve, BT_f)
        self._lu = spla.splu((S + coefficient * M_A).tocsc(), permc_spec="COLAMD")

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        r_f, r_s = rhs[: self.n_f], rhs[self.n_f:]
        y = self.inner.solve(r_f)
        dx = self._lu.solve(r_s + self.B.T @ y)
        dp = y - self.c * self.inner.solve(self.B @ dx)
        return np.concatenate([dp, dx])


@coupled_solver("schur-krylov")
class SchurKrylov:
    """The Schur complement system solved without forming M_A: GMRES on
    (S + c B^T A^-1 B) dx = r_s + B^T A^-1 r_f, each product one pressure solve (the pressure
    solver of `numerics.pressure_solver`, e.g. AMG-CG, ~N), preconditioned by the sparse LU of
    the structure block S alone (the shells' own, small). Nothing of the fuel's size is
    factorized and nothing dense is formed: the cost grows like the pressure solves times the
    GMRES iterations, which the added-mass ratio sets (the structure block leaves the added
    mass to the Krylov iterations)."""

    def __init__(self, A, BT_f, S, coefficient: float, pressure_method: str = "amg-cg",
                 ordering: str = "mmd", tolerance: float = 1e-10):
        self.inner = InnerSolve(A, pressure_method, ordering)
        self.B, self.c, self.n_f = sp.csr_matrix(BT_f), coefficient, A.shape[0]
        self.tolerance = tolerance
        self._S = spla.splu(sp.csc_matrix(S), permc_spec="COLAMD")
        self.S = sp.csr_matrix(S)
        n = S.shape[0]
        self._op = spla.LinearOperator((n, n), matvec=self._schur, dtype=float)
        self._pre = spla.LinearOperator((n, n), matvec=self._S.solve, dtype=float)
        self.krylov_iterations = 0

    def _schur(self, x: np.ndarray) -> np.ndarray:
        return self.S @ x + self.c * (self.B.T @ self.inner.solve(self.B @ x))

    def _count(self, _residual) -> None:
        self.krylov_iterations += 1

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        r_f, r_s = rhs[: self.n_f], rhs[self.n_f:]
        y = self.inner.solve(r_f)
        dx, info = spla.gmres(self._op, r_s + self.B.T @ y, rtol=self.tolerance, atol=0.0,
                              restart=60, maxiter=20, M=self._pre, callback=self._count,
                              callback_type="pr_norm")
        if info != 0:
            raise RuntimeError(f"GMRES of the Schur complement did not converge ({info})")
        dp = y - self.c * self.inner.solve(self.B @ dx)
        return np.concatenate([dp, dx])


def coupled_factorization(name: str, H, BT, free, coefficient: float, S,
                          pressure_method: str = "lu-cg", ordering: str = "mmd"):
    """The registered solver `name` of [[H_ff, c (B T)_f], [-(B T)_f^T, S]]."""
    BT_f = BT[free]
    A = H[free][:, free]
    return COUPLED_SOLVERS[name](A, BT_f, S, coefficient, pressure_method, ordering)
