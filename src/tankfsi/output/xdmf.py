"""Crash-safe XDMF time series that ParaView opens.

The mesh (reference coordinates, all cell blocks) is written once to `<name>_mesh.h5` (a
remeshed run adds `<name>_mesh_<k>.h5`, one per remesh, D125); each
snapshot goes to its own HDF5 file `<name>_data/<index>.h5`, written atomically, and the XDMF
index is rewritten atomically after every snapshot. A run that stops at any point leaves a
valid file listing every finished snapshot with its real time. Point fields with 2 components
(axisymmetric (r, z) vectors) are padded to 3, so "Warp By Vector" works on `displacement`.
"""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

from ..runfolder import atomic_path, write_text_atomic

# XDMF topology ids and node counts (XDMF 3 Mixed topology).
_XDMF_TYPE = {"line": (2, 2), "quad": (5, 4), "hexahedron": (9, 8), "triangle": (4, 3)}


def _mixed_topology(blocks: list[tuple[str, np.ndarray]]) -> tuple[np.ndarray, int]:
    parts = []
    for cell_type, conn in blocks:
        code, nodes = _XDMF_TYPE[cell_type]
        head = [np.full((len(conn), 1), code)]
        if cell_type == "line":  # polylines carry their node count
            head.append(np.full((len(conn), 1), nodes))
        parts.append(np.hstack(head + [conn]).ravel())
    return np.concatenate(parts).astype(np.int64), sum(len(c) for _, c in blocks)


def _pad3(values: np.ndarray) -> np.ndarray:
    values = np.asarray(values, dtype=float)
    if values.ndim == 2 and values.shape[1] < 3:
        values = np.hstack([values, np.zeros((len(values), 3 - values.shape[1]))])
    return values


