"""Cost of ``simulation.tolerance`` against a fixed dt of the same accuracy, in one process.

    python benchmarks/bench_tolerance.py          # about a minute on 2 cores
    python benchmarks/bench_tolerance.py --json   # the numbers as one JSON object at the end

For each case and tolerance it times (best of interleaved repeats, warm):

- the tolerance run (every run of the step-doubling sequence included);
- one run at the step it chose (``dt_s``): what a user who knew that step would pay;
- one run at the largest step of the same sequence from which every finer step is within the
  tolerance: what a user who knew the errors in hindsight would pay (the cheapest fixed dt
  "of the same accuracy").

True errors: Frýba's moving force against his series over the same modes
(``cranedyn.paper.studies.fryba_midspan_deflection``); the paper's moving mass against the
DOP853 solution of tests/validation/test_moving_mass.py; the QD-300t/31m crane
(examples/qd300t31m.toml) against a run at 1/64 of the chosen step (second order: its own
error is below 1/4000 of the tolerance).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import minimize_scalar

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests"))

from beams import EI, MU, OMEGA_1, L, P, fryba_crossing  # noqa: E402
from validation.test_moving_mass import MODES as MASS_MODES  # noqa: E402
from validation.test_moving_mass import SPEED as MASS_SPEED  # noqa: E402
from validation.test_moving_mass import L as MASS_SPAN  # noqa: E402
from validation.test_moving_mass import (  # noqa: E402
    reference_modal_coordinates,
    simulate_mass,
)

import cranedyn  # noqa: E402
from cranedyn.paper.studies import fryba_midspan_deflection  # noqa: E402
from cranedyn.solve import accuracy  # noqa: E402

EXAMPLE = HERE.parent / "src" / "cranedyn" / "examples" / "qd300t31m.toml"
KEYS = accuracy.CONTROLLED


def best(fn, repeats: int) -> float:
    wall = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        wall = min(wall, time.perf_counter() - t0)
    return wall


def peak(f, duration: float) -> float:
    t = np.linspace(0.0, duration, 100_001)
    w = f(t)
    k = int(np.argmax(w))
    found = minimize_scalar(
        lambda s: -f(np.array([s]))[0],
        bounds=(t[max(k - 1, 0)], t[min(k + 1, len(t) - 1)]),
        method="bounded",
        options={"xatol": 1e-13},
    )
    return max(-found.fun, w[k])


def with_tolerance(data: dict, tolerance: float) -> dict:
    simulation = {k: v for k, v in data["simulation"].items() if k != "dt"}
    return {**data, "simulation": {**simulation, "tolerance": tolerance}}


def true_error(summary: dict, exact: dict) -> float:
    return max(
        abs(summary[key] - exact[key]) / abs(exact[key])
        for key in KEYS
        if exact.get(key) not in (None, 0.0)
    )


def cases():
    """(name, scenario dict with a dt, exact-answer function of a tolerance run's summary)."""
    alpha, modes = 0.25, 9
    speed = alpha * OMEGA_1 * L / np.pi
    fryba_peak = peak(
        lambda t: fryba_midspan_deflection(t, L, EI, MU, P, speed, terms=modes), 1.5 * L / speed
    )
    yield (
        "Frýba, α = 0.25, 9 modes",
        fryba_crossing(alpha, modes=modes),
        lambda s: {"max_midspan_deflection_m": fryba_peak},
    )
    k = np.arange(1, MASS_MODES + 1) * np.pi / MASS_SPAN
    mass_peak = peak(
        lambda t: reference_modal_coordinates(t) @ np.sin(k * MASS_SPAN / 2),
        MASS_SPAN / MASS_SPEED,
    )
    yield (
        "moving mass (paper 4.1.1)",
        simulate_mass(1e-3).scenario.to_dict(),
        lambda s: {"max_midspan_deflection_m": mass_peak},
    )
    qd = cranedyn.load_scenario(EXAMPLE)

    def qd_exact(summary):
        return cranedyn.simulate(qd.replace({"simulation.dt": summary["dt_s"] / 64})).summary()

    yield "QD-300t/31m crane, full move", qd.to_dict(), qd_exact


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    cranedyn.simulate(EXAMPLE)  # load the kernel
    out = []
    for name, data, exact_of in cases():
        for tolerance in (1e-3, 1e-4, 1e-5):
            scenario = cranedyn.load_scenario(with_tolerance(data, tolerance))
            summary = cranedyn.simulate(scenario).summary()
            exact = exact_of(summary)
            fixed = cranedyn.load_scenario(data)
            # The steps the controller walked, and the largest from which every finer one is
            # within the tolerance (a coarser step can be accurate by chance, the error changes
            # sign with dt: that step is not one a user could have trusted).
            start = accuracy.initial_step(scenario, summary["duration_s"])
            chosen_level = round(math.log2(start / summary["dt_s"]))
            errors = [
                true_error(
                    cranedyn.simulate(fixed.replace({"simulation.dt": start / 2**j})).summary(),
                    exact,
                )
                for j in range(chosen_level + 1)
            ]
            first = min(j for j in range(chosen_level + 1) if max(errors[j:]) <= tolerance)
            oracle = start / 2**first
            chosen = fixed.replace({"simulation.dt": summary["dt_s"]})
            cheapest = fixed.replace({"simulation.dt": oracle})
            times = {"tolerance": math.inf, "chosen": math.inf, "cheapest": math.inf}
            for _ in range(args.repeats):  # interleaved, so a load change hits all three
                for key, run in (
                    ("tolerance", scenario),
                    ("chosen", chosen),
                    ("cheapest", cheapest),
                ):
                    times[key] = min(times[key], best(lambda run=run: cranedyn.simulate(run), 1))
            row = {
                "case": name,
                "tolerance": tolerance,
                "dt_s": summary["dt_s"],
                "steps": summary["steps"],
                "true_error": true_error(summary, exact),
                "estimated_error": summary["estimated_error"],
                "cheapest_dt_s": oracle,
                "tolerance_run_ms": times["tolerance"] * 1e3,
                "fixed_at_dt_s_ms": times["chosen"] * 1e3,
                "fixed_at_cheapest_dt_ms": times["cheapest"] * 1e3,
                "cost_vs_fixed_at_dt_s": times["tolerance"] / times["chosen"],
                "cost_vs_cheapest_fixed_dt": times["tolerance"] / times["cheapest"],
            }
            out.append(row)
            print(
                f"{name:32s} tol {tolerance:.0e}: dt {summary['dt_s']:.3g} s "
                f"(cheapest {oracle:.3g} s), error {row['true_error']:.1e} "
                f"(estimate {row['estimated_error']:.1e}); {row['tolerance_run_ms']:.1f} ms = "
                f"{row['cost_vs_fixed_at_dt_s']:.2f}x one run at dt_s, "
                f"{row['cost_vs_cheapest_fixed_dt']:.2f}x one run at the cheapest dt",
                flush=True,
            )
    if args.json:
        print(json.dumps(out))


if __name__ == "__main__":
    main()
