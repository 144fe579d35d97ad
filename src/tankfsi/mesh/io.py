"""Mesh files ParaView opens (VTU via meshio), with tag names in a JSON side file.

`fuel.vtu` holds the fuel cells and the tagged boundary facets (cell data `tag`, 0 on cells);
`structure.vtu` holds the shell elements (cell data `part`, `thickness`); `tags.json` names the
tags and lists the fuel-to-shell node map of the wetted surfaces. Coordinates: x = r, y = z (m).
"""

from __future__ import annotations

import json
from pathlib import Path

import meshio
import numpy as np

from ..runfolder import atomic_path
from .core import FuelMesh, ShellMesh

_CELL = {4: "quad", 8: "hexahedron"}
_FACET = {2: "line", 4: "quad"}


def _xyz(points: np.ndarray) -> np.ndarray:
    return np.column_stack([points, np.zeros((len(points), 3 - points.shape[1]))])


def write_meshes(fuel: FuelMesh, shell: ShellMesh, directory: Path) -> None:
    directory.mkdir(parents=True, exist_ok=True)
    fuel_file = meshio.Mesh(
        _xyz(fuel.points),
        [(_CELL[fuel.cells.shape[1]], fuel.cells), (_FACET[fuel.facets.shape[1]], fuel.facets)],
        cell_data={"tag": [np.zeros(len(fuel.cells), dtype=np.int32),
                           fuel.facet_tags.astype(np.int32)]},
    )
    shell_file = meshio.Mesh(
        _xyz(shell.points), [("line", shell.elements)],
        cell_data={"part": [shell.element_part.astype(np.int32)],
                   "thickness": [shell.element_thickness]},
    )
    for name, mesh in (("fuel.vtu", fuel_file), ("structure.vtu", shell_file)):
        with atomic_path(directory / name) as tmp:
            meshio.write(tmp, mesh, file_format="vtu")
    meta = {
        "units": "m; x = r, y = z",
        "fuel_boundary_tags": fuel.tags,
        "shell_parts": shell.parts,
        "shell_supports": {k: v.tolist() for k, v in shell.supports.items()},
        "wetted_fuel_nodes": shell.fuel_nodes.tolist(),
        "wetted_shell_nodes": shell.shell_nodes.tolist(),
    }
    with atomic_path(directory / "tags.json") as tmp:
        tmp.write_text(json.dumps(meta, indent=1))


def read_fuel_mesh(directory: Path) -> FuelMesh:
    """Read back `fuel.vtu` + `tags.json` written by `write_meshes`."""
    mesh = meshio.read(directory / "fuel.vtu")
    meta = json.loads((directory / "tags.json").read_text())
    cells, facets, tags = None, None, None
    for block, data in zip(mesh.cells, mesh.cell_data["tag"]):
        if block.type in ("quad", "hexahedron") and cells is None:
            cells = block.data
        else:
            facets, tags = block.data, np.asarray(data)
    return FuelMesh(mesh.points[:, :2].copy(), cells, facets, tags, meta["fuel_boundary_tags"])
