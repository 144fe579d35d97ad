"""Analyses by name: what `tankfsi mesh`, `static`, `modes`, `run` and the sweeps execute.

Each analysis takes a validated case and a run folder, writes its files there and returns a
JSON-able summary (flat or nested dicts of numbers). The CLI commands and the sweep workers
call the same functions, so a sweep runs every case through the code path of the command.
"""

from __future__ import annotations

from typing import Callable

from .case import Case, resolved_toml
from .registry import registrar
from .runfolder import RunFolder

Analysis = Callable[[Case, RunFolder], dict]
ANALYSES: dict[str, Analysis] = {}


register = registrar(ANALYSES)


def get_analysis(name: str) -> Analysis:
    _load_all()
    if name not in ANALYSES:
        raise KeyError(f"unknown analysis {name!r}; available: {', '.join(sorted(ANALYSES))}")
    return ANALYSES[name]


def _load_all() -> None:
    """Import the modules that register analyses (kept lazy: they pull in numba kernels)."""
    import importlib

    for module in ("tankfsi.shells.analysis", "tankfsi.timeloop"):
        importlib.import_module(module)


@register("mesh")
def mesh_analysis(case: Case, folder: RunFolder) -> dict:
    """Fuel and shell meshes (VTU), their picture, and mesh statistics."""
    from .mesh import tank_meshes
    from .mesh.io import write_meshes
    from .mesh.picture import write_mesh_picture

    folder.write_text("case.resolved.toml", resolved_toml(case))
    fuel, shell = tank_meshes(case)
    mesh_dir = folder.folder("mesh")
    write_meshes(fuel, shell, mesh_dir)
    write_mesh_picture(fuel, shell, mesh_dir / "mesh.png", title=case.title)
    summary = {"fuel_cells": len(fuel.cells), "fuel_nodes": len(fuel.points),
               "shell_elements": len(shell.elements), "shell_nodes": len(shell.points),
               "fuel_volume_m3": fuel.volume()}
    folder.log(f"mesh: {summary}")
    return summary
