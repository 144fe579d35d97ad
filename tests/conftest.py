from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CASES = ROOT / "cases"


@pytest.fixture
def cases_dir() -> Path:
    return CASES


def restart_copy(run: Path, tmp_path: Path, step: int, every: int) -> Path:
    """Copy a finished run folder and restart the copy from its checkpoint at `step` through
    the CLI (checkpointing every `every` steps, as the original did)."""
    import shutil

    from typer.testing import CliRunner

    from tankfsi.cli import app

    copy = tmp_path / "copy"
    shutil.copytree(run, copy)
    result = CliRunner().invoke(app, ["run", "--restart",
                                      str(copy / "checkpoints" / f"step_{step:07d}.npz"),
                                      "--checkpoint-every", str(every), "--quiet"])
    assert result.exit_code == 0, result.output
    return copy


@pytest.fixture(scope="module")
def quick_model(request):
    """The quick case's model after 30 steps (one per test module that asks for it)."""
    from tankfsi.case import load_case
    from tankfsi.model import build_model
    from tankfsi.timeloop import advance, next_time_step

    case = load_case(request.config.rootpath / "cases" / "quick.toml")
    model = build_model(case)
    for _ in range(30):
        advance(model, next_time_step(model, case.numerics.end_time))
    return model
