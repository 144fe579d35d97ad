"""Step (S2) of the remeshing: (S2-1) boundary nodes by Eq. (34), (S2-2) interior nodes by
Eq. (35), to the stopping rule of Eq. (39). Two interchangeable smoothers (decision D34):

- `GaussSeidelSmoother` ("gauss-seidel"): the paper's iteration, node by node, until Eq. (39);
- `DirectSmoother` ("direct", default): the converged limit of the same iteration, computed
  exactly. (S2-1) does not depend on the interior, so its limit is explicit; (S2-2) is then a
  linear Dirichlet problem with a constant matrix, factorised once (sparse LU).

Both average node offsets from a reference mesh: x_A = ref_A + sum_M w_AM (x_M - ref_M) / sum w
(D31: ref = the initial mesh, weights 1/|X_A - X_M|^2 of the initial mesh; ref = 0 and w = 1
is the literal simple averaging of the paper).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spl

from . import kernels as k
from .topology import NodeRoles


class Smoother:
    """Common set-up: the reference mesh, the chain parameters and the averaging weights."""

    def __init__(self, roles: NodeRoles, initial: np.ndarray, form: str, weighting: str,
                 eps_S: float, max_iterations: int, cubic: bool):
        self.roles, self.eps_S, self.max_iterations = roles, eps_S, max_iterations
        self.cubic = cubic
        displacement = form == "displacement"
        self.reference = initial.copy() if displacement else np.zeros_like(initial)
        n_chain = len(roles.chain_nodes)
        self.sigma = np.zeros(n_chain)  # tangential reference parameter of Eq. (34)
        self.curve = np.empty((n_chain, 5))  # points, tangents, spacing parameters of the curves
        self.curve_s, self.t = np.empty(n_chain), np.empty(n_chain)
        if displacement:
            k.chain_curves(initial, roles.chain_ptr, roles.chain_nodes, self.curve,
                           self.curve_s, self.sigma, False, roles.chain_projected)
        self.weights = averaging_weights(roles, initial, weighting)

    def boundary_curves(self, x):
        """The curves through the (S1) positions of every chain, which (S2-1) keeps."""
        r = self.roles
        k.chain_curves(x, r.chain_ptr, r.chain_nodes, self.curve, self.curve_s, self.t,
                       self.cubic, r.chain_projected)
        self.t_moved = self.t.copy()

    def relax(self, x, moved, fraction):
        """Take only `fraction` of the last smoothing, from the (S1) positions `moved`: interior
        nodes on the straight line, boundary nodes along their curve (D36)."""
        r = self.roles
        self.t[:] = self.t_moved + fraction * (self.t - self.t_moved)
        k.place_on_chains(x, self.curve, self.curve_s, r.chain_ptr, r.chain_nodes,
                          r.chain_projected, self.t)
        x[r.interior] = moved[r.interior] + fraction * (x[r.interior] - moved[r.interior])
        k.copy_ties(x, r.tie_from, r.tie_to)


def averaging_weights(roles: NodeRoles, initial: np.ndarray, weighting: str) -> np.ndarray:
    """w_AM per CSR entry: 1 (simple averaging) or 1/|X_A - X_M|^2 (inverse distance)."""
    if weighting == "simple":
        return np.ones(len(roles.indices))
    rows = np.repeat(np.arange(len(initial)), np.diff(roles.indptr))
    return 1.0 / ((initial[roles.indices] - initial[rows]) ** 2).sum(axis=1)


class GaussSeidelSmoother(Smoother):
    def smooth(self, x) -> int:
        """Iterate (S2-1)/(S2-2) in place until max_A d_A^l <= eps_S max_A d_A^1 (Eq. (39),
        D34) or max_iterations; returns the iterations."""
        r = self.roles
        self.boundary_curves(x)
        d = np.zeros(len(x))
        first = 0.0
        for iteration in range(1, self.max_iterations + 1):
            k.chain_sweep(x, self.curve, self.curve_s, r.chain_ptr, r.chain_nodes,
                          r.chain_projected, self.sigma, self.t, d)  # (S2-1), Eq. (34)
            k.copy_ties(x, r.tie_from, r.tie_to)
            sweep = k.interior_sweep if x.shape[1] == 2 else k.interior_sweep_nd
            sweep(x, self.reference, r.interior, r.indptr, r.indices, self.weights,
                  d)  # (S2-2), Eq. (35)
            largest = d.max()
            first = largest if iteration == 1 else first
            if largest <= self.eps_S * first:  # Eq. (39)
                break
        return iteration


class DirectSmoother(Smoother):
    def __init__(self, roles: NodeRoles, initial: np.ndarray, *args):
        super().__init__(roles, initial, *args)
        n = len(initial)
        average = sp.csr_matrix((self.weights, roles.indices, roles.indptr), shape=(n, n))
        inner = roles.interior
        self.outer = np.setdiff1d(np.arange(n), inner)
        # Eq. (35) at convergence: sum_M w_AM (u_A - u_M) = 0 for every interior node A
        laplacian = sp.diags(np.asarray(average.sum(axis=1)).ravel()) - average
        self.lu = spl.splu(laplacian[inner][:, inner].tocsc(), permc_spec="MMD_AT_PLUS_A")
        self.coupling = average[inner][:, self.outer].tocsr()

    def smooth(self, x) -> int:
        """(S2-1) then (S2-2) at their converged limits, in place; one pass (the boundary
        limit does not depend on the interior, so a second pass would not move any node)."""
        r = self.roles
        self.boundary_curves(x)
        k.chain_solve(x, self.curve, self.curve_s, r.chain_ptr, r.chain_nodes,
                      r.chain_projected, self.sigma, self.t)  # (S2-1), Eq. (34)
        k.copy_ties(x, r.tie_from, r.tie_to)
        offsets = x[self.outer] - self.reference[self.outer]
        x[r.interior] = self.reference[r.interior] + self.lu.solve(self.coupling @ offsets)
        return 1


SMOOTHERS = {"direct": DirectSmoother, "gauss-seidel": GaussSeidelSmoother}


def make_smoother(name: str, roles: NodeRoles, initial: np.ndarray, form: str, weighting: str,
                  eps_S: float, max_iterations: int, boundary_curve: str) -> Smoother:
    for option, value, valid in (("smoother", name, SMOOTHERS),
                                 ("smoothing_form", form, ("displacement", "position")),
                                 ("weighting", weighting, ("inverse_distance", "simple")),
                                 ("boundary_curve", boundary_curve, ("cubic", "linear"))):
        if value not in valid:
            raise ValueError(f"{option} must be one of {sorted(valid)}, got {value!r}")
    return SMOOTHERS[name](roles, initial, form, weighting, eps_S, max_iterations,
                           boundary_curve == "cubic")
