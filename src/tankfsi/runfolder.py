"""Run folders: a fixed layout, every file written atomically (temporary name, then rename).

    OUT/case.resolved.toml   the case with every default filled in
    OUT/run.log              what the run did
    OUT/mesh/                fuel.vtu, structure.vtu, tags.json, mesh.png
    OUT/history.csv          probe time histories
    OUT/summary.json         peak values, frequencies, run facts
    OUT/fields.xdmf (+ .h5)  field snapshots
    OUT/plots/               PNG figures
    OUT/checkpoints/         restart files

An existing non-empty folder is refused unless the caller asks to overwrite it.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from contextlib import contextmanager
from datetime import datetime, timezone
from pathlib import Path


MARKER = ".tankfsi"
_UMASK = os.umask(0)
os.umask(_UMASK)
_FILE_MODE = 0o666 & ~_UMASK


class RunFolderError(RuntimeError):
    pass


@contextmanager
def atomic_path(target: Path):
    """Yield a temporary path beside `target`; rename it onto `target` if the block succeeds."""
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(prefix=f".{target.stem}.", suffix=target.suffix + ".tmp",
                                dir=target.parent)
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        os.chmod(tmp, _FILE_MODE)
        os.replace(tmp, target)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_text_atomic(target: Path, text: str) -> None:
    with atomic_path(target) as tmp:
        tmp.write_text(text)


class RunFolder:
    """The output folder of one command (`tankfsi mesh`, `run`, `static`, ...)."""

    def __init__(self, path: str | Path, overwrite: bool = False):
        self.path = Path(path)
        if self.path.exists() and not self.path.is_dir():
            raise RunFolderError(f"output path {self.path} exists and is not a folder; "
                                 "choose another -o/--output")
        if self.path.is_dir() and any(self.path.iterdir()):
            if not overwrite:
                raise RunFolderError(
                    f"output folder {self.path} is not empty; choose another -o/--output or "
                    "pass --overwrite to replace its contents")
            if not (self.path / MARKER).exists():
                raise RunFolderError(
                    f"output folder {self.path} is not empty and is not a tankfsi output folder "
                    f"(no {MARKER}); refusing to delete it even with --overwrite")
            shutil.rmtree(self.path)
        self.path.mkdir(parents=True, exist_ok=True)
        (self.path / MARKER).write_text("written by tankfsi\n")

    @classmethod
    def reopen(cls, path: str | Path) -> "RunFolder":
        """An existing run folder, kept as it is (restart)."""
        folder = cls.__new__(cls)
        folder.path = Path(path)
        if not (folder.path / MARKER).exists():
            raise RunFolderError(f"{folder.path} is not a tankfsi output folder")
        return folder

    def file(self, name: str) -> Path:
        return self.path / name

    def folder(self, name: str) -> Path:
        sub = self.path / name
        sub.mkdir(parents=True, exist_ok=True)
        return sub

    def write_text(self, name: str, text: str) -> Path:
        write_text_atomic(self.file(name), text)
        return self.file(name)

    def log(self, message: str) -> None:
        """Append a time-stamped line to run.log (appends are atomic per line on POSIX)."""
        stamp = datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
        with open(self.file("run.log"), "a") as fh:
            fh.write(f"{stamp} {message}\n")
