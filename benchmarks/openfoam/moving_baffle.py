"""Benchmark 2 of issue 12 in an independent code: the fuel alone driven by a coupled run's
recorded wall motions, OpenFOAM (Debian package `openfoam`, ESI v1912) pimpleFoam on an
axisymmetric wedge with the mesh moving (docs/baffle-damping.md, D76-D78).

The record comes from `python benchmarks/baffle_damping.py record -o REC.npz` (the coupled
one-baffle paper case): the displacement of the fuel's wall nodes at every time level. Here
the bottom, the cylindrical wall and both faces of the baffle (zero thickness: two wall patches
on coincident faces, as our slit, D72) get that displacement as a prescribed
pointDisplacement (timeVaryingMappedFixedValue with a snapshot at every time step, taken from a
cubic spline in time of the record, linear along the wall between the recorded nodes, the
same motion as `baffle_damping.py prescribed`); the mesh follows by displacementLaplacian
(dynamicMotionSolverFvMesh, diffusivity quadratic in the inverse distance from the moving
walls); the walls are movingWallVelocity (no slip on the moving face). The flat top z = 0.9 m
is a p = 0 section (pressureInletOutletVelocity) as in benchmark 1, stretched radially with the
wall; no body force (with a p = 0 top at fixed height a uniform body force adds only a
hydrostatic pressure, whose work on the walls cancels the body force's work on the fuel, D77).
From rest, fixed time step, backward time stepping, linear-upwind convection, 2 PISO
correctors, correctPhi.

Absorbed energy E(t) = int P_walls dt - K - int (kinetic-energy flux out of the top) dt, with
P_walls = -rho sum_f p_f A_f v_f . n_f on the moving patches (p kinematic, written on the
faces every step; v the prescribed wall velocity; n outward) and K = rho/2 int |U|^2 dV, both
times 360 / wedge angle:

    python benchmarks/openfoam/moving_baffle.py REC.npz --h 0.01 --baffle moving -o DIR

--baffle rigid holds the baffle still (bottom and wall move); --baffle moving-thick and
rigid-thick use the paper's 3 mm plate (the cells of the plate removed, as benchmark 1's
'thick'; moving: every point of its faces displaced as the recorded baffle at its radius, the
power from each face's area vector); --baffle none removes it,
--rigid-wall holds the cylindrical wall still. Runs serially under `nice`; the last printed
line is a JSON object with the absorbed energy.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fuel_only import (FILL, FV_SCHEMES, HEADER, RADIUS, RHO, WEDGE_DEG,  # noqa: E402
                       block_mesh_dict)

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from baffle_damping import load_record, part_coordinate  # noqa: E402

BAFFLE_FACES = ("baffle_lower", "baffle_upper")
# outward normal (from the fuel) of each wall patch: (component of (u_r, u_z), sign)
NORMAL = {"bottom": (1, -1.0), "baffle_lower": (1, 1.0), "baffle_upper": (1, -1.0),
          "wall": (0, 1.0)}
MOVING_BC = ("type timeVaryingMappedFixedValue; offset (0 0 0); setAverage false; "
             "value uniform (0 0 0);")
FIXED_BC = "type fixedValue; value uniform (0 0 0);"


def foam(case: Path, app: str, *args):
    """Runs an OpenFOAM application in the case folder (the point-patch
    timeVaryingMappedFixedValue of v1912 reads constant/boundaryData relative to the working
    directory)."""
    env = dict(os.environ, WM_PROJECT_DIR="/usr/share/openfoam")
    with open(case / f"log.{app}", "w") as log:
        subprocess.run(["nice", "-n", "10", app, *args], cwd=case, env=env, stdout=log,
                       stderr=subprocess.STDOUT, check=True)


def fields(walls, moving):
    """pointDisplacement, U and p; `walls`: the wall patches, `moving`: those prescribed
    (plus 'top' when the wall moves)."""
    bc = lambda name: MOVING_BC if name in moving else FIXED_BC
    D = (HEADER.format(cls="pointVectorField", obj="pointDisplacement")
         + "dimensions [0 1 0 0 0 0 0];\ninternalField uniform (0 0 0);\nboundaryField {\n"
         + "".join(f"{w} {{ {bc(w)} }}\n" for w in (*walls, "top"))
         # the axis sliver (r = 1e-5 m) slides along z only: a plain slip let its points
         # cross the axis (3.7e-5 m at 10 ms on the 0.01 m mesh: inverted cells)
         + "axis { type fixedNormalSlip; n (1 0 0); value uniform (0 0 0); }\n"
         "front { type wedge; }\nback { type wedge; }\n}\n")
    U = (HEADER.format(cls="volVectorField", obj="U") + "dimensions [0 1 -1 0 0 0 0];\n"
         "internalField uniform (0 0 0);\nboundaryField {\n"
         + "".join(f"{w} {{ type movingWallVelocity; value uniform (0 0 0); }}\n"
                   for w in walls)
         + "top { type pressureInletOutletVelocity; value uniform (0 0 0); }\n"
         "axis { type slip; }\nfront { type wedge; }\nback { type wedge; }\n}\n")
    p = (HEADER.format(cls="volScalarField", obj="p") + "dimensions [0 2 -2 0 0 0 0];\n"
         "internalField uniform 0;\nboundaryField {\n"
         + "".join(f"{w} {{ type fixedFluxPressure; value uniform 0; }}\n" for w in walls)
         + "top { type fixedValue; value uniform 0; }\naxis { type zeroGradient; }\n"
         "front { type wedge; }\nback { type wedge; }\n}\n")
    return D, U, p


def dynamic_mesh(walls) -> str:
    return HEADER.format(cls="dictionary", obj="dynamicMeshDict") + f"""
