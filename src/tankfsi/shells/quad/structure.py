"""The 3D quadrilateral shell structure: mesh, sections, nodal directors, supports by node sets
and its assembled operators (the `Structure` contract of `coupling.protocols`).

`QuadShellStructure` evaluates, for a full DOF vector u (node-major (u_x, u_y, u_z, psi_x,
psi_y, psi_z)), the internal force f_int(u) and the consistent tangent K_T(u) = d f_int/du of the
MITC4 elements (`kinematics`) on the free equations, the consistent mass and the strain energy,
assembled by numba loops into the fixed CSR pattern of `shells.assembly`: the nodal directors
and the director-curvature part of K_T once per node and reference director (`director_slots`,
D181), the element matrices through an int32 map into the CSR data (D131). The equation of
motion is the paper's Eq. (16), M a + C v + f_int(u) = f, integrated by the shared Newmark.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numba import njit

from ...mesh.core import ShellMesh
from ..assembly import AssembledOperators, CsrPattern, DofMap, scatter_matrix
from ..errors import ShellError
from ..section import ShellSection
from .director import director, hessian_contracted
from .kinematics import (SPLIT_ORDER, element_force_tangent, element_mass, reference_arrays,
                         workspace)

DOFS_PER_NODE = 6
U_X, U_Y, U_Z, PSI_X, PSI_Y, PSI_Z = range(6)
NODE_DOFS = 24  # per element
CREASE_DEGREES = 20.0  # nodal directors are not averaged across a larger kink (D101)


def symmetry_components(axis: int) -> tuple[int, ...]:
    """Symmetry about the plane normal to co-ordinate `axis`: the normal displacement and the
    rotations about the two in-plane axes vanish."""
    return (axis, 3 + (axis + 1) % 3, 3 + (axis + 2) % 3)


SUPPORT_KINDS: dict[str, tuple[int, ...]] = {
    "clamped": (U_X, U_Y, U_Z, PSI_X, PSI_Y, PSI_Z),
    "pinned": (U_X, U_Y, U_Z),
    "symmetry_x": symmetry_components(0),
    "symmetry_y": symmetry_components(1),
    "symmetry_z": symmetry_components(2),
}


@dataclass(frozen=True)
class NodeSupports:
    """Supported (prescribed-zero) DOFs as (node, component) pairs."""

    node: np.ndarray
    component: np.ndarray

    @classmethod
    def of(cls, groups: list[tuple[np.ndarray, tuple[int, ...]]]) -> "NodeSupports":
        nodes, comps = [], []
        for n, c in groups:
            n = np.asarray(n, np.int64).ravel()
            nodes.append(np.repeat(n, len(c)))
            comps.append(np.tile(np.asarray(c, np.int64), n.size))
        return cls(np.concatenate(nodes) if nodes else np.zeros(0, np.int64),
                   np.concatenate(comps) if comps else np.zeros(0, np.int64))

    def dofs(self) -> np.ndarray:
        return np.unique(self.node * DOFS_PER_NODE + self.component)


def node_set_supports(mesh: ShellMesh, spec: dict[str, str | tuple[int, ...]]) -> NodeSupports:
    """Supports from the mesh's named node sets: {set name: kind or DOF components}, kind one
    of SUPPORT_KINDS ('clamped', 'pinned', 'symmetry_x|y|z')."""
    groups = []
    for name, kind in spec.items():
        if name not in mesh.supports:
            raise ShellError(f"support node set '{name}' is not in the mesh (it has "
                             f"{sorted(mesh.supports)})")
        if isinstance(kind, str):
            if kind not in SUPPORT_KINDS:
                raise ShellError(f"support kind '{kind}' for '{name}': expected one of "
                                 f"{sorted(SUPPORT_KINDS)} or a tuple of DOF components")
            kind = SUPPORT_KINDS[kind]
        groups.append((mesh.supports[name], tuple(kind)))
    return NodeSupports.of(groups)


def corner_normals(coordinates: np.ndarray) -> np.ndarray:
    """(n_e, 4, 3) unit normals X_,xi x X_,eta of each element at its four corners."""
    x = coordinates
    # at corner a, X_,xi ~ (x_next_in_xi - x_a), X_,eta ~ (x_next_in_eta - x_a)
    nxt = np.array([1, 0, 3, 2])  # xi-neighbour of corners 0..3
    oth = np.array([3, 2, 1, 0])  # eta-neighbour
    sign_xi = np.array([1.0, -1.0, -1.0, 1.0])[None, :, None]
    sign_eta = np.array([1.0, 1.0, -1.0, -1.0])[None, :, None]
    g1 = sign_xi * (x[:, nxt] - x)
    g2 = sign_eta * (x[:, oth] - x)
    n = np.cross(g1, g2)
    return n / np.linalg.norm(n, axis=2, keepdims=True)


def nodal_directors(points: np.ndarray, elements: np.ndarray, element_part: np.ndarray
                    ) -> np.ndarray:
    """(n_e, 4, 3) reference directors D_a per element node (D101): the normals averaged over
    the elements of the same part at a node; an element whose normal differs from that
    average by more than CREASE_DEGREES keeps its own normal (a kink inside a part)."""
    corner = corner_normals(points[elements])
    parts, part_index = np.unique(element_part, return_inverse=True)
    key = (elements * len(parts) + part_index[:, None]).ravel()
    _, slot = np.unique(key, return_inverse=True)
    total = np.zeros((slot.max() + 1, 3))
    np.add.at(total, slot, corner.reshape(key.size, 3))
    average = total[slot].reshape(corner.shape)
    norm = np.linalg.norm(average, axis=2, keepdims=True)
    if np.any(norm < 1e-12):
        raise ShellError("shell elements meeting at a node have opposite normals: orient the "
                         "quadrilaterals of each part consistently")
    average /= norm
    cos = np.einsum("eai,eai->ea", average, corner)
    return np.where((cos < np.cos(np.radians(CREASE_DEGREES)))[..., None], corner, average)


@dataclass
class QuadShellStructure(AssembledOperators):
    """Assembled 3D MITC4 shell (supports: `NodeSupports`). `linear=True`: strains
    linearised about the reference state."""

    def __post_init__(self):
        points = np.asarray(self.mesh.points, float)
        elements = np.asarray(self.mesh.elements, np.int64)
        if points.shape[1] != 3 or elements.shape[1] != 4:
            raise ShellError("QuadShellStructure needs 3D points and 4-node quadrilateral "
                             f"elements (got points {points.shape}, elements {elements.shape})")
        self.reference_coordinates = np.ascontiguousarray(points[elements])
        _check_elements(self.reference_coordinates)
        self.directors = np.ascontiguousarray(
            nodal_directors(points, elements, self.mesh.element_part))
        self.dofs = DofMap.with_fixed(len(points), DOFS_PER_NODE, self.supports.dofs())
        self.pattern = CsrPattern.build(self.dofs, elements)
        self.element_dofs = self.dofs.element_dofs(elements)
        self._material = tuple(np.ascontiguousarray(a, dtype=float) for a in (
            self.section.thickness, self.section.youngs_modulus, self.section.poisson_ratio))
        self.reference = reference_arrays(self.reference_coordinates, *self._material)
        self.split_positions, self.split_equations = split_scatter_map(self.pattern)
        self.slots = director_slots(elements, self.directors, self.split_positions)
        self._full_mass = None
        self._full_equations = np.ascontiguousarray(  # every DOF, in the kernel's order
            self.element_dofs[:, SPLIT_ORDER].astype(np.int32))

    # -- operators -----------------------------------------------------------------------

    def _assemble(self, u: np.ndarray, linear: bool):
        n, nnz = self.pattern.n_equations, self.pattern.indices.size
        data, f = np.zeros(nnz + 1), np.zeros(n + 1)  # the last entries: supported DOFs
        energy = assemble_internal(u, self.directors, self.element_displacements(u),
                                   self.slots, *self.reference, linear, self.split_positions,
                                   self.split_equations, data, f)
        return f[:n], data[:nnz], float(energy)

    def internal_force(self, u: np.ndarray) -> np.ndarray:
        """f_int(u) alone: the element forces without their tangents (D87; the coupled Newton's
        residuals between refactorizations)."""
        n = self.pattern.n_equations
        f = np.zeros(n + 1)
        assemble_forces(u, self.directors, self.element_displacements(u), self.slots,
                        *self.reference, self.linear, self.split_equations, f)
        return f[:n]

    def internal_force_full(self, u: np.ndarray) -> np.ndarray:
        """f_int(u) on every DOF, the supported ones included (their support reactions)."""
        f = np.zeros(self.n_dofs)
        assemble_forces(u, self.directors, self.element_displacements(u), self.slots,
                        *self.reference, self.linear, self._full_equations, f)
        return f

    def mass(self) -> sp.csr_matrix:
        """Consistent mass on the free equations."""
        data = self.pattern.new_data()
        _assemble_mass(self.reference_coordinates, self.section.density,
                       self.section.thickness, self.pattern.element_positions, data)
        return self.pattern.matrix(data)

    def full_mass(self) -> sp.csr_matrix:
        """Consistent mass on all DOFs (body loads f = M g); computed once."""
        if self._full_mass is None:
            xe, n = self.reference_coordinates, self.n_dofs
            Me = np.zeros((len(xe), NODE_DOFS, NODE_DOFS))
            _element_masses(xe, self.section.density, self.section.thickness, Me)
            rows = np.repeat(self.element_dofs, NODE_DOFS, axis=1).ravel()
            cols = np.tile(self.element_dofs, (1, NODE_DOFS)).ravel()
            self._full_mass = sp.csr_matrix((Me.ravel(), (rows, cols)), shape=(n, n))
        return self._full_mass

    def factorize(self, matrix: sp.spmatrix):
        """Sparse LU of a free-equation matrix in SuperLU's symmetric mode (minimum degree on
        A^T + A, diagonal pivots, D106): the shell matrices are symmetric or nearly so with
        dominant diagonals. With partial pivoting SuperLU filled the 4,182-equation plate
        tangent 6.6 times more and took 2.2 s instead of 0.06 s."""
        try:
            lu = spla.splu(matrix.tocsc(), permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                           options={"SymmetricMode": True})
        except RuntimeError as err:
            raise ShellError(f"the structure matrix is singular ({err}): a part of the "
                             "structure is not supported (free rigid-body motion) or is "
                             "disconnected") from None
        return lu

    def node_dof(self, node: int, component: int) -> int:
        return node * DOFS_PER_NODE + component

    def translations(self, u: np.ndarray) -> np.ndarray:
        """(n_nodes, 3) nodal displacement (or velocity) vectors of a full-DOF vector."""
        return u.reshape(-1, DOFS_PER_NODE)[:, :3]

    def rotations(self, u: np.ndarray) -> np.ndarray:
        """(n_nodes, 3) nodal rotation vectors psi."""
        return u.reshape(-1, DOFS_PER_NODE)[:, 3:]

    def uniform_translation(self, g: np.ndarray) -> np.ndarray:
        """Full-DOF vector with the same translation g = (g_x, g_y, g_z) at every node."""
        g = np.asarray(g, float)
        if g.size != 3:
            raise ShellError(f"a 3D shell needs a 3-component translation, got {g.size}")
        out = np.zeros(self.n_dofs)
        for i in range(3):
            out[i::DOFS_PER_NODE] = g[i]
        return out



def _check_elements(xe: np.ndarray):
    n = np.cross(xe[:, 2] - xe[:, 0], xe[:, 3] - xe[:, 1])
    area = 0.5 * np.linalg.norm(n, axis=1)
    if np.any(area <= 0):
        raise ShellError(f"shell element {int(np.argmin(area))} has zero area")
    corner = corner_normals(xe)
    if np.any(np.einsum("eai,ei->ea", corner, n) <= 0):
        bad = int(np.flatnonzero((np.einsum("eai,ei->ea", corner, n) <= 0).any(axis=1))[0])
        raise ShellError(f"shell element {bad} is not convex (a corner Jacobian is <= 0)")


def split_scatter_map(pattern: CsrPattern) -> tuple[np.ndarray, np.ndarray]:
    """The CSR data position of every element matrix entry (row-major, n_elements x 576) and
    the equation of every element DOF in the kernel's split DOF order
    (`kinematics.SPLIT_ORDER`), int32; a supported DOF's entries point at one extra slot past
    the end (nnz, n_equations), so the scatter has no branch (D131)."""
    positions = pattern.element_positions[:, SPLIT_ORDER][:, :, SPLIT_ORDER]
    equations = pattern.element_equations[:, SPLIT_ORDER]
    positions = np.where(positions < 0, pattern.indices.size, positions).astype(np.int32)
    equations = np.where(equations < 0, pattern.n_equations, equations).astype(np.int32)
    return (np.ascontiguousarray(positions.reshape(len(positions), -1)),
            np.ascontiguousarray(equations))


def director_slots(elements: np.ndarray, directors: np.ndarray, split_positions: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The nodal directors as slots, one per node and reference director (D181; at a node
    where parts meet each part keeps its own director, D101): (slot of every element node
    (n_elements, 4) int32, node of every slot, its reference director D (n_slots, 3), and the
    CSR data positions of its psi-psi block (n_slots, 9) int32, from `split_scatter_map`)."""
    key = np.column_stack([elements.ravel().astype(float), directors.reshape(-1, 3)])
    unique, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    element, a = np.divmod(first, 4)
    rows = 12 + 3 * a[:, None] + np.arange(3)[None]  # psi_a rows (and columns), split order
    block = rows[:, :, None] * NODE_DOFS + rows[:, None, :]
    positions = split_positions[element[:, None], block.reshape(len(first), 9)]
    return (inverse.reshape(elements.shape).astype(np.int32), unique[:, 0].astype(np.int64),
            np.ascontiguousarray(unique[:, 1:]), np.ascontiguousarray(positions))


