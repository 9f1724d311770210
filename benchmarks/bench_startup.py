"""Start-up of a warm ``cranedyn run examples/qd300t31m.toml --json``: where the time goes.

    python benchmarks/bench_startup.py            # about a minute
    python benchmarks/bench_startup.py --json     # the numbers as one JSON object at the end

Target (docs/performance.md): <= 0.8 s wall for the command on a warm numba cache. Every
command runs as a fresh process, interleaved with the baselines and repeated (best of
``--repeats``), so a change in the machine's load hits all of them:

- ``python -c pass``: the interpreter and its site hooks, which no package can avoid;
- ``python -c "import numpy, numba"``: the libraries every kernel run needs;
- the numba floor: ``import numpy, numba`` and the first call of a one-line ``@njit`` function
  loaded from numba's cache. numba's first call from the cache loads all of its registries
  (``CPUContext.refresh``), and with them ``numba.np.arraymath``, whose BLAS check imports
  ``scipy.linalg``; a run of the compiled kernel cannot start for less, whatever cranedyn does;
- ``cranedyn --help`` and the run itself.

Each command's CPU time (user + system, from the children's resource usage) is printed beside
its wall time: on a shared machine the CPU time is the steadier of the two. The run is given as
a ratio to the floor and as the time it adds to it. Then one ``python -X importtime`` run of
the command splits its imports by top-level package (cranedyn by module), and an in-process
timeline (wall and CPU, least CPU of 3 processes) follows the run's stages in order.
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
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
EXAMPLE = HERE.parent / "src" / "cranedyn" / "examples" / "qd300t31m.toml"
RUN = [sys.executable, "-m", "cranedyn.cli", "run", str(EXAMPLE), "--json"]
#: a one-line compiled function with a numba cache of its own (written to a temporary folder)
FLOOR_MODULE = """from numba import njit


@njit(cache=True)
def one(x):
    return x + 1.0
"""
FLOOR = "import numpy, numba, startup_floor; startup_floor.one(1.0)"


def commands(floor_dir: str) -> dict[str, list[str]]:
    """The commands, by name; the floor imports its module from ``floor_dir``."""
    floor = f"import sys; sys.path.insert(0, {floor_dir!r}); {FLOOR}"
    return {
        "python -c pass": [sys.executable, "-c", "pass"],
        "import numpy, numba": [sys.executable, "-c", "import numpy, numba"],
        "numba floor": [sys.executable, "-c", floor],
        "cranedyn --help": [sys.executable, "-m", "cranedyn.cli", "--help"],
        "cranedyn run --json": RUN,
    }


#: the run's stages in the order ``cranedyn run`` meets them, each import made explicit so
#: that it is charged to the stage that first needs it
TIMELINE = f"""
import time
t0, c0 = time.perf_counter(), time.process_time()
marks = []
def mark(name):
    marks.append((name, time.perf_counter(), time.process_time()))
from cranedyn.cli.app import app
mark("import the CLI (typer)")
import pydantic, typer._adapters
mark("import pydantic (typer's parameters need it too)")
import numpy
mark("import numpy")
from cranedyn.scenario import load_scenario
mark("import the scenario schema (build its models)")
scenario = load_scenario({str(EXAMPLE)!r})
mark("load and check the scenario")
import scipy.linalg
mark("import scipy.linalg (eigh; numba's BLAS check)")
from cranedyn.analysis.frequencies import resonance_warning
resonance_warning(scenario)
mark("the CLI's resonance check")
import numba
mark("import numba")
from cranedyn.solve import kernel
from cranedyn.solve.simulate import simulate
mark("import the kernel and simulate modules")
from numba.core.registry import cpu_target
cpu_target.target_context.refresh()
mark("numba's registries (first call from the cache)")
result = simulate(scenario)
mark("first simulate: load the cached kernel, and run")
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
    """Import time (s) of the command by top-level package (cranedyn by module), from
    ``-X importtime``."""
    err = subprocess.run(
        [sys.executable, "-X", "importtime", *RUN[1:]], capture_output=True, text=True, check=True
    ).stderr
    split: dict[str, float] = {}
    for line in err.splitlines():
        m = re.match(r"import time:\s+(\d+) \|\s+\d+ \|( *)(\S+)", line)
        if not m:
            continue
        name = m.group(3)
        package = name if name.startswith("cranedyn.") else name.split(".")[0]
        split[package] = split.get(package, 0.0) + int(m.group(1)) * 1e-6
    return dict(sorted(split.items(), key=lambda kv: -kv[1]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as floor_dir:
        (Path(floor_dir) / "startup_floor.py").write_text(FLOOR_MODULE)
        todo = commands(floor_dir)
        for warm in (RUN, todo["numba floor"]):  # warm the numba caches and the disk
            subprocess.run(warm, capture_output=True, check=True)
        best = dict.fromkeys(todo, math.inf)
        best_cpu = dict.fromkeys(todo, math.inf)
        for _ in range(args.repeats):
            for name, command in todo.items():
                wall, cpu = timed(command)
                best[name], best_cpu[name] = min(best[name], wall), min(best_cpu[name], cpu)
    load = os.getloadavg()[0]
    out = {"load_average_1min": load, "wall_s": best, "cpu_s": best_cpu}
    print("fresh processes, best of", args.repeats, f"(load average {load:.1f})")
    print(f"  {'':<24} {'wall':>7}   {'CPU':>7}")
    for name, seconds in best.items():
        print(f"  {name:<24} {seconds:6.3f} s  {best_cpu[name]:6.3f} s")
    run, floor = best["cranedyn run --json"], best["numba floor"]
    out["run_minus_interpreter_s"] = run - best["python -c pass"]
    out["run_over_numpy_numba_import"] = run / best["import numpy, numba"]
    out["run_over_numba_floor"] = run / floor
    out["run_minus_numba_floor_s"] = run - floor
    out["run_minus_numba_floor_cpu_s"] = best_cpu["cranedyn run --json"] - best_cpu["numba floor"]
    print(
        f"  -> the run takes {run:.3f} s, {out['run_minus_interpreter_s']:.3f} s beyond the "
        f"interpreter, {out['run_over_numpy_numba_import']:.2f}x importing numpy and numba, "
        f"{out['run_over_numba_floor']:.2f}x the numba floor "
        f"({out['run_minus_numba_floor_s']:+.3f} s wall, "
        f"{out['run_minus_numba_floor_cpu_s']:+.3f} s CPU beyond it)"
    )
    split = import_split()
    out["imports_s"] = split
    total = sum(split.values())
    print(f"imports of the run (python -X importtime, {total:.3f} s in all), the largest:")
    for package, seconds in list(split.items())[:16]:
        print(f"  {package:<32} {seconds:6.3f} s")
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
