"""The `tankfsi` command line. One module per group of commands."""

from __future__ import annotations

import typer

from . import mesh as _mesh
from . import optimize as _optimize
from . import paper as _paper
from . import run as _run
from . import structure as _structure
from . import sweep as _sweep

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="tankfsi: fluid-structure dynamics of baffled fuel tanks (SI units).")

app.command()(_mesh.check)
app.command()(_mesh.mesh)
app.command()(_run.run)
app.command()(_structure.static)
app.command()(_structure.modes)
app.command()(_sweep.sweep)
app.command()(_paper.paper)
app.command()(_optimize.optimize)


def main() -> None:
    app()