@njit(cache=True)
def slot_directors(u, node, D, linear, d, L, dd):
    """d = R(psi) D, d d/d psi and d - D of every director slot (`director.director`), psi of
    the slot's node in the full-DOF u (zero for the linear model)."""
    psi = np.zeros(3)
    for s in range(node.size):
        for i in range(3):
            psi[i] = 0.0 if linear else u[DOFS_PER_NODE * node[s] + 3 + i]
        director(psi, D[s], d[s], L[s], dd[s])


@njit(cache=True)
def gather_directors(slot, d, L, dd, de, Le, dde):
    """The element's nodal directors (de, Le, dde) from the slots' (d, L, dd)."""
    for a in range(4):
        s = slot[a]
        for i in range(3):
            de[a, i], dde[a, i] = d[s, i], dd[s, i]
            for j in range(3):
                Le[a, i, j] = L[s, i, j]


@njit(cache=True)
def add_director_curvature(u, node, D, V, positions, data):
    """data[psi-psi block of slot s] += V[s] . d^2 d / d psi^2 (`director.hessian_contracted`):
    the director-curvature term of the tangent, once per slot for the sum V[s] of its
    elements' vectors (the term is linear in V, D181)."""
    psi, H = np.zeros(3), np.zeros((3, 3))
    for s in range(node.size):
        for i in range(3):
            psi[i] = u[DOFS_PER_NODE * node[s] + 3 + i]
        hessian_contracted(psi, D[s], V[s], H)
        for i in range(3):
            for j in range(3):
                data[positions[s, 3 * i + j]] += H[i, j]


