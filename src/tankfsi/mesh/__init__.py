"""Meshes of the tank: fuel region and shell structure (see `core` for the data structures)."""

from .core import FuelMesh, ShellMesh
from .axisymmetric import tank_meshes

__all__ = ["FuelMesh", "ShellMesh", "tank_meshes"]
