"""The coupled FSI analysis (`tankfsi run`, sweeps' "run"): build the model of the case, advance
it to the end time by the loop of the paper's Figure 3 (`tankfsi.timeloop`), and record as it
goes (`tankfsi.recorder`: history, fields, checkpoints, summary, figures)."""

from __future__ import annotations

import time
from pathlib import Path

from ..case import Case
from ..model import build_model
from ..recorder import Recorder
from ..runfolder import RunFolder
from ..timeloop import RunDiverged, run_steps
from . import check_model, register


@register("run")
def run_analysis(case: Case, folder: RunFolder, progress=None, checkpoint_every: int = 0,
                 restart: Path | None = None) -> dict:
    """The coupled FSI analysis of a case (`tankfsi run`); see `recorder` for the outputs."""
    check_model(case, "run")
    started = time.perf_counter()
    model = build_model(case)
    recorder = Recorder(case, folder, model, checkpoint_every, restart)
    if restart is not None:
        folder.log(f"continuing to t = {case.numerics.end_time} s")
    try:
        run_steps(model, case.numerics.end_time, recorder.stop_times(),
                  lambda info: recorder.after_step(info, progress),
                  on_remesh=recorder.on_remesh)
    except RunDiverged as err:
        recorder.finish("diverged", str(err), time.perf_counter() - started)
        raise
    except Exception as err:  # an unforeseen error: keep what the run computed (D149)
        try:
            recorder.finish("failed", f"{type(err).__name__}: {err}",
                            time.perf_counter() - started)
        except Exception:  # the model may be half-updated: the original error matters
            pass
        raise
    return recorder.finish("completed", "", time.perf_counter() - started)