@njit(cache=True)
def assemble_internal(u, D, ue, slots, Xg, Cg, A, Xt, mod, linear, positions, equations,
                      data, f):
    """Add element forces into f and tangents into data (both one entry longer: the slot of
    the supported DOFs, `split_scatter_map`); returns the strain energy. The directors are
    formed once per slot (`director_slots`), the director curvature added once per slot
    after the element loop. The elements are added in their order: the sums are the same
    bits run to run."""
    slot, node, SD, curvature_positions = slots
    n = node.size
    sd, sL, sdd, sV = np.empty((n, 3)), np.empty((n, 3, 3)), np.empty((n, 3)), np.zeros((n, 3))
    slot_directors(u, node, SD, linear, sd, sL, sdd)
    d, L, dd, V = np.empty((4, 3)), np.empty((4, 3, 3)), np.empty((4, 3)), np.zeros((4, 3))
    fe, Ke, ws = np.zeros(NODE_DOFS), np.zeros(NODE_DOFS * NODE_DOFS), workspace()
    energy = 0.0
    for k in range(D.shape[0]):
        gather_directors(slot[k], sd, sL, sdd, d, L, dd)
        energy += element_force_tangent(D[k], ue[k], d, L, dd, Xg[k], Cg[k], A[k], Xt[k],
                                        mod[k], linear, True, fe, Ke, V, ws)
        p, e = positions[k], equations[k]
        for i in range(NODE_DOFS):
            f[e[i]] += fe[i]
        for m in range(NODE_DOFS * NODE_DOFS):
            data[p[m]] += Ke[m]
        for a in range(4):
            for i in range(3):
                sV[slot[k, a], i] += V[a, i]
    if not linear:
        add_director_curvature(u, node, SD, sV, curvature_positions, data)
    return energy


