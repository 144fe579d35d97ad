"""`tankfsi run`: the coupled FSI analysis."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from .common import (EXIT_UNAVAILABLE, CaseArg, OutputOpt, OverwriteOpt, QuietOpt, SetOpt, fail,
                     read_case)


def run(case_file: CaseArg, output: OutputOpt, set_: SetOpt = None,
        overwrite: OverwriteOpt = False, quiet: QuietOpt = False,
        checkpoint_every: Annotated[int, typer.Option(
            help="write a restart checkpoint every N steps (0: none)")] = 0,
        restart: Annotated[Path | None, typer.Option(
            help="continue from a checkpoint file of an earlier run")] = None) -> None:
    """Run the coupled fuel-structure analysis of a case and write results into OUTPUT."""
    case = read_case(case_file, set_)
    fail(f"the coupled solver is not available in this version of tankfsi (case "
         f"{case_file} is valid: {len(case.geometry().baffles)} baffle(s)); use `tankfsi mesh` "
         "to prepare meshes. Nothing was written.", EXIT_UNAVAILABLE)
