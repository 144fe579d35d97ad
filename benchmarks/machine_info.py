"""What every benchmark prints about where it ran (the machine is shared: quote it with the load),
the one timing helper they share, and the extraction of a git ref for A/B runs. Imported by the scripts of this folder, which are run as
`python benchmarks/<name>.py` (this folder is then on sys.path)."""

from __future__ import annotations

import os
import platform
import subprocess
import tarfile
import time
from pathlib import Path

import numpy as np


def cpu_name() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return cpu


def machine() -> dict:
    return {"cpu": cpu_name(), "cores": os.cpu_count(), "python": platform.python_version(),
            "load_average": os.getloadavg()}


def machine_line() -> str:
    return f"{cpu_name()}, {os.cpu_count()} cores, Python {platform.python_version()}"


def best_of(fun, repeats: int = 50, clock=time.perf_counter) -> tuple[float, float]:
    """(best, median) time of fun() in ms after one warm-up call, by `clock` (wall time by
    default)."""
    fun()
    times = []
    for _ in range(repeats):
        t0 = clock()
        fun()
        times.append(clock() - t0)
    return 1e3 * min(times), 1e3 * float(np.median(times))


def best_cpu_of(fun, repeats: int = 50) -> tuple[float, float]:
    """(best, median) CPU time of the calling thread for fun() in ms after one warm-up call:
    what the other jobs of a loaded machine do not add to (a wall time they do)."""
    return best_of(fun, repeats, time.thread_time)


def extract(ref: str, into: Path, root: Path = Path(__file__).resolve().parents[1]) -> Path:
    """The tree of git ref REF of this repository (`git archive`) in `into`/checkout."""
    target = into / "checkout"
    target.mkdir(parents=True)
    archive = into / "ref.tar"
    with open(archive, "wb") as f:
        subprocess.run(["git", "-C", str(root), "archive", ref], stdout=f, check=True)
    with tarfile.open(archive) as tar:
        tar.extractall(target, filter="data")
    return target


def load() -> str:
    return "load average {:.2f} {:.2f} {:.2f} (1, 5, 15 min)".format(*os.getloadavg())
