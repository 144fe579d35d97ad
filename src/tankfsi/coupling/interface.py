"""The wetted interface: wetted fuel nodes coincide with structure nodes (decision D4), so

    v_wall = T v_s          (Eq. (8a), (26a): fuel velocity on the wall = structure velocity)
    f_s    = T^T B^T p      (Eq. (3b): the structure carries the fuel pressure)

with v_s the structure velocity on its free equations, v_wall the (n_fuel, dim) wall velocity
raveled, and B the fuel's wall-normal matrix (Theta = -B a_wall, B^T p = nodal pressure force;
`FuelSolver.wall_normal_matrix`). Using one B for both directions makes the coupling energy
consistent: the power of the pressure on the structure equals the power the fuel receives.
The interface owns the coupling operator B T (`coupling_operator`) that every scheme, the
consistent initial state and the added mass use.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..mesh.core import FuelMesh, ShellMesh


@dataclass(frozen=True)
class WettedInterface:
    T: sp.csr_matrix  # (n_fuel * dim, n_equations)
    dim: int

    @classmethod
    def shell(cls, fuel: FuelMesh, shell: ShellMesh, dofs) -> "WettedInterface":
        """Fuel node f on shell node s: v_f,c = v_s,c for the translations c (the first `dim`
        DOFs of a node; `dofs`: the structure's DofMap, DOF -> equation)."""
        dim, equation, per_node = fuel.dim, dofs.equation, dofs.dofs_per_node
        rows, cols = [], []
        for f, s in zip(shell.fuel_nodes, shell.shell_nodes):
            for c in range(dim):
                eq = equation[s * per_node + c]
                if eq >= 0:  # supported DOFs do not move
                    rows.append(f * dim + c)
                    cols.append(eq)
        T = sp.csr_matrix((np.ones(len(rows)), (rows, cols)),
                          shape=(len(fuel.points) * dim, int(equation.max()) + 1))
        return cls(T, dim)

    @classmethod
    def rigid_bottom(cls, fuel: FuelMesh) -> "WettedInterface":
        """One axial DOF: the whole bottom moves along the tank axis (the elastic piston)."""
        dim, up = fuel.dim, fuel.space.vertical
        nodes = fuel.boundary_nodes("bottom")
        T = sp.csr_matrix((np.ones(len(nodes)), (nodes * dim + up, np.zeros(len(nodes)))),
                          shape=(len(fuel.points) * dim, 1))
        return cls(T, dim)

    @classmethod
    def fixed(cls, fuel: FuelMesh) -> "WettedInterface":
        """No structure equation: every wall at rest in the tank frame (the rigid tank)."""
        return cls(sp.csr_matrix((len(fuel.points) * fuel.dim, 0)), fuel.dim)

    def remapped(self, kept: np.ndarray) -> "WettedInterface":
        """The interface on a remeshed fuel domain (D125): new node i is old node kept[i]
        (every wetted node is kept), -1 for a new interior node, which no wall moves."""
        dim = self.dim
        rows = np.flatnonzero(kept >= 0)
        old = (kept[rows][:, None] * dim + np.arange(dim)).ravel()
        new = (rows[:, None] * dim + np.arange(dim)).ravel()
        select = sp.csr_matrix((np.ones(len(new)), (new, old)),
                               shape=(len(kept) * dim, self.T.shape[0]))
        return WettedInterface((select @ self.T).tocsr(), dim)

    def wall_velocity(self, v_s: np.ndarray) -> np.ndarray:
        return (self.T @ v_s).reshape(-1, self.dim)

    def coupling_operator(self, B: sp.spmatrix) -> sp.csr_matrix:
        """B T (fuel pressure nodes x structure equations): Theta = -(B T) a_s and the
        pressure load on the structure (B T)^T p (Eqs. (28b), (3b))."""
        return (B @ self.T).tocsr()


class CoupledWall:
    """The `WallMotion` the fuel solver reads: the wall velocity at the last two time levels,
    set by the coupling once the structure velocity of t^{n+1} is known."""

    def __init__(self, n_nodes: int, dim: int, t0: float = 0.0):
        self._levels = [(t0, np.zeros((n_nodes, dim)))]

    def set(self, t: float, v_wall: np.ndarray) -> None:
        self._levels = [*self._levels[-1:], (t, v_wall)]

    @property
    def levels(self) -> list[tuple[float, np.ndarray]]:
        """(t, v_wall) of the last two levels, oldest first (checkpoints)."""
        return list(self._levels)

    @levels.setter
    def levels(self, levels: list[tuple[float, np.ndarray]]) -> None:
        self._levels = [(float(t), np.array(v)) for t, v in levels][-2:]

    def velocity(self, t: float) -> np.ndarray:
        for level, v in self._levels:
            if abs(level - t) <= 1e-12 * max(1.0, abs(t)):
                return v
        raise KeyError(f"no wall velocity at t = {t!r} (have {[lv[0] for lv in self._levels]})")
