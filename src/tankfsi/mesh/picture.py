"""PNG picture of the meshes. Axisymmetric: the whole tank meridian and a zoom on a baffle
edge. 3D: a cut-away view (one quadrant removed: the fuel mesh on the two cut planes, the
shells of the other three quadrants, the baffles visible inside) and the O-grid cross-section.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.collections import LineCollection, PolyCollection
from matplotlib.colors import to_rgba
from matplotlib.figure import Figure
from matplotlib.patches import Circle
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from ..plots import save_figure
from ..plots3d import frame_tank_axes
from .cartesian3d import HEX_FACES
from .core import FuelMesh, ShellMesh


def _draw(ax, fuel: FuelMesh, shell: ShellMesh, mirror: bool) -> None:
    for sign in ((1, -1) if mirror else (1,)):
        xy = fuel.points[fuel.cells].copy()
        xy[..., 0] *= sign
        ax.add_collection(PolyCollection(xy, facecolors="#dcecf8" if sign > 0 else "#eef5fb",
                                         edgecolors="#4a7bb0", linewidths=0.15))
        segs = shell.points[shell.elements].copy()
        segs[..., 0] *= sign
        ax.add_collection(LineCollection(segs, colors="#b03a2e", linewidths=1.6))
    ax.set_aspect("equal")
    ax.autoscale_view()


def write_mesh_picture(fuel: FuelMesh, shell: ShellMesh, path: Path, title: str = "") -> None:
    if fuel.space.dim == 3:
        return _write_3d_picture(fuel, shell, path, title)
    fig = Figure(figsize=(10, 7))
    axes = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1, 1.2]})
    _draw(axes[0], fuel, shell, mirror=True)
    axes[0].set_title(title or "tank meridian (fuel blue, shells red)")
    axes[0].set_xlabel("r (m)")
    axes[0].set_ylabel("z (m)")
    _draw(axes[1], fuel, shell, mirror=False)
    baffle_parts = [n for n in shell.parts if n.startswith("baffle")]
    wet = [n for n in baffle_parts if f"{n}_lower" in fuel.tags]  # a wet baffle if any (D141)
    baffle_parts = wet + [n for n in baffle_parts if n not in wet]
    if baffle_parts:
        nodes = shell.part_nodes(baffle_parts[0])
        r_edge, z_edge = shell.points[nodes[0]]
        axes[1].set_title(f"zoom: free edge of {baffle_parts[0]} and wall junction")
    else:
        r_edge, z_edge = shell.points[shell.supports["bottom_edge"][0]]
        axes[1].set_title("zoom: bottom edge (plate or head junction)")
    half = 0.04
    axes[1].set_xlim(r_edge - half, r_edge + half)
    axes[1].set_ylim(z_edge - half, z_edge + half)
    axes[1].set_xlabel("r (m)")
    save_figure(fig, path, dpi=130, tight=True)


# ----------------------------------------------------------------------------------------------
# 3D

FUEL_FACE, FUEL_EDGE = "#dcecf8", "#4a7bb0"
SHELL_COLOURS = {"bottom": "#c9a9a3", "wall": "#e8d3cf", "top": "#e8d3cf"}
BAFFLE_COLOUR = "#b03a2e"


def _cut_faces(fuel: FuelMesh) -> np.ndarray:
    """Fuel faces on the cut planes of the removed quadrant x > 0, y < 0: x = 0 (y <= 0) seen
    from the cells at x < 0, y = 0 (x >= 0) seen from the cells at y > 0."""
    p = fuel.points
    near = np.flatnonzero(((p[fuel.cells, 0] == 0.0) | (p[fuel.cells, 1] == 0.0)).any(axis=1))
    cells = fuel.cells[near]
    centre = p[cells].mean(axis=1)
    x = p[cells[:, HEX_FACES]]  # (nc, 6, 4, 3)
    on_x = np.all(x[..., 0] == 0.0, axis=-1) & np.all(x[..., 1] <= 0.0, axis=-1)
    on_y = np.all(x[..., 1] == 0.0, axis=-1) & np.all(x[..., 0] >= 0.0, axis=-1)
    keep = (on_x & (centre[:, None, 0] < 0)) | (on_y & (centre[:, None, 1] > 0))
    return x[keep]


def _write_3d_picture(fuel: FuelMesh, shell: ShellMesh, path: Path, title: str) -> None:
    fig = Figure(figsize=(12, 6.5))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    cut = _cut_faces(fuel)
    polygons, colours = [cut], [to_rgba(FUEL_FACE, 0.35)] * len(cut)
    centre = shell.points[shell.elements].mean(axis=1)
    kept = ~((centre[:, 0] > 0) & (centre[:, 1] < 0))
    for name, tag in shell.parts.items():
        if name == "top":
            continue  # it would hide the inside
        chosen = kept & (shell.element_part == tag)
        polygons.append(shell.points[shell.elements[chosen]])
        colours += [to_rgba(SHELL_COLOURS.get(name, BAFFLE_COLOUR))] * int(chosen.sum())
    polygons = np.concatenate(polygons)
    ax.add_collection3d(Poly3DCollection(polygons, facecolors=colours, edgecolors=FUEL_EDGE,
                                         linewidths=0.1 if len(polygons) > 20000 else 0.25))
    R = float(np.hypot(shell.points[:, 0], shell.points[:, 1]).max())
    H = float(shell.points[:, 2].max())
    for axis, (lo, hi) in zip((ax.xaxis, ax.yaxis, ax.zaxis), ((-R, R), (-R, R), (0.0, H))):
        axis.set_ticks([lo, 0.5 * (lo + hi), hi])
    frame_tank_axes(ax, R, H)
    ax.set_title("cut-away: fuel on the cut planes (blue), wall, bottom, baffles (red)")
    _cross_section(fig.add_subplot(1, 2, 2), fuel, shell)
    save_figure(fig, path, title=title, dpi=130)


def _cross_section(ax, fuel: FuelMesh, shell: ShellMesh) -> None:
    """The O-grid of the fuel cross-section (the bottom faces) and the baffle hole circles."""
    quads = fuel.points[fuel.facets_of("bottom")][..., :2]
    ax.add_collection(PolyCollection(quads, facecolors=FUEL_FACE, edgecolors=FUEL_EDGE,
                                     linewidths=0.3))
    for name in shell.supports:
        if name.startswith("baffle") and name.endswith("_edge"):
            r = float(np.hypot(*shell.points[shell.supports[name][0], :2]))
            ax.add_patch(Circle((0, 0), r, fill=False, color=BAFFLE_COLOUR, linewidth=1.2))
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("fuel cross-section (O-grid), baffle holes (red)")
