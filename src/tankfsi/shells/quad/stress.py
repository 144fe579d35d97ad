"""Stresses of the 3D shell (D105): resultants and stresses at the 2 x 2 Gauss points, on the
surfaces and at the through-thickness Gauss points, recovered to the nodes per part.

At a Gauss point, in its local orthonormal frame (e1, e2, n) of `kinematics.frame`, the strains
E(z) = eps + z kappa (z along the director, + on the '+' face) give the plane stresses

    (sigma_11, sigma_22, sigma_12)(z) = N/t + 12 z M / t^3,   N = C_m eps, M = C_b kappa,

and the transverse shear stresses tau_i3(z) = 1.5 (Q_i / t) (1 - (2 z / t)^2) (the parabolic
distribution of the resultant Q_i; zero on the surfaces). Surfaces (z / t): 'top' +1/2 (the
'+' face, the director side), 'mid' 0, 'bottom' -1/2, and the two-point through-thickness Gauss
points 'gauss_top' +1/(2 sqrt 3), 'gauss_bottom' -1/(2 sqrt 3). Each stress is kept as a global
Cartesian tensor (xx, yy, zz, xy, yz, xz) so that values of neighbouring elements can be
averaged; von Mises is the invariant sqrt(3 J2) of that tensor. Small strains: the second
Piola-Kirchhoff stresses of the total Lagrangian element are reported in the reference frame.

Nodal values per part (as the axisymmetric `shells.stress`): superconvergent patch recovery of
the Gauss values (`recovery`, D108; a part's boundary nodes extrapolated across two element
rows); `element_nodal` keeps one value per part at a junction, `nodal_von_mises` averages the
parts meeting at a node.

`StressSampler` gives the few of these values a history row reads (the surface von Mises at
some nodes, element corners and Gauss points) from the resultants of the elements they depend
on and the patch recovery as a precomputed sparse matrix (`recovery.patch_operator`): the same
numbers as `shell_stresses` to round-off at a fraction of its cost (D137).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numba import njit

from .kinematics import (SPLIT_ORDER, frame, gauss_rows, local_frame, moduli, nodal_state,
                         plane_stress, shear_weights, strain_transformation, tying_rows,
                         workspace)
from .recovery import element_extrapolation, patch_operator, patch_recovery
from .structure import QuadShellStructure

SURFACES = {"top": 0.5, "mid": 0.0, "bottom": -0.5, "gauss_top": 0.5 / math.sqrt(3.0),
            "gauss_bottom": -0.5 / math.sqrt(3.0)}  # z / t
COMPONENTS = ("xx", "yy", "zz", "xy", "yz", "xz")


@dataclass(frozen=True)
class QuadShellStresses:
    resultants: np.ndarray  # (n_e, 4, 8) N11, N22, N12, M11, M22, M12, Q1, Q2 (local frame)
    frames: np.ndarray  # (n_e, 4, 3, 3) rows e1, e2, n at the Gauss points
    gauss: dict[str, np.ndarray]  # surface -> (n_e, 4, 6) global tensor, Pa
    von_mises: dict[str, np.ndarray]  # surface -> (n_e, 4) at the Gauss points, Pa
    element_nodal: dict[str, np.ndarray]  # surface -> (n_e, 4, 6) recovered per part, Pa
    element_nodal_von_mises: dict[str, np.ndarray]  # surface -> (n_e, 4), Pa
    nodal_von_mises: dict[str, np.ndarray]  # surface -> (n_nodes,) parts averaged, Pa


def resultants(structure: QuadShellStructure, u: np.ndarray, elements: np.ndarray | None = None):
    """(S, frames) at the Gauss points for the full-DOF displacement u; of `elements` only if
    given (indices, in their order)."""
    pick = slice(None) if elements is None else elements
    D = np.ascontiguousarray(structure.directors[pick])
    n = len(D)
    S, frames = np.zeros((n, 4, 8)), np.zeros((n, 4, 3, 3))
    h, E, nu = (np.ascontiguousarray(a[pick]) for a in structure._material)
    Xg, _, _, Xt, _ = (np.ascontiguousarray(a[pick]) for a in structure.reference)
    ue = np.ascontiguousarray(structure.element_displacements(u)[pick])
    _resultants(D, ue, Xg, Xt, h, E, nu, structure.linear, S, frames)
    return S, frames


@njit(cache=True)
def _resultants(D, ue, Xg, Xt, h, E, nu, linear, S, frames):
    """The strains of `kinematics` (covariant, with their rows for the linear model) turned
    to the local frame, e = Tm e_cov, and the local resultants."""
    d, L, psi, u, dd, Bm, Bs, v, xt, values, _, qs, _, _, _, _ = workspace()
    T, Tm, W = np.zeros((2, 2)), np.zeros((3, 3)), np.zeros((2, 4))
    for k in range(D.shape[0]):
        nodal_state(D[k], ue[k], linear, d, L, psi, u, dd)
        for s in range(24):
            qs[s] = ue[k, SPLIT_ORDER[s]]
        cm, cb, cs = moduli(h[k], E[k], nu[k])
        for gp in range(4):
            c = gauss_rows(gp, Xg[k], u, d, dd, L, Bm, Bs, v)
            if linear:
                r0 = 3 * gp
                c = (np.dot(Bm[r0, :12], qs[:12]), np.dot(Bm[r0 + 1, :12], qs[:12]),
                     np.dot(Bm[r0 + 2, :12], qs[:12]), np.dot(Bs[r0], qs), np.dot(Bs[r0 + 1], qs),
                     np.dot(Bs[r0 + 2], qs))
            frame(Xg[k, gp, 0], Xg[k, gp, 1], T)
            strain_transformation(T, Tm)
            for blk in range(2):
                o = 3 * blk
                e = [Tm[i, 0] * c[o] + Tm[i, 1] * c[o + 1] + Tm[i, 2] * c[o + 2]
                     for i in range(3)]
                S[k, gp, o:o + 3] = plane_stress(cm if blk == 0 else cb, nu[k], e[0], e[1],
                                                 e[2])
        tying_rows(Xt[k], u, d, dd, L, Bs, xt, values, v)
        if linear:
            for t in range(4):
                values[t] = np.dot(Bs[12 + t], qs)
        for gp in range(4):
            frame(Xg[k, gp, 0], Xg[k, gp, 1], T)
            shear_weights(gp, T, W)
            for i in range(2):
                S[k, gp, 6 + i] = cs * (W[i, 0] * values[0] + W[i, 1] * values[1]
                                        + W[i, 2] * values[2] + W[i, 3] * values[3])
            local_frame(Xg[k, gp, 0], Xg[k, gp, 1], frames[k, gp])


def global_stresses(S: np.ndarray, frames: np.ndarray, t: np.ndarray, z_over_t: float
                    ) -> np.ndarray:
    """(n_e, 4, 6) global Cartesian stress components at z = z_over_t * t."""
    local = local_stresses(S, t, z_over_t)
    return to_components(np.einsum("egia,egij,egjb->egab", frames, local, frames))


def local_stresses(S: np.ndarray, t: np.ndarray, z_over_t: float) -> np.ndarray:
    """(..., 3, 3) local stress tensors at z = z_over_t * t (module docstring)."""
    t = t[:, None]
    sig = np.zeros(S.shape[:-1] + (3, 3))
    plane = S[..., 0:3] / t[..., None] + 12.0 * z_over_t * S[..., 3:6] / t[..., None] ** 2
    shear = 1.5 * S[..., 6:8] / t[..., None] * (1.0 - 4.0 * z_over_t**2)
    sig[..., 0, 0], sig[..., 1, 1] = plane[..., 0], plane[..., 1]
    sig[..., 0, 1] = sig[..., 1, 0] = plane[..., 2]
    sig[..., 0, 2] = sig[..., 2, 0] = shear[..., 0]
    sig[..., 1, 2] = sig[..., 2, 1] = shear[..., 1]
    return sig


def to_components(sig: np.ndarray) -> np.ndarray:
    """(..., 3, 3) -> (..., 6) in COMPONENTS order."""
    return np.stack([sig[..., 0, 0], sig[..., 1, 1], sig[..., 2, 2], sig[..., 0, 1],
                     sig[..., 1, 2], sig[..., 0, 2]], axis=-1)


def von_mises(c: np.ndarray) -> np.ndarray:
    """sqrt(3 J2) of tensors given by their (..., 6) components."""
    xx, yy, zz, xy, yz, xz = np.moveaxis(c, -1, 0)
    return np.sqrt(0.5 * ((xx - yy) ** 2 + (yy - zz) ** 2 + (zz - xx) ** 2)
                   + 3.0 * (xy**2 + yz**2 + xz**2))


def nodal_average(elements: np.ndarray, element_nodal: np.ndarray, n_nodes: int) -> np.ndarray:
    total = np.bincount(elements.ravel(), element_nodal.ravel(), minlength=n_nodes)
    count = np.bincount(elements.ravel(), minlength=n_nodes)
    return total / np.maximum(count, 1)


def shell_stresses(structure: QuadShellStructure, u: np.ndarray, recovery: str = "patch"
                   ) -> QuadShellStresses:
    """All stress outputs of the module docstring for the full-DOF displacement u; `recovery`
    'patch' (superconvergent patch recovery, D108) or 'element' (bilinear extrapolation from
    each element's Gauss points, averaged)."""
    S, frames = resultants(structure, u)
    t = structure.section.thickness
    mesh = structure.mesh
    gauss, vm, en_vm, nodal = {}, {}, {}, {}
    for name, z in SURFACES.items():
        gauss[name] = global_stresses(S, frames, t, z)
        vm[name] = von_mises(gauss[name])
    stacked = np.concatenate([gauss[name] for name in SURFACES], axis=2)
    if recovery == "patch":
        recovered = patch_recovery(mesh.points, mesh.elements, mesh.element_part,
                                   structure.directors, stacked)
    elif recovery == "element":
        recovered = element_extrapolation(mesh.elements, mesh.element_part, stacked)
    else:
        raise ValueError(f"recovery {recovery!r}: expected 'patch' or 'element'")
    en = {name: recovered[..., 6 * k:6 * k + 6] for k, name in enumerate(SURFACES)}
    for name in SURFACES:
        en_vm[name] = von_mises(en[name])
        nodal[name] = nodal_average(mesh.elements, en_vm[name], len(mesh.points))
    return QuadShellStresses(S, frames, gauss, vm, en, en_vm, nodal)


class StressSampler:
    """The surface von Mises stresses of a history row (D137), max over the two faces ('top'
    and 'bottom'), as `shell_stresses` gives them: at `nodes` the nodal values (the parts
    meeting at a node averaged), at the element corners `slots` (index 4 e + a) the per-part
    recovered values, at the Gauss points of `elements` the Gauss values. Only the elements
    these depend on are evaluated (the patches of the wanted corners and `elements`), and the
    patch recovery is the precomputed matrix of `recovery.patch_operator`."""

    faces = ("top", "bottom")

    def __init__(self, structure: QuadShellStructure, nodes, slots, elements):
        mesh = structure.mesh
        nodes, slots, elements = (np.asarray(a, dtype=np.int64) for a in (nodes, slots, elements))
        corners = mesh.elements.ravel()
        at_nodes = np.flatnonzero(np.isin(corners, nodes))  # every corner slot at the nodes
        wanted = np.unique(np.concatenate([at_nodes, slots]))
        R = patch_operator(mesh.points, mesh.elements, mesh.element_part,
                           structure.directors)[wanted]
        self.elements = np.unique(np.concatenate([R.indices, elements]))
        position = np.full(len(mesh.elements), -1)
        position[self.elements] = np.arange(len(self.elements))
        self.recovery = sp.csr_matrix((R.data, position[R.indices], R.indptr),
                                      shape=(len(wanted), len(self.elements)))
        # nodal average over the wanted slots at each node (all of the node's corners)
        order = np.argsort(nodes)
        sorted_nodes = nodes[order]
        rows_at = np.flatnonzero(np.isin(corners[wanted], nodes))
        k = order[np.searchsorted(sorted_nodes, corners[wanted][rows_at])]
        count = np.bincount(k, minlength=len(nodes))
        self.average = sp.csr_matrix((1.0 / count[k], (k, rows_at)),
                                     shape=(len(nodes), len(wanted)))
        self.slot_rows = np.searchsorted(wanted, slots)
        self.gauss_rows = position[elements]
        self.structure = structure
        self.thickness = structure.section.thickness[self.elements]

    def __call__(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(nodal (len(nodes),), corner (len(slots),), Gauss (len(elements), 4)) in Pa."""
        S, frames = resultants(self.structure, u, self.elements)
        out = None
        for face in self.faces:
            gauss = global_stresses(S, frames, self.thickness, SURFACES[face])
            corner = von_mises(self.recovery @ gauss.mean(axis=1))
            values = (self.average @ corner, corner[self.slot_rows],
                      von_mises(gauss[self.gauss_rows]))
            out = values if out is None else tuple(np.maximum(a, b)
                                                   for a, b in zip(out, values))
        return out
