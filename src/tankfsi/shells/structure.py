"""The shell structure: mesh, sections, supports, and its assembled operators.

`ShellStructure` evaluates, for a full DOF vector u (node-major (u_r, u_z, theta)), the
internal force f_int(u) and the consistent tangent K_T(u) = d f_int/du on the free equations,
the consistent mass M, and the strain energy. The discrete equation of motion is the paper's
Eq. (16), M a + C v + f_int(u) = f (nonlinear: f_int(u) replaces K u).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numba import njit

from ..mesh.core import ShellMesh
from .assembly import AssembledOperators, CsrPattern, DofMap, scatter_matrix, scatter_vector
from .errors import ShellError
from .kinematics import element_force, element_force_tangent, element_mass

DOFS_PER_NODE = 3  # u_r, u_z, theta
U_R, U_Z, THETA = 0, 1, 2


@dataclass(frozen=True)
class Supports:
    """Supported (prescribed-zero) DOFs, as (node, component) pairs."""

    node: np.ndarray
    component: np.ndarray

    @classmethod
    def of(cls, fixed: dict[int, tuple[int, ...]]) -> "Supports":
        pairs = np.array([(n, c) for n, comps in fixed.items() for c in comps],
                         np.int64).reshape(-1, 2)
        return cls(pairs[:, 0], pairs[:, 1])

    def dofs(self) -> np.ndarray:
        return np.unique(self.node * DOFS_PER_NODE + self.component)


def tank_supports(mesh: ShellMesh, edge_support: str) -> Supports:
    """Axis nodes: u_r = theta = 0 (symmetry). Plate-wall edges: 'clamped' = all DOFs fixed,
    'pinned' = displacements fixed, rotation free (the tank is held there by the vehicle)."""
    edge = (U_R, U_Z, THETA) if edge_support == "clamped" else (U_R, U_Z)
    fixed: dict[int, tuple[int, ...]] = {int(n): (U_R, THETA) for n in mesh.supports["axis"]}
    for name in ("bottom_edge", "top_edge"):
        for n in mesh.supports[name]:
            fixed[int(n)] = edge
    return Supports.of(fixed)


def axis_nodes(points: np.ndarray, tol: float = 1e-12) -> np.ndarray:
    return np.flatnonzero(np.abs(points[:, 0]) <= tol * max(1.0, np.abs(points).max()))


@dataclass
class ShellStructure(AssembledOperators):
    """Assembled axisymmetric shell (supports: `Supports`). `linear=True` is the paper's
    linear model (Eq. (16))."""

    def __post_init__(self):
        points = np.asarray(self.mesh.points, float)
        if points.shape[1] != 2:
            raise ShellError("ShellStructure is the axisymmetric (r, z) shell; 3D shells are "
                             "not available yet")
        if np.any(points[:, 0] < 0):
            raise ShellError("shell node with negative radius r < 0")
        _check_elements(points, self.mesh.elements)
        self.dofs = DofMap.with_fixed(len(points), DOFS_PER_NODE, self._fixed_dofs(points))
        self.pattern = CsrPattern.build(self.dofs, self.mesh.elements)
        self.element_dofs = self.dofs.element_dofs(self.mesh.elements)
        self.reference_coordinates = np.ascontiguousarray(points[self.mesh.elements])
        self._C = self.section.resultant_stiffness()
        self._full_mass = None
        self._check_rigid_modes()

    def _fixed_dofs(self, points) -> np.ndarray:
        axis = axis_nodes(points)
        symmetry = np.concatenate([axis * DOFS_PER_NODE + U_R, axis * DOFS_PER_NODE + THETA])
        return np.unique(np.concatenate([self.supports.dofs(), symmetry]))

    def _check_rigid_modes(self):
        fixed_z = self.dofs.equation[np.arange(self.dofs.n_nodes) * DOFS_PER_NODE + U_Z] < 0
        if not fixed_z.any():
            raise ShellError("the structure is singular: no support fixes the axial (u_z) "
                             "rigid-body motion; add supports (tank.edge_support fixes the "
                             "plate-wall edges)")

    # -- operators -----------------------------------------------------------------------

    def _assemble(self, u: np.ndarray, linear: bool):
        data = self.pattern.new_data()
        f = np.zeros(self.pattern.n_equations)
        energy = _assemble_internal(self.reference_coordinates, self.element_displacements(u),
                                    self._C, linear, self.pattern.element_positions,
                                    self.pattern.element_equations, data, f)
        return f, data, float(energy)

    def internal_force(self, u: np.ndarray) -> np.ndarray:
        """f_int(u) on the free equations without the tangent (D87: a Newton residual)."""
        f = np.zeros(self.pattern.n_equations)
        _assemble_forces(self.reference_coordinates, self.element_displacements(u), self._C,
                         self.linear, self.pattern.element_equations, f)
        return f

    def internal_force_full(self, u: np.ndarray) -> np.ndarray:
        """f_int(u) on every DOF, the supported ones included (their support reactions)."""
        f = np.zeros(self.n_dofs)
        _assemble_forces(self.reference_coordinates, self.element_displacements(u), self._C,
                         self.linear, self.element_dofs, f)
        return f

    def mass(self) -> sp.csr_matrix:
        """Consistent mass on the free equations."""
        data = self.pattern.new_data()
        _assemble_mass(self.reference_coordinates, self.section.density, self.section.thickness,
                       self.pattern.element_positions, data)
        return self.pattern.matrix(data)

    def full_mass(self) -> sp.csr_matrix:
        """Consistent mass on all DOFs (for body loads: f = M g); computed once."""
        if self._full_mass is None:
            self._full_mass = self._assemble_full_mass()
        return self._full_mass

    def _assemble_full_mass(self) -> sp.csr_matrix:
        xe, n = self.reference_coordinates, self.n_dofs
        Me = np.zeros((len(xe), 6, 6))
        for k in range(len(xe)):
            element_mass(xe[k], self.section.density[k], self.section.thickness[k], Me[k])
        rows = np.repeat(self.element_dofs, 6, axis=1).ravel()
        cols = np.tile(self.element_dofs, (1, 6)).ravel()
        return sp.csr_matrix((Me.ravel(), (rows, cols)), shape=(n, n))

    def node_dof(self, node: int, component: int) -> int:
        return node * DOFS_PER_NODE + component

    def translations(self, u: np.ndarray) -> np.ndarray:
        """(n_nodes, dim) nodal displacement (or velocity) vectors (u_r, u_z) of a full-DOF
        vector; the rotations are left out."""
        return u.reshape(-1, DOFS_PER_NODE)[:, :2]

    def uniform_translation(self, g: np.ndarray) -> np.ndarray:
        """Full-DOF vector with the same translation g = (g_r, g_z) at every node."""
        out = np.zeros(self.n_dofs)
        out[U_R::DOFS_PER_NODE], out[U_Z::DOFS_PER_NODE] = g[0], g[1]
        return out


    @property
    def resultant_stiffness(self) -> np.ndarray:
        return self._C


def _check_elements(points, elements):
    length = np.linalg.norm(points[elements[:, 1]] - points[elements[:, 0]], axis=1)
    if np.any(length <= 0):
        raise ShellError(f"shell element {int(np.argmin(length))} has zero length")


@njit(cache=True)
def _assemble_internal(xe, ue, C, linear, positions, equations, data, f):
    """Add element forces into f and tangents into data; returns the strain energy."""
    fe, Ke = np.zeros(6), np.zeros((6, 6))
    energy = 0.0
    for k in range(xe.shape[0]):
        energy += element_force_tangent(xe[k], ue[k], C[k], linear, fe, Ke)
        scatter_matrix(positions[k], Ke, data)
        scatter_vector(equations[k], fe, f)
    return energy


@njit(cache=True)
def _assemble_forces(xe, ue, C, linear, equations, f):
    """Add element forces into f (no tangent)."""
    fe, e, B, H = np.zeros(6), np.zeros(5), np.zeros((5, 6)), np.zeros((1, 1, 1))
    for k in range(xe.shape[0]):
        element_force(xe[k], ue[k], C[k], linear, fe, e, B, H)
        scatter_vector(equations[k], fe, f)


@njit(cache=True)
def _assemble_mass(xe, rho, t, positions, data):
    Me = np.zeros((6, 6))
    for k in range(xe.shape[0]):
        element_mass(xe[k], rho[k], t[k], Me)
        scatter_matrix(positions[k], Me, data)
