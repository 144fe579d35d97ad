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
