"""Checkpoints for restart: every array and scalar the time loop needs, in one NPZ file
written atomically (temporary name, then rename). The loader checks the format version and
returns plain numpy arrays."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..runfolder import atomic_path

FORMAT_VERSION = 2  # 2: remeshed fuel meshes, flow stages of any mesh (D125)


def save_checkpoint(path: Path, state: dict[str, np.ndarray | float | int]) -> Path:
    path = Path(path)
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            np.savez(fh, _format_version=FORMAT_VERSION, **{k: np.asarray(v) for k, v in
                                                            state.items()})
    return path


def load_checkpoint(path: Path) -> dict[str, np.ndarray]:
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"checkpoint {path} does not exist")
    with np.load(path) as data:
        version = int(data["_format_version"]) if "_format_version" in data else -1
        if version != FORMAT_VERSION:
            raise ValueError(f"checkpoint {path} has format {version}, this tankfsi reads "
                             f"{FORMAT_VERSION}")
        return {k: data[k].copy() for k in data.files if k != "_format_version"}
