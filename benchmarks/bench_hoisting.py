"""Speed of a hoisting lift-off run in the compiled kernel (N = 10), per step.

    python benchmarks/bench_hoisting.py          # about a minute on 2 cores
    python benchmarks/bench_hoisting.py --json   # the numbers as one JSON object at the end

The run is examples/lift_off.toml (20 t / 22 m crane, elastic rope, 8 falls, grounded load on
2 cm of slack rope) hoisting 3 m at 8 m/min: 24 s at dt = 0.5 ms, 48 000 steps, with the
taut and lift-off events located inside their steps. Beside it, in the same process: the same
crane with the load hanging and no hoist (the same steps, no events, no rope length), so the
ratio is the cost of hoisting and events; and the representative QD-300t/31m move
(examples/qd300t31m.toml: pendulum, N = 10, 69 795 steps), the kernel's documented baseline
(docs/performance.md). Times are the best of several warm runs (the machine is shared: the
best run measures the code, not the neighbours) of the integration, ``kernel.run`` (sampling
the drive chunk by chunk, the compiled steps, the events located in Python), and of the whole
``cranedyn.simulate`` (plus the Result and its summary).
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import cranedyn
from cranedyn.solve import kernel
from cranedyn.solve.simulate import _setup, hoist_and_release

HERE = Path(__file__).resolve().parent
EXAMPLE = HERE.parent / "examples" / "lift_off.toml"
BASELINE = HERE.parent / "examples" / "qd300t31m.toml"


def best(fn, repeats: int) -> float:
    wall = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        wall = min(wall, time.perf_counter() - start)
    return wall


def integration(scenario):
    """A function running the kernel over the scenario's grid, as simulate does."""
    model, motion, grid, u0, v0, settings = _setup(scenario)
    extra = hoist_and_release(scenario)
    span = scenario.girder.length

    def go():
        return kernel.run(model, motion, grid, span, u0, v0, settings, **extra)

    return go, grid.n_steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    lift = cranedyn.load_scenario(EXAMPLE).replace({"hoist.distance": 3.0})
    hanging = lift.replace({
        "payload.initial": "hanging", "payload.slack": 0.0, "hoist.profile": "none",
        "hoist.speed": None, "hoist.accel_time": None, "hoist.distance": None,
        "simulation.duration": cranedyn.simulate(lift).summary()["duration_s"],
    })  # fmt: skip
    results = {
        "machine": f"{platform.processor() or platform.machine()}, {platform.python_version()}"
    }
    cases = (
        ("lift_off", lift),
        ("hanging", hanging),
        ("qd300t31m", cranedyn.load_scenario(BASELINE)),
    )
    for name, scenario in cases:
        run = cranedyn.simulate(scenario)  # warm: compiled code cached
        go, steps = integration(scenario)
        wall = best(go, args.repeats)
        total = best(lambda s=scenario: cranedyn.simulate(s), args.repeats)
        results[name] = {
            "steps": steps,
            "integration_s": wall,
            "us_per_step": 1e6 * wall / steps,
            "simulate_us_per_step": 1e6 * total / steps,
            "events": [n for _, n in run.stats["events"]],
        }
        print(
            f"{name:>9}: {steps} steps, integration {1e6 * wall / steps:.3f} us/step, "
            f"simulate {1e6 * total / steps:.3f} us/step, events {results[name]['events']}"
        )
    for other in ("hanging", "qd300t31m"):
        ratio = results["lift_off"]["us_per_step"] / results[other]["us_per_step"]
        results[f"ratio_lift_off_to_{other}"] = ratio
        print(f"lift-off run per step / {other} run per step: {ratio:.2f}")
    if args.json:
        print(json.dumps(results))


if __name__ == "__main__":
    main()
