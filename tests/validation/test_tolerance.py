"""``simulation.tolerance`` and ``simulation.error_estimate`` against exact answers.

The tolerance bounds the relative error of the max midspan deflection and the residual swing
amplitude (cranedyn.solve.accuracy). The exact answers are independent of the integrator:

- Frýba's moving force: the series of tests/validation/test_moving_force.py, summed over the
  same modes as the run (so the answer is the exact one of the N-mode model the step
  discretises), its maximum located by a bounded scalar search on the series itself;
- the paper's moving mass: the DOP853 solution (rtol 1e-10) of tests/validation/
  test_moving_mass.py, its maximum located the same way;
- the residual swing: no closed form holds on a flexible girder, so a run at a step 32 times
  finer than any the controller accepts here, whose own error (second order) is then below
  1e-3 of the tolerance, stands in for the exact answer.

Each check asks three things: the true error is within the tolerance; the estimate is not below
the true error; and it is not above three times the tolerance (the estimate does not waste
steps on a far smaller error than asked).
"""

from __future__ import annotations

import numpy as np
import pytest
from beams import OMEGA_1, L, fryba_crossing
from scipy.optimize import minimize_scalar

import cranedyn

from .test_moving_force import fryba_midspan
from .test_moving_mass import MODES as MASS_MODES
from .test_moving_mass import SPEED as MASS_SPEED
from .test_moving_mass import L as MASS_SPAN
from .test_moving_mass import reference_modal_coordinates, simulate_mass


def exact_peak(f, duration: float) -> float:
    """The maximum of ``f`` over [0, duration]: a dense scan, then a bounded search."""
    t = np.linspace(0.0, duration, 100_001)
    w = f(t)
    k = int(np.argmax(w))
    lo, hi = t[max(k - 1, 0)], t[min(k + 1, len(t) - 1)]
    found = minimize_scalar(
        lambda s: -f(np.array([s]))[0], bounds=(lo, hi), method="bounded", options={"xatol": 1e-13}
    )
    return max(-found.fun, w[k])


def with_tolerance(data: dict, tolerance: float) -> dict:
    """A scenario dict with its dt replaced by a tolerance."""
    simulation = {k: v for k, v in data["simulation"].items() if k != "dt"}
    return {**data, "simulation": {**simulation, "tolerance": tolerance}}


def check(summary: dict, key: str, exact: float, tolerance: float) -> None:
    true_error = abs(summary[key] - exact) / abs(exact)
    estimate = summary["estimated_error"]
    assert true_error <= tolerance, (true_error, estimate)
    assert estimate >= true_error, (true_error, estimate)
    assert estimate <= 3 * tolerance, (true_error, estimate)


@pytest.mark.parametrize("tolerance", [1e-3, 1e-4, 1e-5])
@pytest.mark.parametrize("modes", [3, 9])
@pytest.mark.parametrize("alpha", [0.25, 0.5])
def test_frybas_moving_force_within_the_tolerance(alpha, modes, tolerance):
    v = alpha * OMEGA_1 * L / np.pi
    exact = exact_peak(lambda t: fryba_midspan(t, alpha, modes), 1.5 * L / v)
    scenario = with_tolerance(fryba_crossing(alpha, modes=modes), tolerance)
    summary = cranedyn.simulate(scenario).summary()
    check(summary, "max_midspan_deflection_m", exact, tolerance)
    assert summary["residual_swing_amplitude_rad"] is None  # the force never stops on the span


@pytest.mark.parametrize("tolerance", [1e-3, 1e-4, 1e-5])
def test_moving_mass_within_the_tolerance(tolerance):
    k = np.arange(1, MASS_MODES + 1) * np.pi / MASS_SPAN
    exact = exact_peak(
        lambda t: reference_modal_coordinates(t) @ np.sin(k * MASS_SPAN / 2),
        MASS_SPAN / MASS_SPEED,
    )
    scenario = with_tolerance(simulate_mass(1e-3).scenario.to_dict(), tolerance)
    check(cranedyn.simulate(scenario).summary(), "max_midspan_deflection_m", exact, tolerance)


def test_residual_swing_within_the_tolerance(short_qd300):
    tolerance = 1e-4
    data = with_tolerance(short_qd300.to_dict(), tolerance)
    summary = cranedyn.simulate(data).summary()
    fine = short_qd300.replace({"simulation.dt": summary["dt_s"] / 32})
    exact = cranedyn.simulate(fine).summary()
    assert exact["residual_swing_amplitude_rad"] > 0.1 * exact["max_abs_swing_angle_rad"]
    check(summary, "residual_swing_amplitude_rad", exact["residual_swing_amplitude_rad"], tolerance)
    check(summary, "max_midspan_deflection_m", exact["max_midspan_deflection_m"], tolerance)


@pytest.mark.parametrize("steps_per_period", [100, 400, 1600])
@pytest.mark.parametrize("alpha", [0.25, 0.5])
def test_error_estimate_of_a_given_dt_is_not_below_the_true_error(alpha, steps_per_period):
    v = alpha * OMEGA_1 * L / np.pi
    exact = exact_peak(lambda t: fryba_midspan(t, alpha, 9), 1.5 * L / v)
    data = fryba_crossing(alpha, modes=9, steps_per_period=steps_per_period)
    data["simulation"]["error_estimate"] = True
    summary = cranedyn.simulate(data).summary()
    true_error = abs(summary["max_midspan_deflection_m"] - exact) / exact
    assert summary["estimated_error"] >= true_error
    assert summary["dt_s"] == data["simulation"]["dt"]
    # The run itself is the one at the given dt, not one of the coarser runs of the estimate.
    plain = {**data, "simulation": {**data["simulation"], "error_estimate": False}}
    assert (
        summary["max_midspan_deflection_m"]
        == cranedyn.simulate(plain).summary()["max_midspan_deflection_m"]
    )


def test_the_chosen_step_reproduces_the_run(short_qd300):
    """``dt_s`` is the step of the returned run: running at it gives the same numbers."""
    summary = cranedyn.simulate(with_tolerance(short_qd300.to_dict(), 1e-4)).summary()
    again = cranedyn.simulate(short_qd300.replace({"simulation.dt": summary["dt_s"]})).summary()
    for key in ("max_midspan_deflection_m", "residual_swing_amplitude_rad", "steps"):
        assert again[key] == summary[key]
    assert again["estimated_error"] is None