dynamicFvMesh dynamicMotionSolverFvMesh;
motionSolverLibs (fvMotionSolvers);
motionSolver displacementLaplacian;
displacementLaplacianCoeffs {{ diffusivity quadratic inverseDistance ({' '.join(walls)}); }}
"""


FV_SOLUTION = HEADER.format(cls="dictionary", obj="fvSolution") + """
solvers {
  p { solver GAMG; smoother DICGaussSeidel; tolerance 1e-8; relTol 0.01; }
  pFinal { $p; relTol 0; }
  "pcorr.*" { solver GAMG; smoother DICGaussSeidel; tolerance 1e-8; relTol 0; }
  "(U|UFinal)" { solver smoothSolver; smoother symGaussSeidel; tolerance 1e-9; relTol 0; }
  "cellDisplacement.*" { solver GAMG; smoother GaussSeidel; tolerance 1e-10; relTol 0; }
}
PIMPLE { momentumPredictor yes; nOuterCorrectors 1; nCorrectors 2;
         nNonOrthogonalCorrectors 0; correctPhi yes; moveMeshOuterCorrectors no; }
"""


def control_dict(dt, end, powered):
    pressure = "".join(f"""
  pressure_{name} {{ type surfaceFieldValue; libs ("libfieldFunctionObjects.so");
             regionType patch; name {name}; operation none; fields (p);
             writeFields true; surfaceFormat raw; writeControl timeStep; writeInterval 1;
             log false; }}""" for name in powered)
    return HEADER.format(cls="dictionary", obj="controlDict") + f"""
