"""Speed of a hoisting lift-off run in the compiled kernel (N = 10), per step.

    python benchmarks/bench_hoisting.py          # about a minute on 2 cores
    python benchmarks/bench_hoisting.py --json   # the numbers as one JSON object at the end

The run is examples/lift_off.toml (20 t / 22 m crane, elastic rope, 8 falls, grounded load on
2 cm of slack rope) hoisting 3 m at 8 m/min: 24 s at dt = 0.5 ms, 48 000 steps, with the
taut and lift-off events located inside their steps. Beside it, in the same process: the same
crane with the load hanging and no hoist (the same steps, no events, no rope length), so the
ratio is the cost of hoisting and events; and the representative QD-300t/31m move
(examples/qd300t31m.toml: pendulum, N = 10, 69 795 steps), the kernel's documented baseline
(docs/performance.md); and the lift-off with ``simulation.swing = "spherical"`` (the elastic
rope in two planes). Times are the best of several warm rounds, the three cases
interleaved in each round (the machine is shared: the best run measures the code, not the
neighbours), as wall time and as CPU time of this process (``time.process_time``, steadier
under load), of the integration, ``kernel.run`` (sampling the drive chunk by chunk, the
compiled steps, the events located in Python), and of the whole ``cranedyn.simulate`` (plus
the Result and its summary). The load average is printed before and after.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import cranedyn
from cranedyn.solve import kernel
from cranedyn.solve.simulate import _setup, hoist_and_release

HERE = Path(__file__).resolve().parent
EXAMPLE = HERE.parent / "examples" / "lift_off.toml"
BASELINE = HERE.parent / "examples" / "qd300t31m.toml"


def timed(fn) -> tuple[float, float]:
    """Wall and CPU time (s) of one call of ``fn``."""
    wall, cpu = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - wall, time.process_time() - cpu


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
        # the same lift-off with the spherical swing (spherical_elastic_pendulum, 3 unknowns)
        ("lift_off_spherical", lift.replace({"simulation.swing": "spherical"})),
        ("hanging", hanging),
        ("qd300t31m", cranedyn.load_scenario(BASELINE)),
    )
    results["load_average_before"] = os.getloadavg()
    runs, best = {}, {}
    for name, scenario in cases:
        runs[name] = cranedyn.simulate(scenario)  # warm: compiled code cached
        best[name] = {"integration": [float("inf")] * 2, "simulate": [float("inf")] * 2}
    calls = {name: integration(scenario) for name, scenario in cases}
    for _ in range(args.repeats):  # rounds, the cases interleaved in each
        for name, scenario in cases:
            for part, fn in (("integration", calls[name][0]),
                             ("simulate", lambda s=scenario: cranedyn.simulate(s))):  # fmt: skip
                best[name][part] = [min(b, t) for b, t in zip(best[name][part], timed(fn),
                                                               strict=True)]  # fmt: skip
    results["load_average_after"] = os.getloadavg()
    for name, _ in cases:
        steps = calls[name][1]
        (wall, cpu), (total, total_cpu) = best[name]["integration"], best[name]["simulate"]
        results[name] = {
            "steps": steps,
            "integration_s": wall,
            "us_per_step": 1e6 * wall / steps,
            "cpu_us_per_step": 1e6 * cpu / steps,
            "simulate_us_per_step": 1e6 * total / steps,
            "simulate_cpu_us_per_step": 1e6 * total_cpu / steps,
            "events": [n for _, n in runs[name].stats["events"]],
        }
        r = results[name]
        print(
            f"{name:>18}: {steps} steps, integration {r['us_per_step']:.3f} us/step wall, "
            f"{r['cpu_us_per_step']:.3f} CPU; simulate {r['simulate_us_per_step']:.3f} wall, "
            f"{r['simulate_cpu_us_per_step']:.3f} CPU; events {r['events']}"
        )
    for other in ("hanging", "qd300t31m"):
        ratio = results["lift_off"]["cpu_us_per_step"] / results[other]["cpu_us_per_step"]
        results[f"cpu_ratio_lift_off_to_{other}"] = ratio
        print(f"lift-off run per step / {other} run per step (CPU): {ratio:.2f}")
    print(f"load average {results['load_average_before']} -> {results['load_average_after']}")
    if args.json:
        print(json.dumps(results))


if __name__ == "__main__":
    main()
