"""Robustness: run every shipped case file to its end time through the public CLI.

    python benchmarks/run_shipped.py [-o OUT] [--only PATTERN]

Every case file under cases/ (not the sweep and optimisation specs, which are checked by their
own commands) is run with `tankfsi run CASE -o OUT/<name>` in a fresh process, one after the
other. For each: the exit code, the status and end of the record in its summary.json against
the case's numerics.end_time, the remeshes and smoothing events, and the wall time. A case
"runs to the end" when the command exits with 0 and the record reaches the end time. Prints one
line per case and, as its last line, one JSON object with every result and the machine. The
runs are the shipped resolutions (the 3D paper cases take minutes each).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

from machine_info import machine_line

ROOT = Path(__file__).resolve().parents[1]
SPEC_FOLDERS = {"sweeps", "optimize"}
TANKFSI = shutil.which("tankfsi") or str(Path(sys.executable).with_name("tankfsi"))


def case_files(pattern: str | None) -> list[Path]:
    files = sorted(p for p in (ROOT / "cases").rglob("*.toml")
                   if p.parent.name not in SPEC_FOLDERS)
    return [p for p in files if pattern is None or pattern in str(p.relative_to(ROOT))]


def run_one(path: Path, out: Path) -> dict:
    name = str(path.relative_to(ROOT / "cases")).removesuffix(".toml").replace("/", "_")
    folder = out / name
    started = time.perf_counter()
    done = subprocess.run([TANKFSI, "run", str(path), "-o", str(folder)],
                          capture_output=True, text=True, cwd=ROOT)
    wall = time.perf_counter() - started
    end_time = tomllib.loads(path.read_text()).get("numerics", {}).get("end_time")
    summary_file = folder / "summary.json"
    summary = json.loads(summary_file.read_text()) if summary_file.exists() else {}
    run = summary.get("run", {})
    reached = run.get("end_time_s")
    result = {"case": str(path.relative_to(ROOT)), "exit_code": done.returncode,
              "status": summary.get("status", "no summary"), "end_time_s": end_time,
              "record_end_s": reached, "remeshes": run.get("remeshes"),
              "smoothing_events": run.get("smoothing_events"), "wall_s": round(wall, 1)}
    if end_time is None:  # the case's default end time: trust the summary's status
        result["to_the_end"] = done.returncode == 0 and result["status"] != "diverged"
    else:
        result["to_the_end"] = (done.returncode == 0 and reached is not None
                                and reached >= end_time * (1 - 1e-9))
    if not result["to_the_end"]:
        result["message"] = (summary.get("message") or done.stderr.strip().splitlines()[-1:]
                             or [""])
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("-o", "--output", type=Path, help="where the runs go (default: a "
                        "temporary folder, removed at the end)")
    parser.add_argument("--only", help="run only the case files whose path contains this")
    args = parser.parse_args()
    print(f"machine: {machine_line()}; load average before "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}", flush=True)
    with tempfile.TemporaryDirectory(prefix="tankfsi-shipped-") as tmp:
        out = args.output or Path(tmp)
        results = []
        for path in case_files(args.only):
            r = run_one(path, out)
            results.append(r)
            print(f"{r['case']:42s} {'to the end' if r['to_the_end'] else 'STOPPED':10s} "
                  f"exit {r['exit_code']}  record {r['record_end_s']} of {r['end_time_s']} s  "
                  f"remeshes {r['remeshes']}  {r['wall_s']:.0f} s", flush=True)
    ok = sum(r["to_the_end"] for r in results)
    print(f"{ok} of {len(results)} shipped cases run to the end; load average after "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(json.dumps({"machine": machine_line(), "to_the_end": ok, "cases": len(results),
                      "results": results}))


if __name__ == "__main__":
    main()
