"""The fill-reducing orderings of the sparse LU factorizations (`tankfsi.sparse_lu`, D183).

References: the exact solution of a manufactured system (residual at round-off, 1e-10
relative); nested dissection's fill on a 3D grid Laplacian below the minimum degree's
(George 1973: O(N^(4/3)) against the minimum degree's larger fill on 3D grids; measured on
a 16^3 grid 0.72x, criterion 0.8x), and the same solution from both orderings (1e-10)."""

import numpy as np
import pytest
import scipy.sparse as sp

from tankfsi.coupling.linear import block_matrix
from tankfsi.sparse_lu import ORDERINGS, SparseLU, nested_dissection


def laplacian_3d(n: int) -> sp.csr_matrix:
    """The 7-point Laplacian of an n^3 grid with Dirichlet boundaries (SPD)."""
    one = sp.diags([-np.ones(n - 1), 2 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1])
    eye = sp.identity(n)
    return (sp.kron(sp.kron(one, eye), eye) + sp.kron(sp.kron(eye, one), eye)
            + sp.kron(sp.kron(eye, eye), one)).tocsr()


def test_nested_dissection_is_a_permutation():
    A = laplacian_3d(8)
    perm = nested_dissection(A)
    assert np.array_equal(np.sort(perm), np.arange(A.shape[0]))


@pytest.mark.parametrize("name", sorted(ORDERINGS))
@pytest.mark.parametrize("symmetric_mode", [True, False])
def test_every_ordering_solves_a_system_to_round_off(name, symmetric_mode):
    A = laplacian_3d(10) + sp.diags(np.linspace(0.0, 1.0, 1000))  # SPD, not symmetric in values
    A = (A + sp.triu(A, 1) * 0.1).tocsr()  # a non-symmetric matrix with a dominant diagonal
    rng = np.random.default_rng(3)
    b = rng.standard_normal((A.shape[0], 2))
    lu = SparseLU(A, name, symmetric_mode)
    x = lu.solve(b)
    assert np.linalg.norm(A @ x - b) <= 1e-10 * np.linalg.norm(b)
    assert np.allclose(lu.solve(b[:, 0]), x[:, 0], rtol=0, atol=1e-12)


def test_nested_dissection_fills_less_than_minimum_degree_in_3d():
    A = laplacian_3d(16)  # 4,096 unknowns
    mmd, nd = SparseLU(A, "mmd"), SparseLU(A, "nested-dissection")
    assert nd.nnz < 0.8 * mmd.nnz
    b = np.ones(A.shape[0])
    assert np.linalg.norm(nd.solve(b) - mmd.solve(b)) <= 1e-10 * np.linalg.norm(mmd.solve(b))


def test_the_coupled_block_matrix_in_nested_dissection():
    """The block Jacobian [[A, c B], [-B^T, S]] of the semi-implicit Newton (coupling.linear)
    with diagonal pivots in the nested-dissection order: its symmetric part diag(A, c S) is
    positive definite, so every principal submatrix is non-singular (D86)."""
    A = laplacian_3d(8)
    n_s = 60
    rng = np.random.default_rng(5)
    B = sp.random(A.shape[0], n_s, density=0.02, random_state=7, format="csr")
    K = sp.random(n_s, n_s, density=0.1, random_state=8)
    S = (K @ K.T + sp.identity(n_s) * 4.0).tocsr()
    J = block_matrix(A, B, S, 1e3)
    b = rng.standard_normal(J.shape[0])
    x = SparseLU(J, "nested-dissection").solve(b)
    assert np.linalg.norm(J @ x - b) <= 1e-10 * np.linalg.norm(b)


def test_the_order_of_a_pattern_is_computed_once():
    """A run refactors the same pattern with new values: METIS runs once per pattern."""
    A = laplacian_3d(6)
    first = nested_dissection(A)
    again = nested_dissection((A * 3.0 + sp.identity(A.shape[0])).tocsr())  # same pattern
    assert again is first
    other = nested_dissection(laplacian_3d(5))
    assert len(other) == 125