@njit(cache=True)
def assemble_forces(u, D, ue, slots, Xg, Cg, A, Xt, mod, linear, equations, f):
    """Add the element forces alone into f (one entry longer, as `assemble_internal`)."""
    slot, node, SD, _ = slots
    n = node.size
    sd, sL, sdd = np.empty((n, 3)), np.empty((n, 3, 3)), np.empty((n, 3))
    slot_directors(u, node, SD, linear, sd, sL, sdd)
    d, L, dd, V = np.empty((4, 3)), np.empty((4, 3, 3)), np.empty((4, 3)), np.zeros((4, 3))
    fe, Ke, ws = np.zeros(NODE_DOFS), np.zeros(NODE_DOFS * NODE_DOFS), workspace()
    for k in range(D.shape[0]):
        gather_directors(slot[k], sd, sL, sdd, d, L, dd)
        element_force_tangent(D[k], ue[k], d, L, dd, Xg[k], Cg[k], A[k], Xt[k], mod[k],
                              linear, False, fe, Ke, V, ws)
        e = equations[k]
        for i in range(NODE_DOFS):
            f[e[i]] += fe[i]


@njit(cache=True)
def _assemble_mass(X, rho, h, positions, data):
    Me = np.zeros((NODE_DOFS, NODE_DOFS))
    for k in range(X.shape[0]):
        element_mass(X[k], rho[k], h[k], Me)
        scatter_matrix(positions[k], Me, data)


