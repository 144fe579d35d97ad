"""`tankfsi check` and `tankfsi mesh`."""

from __future__ import annotations

from ..case import resolved_toml
from ..mesh import tank_meshes
from ..mesh.io import write_meshes
from ..mesh.picture import write_mesh_picture
from .common import (CaseArg, OutputOpt, OverwriteOpt, QuietOpt, SetOpt, open_folder, out,
                     read_case)


def check(case_file: CaseArg, set_: SetOpt = None) -> None:
    """Validate a case file and print the resolved case (every default filled in)."""
    case = read_case(case_file, set_)
    out.print(resolved_toml(case), highlight=False, markup=False)


def mesh(case_file: CaseArg, output: OutputOpt, set_: SetOpt = None,
         overwrite: OverwriteOpt = False, quiet: QuietOpt = False) -> None:
    """Write the fuel and structure meshes (VTU for ParaView) and a PNG picture of them."""
    case = read_case(case_file, set_)
    folder = open_folder(output, overwrite)
    folder.write_text("case.resolved.toml", resolved_toml(case))
    fuel, shell = tank_meshes(case)
    mesh_dir = folder.folder("mesh")
    write_meshes(fuel, shell, mesh_dir)
    write_mesh_picture(fuel, shell, mesh_dir / "mesh.png", title=case.title)
    folder.log(f"mesh: {len(fuel.cells)} fuel cells, {len(fuel.points)} fuel nodes, "
               f"{len(shell.elements)} shell elements; fuel volume {fuel.volume():.12g} m^3")
    if not quiet:
        out.print(f"fuel: {len(fuel.cells)} quads, {len(fuel.points)} nodes, volume "
                  f"{fuel.volume():.9g} m^3; shell: {len(shell.elements)} elements, "
                  f"{len(shell.points)} nodes -> {mesh_dir}")
