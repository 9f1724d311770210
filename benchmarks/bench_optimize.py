"""Time of ``cranedyn optimize-motion`` on the QD-300t/31m move, against its target.

Target: the QD move with a ±20 % cable range (8..12 m) and the five default families in
<= 30 s on 2 cores.

    python benchmarks/bench_optimize.py            # the command as a fresh process, and stages
    python benchmarks/bench_optimize.py --json     # the numbers as one JSON object at the end

The command runs as a fresh process (start-up, numba cache lookup and all), timed by wall clock
and by the CPU time of the child (the machine is shared: the CPU time is the steadier number).
The stages are then timed in this process, with one plain simulation of the scenario as the
baseline (the optimiser's cost in simulations of the move).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import cranedyn

EXAMPLE = Path(cranedyn.__file__).parent / "examples" / "qd300t31m.toml"
ARGS = ["optimize-motion", str(EXAMPLE), "--max-residual", "0.005", "--cable-range", "8", "12"]
TARGET_S = 30.0


def command() -> dict[str, float]:
    """Wall and CPU seconds of the command as a fresh process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    subprocess.run([sys.executable, "-m", "cranedyn.cli", *ARGS, "--json"], check=True,
                   capture_output=True)  # fmt: skip
    wall = time.perf_counter() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall_s": wall, "cpu_s": cpu}


def stages() -> dict[str, float]:
    """CPU seconds of one simulation (the baseline), the five families and the Pareto front."""
    from cranedyn.analysis.motion_optimize import (
        FAMILIES,
        default_limits,
        optimize_family,
        pareto_front,
    )

    qd = cranedyn.load_scenario(EXAMPLE)
    cranedyn.simulate(qd)  # warm: numba cache and imports
    t0 = time.process_time()
    for _ in range(3):
        cranedyn.simulate(qd)
    out = {"simulate_s": (time.process_time() - t0) / 3}
    limits = default_limits(qd, 0.005, (8.0, 12.0))
    for family in FAMILIES:
        t0 = time.process_time()
        optimize_family(qd, family, limits)
        out[f"{family}_s"] = time.process_time() - t0
    t0 = time.process_time()
    pareto_front(qd, limits, FAMILIES)
    out["pareto_front_s"] = time.process_time() - t0
    total = sum(out[f"{f}_s"] for f in FAMILIES) + out["pareto_front_s"]
    out["in_simulations"] = total / out["simulate_s"]
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print the numbers as JSON")
    args = parser.parse_args()
    numbers = {"load_average": os.getloadavg()[0], **command(), **stages()}
    numbers["met"] = numbers["wall_s"] <= TARGET_S
    for key, value in numbers.items():
        print(f"{key:<22} {value:.3f}" if isinstance(value, float) else f"{key:<22} {value}")
    if args.json:
        print(json.dumps(numbers))


if __name__ == "__main__":
    main()
