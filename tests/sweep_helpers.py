"""Small sweeps for the sweep tests, and the direct (no cluster) answers to check them with."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

import cranedyn
from cranedyn.sweep.run import numeric_metrics

EXAMPLES = Path(__file__).resolve().parents[1] / "src" / "cranedyn" / "examples"
BASE = str(EXAMPLES / "qd300t31m.toml")

#: a short, coarse move of the representative crane: plumbing, not accuracy
TINY = {
    "simulation.dt": 0.05,
    "simulation.modes": 3,
    "motion.distance": 3.0,
    "motion.accel_time": 2.0,
}


def sweep_dict(axes: dict[str, Any], overrides: dict[str, Any] | None = None, **extra) -> dict:
    fixed = {k: v for k, v in {**TINY, **(overrides or {})}.items() if k not in axes}
    return {"base": BASE, "overrides": fixed, "axes": axes, **extra}


def dt_for_case_seconds(target: float) -> float:
    """A time step making one TINY case take about ``target`` seconds on this machine.

    Measured, because the cost per step differs by orders of magnitude between integrators;
    tests that must catch a case in flight need cases of a known length. The cost is a fixed
    part plus a part per step, so the step is refined on a few measured runs.
    """
    base = cranedyn.load_scenario(BASE).replace(TINY)
    cranedyn.simulate(base)  # warm-up (a compiled kernel compiles or loads here)
    dt = 0.05
    for _ in range(3):
        start = time.perf_counter()
        cranedyn.simulate(base.replace({"simulation.dt": dt}))
        elapsed = time.perf_counter() - start
        dt = float(min(0.05, max(2e-5, dt * elapsed / target)))
        if 0.7 < elapsed / target < 1.4:
            break
    return dt


_DIRECT: dict[str, cranedyn.Result] = {}


def direct_result(scenario) -> cranedyn.Result:
    """simulate() run here, in the test process (remembered: several tests ask for it)."""
    key = json.dumps(scenario.to_dict(), sort_keys=True)
    if key not in _DIRECT:
        _DIRECT[key] = cranedyn.simulate(scenario)
    return _DIRECT[key]


def direct_metrics(scenario) -> dict[str, float]:
    """What a sweep must store for a case: the numeric summary of simulate() run here."""
    return numeric_metrics(direct_result(scenario).summary())


def assert_case_matches(ds, case: int, expected: dict[str, float]) -> None:
    """Every metric of ``expected`` equals the store's value for ``case`` (NaN == NaN)."""
    for name, value in expected.items():
        stored = float(ds[name].values[case])
        if math.isnan(value):
            assert math.isnan(stored), (case, name, stored)
        else:
            np.testing.assert_allclose(stored, value, rtol=1e-12, err_msg=f"case {case} {name}")