application pimpleFoam; startFrom startTime; startTime 0; stopAt endTime;
endTime {end:.12g}; deltaT {dt:.12g}; writeControl runTime; writeInterval {end:.12g};
purgeWrite 1; writeFormat ascii; writePrecision 10; timeFormat general; timePrecision 10;
runTimeModifiable false; adjustTimeStep no;
functions {{
  magSqrU {{ type magSqr; libs ("libfieldFunctionObjects.so"); field U;
             writeControl writeTime; executeControl timeStep; executeInterval 1; }}
  kinetic {{ type volFieldValue; libs ("libfieldFunctionObjects.so"); fields (magSqr(U));
             operation volIntegrate; regionType all; writeFields false;
             writeControl timeStep; writeInterval 1; log false; }}
  topKEflux {{ type surfaceFieldValue; libs ("libfieldFunctionObjects.so");
             regionType patch; name top; operation weightedSum; weightField phi;
             fields (magSqr(U)); writeFields false; writeControl timeStep; writeInterval 1;
             log false; }}{pressure}
}}
"""


def read_foam_list(path: Path) -> str:
    """The text between the outer parentheses of an ascii OpenFOAM list file."""
    text = re.sub(r"//.*", "", path.read_text())
    text = text[text.index("}", text.index("FoamFile")) + 1:] if "FoamFile" in text else text
    return text[text.index("(") + 1:text.rindex(")")]


def patch_faces(case: Path, patch: str) -> tuple[np.ndarray, list[list[int]]]:
    """Mesh points and the vertex lists of the faces of `patch` (constant/polyMesh, ascii)."""
    mesh = case / "constant" / "polyMesh"
    pts = np.array([[float(x) for x in m.split()] for m in
                    re.findall(r"\(([^()]+)\)", read_foam_list(mesh / "points"))])
    faces = [[int(x) for x in m.split()] for m in
             re.findall(r"\d+\(([^()]+)\)", read_foam_list(mesh / "faces"))]
    boundary = (mesh / "boundary").read_text()
    block = re.search(rf"\b{patch}\s*\{{([^}}]*)\}}", boundary).group(1)
    n = int(re.search(r"nFaces\s+(\d+)", block).group(1))
    start = int(re.search(r"startFace\s+(\d+)", block).group(1))
    return pts, faces[start:start + n]


def patch_points(case: Path, patch: str) -> np.ndarray:
    """Co-ordinates of the points of `patch`."""
    pts, faces = patch_faces(case, patch)
    return pts[sorted({v for f in faces for v in f})]


def along(patch: str, xyz: np.ndarray) -> np.ndarray:
    """Co-ordinate along a patch: z on the cylindrical wall, the radius elsewhere."""
    return xyz[:, 2] if patch == "wall" else np.hypot(xyz[:, 0], xyz[:, 1])


def face_centres_areas(case: Path, patch: str) -> tuple[np.ndarray, np.ndarray]:
    """Centre (x, y, z) and area of every face of `patch` on the initial mesh, sorted along the
    patch; the quadrilaterals' area by the cross product of the diagonals."""
    pts, faces = patch_faces(case, patch)
    quads = pts[np.array(faces)]
    area = 0.5 * np.linalg.norm(np.cross(quads[:, 2] - quads[:, 0], quads[:, 3] - quads[:, 1]),
                                axis=1)
    centre = quads.mean(axis=1)
    order = np.argsort(along(patch, centre))
    return centre[order], area[order]


def part_for_patch(patch: str) -> str:
    """The recorded wall part that drives the patch (the top follows the wall at z = H_F)."""
    return {"bottom": "bottom", "baffle_lower": "baffle1_lower", "baffle_upper": "baffle1_upper",
            "baffle": "baffle1_lower", "wall": "wall", "top": "wall"}[patch]


def interpolation_matrix(s: np.ndarray, s_rec: np.ndarray) -> np.ndarray:
    """Linear interpolation in s from the recorded nodes s_rec (sorted) to the points s."""
    return np.array([np.interp(s, s_rec, np.eye(len(s_rec))[j]) for j in range(len(s_rec))]).T