@njit(cache=True)
def _element_masses(X, rho, h, Me):
    for k in range(X.shape[0]):
        element_mass(X[k], rho[k], h[k], Me[k])


def part_thickness(mesh: ShellMesh, thickness: dict[str, float] | None) -> np.ndarray:
    """Per-element thickness: the mesh's own, or one value per named part."""
    if thickness is None:
        return np.asarray(mesh.element_thickness, float)
    t = np.full(len(mesh.elements), np.nan)
    for name, value in thickness.items():
        if name not in mesh.parts:
            raise ShellError(f"thickness given for part '{name}', which the mesh does not "
                             f"have (parts: {sorted(mesh.parts)})")
        t[mesh.part_elements(name)] = value
    if np.isnan(t).any():
        missing = sorted({n for n, tag in mesh.parts.items()
                          if np.isnan(t[mesh.element_part == tag]).any()})
        raise ShellError(f"no thickness for shell parts {missing}")
    return t


def quad_shell_structure(mesh: ShellMesh, youngs_modulus: float, poisson_ratio: float,
                         density: float, supports: dict[str, str | tuple[int, ...]],
                         thickness: dict[str, float] | None = None,
                         linear: bool = False) -> QuadShellStructure:
    """The builder a structure model registers: a quadrilateral ShellMesh, one isotropic
    material, thickness per part (default: the mesh's element thickness) and supports on the
    mesh's node sets (`node_set_supports`)."""
    t = part_thickness(mesh, thickness)
    section = ShellSection.uniform(t, youngs_modulus, poisson_ratio, density, len(t))
    return QuadShellStructure(mesh, section, node_set_supports(mesh, supports), linear)
