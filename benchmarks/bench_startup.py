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
  ``scipy.linalg``. A plain process that runs anything from numba's cache pays that much;
  with the garbage collector off and frozen at the end, as ``cranedyn run`` has it
  (``cli/startup.py``), it pays what the libraries cost, with nothing of cranedyn's;
- ``cranedyn --help`` and the run itself.

The processes run with Python's bytecode cache on (in a temporary ``PYTHONPYCACHEPREFIX``), as
a user's Python has it; the run is also timed in this shell's own environment, where
``PYTHONDONTWRITEBYTECODE`` may make every module of the source tree compile at every start.

Each command's CPU time (user + system, from the children's resource usage) is printed beside
its wall time: on a shared machine the CPU time is the steadier of the two. The run is given as
a ratio to the floor and as the time it adds to it. Then ``python -X importtime`` (each
module's least of 3 runs) splits the command's imports by top-level package (cranedyn by
module), and an in-process timeline (wall and CPU, least CPU of 3 processes, the garbage
collector off as the command line has it during start-up) follows the run's stages in order.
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
        "numba floor, collector off": [
            sys.executable,
            "-c",
            f"import gc; gc.disable(); {floor}; gc.freeze()",
        ],
        "cranedyn --help": [sys.executable, "-m", "cranedyn.cli", "--help"],
        "cranedyn run --json": RUN,
        AS_IS: RUN,
    }


#: the run's stages in the order ``cranedyn run`` meets them, each import made explicit so
#: that it is charged to the stage that first needs it
TIMELINE = f"""
import gc, time
gc.disable()  # as cranedyn.cli.main does (cli/startup.py)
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


def bytecode_env(prefix: str) -> dict[str, str]:
    """This environment with Python's bytecode cache on, kept under ``prefix``: a user's
    Python writes ``__pycache__`` (pip compiles it at install), where a shell with
    ``PYTHONDONTWRITEBYTECODE`` set compiles every module of the source tree at every start;
    the prefix keeps the source tree clean."""
    env = dict(os.environ, PYTHONPYCACHEPREFIX=prefix)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    return env


#: the environment of the child processes (bytecode_env, set in main)
ENV: dict[str, str] | None = None
#: the run as this shell's own environment makes it (the bytecode cache maybe off)
AS_IS = "cranedyn run --json, this shell"


def timed(command: list[str], env: dict[str, str] | None = None) -> tuple[float, float]:
    """Wall and CPU time (user + system, s) of a fresh process running ``command``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(command, capture_output=True, check=True, env=env)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def import_split(runs: int = 3) -> dict[str, float]:
    """Import time (s) of the command by top-level package (cranedyn by module), from
    ``-X importtime``: each module's least self time over ``runs`` processes."""
    least: dict[str, float] = {}
    for _ in range(runs):
        err = subprocess.run(
            [sys.executable, "-X", "importtime", *RUN[1:]],
            capture_output=True,
            text=True,
            check=True,
            env=ENV,
        ).stderr
        for line in err.splitlines():
            m = re.match(r"import time:\s+(\d+) \|\s+\d+ \|( *)(\S+)", line)
            if m:
                seconds = int(m.group(1)) * 1e-6
                least[m.group(3)] = min(least.get(m.group(3), math.inf), seconds)
    split: dict[str, float] = {}
    for name, seconds in least.items():
        package = name if name.startswith("cranedyn.") else name.split(".")[0]
        split[package] = split.get(package, 0.0) + seconds
    return dict(sorted(split.items(), key=lambda kv: -kv[1]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    global ENV
    with tempfile.TemporaryDirectory() as floor_dir, tempfile.TemporaryDirectory() as pyc:
        ENV = bytecode_env(pyc)
        (Path(floor_dir) / "startup_floor.py").write_text(FLOOR_MODULE)
        todo = commands(floor_dir)
        # warm the numba caches, the bytecode cache and the disk
        for command in todo.values():
            subprocess.run(command, capture_output=True, check=True, env=ENV)
        best = dict.fromkeys(todo, math.inf)
        best_cpu = dict.fromkeys(todo, math.inf)
        for _ in range(args.repeats):
            for name, command in todo.items():
                wall, cpu = timed(command, None if name == AS_IS else ENV)
                best[name], best_cpu[name] = min(best[name], wall), min(best_cpu[name], cpu)
        split = import_split()
        timeline = min(
            (
                json.loads(
                    subprocess.run(
                        [sys.executable, "-c", TIMELINE],
                        capture_output=True,
                        text=True,
                        check=True,
                        env=ENV,
                    ).stdout
                )
                for _ in range(3)
            ),
            key=lambda marks: sum(cpu for _, _, cpu in marks[:-1]),
        )
    load = os.getloadavg()[0]
    out = {"load_average_1min": load, "wall_s": best, "cpu_s": best_cpu}
    print("fresh processes, best of", args.repeats, f"(load average {load:.1f})")
    print(
        "  (bytecode cached, as a user's Python has it; the last line with this shell's "
        f"PYTHONDONTWRITEBYTECODE={os.environ.get('PYTHONDONTWRITEBYTECODE', '')!r})"
    )
    print(f"  {'':<32} {'wall':>7}   {'CPU':>7}")
    for name, seconds in best.items():
        print(f"  {name:<32} {seconds:6.3f} s  {best_cpu[name]:6.3f} s")
    run, floor = best["cranedyn run --json"], best["numba floor, collector off"]
    out["run_minus_interpreter_s"] = run - best["python -c pass"]
    out["run_over_numpy_numba_import"] = run / best["import numpy, numba"]
    out["run_over_numba_floor"] = run / floor
    out["run_minus_numba_floor_s"] = run - floor
    out["run_minus_numba_floor_cpu_s"] = (
        best_cpu["cranedyn run --json"] - best_cpu["numba floor, collector off"]
    )
    print(
        f"  -> the run takes {run:.3f} s, {out['run_minus_interpreter_s']:.3f} s beyond the "
        f"interpreter, {out['run_over_numpy_numba_import']:.2f}x importing numpy and numba, "
        f"{out['run_over_numba_floor']:.2f}x the numba floor with the collector off "
        f"({out['run_minus_numba_floor_s']:+.3f} s wall, "
        f"{out['run_minus_numba_floor_cpu_s']:+.3f} s CPU beyond it)"
    )
    out["imports_s"] = split
    total = sum(split.values())
    print(f"imports of the run (python -X importtime, {total:.3f} s in all), the largest:")
    for package, seconds in list(split.items())[:16]:
        print(f"  {package:<32} {seconds:6.3f} s")
    out["timeline_s"] = {name: wall for name, wall, _ in timeline}
    out["timeline_cpu_s"] = {name: cpu for name, _, cpu in timeline}
    print("in-process timeline of the run (least CPU of 3):")
    for name, seconds, cpu in timeline:
        print(f"  {name:<52} {seconds:6.3f} s  {cpu:6.3f} s CPU")
    if args.json:
        print(json.dumps(out))


if __name__ == "__main__":
    main()
