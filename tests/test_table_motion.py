"""The ``table`` and ``uniform`` trolley motions.

``table``: speed and acceleration are the derivatives of the spline through the rows, the
trolley rests before the first and after the last row, a shipped example uses a CSV file, and a
table sampled from a known smooth move reproduces that move in a simulation.

``uniform``: the load may run off the span; from then on it loads nothing and the girder
vibrates freely at its own frequencies.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest
import tomli_w

import cranedyn
from cranedyn.motion import TableMotion, trolley_motion

EXAMPLES = Path(__file__).resolve().parents[1] / "src" / "cranedyn" / "examples"

NO_SYMMETRIC_KEYS = {
    "motion.start": None,
    "motion.max_speed": None,
    "motion.accel_time": None,
    "motion.distance": None,
}


@pytest.fixture
def crane() -> cranedyn.Scenario:
    """The representative crane on a coarse, short setting (2 modes, dt = 10 ms)."""
    return cranedyn.load_scenario(EXAMPLES / "qd300t31m.toml").replace(
        {"simulation.dt": 0.01, "simulation.modes": 2}
    )


def as_table(scenario: cranedyn.Scenario, times, positions, **more) -> cranedyn.Scenario:
    changes = {
        **NO_SYMMETRIC_KEYS,
        "motion.profile": "table",
        "motion.times": [float(t) for t in times],
        "motion.positions": [float(x) for x in positions],
    }
    return scenario.replace({**changes, **more})


# -- the spline and its derivatives ------------------------------------------------------------


def test_not_a_knot_spline_reproduces_a_cubic_exactly():
    # A cubic spline with not-a-knot ends interpolates any cubic polynomial exactly, so its
    # speed and acceleration must be the polynomial's derivatives (to round-off).
    def x(t):
        return 2.0 + 0.5 * t + 0.02 * t**2 - 0.001 * t**3

    times = np.array([0.0, 1.5, 4.0, 4.5, 7.0, 10.0])
    motion = TableMotion(times, x(times), "not-a-knot")
    t = np.linspace(0.01, 9.99, 301)
    k = motion.evaluate(t)
    np.testing.assert_allclose(k.x, x(t), rtol=0, atol=1e-12)
    np.testing.assert_allclose(k.v, 0.5 + 0.04 * t - 0.003 * t**2, rtol=0, atol=1e-12)
    np.testing.assert_allclose(k.a, 0.04 - 0.006 * t, rtol=0, atol=1e-12)


def smoothstep(t, x0=2.0, travel=20.0, period=40.0):
    """x0 + D (3 s^2 - 2 s^3), s = t / T, and its two derivatives: a cubic at rest at both ends."""
    s = t / period
    return (
        x0 + travel * (3 * s**2 - 2 * s**3),
        travel / period * (6 * s - 6 * s**2),
        travel / period**2 * (6 - 12 * s),
    )


def test_clamped_spline_reproduces_a_cubic_at_rest_and_rests_outside():
    # The clamped spline has zero end speed, so it reproduces a cubic with zero end speed
    # exactly; before the first and after the last row the trolley rests.
    start, period = 5.0, 40.0
    rows = np.linspace(0.0, period, 6)
    motion = TableMotion(start + rows, smoothstep(rows)[0], "clamped")

    inside = np.linspace(start + 0.01, start + period - 0.01, 200)
    k = motion.evaluate(inside)
    x, v, a = smoothstep(inside - start)
    np.testing.assert_allclose(k.x, x, atol=1e-12)
    np.testing.assert_allclose(k.v, v, atol=1e-13)
    np.testing.assert_allclose(k.a, a, atol=1e-13)

    before, after = motion.evaluate(np.linspace(0, start, 7)), motion.evaluate([50.0, 90.0])
    assert np.all(before.x == 2.0) and np.all(before.v == 0) and np.all(before.a == 0)
    assert np.all(after.x == 22.0) and np.all(after.v == 0) and np.all(after.a == 0)
    # One-sided limits at the first and last row: the acceleration jumps there (a cubic at
    # rest starts with a = 6 D / T^2), the speed does not.
    a0 = 6 * 20.0 / period**2
    assert motion.evaluate(start, side=-1).a == 0
    assert motion.evaluate(start, side=+1).a == pytest.approx(a0, rel=1e-12)
    assert motion.evaluate(start + period, side=-1).a == pytest.approx(-a0, rel=1e-12)
    assert motion.evaluate(start + period, side=+1).a == 0
    assert motion.evaluate(start, side=+1).v == pytest.approx(0, abs=1e-12)
    # ... so both are breakpoints of the time grid, and the trolley stops at the last row
    assert {start, start + period} <= set(motion.breakpoints)
    assert motion.stop_time == start + period


def test_speed_and_acceleration_are_derivatives_of_the_position():
    # Irregular rows; compare with central differences of the interpolated position (error
    # O(h^2) with h = 1e-4 s, far below the tolerance) and with the integral of the speed.
    from scipy.integrate import cumulative_trapezoid

    rng = np.random.default_rng(7)
    times = np.cumsum(rng.uniform(0.5, 3.0, 12))
    positions = 3.0 + np.cumsum(rng.uniform(0.0, 2.0, 12))
    motion = TableMotion(times, positions, "clamped")
    np.testing.assert_allclose(motion.evaluate(times).x, positions, atol=1e-12)

    # Away from the rows: there the spline's third derivative jumps, which a difference
    # across the row would smear.
    h = 1e-4
    t = np.linspace(times[0], times[-1], 997)
    t = t[np.abs(t[:, None] - times[None, :]).min(axis=1) > 2 * h]
    k = motion.evaluate(t)
    v_diff = (motion.evaluate(t + h).x - motion.evaluate(t - h).x) / (2 * h)
    a_diff = (motion.evaluate(t + h).v - motion.evaluate(t - h).v) / (2 * h)
    np.testing.assert_allclose(k.v, v_diff, atol=1e-7)
    np.testing.assert_allclose(k.a, a_diff, atol=1e-7)

    fine = np.linspace(times[0], times[-1], 20001)
    travelled = cumulative_trapezoid(motion.evaluate(fine).v, fine, initial=0.0)
    np.testing.assert_allclose(positions[0] + travelled, motion.evaluate(fine).x, atol=1e-6)
    # the acceleration of a cubic spline is linear between rows: its peak sits on a row
    peak = np.abs(motion.evaluate(fine).a).max()
    assert motion.peak_acceleration == pytest.approx(peak, rel=1e-3)
    assert motion.peak_acceleration >= peak


# -- in a simulation ---------------------------------------------------------------------------


def sampled(move, spacing: float):
    """Rows every ~spacing (s) on each phase of a motion, its breakpoints among them."""
    edges = move.breakpoints
    pieces = [
        np.linspace(lo, hi, max(1, math.ceil((hi - lo) / spacing)) + 1)
        for lo, hi in zip(edges[:-1], edges[1:], strict=True)
    ]
    times = np.unique(np.concatenate(pieces))
    return times, move.evaluate(times).x


def test_table_sampled_from_the_sine_profile_reproduces_it(crane):
    # The half-sine acceleration profile, sampled into a table and interpolated by the clamped
    # spline, must give the same swing. The spline's acceleration error is O(h^2) in the row
    # spacing h; the swing, which integrates the acceleration twice, converges at least as
    # fast. The reference is the analytic profile run through the same integrator.
    sine = crane.replace(
        {
            "motion.profile": "sine",
            "motion.accel_time": 2.0,
            "motion.distance": 3.0,
            "simulation.duration": 14.0,
        }
    )
    move = trolley_motion(sine)
    reference = cranedyn.simulate(sine)
    scale = np.abs(reference.swing_angle).max()
    assert scale > 1e-3  # the move does swing the payload

    fine = np.linspace(0.0, 14.0, 4001)
    swing_error, accel_error = [], []
    for spacing in (0.5, 0.25):
        table = as_table(sine, *sampled(move, spacing))
        got = trolley_motion(table)
        accel_error.append(np.abs(got.evaluate(fine).a - move.evaluate(fine).a).max())
        result = cranedyn.simulate(table)
        assert result.summary()["trolley_stop_time_s"] == pytest.approx(move.stop_time)
        theta = np.interp(reference.time, result.time, result.swing_angle)
        swing_error.append(np.abs(theta - reference.swing_angle).max() / scale)
    assert accel_error[0] / accel_error[1] > 2**1.7  # order >= 1.7 (theory: 2)
    assert swing_error[0] / swing_error[1] > 2**2  # order > 2
    assert swing_error[1] < 1e-3


def test_rest_before_and_after_the_table_in_a_simulation(crane):
    # Rows from 3 s to 13 s: the trolley waits at the first position, so the payload hangs still
    # and the girder stays in its static equilibrium; after 13 s it rests, and the residual
    # swing is measured from there.
    times = np.linspace(0.0, 10.0, 6)
    x, _, _ = smoothstep(times, x0=4.0, travel=6.0, period=10.0)
    scenario = as_table(crane, times + 3.0, x, **{"simulation.duration": 20.0})
    result = cranedyn.simulate(scenario)
    waiting = result.time < 3.0
    assert np.all(result.trolley_position[waiting] == 4.0)
    assert np.all(result.trolley_velocity[waiting] == 0.0)
    np.testing.assert_allclose(result.swing_angle[waiting], 0.0, atol=1e-12)
    w0 = result.midspan_deflection[0]
    np.testing.assert_allclose(result.midspan_deflection[waiting], w0, rtol=1e-9)

    resting = result.time > 13.0
    assert np.all(result.trolley_position[resting] == pytest.approx(10.0))
    assert np.all(result.trolley_velocity[resting] == 0.0)
    summary = result.summary()
    assert summary["trolley_stop_time_s"] == 13.0
    residual = summary["residual_swing_amplitude_rad"]
    assert residual == pytest.approx(np.abs(result.swing_angle[result.time >= 13.0]).max())
    assert residual > 0


def test_relative_table_file_is_taken_from_the_scenario_folder(crane, tmp_path, monkeypatch):
    case = tmp_path / "case"
    (case / "tables").mkdir(parents=True)
    (case / "tables" / "move.csv").write_text("time,position\n0,4\n5,7\n")
    data = as_table(crane, [0, 1], [4, 5]).to_dict()
    del data["motion"]["times"], data["motion"]["positions"]
    data["motion"]["file"] = "tables/move.csv"
    (case / "s.toml").write_text(tomli_w.dumps(data))
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)

    scenario = cranedyn.load_scenario("../case/s.toml")
    assert Path(scenario.motion.file) == (case / "tables" / "move.csv").resolve()
    move = trolley_motion(scenario)
    assert move.evaluate(5.0).x == pytest.approx(7.0)
    # the resolved path survives a round trip through to_toml and replace
    assert cranedyn.load_scenario(scenario.to_dict()).motion.file == scenario.motion.file


def test_shipped_table_example():
    scenario = cranedyn.load_scenario(EXAMPLES / "table_move.toml")
    assert Path(scenario.motion.file) == (EXAMPLES / "table_move.csv").resolve()
    move = trolley_motion(scenario)
    # The table samples x = 2 + 27 (10 s^3 - 15 s^4 + 6 s^5), s = t / 90 s (its header), whose
    # peak speed is 1.875 D / T at s = 1/2.
    assert move.evaluate(0.0).x == pytest.approx(2.0) and move.evaluate(90.0).x == pytest.approx(
        29.0
    )
    assert move.evaluate(45.0).v == pytest.approx(1.875 * 27.0 / 90.0, rel=1e-3)
    assert move.stop_time == 90.0
    short = scenario.replace({"simulation.duration": 1.0, "simulation.dt": 0.01})
    summary = cranedyn.simulate(short).summary()
    assert summary["max_midspan_deflection_m"] > 0


def test_shipped_example_folder_is_self_contained(tmp_path):
    # Copying the example pair elsewhere keeps it working (the CSV is found beside the TOML).
    for name in ("table_move.toml", "table_move.csv"):
        shutil.copy(EXAMPLES / name, tmp_path / name)
    scenario = cranedyn.load_scenario(tmp_path / "table_move.toml")
    assert Path(scenario.motion.file) == (tmp_path / "table_move.csv").resolve()


# -- uniform: running off the span -------------------------------------------------------------


def test_uniform_load_runs_off_the_span_and_the_girder_vibrates_freely():
    # From x = 25 m at 5 m/s the load leaves the 31 m span at t_e = 1.2 s and runs on to 37.5 m.
    scenario = cranedyn.load_scenario(EXAMPLES / "qd300t31m.toml").replace(
        {
            "motion.profile": "uniform",
            "motion.accel_time": None,
            "motion.start": 25.0,
            "motion.max_speed": 5.0,
            "motion.distance": 12.5,
            "simulation.dt": 0.002,
            "simulation.modes": 3,
        }
    )
    result = cranedyn.simulate(scenario)
    g = scenario.girder
    t_exit = (g.length - 25.0) / 5.0
    assert result.time[-1] == pytest.approx(12.5 / 5.0)
    assert result.trolley_position[-1] == pytest.approx(37.5)
    assert result.summary()["residual_swing_amplitude_rad"] is None  # it never stops

    on, off = result.time < t_exit - 1e-9, result.time > t_exit + 1e-9
    assert np.all(result.wheel_load[on] > 0)
    assert np.all(result.wheel_load[off] == 0.0)

    # Off the span each mode is a free undamped oscillator at ω_i = (iπ/L)² √(EI/ρA)
    # (simply supported Euler–Bernoulli beam). Newmark's average-acceleration rule is the
    # trapezoidal rule, which advances such an oscillator by the phase Ω h = 2 arctan(ω h / 2)
    # per step exactly (Hughes, "The Finite Element Method", 2000, §9.3: period elongation),
    # so each modal coordinate must be A cos Ω(t - t_e) + B sin Ω(t - t_e) to round-off.
    free = result.time >= t_exit - 1e-12
    t = result.time[free] - t_exit
    h = np.diff(t)
    assert np.ptp(h) < 1e-12  # equal steps after the exit breakpoint
    h = float(h.mean())
    c = math.sqrt(g.youngs_modulus * g.second_moment / (g.density * g.area))
    for i in (1, 2, 3):
        omega = (i * math.pi / g.length) ** 2 * c
        discrete = 2 * math.atan(omega * h / 2) / h
        q = result.modal_coordinates[free, i - 1]
        basis = np.column_stack([np.cos(discrete * t), np.sin(discrete * t)])
        coef, *_ = np.linalg.lstsq(basis, q, rcond=None)
        assert np.abs(q).max() > 0
        np.testing.assert_allclose(basis @ coef, q, rtol=0, atol=1e-9 * np.abs(q).max())
        # and the discrete frequency is the girder's own: the same as ω to (ω h)² / 12
        assert discrete == pytest.approx(omega, rel=(omega * h) ** 2 / 12 * 1.1)
