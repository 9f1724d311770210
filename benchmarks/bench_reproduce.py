"""Wall time of ``cranedyn demo`` and ``cranedyn reproduce``, against their targets.

Targets: ``demo`` well under a minute, ``reproduce`` (the paper's whole study, default
settings) a few minutes at most on a 2-core machine.

    python benchmarks/bench_reproduce.py            # demo + full reproduce + the quick preview
    python benchmarks/bench_reproduce.py --json     # the numbers as one JSON object at the end

Each command runs as a fresh process (``python -m cranedyn.cli ... --quiet``) into a temporary
folder, so the times include start-up, the numba cache lookup and writing every file. The
reproduce time is then split into its runs and its figures by timing the stages in this process.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TARGETS_S = {"demo": 60.0, "reproduce": 180.0, "reproduce --quick": 60.0}


def wall(args: list[str]) -> float:
    started = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "cranedyn.cli", *args, "--quiet"], check=True, capture_output=True
    )
    return time.perf_counter() - started


def stages() -> dict[str, float]:
    """Seconds spent in the runs, the table and the figures of a full reproduce."""
    from cranedyn.paper import report, studies

    out: dict[str, float] = {}
    t0 = time.perf_counter()
    res = studies.run_studies(studies.plan())
    out["runs"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    studies.table_rows(res)
    out["table"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        for stem, fig in report.study_figures(res):
            fig.savefig(Path(tmp) / f"{stem}.png", dpi=120)
    out["figures"] = time.perf_counter() - t0
    out["run_count"] = len(res.runs)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print the numbers as JSON")
    args = parser.parse_args()
    numbers: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp:
        numbers["demo"] = wall(["demo", "--out", f"{tmp}/demo"])
        numbers["reproduce"] = wall(["reproduce", "--out", f"{tmp}/paper"])
        numbers["reproduce --quick"] = wall(["reproduce", "--quick", "--out", f"{tmp}/quick"])
    for name, seconds in numbers.items():
        verdict = "ok" if seconds <= TARGETS_S[name] else "SLOWER THAN TARGET"
        print(f"{name:<20} {seconds:7.1f} s   target <= {TARGETS_S[name]:.0f} s   {verdict}")
    split = stages()
    print(
        f"reproduce stages: {split['run_count']:.0f} runs {split['runs']:.1f} s, table "
        f"{split['table']:.1f} s, 11 figures {split['figures']:.1f} s"
    )
    if args.json:
        print(json.dumps({"wall_s": numbers, "stages_s": split, "targets_s": TARGETS_S}))


if __name__ == "__main__":
    main()