def patch_motion(record: dict, patch: str, xyz: np.ndarray):
    """Functions t -> (n, 2) displacement and velocity (u_r, u_z) at the points xyz (n, 3) of
    `patch`, from a cubic spline in t of the recorded part (not-a-knot, as
    `baffle_damping.SplineWall`), linear along the wall between the recorded nodes: bottom and
    baffle faces as recorded; the wall radially only (its recorded axial motion is the shell's,
    micrometres, plus the sliding contact node's, which is not a wall motion); the top stretched
    radially with the wall's motion at z = H_F (u_r = u_r,wall(H_F) r/R) so that the corner
    point agrees."""
    part = part_for_patch(patch)
    ref, disp = record["parts"][part]
    s_rec = part_coordinate(part, ref)
    order = np.argsort(s_rec)
    spline = CubicSpline(record["t"], disp[:, order, :], axis=0)
    s_rec = s_rec[order]
    if patch == "top":
        r = np.hypot(xyz[:, 0], xyz[:, 1])
        W = interpolation_matrix(np.full(len(xyz), FILL), s_rec) * (r / RADIUS)[:, None]
    else:
        W = interpolation_matrix(along(patch, xyz), s_rec)
    mask = np.array([1.0, 0.0]) if patch in ("wall", "top") else np.ones(2)
    return (lambda t: (W @ spline(t)) * mask), (lambda t: (W @ spline(t, 1)) * mask)


def write_boundary_data(case: Path, record: dict, patch: str, times: np.ndarray) -> float:
    """constant/boundaryData/<patch>: the patch points and one pointDisplacement snapshot per
    time step (`patch_motion`), the axisymmetric (u_r, u_z) rotated onto the wedge's front and
    back planes. Returns the largest |displacement| written, m."""
    pts = np.unique(np.round(patch_points(case, patch), 12), axis=0)  # duplicated slit points
    displacement, _ = patch_motion(record, patch, pts)
    root = case / "constant" / "boundaryData" / patch
    root.mkdir(parents=True, exist_ok=True)
    (root / "points").write_text(f"{len(pts)}\n(\n" + "\n".join(
        f"({x:.12g} {y:.12g} {z:.12g})" for x, y, z in pts) + "\n)\n")
    radial = pts[:, :2] / np.hypot(pts[:, 0], pts[:, 1])[:, None]
    largest = 0.0
    for t in times:
        d = displacement(t)
        vec = np.column_stack([d[:, 0:1] * radial, d[:, 1]])
        largest = max(largest, float(np.abs(vec).max()))
        folder = root / f"{t:.10g}"
        folder.mkdir(exist_ok=True)
        (folder / "pointDisplacement").write_text(f"{len(vec)}\n(\n" + "\n".join(
            f"({a:.10e} {b:.10e} {c:.10e})" for a, b, c in vec) + "\n)\n")
    return largest


def write_case(case: Path, record: dict, h, grading, baffle, rigid_wall, dt, end,
               convection="linearUpwind"):
    """The case folder; returns (cells, the wall patches with a prescribed motion)."""
    for d in ("system", "constant", "0"):
        (case / d).mkdir(parents=True, exist_ok=True)
    thick = baffle in ("rigid-thick", "moving-thick")
    kind = "none" if baffle == "none" else "thick" if thick else "thin"
    bmd, cells = block_mesh_dict(h, grading, kind, split_baffle=True)
    (case / "system" / "blockMeshDict").write_text(bmd)
    walls = ("bottom", "wall") + (() if baffle == "none" else ("baffle",) if thick
                                  else BAFFLE_FACES)
    powered = ("bottom",) + (() if rigid_wall else ("wall",)) + (
        BAFFLE_FACES if baffle == "moving" else ("baffle",) if baffle == "moving-thick" else ())
    (case / "system" / "controlDict").write_text(control_dict(dt, end, powered))
    schemes = FV_SCHEMES if convection == "linearUpwind" else FV_SCHEMES.replace(
        "Gauss linearUpwind grad(U)", "Gauss linear")
    (case / "system" / "fvSchemes").write_text(schemes + "fluxRequired { default no; p; pcorr; }\n")
    (case / "system" / "fvSolution").write_text(FV_SOLUTION)
    (case / "constant" / "dynamicMeshDict").write_text(dynamic_mesh(walls))
    (case / "constant" / "transportProperties").write_text(
        HEADER.format(cls="dictionary", obj="transportProperties")
        + f"transportModel Newtonian;\nnu {record['nu']:.12g};\n")
    (case / "constant" / "turbulenceProperties").write_text(
        HEADER.format(cls="dictionary", obj="turbulenceProperties") + "simulationType laminar;\n")
    prescribed = powered + (() if rigid_wall else ("top",))
    for name, text in zip(("pointDisplacement", "U", "p"), fields(walls, prescribed)):
        (case / "0" / name).write_text(text)
    return cells, powered, prescribed


