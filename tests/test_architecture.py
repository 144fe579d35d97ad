"""The package's structure (docs/architecture.md): every module imports on its own (no import
cycle that only works in one order), no function-local import of a tankfsi module outside the
CLI (which imports lazily to start fast), the wings (fuel, shells, ALE) do not import each
other, and the dimension lives in the space object and the element kernels."""

import ast
import re
import subprocess
import sys
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src" / "tankfsi"
MODULES = sorted(".".join(("tankfsi",) + p.relative_to(SRC).with_suffix("").parts)
                 .removesuffix(".__init__") for p in SRC.rglob("*.py")
                 if p.name != "__main__.py")  # runs the CLI when imported


def test_every_module_imports_on_its_own():
    """Each module is imported first, with no tankfsi module loaded before it."""
    script = (
        "import importlib, sys\n"
        f"failed = []\nfor name in {MODULES!r}:\n"
        "    for m in [m for m in sys.modules if m == 'tankfsi' or m.startswith('tankfsi.')]:\n"
        "        del sys.modules[m]\n"
        "    try:\n        importlib.import_module(name)\n"
        "    except Exception as err:\n        failed.append(f'{name}: {err!r}')\n"
        "print('\\n'.join(failed))\nsys.exit(1 if failed else 0)\n")
    result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                            timeout=600)
    assert result.returncode == 0, result.stdout + result.stderr


def _imports(path: Path):
    """(inside a function?, absolute module name) of every import of a source file."""
    tree = ast.parse(path.read_text())
    package = ".".join(("tankfsi",) + path.relative_to(SRC).parent.parts)
    local = {id(n) for f in ast.walk(tree) if isinstance(f, (ast.FunctionDef,
                                                               ast.AsyncFunctionDef))
             for n in ast.walk(f) if isinstance(n, (ast.Import, ast.ImportFrom))}
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield id(node) in local, alias.name
        elif isinstance(node, ast.ImportFrom):
            base = package.split(".")
            if node.level:
                base = base[: len(base) - node.level + 1]
                name = ".".join(base + ([node.module] if node.module else []))
            else:
                name = node.module
            yield id(node) in local, name


# imported inside functions for their cost, each measured where it is imported (D80):
LAZY = {"tankfsi.plots": "matplotlib, 0.45 s", "tankfsi.plots3d": "matplotlib (mplot3d)",
        "tankfsi.mesh.grading": "gmsh through mesh/",
        "tankfsi.shells.quad.picture": "matplotlib with mplot3d"}


def test_no_function_local_imports_of_the_package_outside_the_cli():
    """Only the CLI (start-up time) and the heavy modules of LAZY are imported inside
    functions: no function-local import stands in for a broken import cycle."""
    offenders = [f"{p.relative_to(SRC)}: {name}" for p in SRC.rglob("*.py")
                 if "cli" not in p.relative_to(SRC).parts
                 for inside, name in _imports(p)
                 if inside and name.startswith("tankfsi") and name not in LAZY]
    assert not offenders, offenders


def test_the_wings_do_not_import_each_other():
    wings = ("fuel", "shells", "ale")
    for wing in wings:
        for p in (SRC / wing).rglob("*.py"):
            for _, name in _imports(p):
                others = [w for w in wings if w != wing and name.startswith(f"tankfsi.{w}")]
                assert not others, f"{p.relative_to(SRC)} imports {name}"


def test_the_dimension_lives_in_the_space_and_the_kernels():
    """No `dim=2`, hand-written 2 pi r or second TWO_PI outside space.py, units.py and the
    element kernels (fuel/kernels, cells, the axisymmetric and the quadrilateral shell
    elements)."""
    allowed = {"space.py", "units.py"}
    kernel_dirs = ("fuel/kernels", "cells", "shells/quad")  # element kernels (3D shell too)
    shell_element = {"shells/kinematics.py", "shells/loads.py", "shells/structure.py"}
    pattern = re.compile(r"dim=2\b|TWO_PI = |2(\.0)? \* (np|math)\.pi \* r\b|reshape\(-1, 3\)")
    offenders = []
    for p in SRC.rglob("*.py"):
        rel = p.relative_to(SRC).as_posix()
        if rel in allowed or rel in shell_element or rel.startswith(kernel_dirs):
            continue
        if rel in ("mesh/axisymmetric.py", "mesh/cartesian3d.py", "mesh/remesh.py"):
            continue  # the meshers read gmsh's (x, y, z) node array, each for its own space
        for k, line in enumerate(p.read_text().splitlines(), 1):
            if pattern.search(line):
                offenders.append(f"{rel}:{k}: {line.strip()}")
    assert not offenders, offenders
