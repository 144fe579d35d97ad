"""history.csv: one row per recorded step, flushed as it is written, so a run that stops keeps
every row it recorded. Column names carry their unit suffix (`_m`, `_Pa`, `_s`, `_m3`)."""

from __future__ import annotations

import csv
import io
from pathlib import Path

from ..runfolder import write_text_atomic


class HistoryWriter:
    def __init__(self, path: Path, columns: list[str], append: bool = False):
        self.path = Path(path)
        self.columns = list(columns)
        exists = append and self.path.exists()
        self._fh = open(self.path, "a" if exists else "w", newline="")
        self._csv = csv.writer(self._fh)
        if not exists:
            self._csv.writerow(self.columns)
            self._fh.flush()

    def write(self, row: dict[str, float]) -> None:
        missing = set(self.columns) - set(row)
        if missing:
            raise KeyError(f"history row lacks {sorted(missing)}")
        self._csv.writerow([repr(float(row[c])) for c in self.columns])
        self._fh.flush()

    def close(self) -> None:
        self._fh.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def read_history(path: Path) -> dict[str, list[float]]:
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    header, body = rows[0], rows[1:]
    return {name: [float(r[j]) for r in body] for j, name in enumerate(header)}


def truncate_history(path: Path, after_time: float, time_column: str = "time_s") -> None:
    """Drop rows later than `after_time` (a restart continues from a checkpoint time)."""
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    j = rows[0].index(time_column)
    limit = after_time + 1e-12 * max(abs(after_time), 1e-30)
    keep = [rows[0]] + [r for r in rows[1:] if float(r[j]) <= limit]
    buf = io.StringIO()
    csv.writer(buf).writerows(keep)
    write_text_atomic(path, buf.getvalue())