def wall_power(case: Path, record: dict, patch: str) -> tuple[np.ndarray, np.ndarray]:
    """(t, P(t)): the power the moving patch delivers to the fuel at the time levels,
    P = -rho sum_f p_f A_f v(s_f, t) . n_f, p the face pressure written every step (raw surface
    files; kinematic), v the prescribed wall velocity (`patch_motion`: the spline's time
    derivative, the motion the mesh follows) at the face centre, n the outward normal of the
    nearly flat patch (NORMAL), A_f from the initial mesh; times 360/wedge angle."""
    centre, area = face_centres_areas(case, patch)
    _, velocity = patch_motion(record, patch, centre)
    component, sign = NORMAL[patch]
    rows = []
    for folder in (case / "postProcessing" / f"pressure_{patch}" / "surface").iterdir():
        data = np.loadtxt(next(folder.glob("*.raw")), comments="#", ndmin=2)
        data = data[np.argsort(along(patch, data[:, :3]))]
        t = float(folder.name)
        v_n = sign * velocity(t)[:, component]
        rows.append((t, -RHO * float((data[:, 3] * area * v_n).sum())))
    out = np.array(sorted(rows))
    return out[:, 0], out[:, 1] * 360.0 / WEDGE_DEG


def thick_plate_power(case: Path, record: dict) -> tuple[np.ndarray, np.ndarray]:
    """(t, P(t)) of the 3 mm plate moving with the recorded mid-surface motion (one patch
    'baffle': both faces and the edge face, every point displaced as the recorded baffle at
    its radius): P = -rho sum_f p_f (A n)_f . v_f with the outward area vector of each face
    (OpenFOAM's boundary faces point out of the fuel), faces matched to the pressure samples
    by the nearest displaced face centre; times 360/wedge angle."""
    from scipy.spatial import cKDTree

    pts, faces = patch_faces(case, "baffle")
    quads = pts[np.array(faces)]
    area = 0.5 * np.cross(quads[:, 2] - quads[:, 0], quads[:, 3] - quads[:, 1])
    centre = quads.mean(axis=1)
    displacement, velocity = patch_motion(record, "baffle", centre)
    radial = centre[:, :2] / np.hypot(centre[:, 0], centre[:, 1])[:, None]
    to_3d = lambda u: np.column_stack([u[:, 0:1] * radial, u[:, 1]])
    rows = []
    for folder in (case / "postProcessing" / "pressure_baffle" / "surface").iterdir():
        data = np.loadtxt(next(folder.glob("*.raw")), comments="#", ndmin=2)
        t = float(folder.name)
        _, k = cKDTree(data[:, :3]).query(centre + to_3d(displacement(t)))
        v_n = (to_3d(velocity(t)) * area).sum(axis=1)
        rows.append((t, -RHO * float((data[k, 3] * v_n).sum())))
    out = np.array(sorted(rows))
    return out[:, 0], out[:, 1] * 360.0 / WEDGE_DEG


def cumulative(t: np.ndarray, f: np.ndarray) -> np.ndarray:
    """int_0^t f dt by the trapezoidal rule, f(0) = 0 (from rest)."""
    tt, ff = np.r_[0.0, t], np.r_[0.0, f]
    return np.cumsum(0.5 * np.diff(tt) * (ff[1:] + ff[:-1]))


def read_series(path: Path) -> np.ndarray:
    """Rows (t, value) of a function-object .dat file (the header repeats when the mesh moves)."""
    rows = [line.split()[:2] for line in path.read_text().splitlines()
            if line.strip() and line[0] != "#"]
    return np.array([[float(x) for x in r] for r in rows])