class XdmfSeries:
    """The series of one run. A remeshed run (D125) starts a new mesh with `new_mesh`: mesh k
    goes to `<name>_mesh_<k>.h5` (mesh 0 to `<name>_mesh.h5`), each snapshot names its mesh in
    its data file, and the XDMF index gives every snapshot its own mesh's grid."""

    def __init__(self, path: Path, points: np.ndarray, blocks: list[tuple[str, np.ndarray]],
                 cell_data: dict[str, np.ndarray] | None = None,
                 resume_until: float | None = None, mesh_index: int = 0):
        self.path = Path(path)
        self.data_dir = self.path.with_name(self.path.stem + "_data")
        self.data_dir.mkdir(parents=True, exist_ok=True)
        self.meshes: dict[str, dict] = {}  # mesh file name -> its sizes and cell data
        self.snapshots: list[tuple[float, str, dict[str, tuple], str]] = []
        self.new_mesh(points, blocks, cell_data, mesh_index)
        if resume_until is not None:
            self._resume(resume_until)

    def mesh_file_name(self, index: int) -> str:
        return f"{self.path.stem}_mesh.h5" if index == 0 else f"{self.path.stem}_mesh_{index}.h5"

    def new_mesh(self, points: np.ndarray, blocks: list[tuple[str, np.ndarray]],
                 cell_data: dict[str, np.ndarray] | None = None,
                 index: int | None = None) -> None:
        """Write mesh `index` (default: the next) and make it the one of the next snapshots."""
        index = len(self.meshes) if index is None else index
        self.mesh_file = self.path.with_name(self.mesh_file_name(index))
        topology, n_cells = _mixed_topology(blocks)
        cell_data = {k: np.asarray(v) for k, v in (cell_data or {}).items()}
        with atomic_path(self.mesh_file) as tmp, h5py.File(tmp, "w") as h5:
            h5.attrs["cells"] = n_cells
            h5["points"] = _pad3(points)
            h5["topology"] = topology
            for name, values in cell_data.items():
                h5[f"cell/{name}"] = values
        self.meshes[self.mesh_file.name] = {
            "points": len(points), "cells": n_cells, "topology": len(topology),
            "cell_data": {name: (v.shape, v.dtype) for name, v in cell_data.items()}}
        self.n_points = len(points)

    @staticmethod
    def _sizes(mesh_file: Path) -> dict:
        """The sizes `new_mesh` records, read back from a mesh file (a restart)."""
        with h5py.File(mesh_file, "r") as h5:
            return {"points": h5["points"].shape[0], "cells": int(h5.attrs["cells"]),
                    "topology": h5["topology"].shape[0],
                    "cell_data": {name: (h5[f"cell/{name}"].shape, h5[f"cell/{name}"].dtype)
                                  for name in h5.get("cell", {})}}

    def _resume(self, until: float) -> None:
        """Keep the snapshots written up to `until` (a restart), drop the later ones."""
        for file in sorted(self.data_dir.glob("*.h5")):
            with h5py.File(file, "r") as h5:
                time = float(h5.attrs["time"])
                mesh = str(h5.attrs.get("mesh", self.mesh_file_name(0)))
                shapes = {name: h5[name].shape for name in h5}
            if time <= until * (1 + 1e-12) + 1e-300:
                if mesh not in self.meshes:
                    self.meshes[mesh] = self._sizes(self.path.with_name(mesh))
                self.snapshots.append((time, file.name, shapes, mesh))
            else:
                file.unlink()
        write_text_atomic(self.path, self._xml())

    def write(self, time: float, point_data: dict[str, np.ndarray]) -> None:
        name = f"{len(self.snapshots):05d}.h5"
        shapes = {}
        with atomic_path(self.data_dir / name) as tmp, h5py.File(tmp, "w") as h5:
            h5.attrs["time"] = time
            h5.attrs["mesh"] = self.mesh_file.name
            for field, values in point_data.items():
                values = _pad3(values)
                if len(values) != self.n_points:
                    raise ValueError(f"field {field!r} has {len(values)} values for "
                                     f"{self.n_points} points")
                h5[field] = values
                shapes[field] = values.shape
        self.snapshots.append((float(time), name, shapes, self.mesh_file.name))
        write_text_atomic(self.path, self._xml())

    def _item(self, file: str, dataset: str, shape: tuple, number: str = "Float") -> str:
        dims = " ".join(str(s) for s in shape)
        precision = 8
        return (f'<DataItem Dimensions="{dims}" NumberType="{number}" Precision="{precision}" '
                f'Format="HDF">{file}:/{dataset}</DataItem>')

    def _grid(self, time: float, name: str, shapes: dict, mesh: str) -> str:
        sizes = self.meshes[mesh]
        data = f"{self.data_dir.name}/{name}"
        lines = [f'<Grid Name="t{time:.9g}" GridType="Uniform">', f'<Time Value="{time!r}"/>',
                 f'<Topology TopologyType="Mixed" NumberOfElements="{sizes["cells"]}">'
                 + self._item(mesh, "topology", (sizes["topology"],), "Int") + "</Topology>",
                 '<Geometry GeometryType="XYZ">'
                 + self._item(mesh, "points", (sizes["points"], 3)) + "</Geometry>"]
        for field, shape in shapes.items():
            kind = "Vector" if len(shape) == 2 and shape[1] == 3 else "Scalar"
            lines.append(f'<Attribute Name="{field}" AttributeType="{kind}" Center="Node">'
                         + self._item(data, field, shape) + "</Attribute>")
        for field, (shape, dtype) in sizes["cell_data"].items():
            number = "Int" if np.issubdtype(dtype, np.integer) else "Float"
            lines.append(f'<Attribute Name="{field}" AttributeType="Scalar" Center="Cell">'
                         + self._item(mesh, f"cell/{field}", shape, number)
                         + "</Attribute>")
        return "\n".join(lines + ["</Grid>"])

    def _xml(self) -> str:
        grids = "\n".join(self._grid(*snapshot) for snapshot in self.snapshots)
        return ('<?xml version="1.0"?>\n<Xdmf Version="3.0">\n<Domain>\n'
                '<Grid Name="tankfsi" GridType="Collection" CollectionType="Temporal">\n'
                f"{grids}\n</Grid>\n</Domain>\n</Xdmf>\n")
