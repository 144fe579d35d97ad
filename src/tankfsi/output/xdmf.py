"""Crash-safe XDMF time series that ParaView opens.

The mesh (reference coordinates, all cell blocks) is written once to `<name>_mesh.h5`; each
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
    def __init__(self, path: Path, points: np.ndarray, blocks: list[tuple[str, np.ndarray]],
                 cell_data: dict[str, np.ndarray] | None = None,
                 resume_until: float | None = None):
        self.path = Path(path)
        self.mesh_file = self.path.with_name(self.path.stem + "_mesh.h5")
        self.data_dir = self.path.with_name(self.path.stem + "_data")
        self.data_dir.mkdir(parents=True, exist_ok=True)
        topology, self.n_cells = _mixed_topology(blocks)
        self.n_points = len(points)
        self.topology_size = len(topology)
        self.cell_data = {k: np.asarray(v) for k, v in (cell_data or {}).items()}
        with atomic_path(self.mesh_file) as tmp, h5py.File(tmp, "w") as h5:
            h5["points"] = _pad3(points)
            h5["topology"] = topology
            for name, values in self.cell_data.items():
                h5[f"cell/{name}"] = values
        self.snapshots: list[tuple[float, str, dict[str, tuple]]] = []
        if resume_until is not None:
            self._resume(resume_until)

    def _resume(self, until: float) -> None:
        """Keep the snapshots written up to `until` (a restart), drop the later ones."""
        for file in sorted(self.data_dir.glob("*.h5")):
            with h5py.File(file, "r") as h5:
                time = float(h5.attrs["time"])
                shapes = {name: h5[name].shape for name in h5}
            if time <= until * (1 + 1e-12) + 1e-300:
                self.snapshots.append((time, file.name, shapes))
            else:
                file.unlink()
        write_text_atomic(self.path, self._xml())

    def write(self, time: float, point_data: dict[str, np.ndarray]) -> None:
        name = f"{len(self.snapshots):05d}.h5"
        shapes = {}
        with atomic_path(self.data_dir / name) as tmp, h5py.File(tmp, "w") as h5:
            h5.attrs["time"] = time
            for field, values in point_data.items():
                values = _pad3(values)
                if len(values) != self.n_points:
                    raise ValueError(f"field {field!r} has {len(values)} values for "
                                     f"{self.n_points} points")
                h5[field] = values
                shapes[field] = values.shape
        self.snapshots.append((float(time), name, shapes))
        write_text_atomic(self.path, self._xml())

    def _item(self, file: str, dataset: str, shape: tuple, number: str = "Float") -> str:
        dims = " ".join(str(s) for s in shape)
        precision = 8
        return (f'<DataItem Dimensions="{dims}" NumberType="{number}" Precision="{precision}" '
                f'Format="HDF">{file}:/{dataset}</DataItem>')

    def _grid(self, time: float, name: str, shapes: dict) -> str:
        mesh = self.mesh_file.name
        data = f"{self.data_dir.name}/{name}"
        lines = [f'<Grid Name="t{time:.9g}" GridType="Uniform">', f'<Time Value="{time!r}"/>',
                 f'<Topology TopologyType="Mixed" NumberOfElements="{self.n_cells}">'
                 + self._item(mesh, "topology", (self.topology_size,), "Int") + "</Topology>",
                 '<Geometry GeometryType="XYZ">'
                 + self._item(mesh, "points", (self.n_points, 3)) + "</Geometry>"]
        for field, shape in shapes.items():
            kind = "Vector" if len(shape) == 2 and shape[1] == 3 else "Scalar"
            lines.append(f'<Attribute Name="{field}" AttributeType="{kind}" Center="Node">'
                         + self._item(data, field, shape) + "</Attribute>")
        for field, values in self.cell_data.items():
            number = "Int" if np.issubdtype(values.dtype, np.integer) else "Float"
            lines.append(f'<Attribute Name="{field}" AttributeType="Scalar" Center="Cell">'
                         + self._item(mesh, f"cell/{field}", values.shape, number)
                         + "</Attribute>")
        return "\n".join(lines + ["</Grid>"])

    def _xml(self) -> str:
        grids = "\n".join(self._grid(t, n, s) for t, n, s in self.snapshots)
        return ('<?xml version="1.0"?>\n<Xdmf Version="3.0">\n<Domain>\n'
                '<Grid Name="tankfsi" GridType="Collection" CollectionType="Temporal">\n'
                f"{grids}\n</Grid>\n</Domain>\n</Xdmf>\n")
