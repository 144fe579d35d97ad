"""Stress recovery: resultants, surface stresses and von Mises effective stress.

At the integration point (element midpoint) the resultants S = C e (see `section`) give, at
distance zeta along the director (plane stress, transverse shear not included),

    sigma_s(zeta) = N_s/t - 12 M_s zeta/t^3,   sigma_theta(zeta) = N_theta/t - 12 M_theta zeta/t^3
    sigma_vm = sqrt(sigma_s^2 - sigma_s sigma_theta + sigma_theta^2)

evaluated on three surfaces: 'inner' zeta = +t/2 (the director side: the wetted side of the
tank parts, the upper face of a baffle), 'mid' zeta = 0, 'outer' zeta = -t/2. The membrane
stresses are N/t and the bending stresses -+6 M/t^2. Values are Biot-type resultants per unit
reference length (small strains).

Nodal values are recovered per part (meridian chain): the midpoint values (superconvergent for
the one-point element) are interpolated linearly to the interior nodes and extrapolated linearly
to the two ends of the chain; a node shared by several parts (a junction) has one value per
part in `element_nodal`, and their average in `nodal`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .kinematics import midpoint_strains
from .structure import ShellStructure

SURFACES = {"inner": 0.5, "mid": 0.0, "outer": -0.5}  # zeta / t


@dataclass(frozen=True)
class ShellStresses:
    """Stresses at the integration points (n_elements, ...) and recovered at the nodes."""

    resultants: np.ndarray  # (n_e, 5): N_s, Q, M_s, N_theta, M_theta (N/m, N m/m)
    meridional: dict[str, np.ndarray]  # surface -> (n_e,) sigma_s, Pa
    hoop: dict[str, np.ndarray]  # surface -> (n_e,) sigma_theta, Pa
    von_mises: dict[str, np.ndarray]  # surface -> (n_e,) Pa
    element_nodal_von_mises: dict[str, np.ndarray]  # surface -> (n_e, 2) Pa
    nodal_von_mises: dict[str, np.ndarray]  # surface -> (n_nodes,) Pa (junctions averaged)
    element_nodal_meridional: dict[str, np.ndarray]  # surface -> (n_e, 2) Pa
    element_nodal_hoop: dict[str, np.ndarray]  # surface -> (n_e, 2) Pa


def von_mises(sigma_s: np.ndarray, sigma_theta: np.ndarray) -> np.ndarray:
    return np.sqrt(sigma_s**2 - sigma_s * sigma_theta + sigma_theta**2)


def resultants(structure: ShellStructure, u: np.ndarray) -> np.ndarray:
    e = np.zeros((len(structure.mesh.elements), 5))
    midpoint_strains(structure.reference_coordinates, structure.element_displacements(u),
                     structure.linear, e)
    return np.einsum("kij,kj->ki", structure.resultant_stiffness, e)


def surface_stress(N: np.ndarray, M: np.ndarray, t: np.ndarray, zeta_over_t: float):
    return N / t - 12.0 * M * zeta_over_t / t**2


def shell_stresses(structure: ShellStructure, u: np.ndarray) -> ShellStresses:
    S = resultants(structure, u)
    t = structure.section.thickness
    sig_s = {k: surface_stress(S[:, 0], S[:, 2], t, z) for k, z in SURFACES.items()}
    sig_t = {k: surface_stress(S[:, 3], S[:, 4], t, z) for k, z in SURFACES.items()}
    chains = part_chains(structure)
    en_s = {k: recover(chains, v) for k, v in sig_s.items()}
    en_t = {k: recover(chains, v) for k, v in sig_t.items()}
    en_vm = {k: von_mises(en_s[k], en_t[k]) for k in SURFACES}
    n_nodes = len(structure.mesh.points)
    nodal = {k: nodal_average(structure.mesh.elements, v, n_nodes) for k, v in en_vm.items()}
    vm = {k: von_mises(sig_s[k], sig_t[k]) for k in SURFACES}
    return ShellStresses(S, sig_s, sig_t, vm, en_vm, nodal, en_s, en_t)


def part_chains(structure: ShellStructure) -> list[tuple[np.ndarray, np.ndarray]]:
    """(elements in meridian order, element midpoint arc lengths) of every part."""
    mesh = structure.mesh
    chains = []
    for name in mesh.parts:
        elems = mesh.part_elements(name)
        if elems.size == 0:
            continue
        conn = mesh.elements[elems]
        if np.any(conn[1:, 0] != conn[:-1, 1]):
            raise ValueError(f"shell part '{name}' is not an ordered meridian chain")
        length = np.linalg.norm(np.diff(mesh.points[conn], axis=1)[:, 0], axis=1)
        ends = np.concatenate([[0.0], np.cumsum(length)])
        chains.append((elems, 0.5 * (ends[:-1] + ends[1:]), ends))
    return chains


def recover(chains, values: np.ndarray) -> np.ndarray:
    """Element-nodal (n_e, 2) values from midpoint values, per chain (module docstring)."""
    out = np.zeros((values.size, 2))
    for elems, mid, ends in chains:
        v = values[elems]
        if elems.size == 1:
            node_values = np.array([v[0], v[0]])
        else:
            node_values = np.interp(ends, mid, v)  # interior: linear between midpoints
            node_values[0] = _extrapolate(mid[0], mid[1], v[0], v[1], ends[0])
            node_values[-1] = _extrapolate(mid[-2], mid[-1], v[-2], v[-1], ends[-1])
        out[elems, 0], out[elems, 1] = node_values[:-1], node_values[1:]
    return out


def _extrapolate(s0, s1, v0, v1, s):
    return v0 + (v1 - v0) * (s - s0) / (s1 - s0)


def nodal_average(elements: np.ndarray, element_nodal: np.ndarray, n_nodes: int) -> np.ndarray:
    total = np.bincount(elements.ravel(), element_nodal.ravel(), minlength=n_nodes)
    count = np.bincount(elements.ravel(), minlength=n_nodes)
    return total / np.maximum(count, 1)
