"""Start-up of a warm ``cranedyn run examples/qd300t31m.toml --json``: where the time goes.

    python benchmarks/bench_startup.py            # about a minute
    python benchmarks/bench_startup.py --json     # the numbers as one JSON object at the end

Target (docs/performance.md): <= 0.8 s wall for the command on a warm numba cache. Every
command runs as a fresh process, interleaved with the baselines and repeated (best of
``--repeats``), so a change in the machine's load hits all of them:

- ``python -c pass``: the interpreter and its site hooks, which no package can avoid;
- ``python -c "import numpy, numba"``: the libraries every kernel run needs;
- ``cranedyn --help`` and the run itself.

Each command's CPU time (user + system, from the children's resource usage) is printed beside
its wall time: on a shared machine the CPU time is the steadier of the two. Then one
``python -X importtime`` run of the command splits its imports by top-level package, and an
in-process timeline (wall and CPU) splits the rest: numba's registries (which import
``scipy.linalg`` for numba's BLAS check), loading the compiled kernel, the run, the output.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import resource
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
EXAMPLE = HERE.parent / "src" / "cranedyn" / "examples" / "qd300t31m.toml"
RUN = [sys.executable, "-m", "cranedyn.cli", "run", str(EXAMPLE), "--json"]
COMMANDS = {
    "python -c pass": [sys.executable, "-c", "pass"],
    "import numpy, numba": [sys.executable, "-c", "import numpy, numba"],
    "cranedyn --help": [sys.executable, "-m", "cranedyn.cli", "--help"],
    "cranedyn run --json": RUN,
}

TIMELINE = f"""
import time
t0, c0 = time.perf_counter(), time.process_time()
marks = []
def mark(name):
    marks.append((name, time.perf_counter(), time.process_time()))
from cranedyn.cli.app import app
mark("import the CLI (typer)")
from cranedyn.scenario import load_scenario
mark("import the scenario schema (pydantic, numpy)")
scenario = load_scenario({str(EXAMPLE)!r})
mark("load and check the scenario")
from cranedyn.analysis.frequencies import resonance_warning
resonance_warning(scenario)
mark("the CLI's resonance check")
from cranedyn.solve import kernel
mark("import the kernel module (numba)")
from numba.core.registry import cpu_target
cpu_target.target_context.refresh()
mark("numba's registries (with scipy.linalg)")
from cranedyn.solve.simulate import simulate
result = simulate(scenario)
mark("first simulate: load the compiled kernel, and run")
import json
json.dumps(result.summary())
mark("summary as JSON")
result = simulate(scenario)
mark("(a second simulate, for comparison)")
import json as j
prev, prev_cpu, out = t0, c0, []
for name, t, c in marks:
    out.append((name, t - prev, c - prev_cpu))
    prev, prev_cpu = t, c
print(j.dumps(out))
"""


def timed(command: list[str]) -> tuple[float, float]:
    """Wall and CPU time (user + system, s) of a fresh process running ``command``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(command, capture_output=True, check=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def import_split() -> dict[str, float]:
    """Import time (s) of the command by top-level package, from ``-X importtime``."""
    err = subprocess.run(
        [sys.executable, "-X", "importtime", *RUN[1:]], capture_output=True, text=True, check=True
    ).stderr
    split: dict[str, float] = {}
    for line in err.splitlines():
        m = re.match(r"import time:\s+(\d+) \|\s+\d+ \|( *)(\S+)", line)
        if not m:
            continue
        package = m.group(3).split(".")[0]
        split[package] = split.get(package, 0.0) + int(m.group(1)) * 1e-6
    return dict(sorted(split.items(), key=lambda kv: -kv[1]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    subprocess.run(RUN, capture_output=True, check=True)  # warm the numba cache and the disk
    best = dict.fromkeys(COMMANDS, math.inf)
    best_cpu = dict.fromkeys(COMMANDS, math.inf)
    for _ in range(args.repeats):
        for name, command in COMMANDS.items():
            wall, cpu = timed(command)
            best[name], best_cpu[name] = min(best[name], wall), min(best_cpu[name], cpu)
    out = {"load_average_1min": os.getloadavg()[0], "wall_s": best, "cpu_s": best_cpu}
    print("fresh processes, best of", args.repeats, f"(load average {os.getloadavg()[0]:.1f})")
    print(f"  {'':<24} {'wall':>7}   {'CPU':>7}")
    for name, seconds in best.items():
        print(f"  {name:<24} {seconds:6.3f} s  {best_cpu[name]:6.3f} s")
    run = best["cranedyn run --json"]
    out["run_minus_interpreter_s"] = run - best["python -c pass"]
    out["run_over_numpy_numba_import"] = run / best["import numpy, numba"]
    print(
        f"  -> the run takes {run:.3f} s, {out['run_minus_interpreter_s']:.3f} s beyond the "
        f"interpreter, {out['run_over_numpy_numba_import']:.2f}x importing numpy and numba"
    )
    split = import_split()
    out["imports_s"] = split
    total = sum(split.values())
    print(f"imports of the run by package (python -X importtime, {total:.3f} s in all):")
    for package, seconds in list(split.items())[:12]:
        print(f"  {package:<24} {seconds:6.3f} s")
    timeline = min(
        (
            json.loads(
                subprocess.run(
                    [sys.executable, "-c", TIMELINE], capture_output=True, text=True, check=True
                ).stdout
            )
            for _ in range(3)
        ),
        key=lambda marks: sum(cpu for _, _, cpu in marks[:-1]),
    )
    out["timeline_s"] = {name: wall for name, wall, _ in timeline}
    out["timeline_cpu_s"] = {name: cpu for name, _, cpu in timeline}
    print("in-process timeline of the run (least CPU of 3):")
    for name, seconds, cpu in timeline:
        print(f"  {name:<52} {seconds:6.3f} s  {cpu:6.3f} s CPU")
    if args.json:
        print(json.dumps(out))


if __name__ == "__main__":
    main()