def post(case: Path, record: dict, powered, report_every: float) -> dict:
    """Absorbed energy (J): the moving walls' cumulative work (trapezoidal rule over the time
    levels) minus K = rho/2 int |U|^2 dV minus the kinetic energy carried out through the top
    (p = 0 there: no pressure work), every report_every; times 360/wedge angle."""
    scale = 360.0 / WEDGE_DEG
    pp = case / "postProcessing"
    series = lambda name, kind: read_series(next((pp / name).glob(f"*/{kind}.dat")))
    K = series("kinetic", "volFieldValue")
    t, kin = K[:, 0], 0.5 * RHO * scale * K[:, 1]
    work = {}
    for name in powered:
        tp, power = (thick_plate_power(case, record) if name == "baffle"
                     else wall_power(case, record, name))
        work[name] = np.interp(t, tp, cumulative(tp, power))
    out_flux = cumulative(t, 0.5 * RHO * scale * series("topKEflux", "surfaceFieldValue")[:, 1])
    absorbed = sum(work.values()) - kin - out_flux
    marks = np.arange(report_every, t[-1] + 1e-9, report_every)
    at = lambda f: [float(np.interp(m, t, f)) for m in marks]
    return {"absorbed": float(absorbed[-1]), "absorbed_by_10ms": at(absorbed),
            **{f"work_{k}": float(v[-1]) for k, v in work.items()},
            "work_by_10ms": at(sum(work.values())), "kinetic_by_10ms": at(kin),
            "kinetic_end": float(kin[-1]), "kinetic_out_top": float(out_flux[-1]),
            "peak_kinetic": float(kin.max()), "t_end": float(t[-1])}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("record", help="record file of `baffle_damping.py record` (.npz)")
    ap.add_argument("--h", type=float, default=0.01, help="element size, m")
    ap.add_argument("--grading", type=float, default=0.25)
    ap.add_argument("--baffle", choices=["moving", "rigid", "moving-thick", "rigid-thick",
                                         "none"], default="moving",
                    help="*-thick: the paper's 3 mm plate instead of a zero-thickness one")
    ap.add_argument("--rigid-wall", action="store_true", help="hold the cylindrical wall still")
    ap.add_argument("--dt", type=float, default=1e-4, help="fixed time step, s")
    ap.add_argument("--end-time", type=float, default=0.06)
    ap.add_argument("--scale", type=float, default=1.0, help="factor on the recorded motion")
    ap.add_argument("--convection", choices=["linearUpwind", "linear"], default="linearUpwind",
                    help="div(phi,U) scheme (linear: central differences)")
    ap.add_argument("-o", "--output", required=True, help="case folder (overwritten)")
    args = ap.parse_args(argv)
    record = load_record(args.record, args.scale)
    record["nu"] = 8.15e-4 / RHO  # Table I: mu / rho_F
    case = Path(args.output)
    if case.exists():
        shutil.rmtree(case)
    steps = int(round(args.end_time / args.dt))
    times = args.dt * np.arange(steps + 2)
    cells, powered, prescribed = write_case(case, record, args.h, args.grading, args.baffle,
                                            args.rigid_wall, args.dt, steps * args.dt,
                                            args.convection)
    start = time.perf_counter()
    foam(case, "blockMesh")
    largest = {p: write_boundary_data(case, record, p, times) for p in prescribed}
    foam(case, "pimpleFoam")
    wall = time.perf_counter() - start
    print(json.dumps({"code": "OpenFOAM v1912 pimpleFoam, moving mesh", "h": args.h,
                      "grading": args.grading, "baffle": args.baffle, "scale": args.scale,
                      "convection": args.convection,
                      "wall_moves": not args.rigid_wall, "dt": args.dt, "cells": cells,
                      "record_h": record["meta"].get("h"),
                      "coupled_loss": record["meta"].get("coupled_loss"),
                      "largest_displacement": largest, **post(case, record, powered, 0.01),
                      "wall_s": wall, "load": os.getloadavg()[0]}))


if __name__ == "__main__":
    main()
