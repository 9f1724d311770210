"""``cranedyn.simulate`` end to end against the dense compiled Newmark step, in one process.

    python benchmarks/bench_simulate.py              # about 30 s
    python benchmarks/bench_simulate.py --json       # the numbers as one JSON object at the end

Targets (docs/performance.md): scenario -> Result with its summary in <= 30 ms for the QD-300t/31m
example (examples/qd300t31m.toml: pendulum model, N = 10, dt = 1 ms, the full 69.8 s move), and
>= 15x the dense compiled Newmark-Newton step of benchmarks/dense_newmark.py (numba,
``np.linalg.solve`` of the full tangent every iteration) on the same steps.

Both are warm (compiled or loaded once before timing) and timed alternately, round after round,
so that a change in the machine's load hits both; each figure is the best over the rounds.
``simulate`` is the whole public call (scenario loaded, time grid, motion sampling, the
integration, the Result, its summary and the finiteness checks); the dense step integrates a
pre-sampled drive and builds nothing. The breakdown times the parts of ``simulate`` alone.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from dense_newmark import run_dense  # noqa: E402
from timing import once  # noqa: E402

import cranedyn  # noqa: E402
from cranedyn.solve import kernel  # noqa: E402
from cranedyn.solve import simulate as runner  # noqa: E402

EXAMPLE = HERE.parent / "src" / "cranedyn" / "examples" / "qd300t31m.toml"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    scenario = cranedyn.load_scenario(EXAMPLE)
    model, drive, u0, v0, settings, _ = runner.prepare(scenario)
    cranedyn.simulate(scenario)  # compile or load the kernel
    run_dense(model, drive, u0, v0, settings)  # compile or load the dense step

    def summary_of_a_fresh_result():
        runner._simulate_streamed(scenario).summary()

    parts = {
        "simulate": lambda: cranedyn.simulate(scenario).summary(),
        "dense": lambda: run_dense(model, drive, u0, v0, settings),
        "kernel integration alone (pre-sampled drive)": lambda: kernel.integrate(
            model, drive, u0, v0, settings
        ),
        "kernel path: scenario -> Result, no summary": lambda: runner._simulate_streamed(scenario),
        "kernel path with its summary": summary_of_a_fresh_result,
    }
    best = dict.fromkeys(parts, math.inf)
    cpu = dict.fromkeys(parts, math.inf)
    for _ in range(args.rounds):
        for name, fn in parts.items():
            w, c = once(fn)
            best[name], cpu[name] = min(best[name], w), min(cpu[name], c)
    steps = drive.n_steps
    ratio = best["dense"] / best["simulate"]
    ratio_cpu = cpu["dense"] / cpu["simulate"]
    print(f"QD-300t/31m, N = {model.N}, {steps} steps; best of {args.rounds} interleaved rounds")
    print(f"  {'':<46} {'wall':>8}     {'per step':>9}  {'CPU':>8}")
    for name, seconds in best.items():
        print(
            f"  {name:<46} {seconds * 1e3:8.2f} ms  {seconds / steps * 1e6:6.3f} us  "
            f"{cpu[name] * 1e3:8.2f} ms"
        )
    print(
        f"  -> simulate end to end is {ratio:.1f}x faster than the dense compiled step "
        f"({ratio_cpu:.1f}x in CPU time)"
    )
    out = {
        "steps": steps,
        "ms": {name: seconds * 1e3 for name, seconds in best.items()},
        "cpu_ms": {name: seconds * 1e3 for name, seconds in cpu.items()},
        "speedup_vs_dense": ratio,
        "speedup_vs_dense_cpu": ratio_cpu,
        "load_average_1min": os.getloadavg()[0],
    }
    if args.json:
        print(json.dumps(out))


if __name__ == "__main__":
    main()
