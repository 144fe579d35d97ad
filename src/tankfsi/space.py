"""The space a model lives in (decision D90): it alone knows the dimension.

A `Space` owns the number of co-ordinates and their names, which axis is vertical (the tank
axis, +z up), the measure of the integrals (dV = 2 pi r dr dz in the axisymmetric meridian
plane, 1 in 3D), how a vector of the tank frame (x, y, z) reads in its co-ordinates (the body
force of the load, Eqs. (1), (5)), the reference cell and facet of the fuel mesh (Eq. (29)) and
the cell volumes. The numba measures of each cell type (scaled Jacobian, the Eq. (37) length)
are `tankfsi.cells`. Meshes carry their space (`FuelMesh.space`, `ShellMesh.space`); the element
kernels receive what they need from it (the axisymmetric flag, the reference element).

- `Axisymmetric`: the meridian (r, z) plane of a body of revolution; 4-node quadrilateral fuel
  cells, 2-node line facets and shell elements. Only axial loads are axisymmetric (the case
  checks refuse the others), so a frame vector (x, y, z) reads as (r, z) = (x, z).
- `Cartesian3D`: (x, y, z); 8-node hexahedra, 4-node quadrilateral facets and shells.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .cells.reference import ReferenceElement, hex8, line2, quad4
from .load import frame_body_force
from .units import TWO_PI


@dataclass(frozen=True)
class Space:
    name: str  # the case's `model`
    dim: int
    vertical: int  # co-ordinate index of the tank axis (+ up)
    coordinates: tuple[str, ...]  # names of the co-ordinates (probes, outputs)
    cell_type: str  # meshio name of the fuel cells
    facet_type: str  # meshio name of the boundary facets and shell elements
    axisymmetric: bool
    default_solvers: tuple[tuple[str, str], ...]  # ('pressure' | 'coupled' | 'ordering', name)

    def solver_choice(self, kind: str, name: str) -> str:
        """The linear solver `name` of a case, or this space's default for 'auto' (D92)."""
        return dict(self.default_solvers)[kind] if name == "auto" else name

    def measure(self, x: np.ndarray) -> np.ndarray:
        """Factor of the integration measure at points x (..., dim): 2 pi r or 1."""
        raise NotImplementedError

    def from_frame(self, vector: np.ndarray) -> np.ndarray:
        """A tank-frame vector (x, y, z) in this space's co-ordinates."""
        raise NotImplementedError

    def to_frame(self, vector: np.ndarray) -> np.ndarray:
        """Vectors (..., dim) of this space as tank-frame vectors (..., 3) (outputs)."""
        raise NotImplementedError

    def reference_cell(self) -> ReferenceElement:
        raise NotImplementedError

    def reference_facet(self) -> ReferenceElement:
        raise NotImplementedError

    def cell_volumes(self, points: np.ndarray, cells: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def body_force(self, load, t: float) -> np.ndarray:
        """Body force per unit mass of the load at time t, in this space's co-ordinates."""
        return self.from_frame(frame_body_force(load, t))

    def height(self, points: np.ndarray) -> np.ndarray:
        """The vertical co-ordinate of points (..., dim)."""
        return points[..., self.vertical]

    def up(self) -> np.ndarray:
        e = np.zeros(self.dim)
        e[self.vertical] = 1.0
        return e

    def radius(self, points: np.ndarray) -> np.ndarray:
        """Distance of points (..., dim) from the tank axis."""
        raise NotImplementedError

    def on_meridian(self, points: np.ndarray) -> np.ndarray:
        """Points (n, dim) of the meridian plane at azimuth 0 (the paper's distribution figures
        and the baffle probes read a 3D model there): every point of the axisymmetric model."""
        raise NotImplementedError


class Axisymmetric(Space):
    def __init__(self):
        super().__init__("axisymmetric", 2, 1, ("r", "z"), "quad", "line", True,
                         (("pressure", "lu-cg"), ("coupled", "block-lu"), ("ordering", "mmd")))

    def measure(self, x):
        return TWO_PI * np.asarray(x)[..., 0]

    def from_frame(self, vector):
        v = np.asarray(vector, dtype=float)
        return np.array([v[0], v[2]])

    def to_frame(self, vector):
        v = np.asarray(vector, dtype=float)
        return np.stack([v[..., 0], np.zeros(v.shape[:-1]), v[..., 1]], axis=-1)

    def radius(self, points):
        return np.asarray(points)[..., 0]

    def on_meridian(self, points):
        return np.ones(len(points), dtype=bool)

    def reference_cell(self):
        return quad4()

    def reference_facet(self):
        return line2()

    def cell_volumes(self, points, cells):
        """2 pi r_c A of each straight-sided quad (Pappus' theorem, exact for polygons)."""
        xy = points[cells]  # (nc, 4, 2)
        x, y = xy[..., 0], xy[..., 1]
        x1, y1 = np.roll(x, -1, axis=1), np.roll(y, -1, axis=1)
        return np.pi / 3.0 * ((x + x1) * (x * y1 - x1 * y)).sum(axis=1)


class Cartesian3D(Space):
    def __init__(self):
        super().__init__("3d", 3, 2, ("x", "y", "z"), "hexahedron", "quad", False,
                         (("pressure", "lu-cg"), ("coupled", "block-lu"),
                          ("ordering", "nested-dissection")))  # D115, D119, D183

    def measure(self, x):
        return np.ones(np.asarray(x).shape[:-1])

    def from_frame(self, vector):
        return np.asarray(vector, dtype=float).copy()

    def to_frame(self, vector):
        return np.asarray(vector, dtype=float).copy()

    def radius(self, points):
        p = np.asarray(points)
        return np.hypot(p[..., 0], p[..., 1])

    def on_meridian(self, points):
        p = np.asarray(points)
        tol = 1e-9 * max(float(np.abs(p).max()), 1.0)
        return (np.abs(p[:, 1]) <= tol) & (p[:, 0] >= -tol)

    def reference_cell(self):
        return hex8()

    def reference_facet(self):
        return quad4()

    def cell_volumes(self, points, cells):
        """sum_q w_q det J_q of each trilinear hexahedron (the 2 x 2 x 2 rule is exact)."""
        ref = hex8()
        J = np.einsum("cad,qaj->cqdj", points[cells], ref.dphi)
        return np.einsum("q,cq->c", ref.weights, np.linalg.det(J))


AXISYMMETRIC = Axisymmetric()
CARTESIAN_3D = Cartesian3D()
SPACES: dict[str, Space] = {s.name: s for s in (AXISYMMETRIC, CARTESIAN_3D)}


def space_of(model: str) -> Space:
    """The space of a case's `model` ('axisymmetric' or '3d')."""
    try:
        return SPACES[model]
    except KeyError:
        raise ValueError(f"model = {model!r}: expected one of {sorted(SPACES)}") from None
