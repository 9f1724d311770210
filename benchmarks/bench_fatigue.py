"""Fatigue: what counting and damage add to a run, and a duty against the equivalent sweep.

Targets (docs/performance.md): counting and damage add <= 10 % to a run; a duty of 1,000 move
classes finishes in the time of the equivalent sweep.

    python benchmarks/bench_fatigue.py                  # 1,000 classes, 2 workers
    python benchmarks/bench_fatigue.py --classes 200 --json

Part 1, one run: the representative crane (examples/qd300t31m.toml, assumed parameters;
dt = 1 ms, N = 10, the full 27 m move) with girder.section_modulus at one section (midspan)
and at three, against the same run without a modulus (no section stresses, no fatigue keys).
The runs are interleaved and each is the best of ``--repeats`` warm runs, so a change in the
machine's load hits all of them alike. The parts of the cost are timed alone on the same
Result: the section histories (moment with the static correction, stress, deflection) and the
counting and damage (rainflow + S-N + Miner).

Part 2, a duty of ``--classes`` move classes (payload mass, cable length and speed varied
together, as bench_sweep.py does) on a 2-worker LocalCluster, without the quasi-static twin
and with it, against ``cranedyn sweep`` of the same cases into a Zarr store (the equivalent
sweep: the same scenarios, the same cluster). The cluster is started once and shared.
"""

from __future__ import annotations

import argparse
import json
import logging
import shutil
import tempfile
import time
from pathlib import Path

import cranedyn
from cranedyn.analysis.fatigue import move_fatigue
from cranedyn.sweep.duty import load_duty, run_duty
from cranedyn.sweep.run import run_sweep
from cranedyn.sweep.spec import load_sweep

EXAMPLES = Path(__file__).resolve().parents[1] / "src" / "cranedyn" / "examples"
MODULUS = 0.36  # m^3, as in examples/duty_qd300t31m.toml


def best_of(repeats: int, runs: dict) -> dict[str, float]:
    """Best wall time (s) and best CPU time (``_cpu_s``) of each callable, interleaved over
    ``repeats`` rounds; CPU time is the steadier measure on a machine shared with other work."""
    best = dict.fromkeys(runs, float("inf"))
    cpu = dict.fromkeys(runs, float("inf"))
    for _ in range(repeats):
        for name, run in runs.items():
            start, start_cpu = time.perf_counter(), time.process_time()
            run()
            best[name] = min(best[name], time.perf_counter() - start)
            cpu[name] = min(cpu[name], time.process_time() - start_cpu)
    return best | {name.removesuffix("_s") + "_cpu_s": value for name, value in cpu.items()}


def one_run(repeats: int) -> dict[str, float]:
    base = cranedyn.load_scenario(EXAMPLES / "qd300t31m.toml")
    one = base.replace({"girder.section_modulus": MODULUS})
    three = one.replace({"outputs.sections": [7.75, 11.625, 15.5]})
    cranedyn.simulate(base)  # compile or load the kernel outside the timing
    result = cranedyn.simulate(three)

    def parts_sections():
        result.__dict__.pop("_sections", None)
        result.section_histories()

    def parts_counting():
        move_fatigue(result)

    times = best_of(
        repeats,
        {
            "run_without_modulus_s": lambda: cranedyn.simulate(base),
            "run_one_section_s": lambda: cranedyn.simulate(one),
            "run_three_sections_s": lambda: cranedyn.simulate(three),
            "section_histories_three_s": parts_sections,
            "counting_and_damage_three_s": parts_counting,
        },
    )
    for clock in ("", "_cpu"):
        plain = times[f"run_without_modulus{clock}_s"]
        for part in ("run_one_section", "run_three_sections"):
            times[f"added_{part.removeprefix('run_')}{clock}_fraction"] = (
                times[f"{part}{clock}_s"] / plain - 1
            )
        for part in ("counting_and_damage_three", "section_histories_three"):
            times[f"{part}{clock}_fraction"] = times[f"{part}{clock}_s"] / plain
    return times


def cases(n: int) -> dict:
    """``n`` move classes: payload mass, cable length and speed varied together."""
    out = []
    for k in range(n):
        f = k / max(n - 1, 1)
        out.append(
            {
                "name": f"class {k}",
                "count_per_year": 10.0,
                "overrides": {
                    "payload.mass": 100e3 + 200e3 * f,
                    "payload.cable_length": 6.0 + 16.0 * f,
                    "motion.max_speed": 0.25 + 0.1667 * f,
                },
            }
        )
    return out


def duty_vs_sweep(n: int) -> dict[str, float]:
    from distributed import Client, LocalCluster

    classes = cases(n)
    duty = load_duty(
        {
            "base": str(EXAMPLES / "qd300t31m.toml"),
            "overrides": {"girder.section_modulus": MODULUS},
            "sections": [15.5],
            "design_life_years": 25,
            "classes": classes,
        }
    )
    sweep = load_sweep(
        {
            "base": str(EXAMPLES / "qd300t31m.toml"),
            "overrides": {"girder.section_modulus": MODULUS, "outputs.sections": [15.5]},
            "combine": "zip",
            "axes": {
                key: [c["overrides"][key] for c in classes]
                for key in ("payload.mass", "payload.cable_length", "motion.max_speed")
            },
        }
    )
    out: dict[str, float] = {}
    with (
        LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",
            silence_logs=logging.ERROR,
        ) as cluster,
        Client(cluster) as client,
    ):
        # Warm the workers: both kernels the duty runs, the dynamic model and the quasi-static
        # twin's force model. (Warming the first only timed the force kernel's load from the
        # cache, or its compile on a cold cache, about 15 s a worker under load, inside
        # duty_with_quasi_static_s.)
        first = duty.classes[0].scenario
        twin = first.replace({"simulation.model": "force"})
        client.run(lambda: [cranedyn.simulate(s) for s in (first, twin)])
        folder = Path(tempfile.mkdtemp(prefix="bench-fatigue-"))
        try:
            start = time.perf_counter()
            run_sweep(sweep, folder / "sweep.zarr", client=client, progress=False)
            out["sweep_s"] = time.perf_counter() - start
        finally:
            shutil.rmtree(folder, ignore_errors=True)
        start = time.perf_counter()
        run_duty(duty, quasi_static=False, client=client, progress=False)
        out["duty_s"] = time.perf_counter() - start
        start = time.perf_counter()
        report = run_duty(duty, quasi_static=True, client=client, progress=False)
        out["duty_with_quasi_static_s"] = time.perf_counter() - start
    out["duty_over_sweep"] = out["duty_s"] / out["sweep_s"]
    out["duty_with_quasi_static_over_sweep"] = out["duty_with_quasi_static_s"] / out["sweep_s"]
    out["life_years"] = report.life_years
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--classes", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--skip-duty", action="store_true", help="part 1 only")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    results: dict[str, float] = {"classes": args.classes}
    results.update(one_run(args.repeats))
    for key, value in results.items():
        print(f"{key:<36} {value:.4g}")
    if not args.skip_duty:
        duty = duty_vs_sweep(args.classes)
        for key, value in duty.items():
            print(f"{key:<36} {value:.4g}")
        results.update(duty)
    if args.json:
        print(json.dumps(results))


if __name__ == "__main__":
    main()
