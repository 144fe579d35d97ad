"""Single-part meridian meshes (a plate, a cylinder, any polyline) for verification problems
and for parts built outside the tank mesher. Same `ShellMesh` as the tank's."""

from __future__ import annotations

import numpy as np

from ..mesh.core import ShellMesh


def meridian_mesh(points: np.ndarray, thickness: float, part: str = "shell") -> ShellMesh:
    """A chain of 2-node elements through `points` ((n, 2) array of (r, z), in order)."""
    points = np.asarray(points, dtype=float)
    n = len(points)
    elements = np.column_stack([np.arange(n - 1), np.arange(1, n)])
    return ShellMesh(points=points, elements=elements, element_part=np.ones(n - 1, int),
                     element_thickness=np.full(n - 1, float(thickness)), parts={part: 1},
                     supports={})


def plate_mesh(radius: float, thickness: float, n_elements: int, z: float = 0.0,
               grading: float = 1.0) -> ShellMesh:
    """Flat circular plate r in [0, radius] at height z. `grading` > 1 refines towards the
    edge (geometric element sizes, last/first = grading)."""
    return meridian_mesh(_plate_points(radius, n_elements, z, grading), thickness, "bottom")


def cylinder_mesh(radius: float, length: float, thickness: float, n_elements: int,
                  grading: float = 1.0) -> ShellMesh:
    """Cylinder r = radius, z in [0, length]; `grading` < 1 refines towards z = 0."""
    s = _graded(n_elements, grading) * length
    return meridian_mesh(np.column_stack([np.full_like(s, radius), s]), thickness, "wall")


def _plate_points(radius, n, z, grading):
    r = _graded(n, grading) * radius
    return np.column_stack([r, np.full_like(r, z)])


def _graded(n: int, ratio: float) -> np.ndarray:
    """n + 1 points on [0, 1], element sizes in geometric progression, last/first = ratio."""
    if ratio == 1.0:
        return np.linspace(0.0, 1.0, n + 1)
    q = ratio ** (1.0 / max(n - 1, 1))
    sizes = q ** np.arange(n)
    return np.concatenate([[0.0], np.cumsum(sizes) / sizes.sum()])
