"""The jerk-limited S-curve, move sequences, the EI and ZVDD shapers, and the free-swing
amplitude: each against an independent closed form, quadrature or ODE solution."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq

import cranedyn
from cranedyn.motion import (
    SCurveMove,
    band_centre_frequency,
    design_frequency,
    free_swing_amplitude,
    shaper_impulses,
    trolley_motion,
)

G = 9.81


def _crane(motion: dict, span: float = 60.0, **simulation) -> cranedyn.Scenario:
    return cranedyn.load_scenario(
        {
            "girder": {
                "length": span,
                "youngs_modulus": 2.06e11,
                "density": 7850.0,
                "area": 0.24,
                "second_moment": 0.3238,
            },
            "trolley": {"mass": 8e4},
            "payload": {"mass": 3e5, "cable_length": 10.0},
            "motion": motion,
            "simulation": {"model": "pendulum", "modes": 2, "dt": 0.01, "gravity": G, **simulation},
        }
    )


# -- the S-curve -----------------------------------------------------------------------------


def test_scurve_segment_times_reaching_full_speed():
    # The textbook seven-segment move (e.g. Biagiotti & Melchiorri, Trajectory Planning for
    # Automatic Machines and Robots, 2008, section 3.4): T_j = A/J, T_a = V/A - A/J, and the
    # total time D/V + V/A + A/J when V and A are both reached.
    v, a, j, d = 0.4, 0.1, 0.05, 27.0
    move = SCurveMove(2.0, v, a, j, d)
    t = move.segments
    assert t.jerk_time == pytest.approx(a / j, rel=1e-14)
    assert t.hold_time == pytest.approx(v / a - a / j, rel=1e-14)
    assert t.move_time == pytest.approx(d / v + v / a + a / j, rel=1e-14)
    assert (t.peak_speed, t.peak_accel) == (v, pytest.approx(a, rel=1e-14))
    np.testing.assert_allclose(
        move.breakpoints, [0, 2, 4, 6, 67.5, 69.5, 71.5, 73.5], rtol=0, atol=1e-12
    )


def _kinematics_by_quadrature(move, t_end):
    """v = ∫a and x = x0 + ∫v by adaptive quadrature, piece by piece between breakpoints."""
    acc = lambda s: float(move.evaluate(np.array([s])).a[0])  # noqa: E731
    speed = lambda s: float(move.evaluate(np.array([s])).v[0])  # noqa: E731
    edges = np.union1d(move.breakpoints, [t_end])
    v = sum(
        quad(acc, lo, hi, epsabs=1e-13)[0] for lo, hi in zip(edges[:-1], edges[1:], strict=True)
    )
    x = sum(
        quad(speed, lo, hi, epsabs=1e-13)[0] for lo, hi in zip(edges[:-1], edges[1:], strict=True)
    )
    return v, x


moves = st.tuples(
    st.floats(0.05, 2.0),  # V (m/s)
    st.floats(0.02, 1.0),  # A (m/s^2)
    st.floats(0.01, 2.0),  # J (m/s^3)
    st.floats(0.01, 30.0),  # D (m)
)


@settings(max_examples=40, deadline=None, derandomize=True)
@given(moves)
def test_scurve_distance_and_limits(case):
    v_max, a_max, j_max, distance = case
    move = SCurveMove(1.0, v_max, a_max, j_max, distance)
    t = move.segments

    # The peak speed: the full one when the distance allows it, else the root of D = v T_1(v)
    # with T_1(v) = v/A + A/J (A reached) or 2 sqrt(v/J) (not reached), found by brentq.
    def accel_phase(v):
        return v / a_max + a_max / j_max if v * j_max >= a_max**2 else 2 * math.sqrt(v / j_max)

    if distance >= v_max * accel_phase(v_max):
        expected = v_max
    else:
        expected = brentq(lambda v: v * accel_phase(v) - distance, 1e-12, v_max, xtol=1e-15)
    assert t.peak_speed == pytest.approx(expected, rel=1e-9)
    # Distance and speed are the integrals of speed and acceleration; it ends at rest.
    v_end, x_travel = _kinematics_by_quadrature(move, t.move_time + 1.0)
    assert x_travel == pytest.approx(distance, rel=1e-9, abs=1e-12)
    assert abs(v_end) < 1e-9 * v_max
    end = move.evaluate(np.array([t.move_time, t.move_time + 5.0]))
    np.testing.assert_allclose(end.x, 1.0 + distance, rtol=1e-12)
    # Limits, on a fine grid with every breakpoint: the jerk from the differences of the
    # piecewise-linear acceleration is exact between breakpoints.
    grid = np.union1d(np.linspace(0, t.move_time, 20001), move.breakpoints)
    k = move.evaluate(grid)
    slack = 1 + 1e-12
    assert np.all(np.abs(k.v) <= v_max * slack)
    assert np.all(np.abs(k.a) <= a_max * slack)
    step = np.diff(grid)
    wide = step > 1e-6 * t.move_time  # a sliver beside a breakpoint only measures round-off
    jerk = np.diff(k.a)[wide] / step[wide]
    assert np.all(np.abs(jerk) <= j_max * (1 + 1e-6))
    assert np.all(np.diff(k.x) >= -1e-14 * np.abs(k.x).max())  # never backs up (to round-off)


def test_scurve_scenario_runs_and_keeps_its_breakpoints_on_the_grid():
    s = _crane(
        {"profile": "scurve", "max_speed": 0.4, "max_accel": 0.1, "max_jerk": 0.05, "distance": 20}
    )
    r = cranedyn.simulate(s)
    assert set(trolley_motion(s).breakpoints) <= set(np.round(r.time, 12))
    assert r.trolley_position[-1] == pytest.approx(20.0, abs=1e-12)
    assert np.abs(r.trolley_acceleration).max() == pytest.approx(0.1, rel=1e-12)


# -- move sequences --------------------------------------------------------------------------


def test_a_return_move_ends_where_it_started_and_rests_in_between():
    moves = [
        {"distance": 20.0, "max_speed": 0.5, "accel_time": 4.0, "dwell": 10.0},
        {"profile": "scurve", "distance": -20.0, "max_speed": 0.5, "max_accel": 0.2,
         "max_jerk": 0.1, "dwell": 3.0},
    ]  # fmt: skip
    s = _crane({"start": 5.0, "moves": moves})
    motion = trolley_motion(s)
    first = 4.0 + 20.0 / 0.5  # constant profile: 2 t_a + t_c = t_a + D / v
    second = 20.0 / 0.5 + 0.5 / 0.2 + 0.2 / 0.1  # S-curve: D/V + V/A + A/J
    assert motion.stop_time == pytest.approx(first + 10.0 + second, rel=1e-14)
    assert motion.end_time == pytest.approx(motion.stop_time + 3.0, rel=1e-14)
    # Inside the dwell; at its ends the one-sided limits belong to the moves.
    dwell = np.linspace(first, first + 10.0, 101)[1:-1]
    for side in (-1, 1):
        k = motion.evaluate(dwell, side=side)
        np.testing.assert_allclose(k.x, 25.0, rtol=1e-14)
        assert np.all(k.v == 0) and np.all(k.a == 0)
    r = cranedyn.simulate(s)
    assert r.trolley_position[-1] == pytest.approx(5.0, abs=1e-12)
    assert r.trolley_position.max() == pytest.approx(25.0, abs=1e-12)
    assert r.time[-1] == pytest.approx(motion.end_time)
    # The speed history integrates to the total (signed) distance, 0, and to +20 m at the dwell.
    between = r.time <= first
    assert np.trapezoid(r.trolley_velocity[between], r.time[between]) == pytest.approx(
        20.0, abs=1e-3
    )


def test_sequence_distance_is_the_sum_of_signed_moves():
    moves = [
        {"distance": 6.0, "max_speed": 1.0, "accel_time": 2.0, "dwell": 1.0},
        {"profile": "sine", "distance": -2.5, "max_speed": 0.5, "accel_time": 1.0},
        {"profile": "ramp", "distance": 4.0, "max_speed": 0.8, "accel_time": 3.0},
    ]
    motion = trolley_motion(_crane({"start": 1.0, "moves": moves}))
    assert motion.distance == pytest.approx(7.5)
    np.testing.assert_allclose(motion.stops, [7.0, 4.5, 8.5])
    assert motion.evaluate(np.array([motion.end_time])).x[0] == pytest.approx(8.5)


@pytest.mark.parametrize(
    ("moves", "match"),
    [
        ([{"distance": 0.0, "max_speed": 1.0, "accel_time": 1.0}], r"moves\[0\].distance = 0"),
        ([{"distance": 5.0, "max_speed": 1.0, "accel_time": 1.0},
          {"distance": -9.0, "max_speed": 1.0, "accel_time": 1.0}], r"moves\[1\].*off the span"),
        ([{"distance": 0.5, "max_speed": 1.0, "accel_time": 1.0}], "too short"),
        ([{"profile": "scurve", "distance": 5.0, "max_speed": 1.0, "max_jerk": 1.0}],
         r"max_jerk = 1.0 needs motion.moves\[0\].max_accel"),
        ([{"distance": 5.0, "max_speed": 1.0, "accel_time": 1.0, "dwel": 1.0}],
         "did you mean 'motion.moves\\[0\\].dwell'"),
        ([{"distance": 5.0, "max_speed": 1.0, "accel_time": 1.0, "dwell": -1.0}],
         r"moves\[0\].dwell = -1.0 is not allowed: must be a finite number >= 0 \(unit: s\)"),
    ],
)  # fmt: skip
def test_sequence_errors(moves, match):
    with pytest.raises(cranedyn.ScenarioError, match=match):
        _crane({"start": 2.0, "moves": moves}, span=10.0)


def test_single_move_keys_are_refused_beside_a_sequence():
    moves = [{"distance": 5.0, "max_speed": 1.0, "accel_time": 1.0}]
    with pytest.raises(cranedyn.ScenarioError, match="motion.profile = 'ramp' is not used"):
        _crane({"profile": "ramp", "moves": moves})
    with pytest.raises(cranedyn.ScenarioError, match="motion.max_speed = 1.0 is not used"):
        _crane({"max_speed": 1.0, "moves": moves})
    with pytest.raises(cranedyn.ScenarioError, match="max_jerk = 2.0 needs motion.max_accel"):
        _crane({"profile": "scurve", "max_speed": 1.0, "max_jerk": 2.0, "distance": 3.0})
    with pytest.raises(cranedyn.ScenarioError, match="max_accel = 2.0 is not used by profile"):
        _crane({"max_speed": 1.0, "accel_time": 1.0, "max_accel": 2.0, "distance": 3.0})


# -- shapers -------------------------------------------------------------------------------


def _gain(amplitudes, times, omega):
    """|Σ A_j exp(iωt_j)|, written here from the impulse sequence."""
    return abs(sum(a * complex(math.cos(omega * t), math.sin(omega * t))
                   for a, t in zip(amplitudes, times, strict=True)))  # fmt: skip


def _insensitive_band(kind, tolerance=0.05):
    """Width, as a fraction of the design frequency, of the frequency band around it on which
    the shaper leaves at most 5 % of the swing: the edges by brentq on the test's own gain."""
    amplitudes, times = shaper_impulses(kind, 1.0)
    excess = lambda w: _gain(amplitudes, times, w) - tolerance  # noqa: E731
    # Walk out from the design frequency until the gain first exceeds the tolerance.
    steps = np.arange(1, 2000) * 1e-3
    high = next(1 + s for s in steps if excess(1 + s) > 0)
    low = next(1 - s for s in steps if excess(1 - s) > 0)
    return brentq(excess, high - 1e-3, high, xtol=1e-14) - brentq(
        excess, low, low + 1e-3, xtol=1e-14
    )


@pytest.mark.parametrize(("kind", "width"), [("zv", 0.064), ("zvd", 0.287), ("ei", 0.40)])
def test_shaper_insensitivity_bands(kind, width):
    # Singhose, Seering & Singer (1994), "Residual vibration reduction using vector diagrams
    # to generate shaping inputs", and Singhose (2009), Table 1: the 5 % insensitivity of ZV,
    # ZVD and EI is 0.064, 0.287 and 0.40 (quoted to these digits).
    assert _insensitive_band(kind) == pytest.approx(width, abs=0.0015)


def test_ei_leaves_its_tolerance_at_the_design_frequency_with_a_flat_gain():
    for tolerance in (0.02, 0.05, 0.1):
        a, t = shaper_impulses("ei", 1.3, tolerance=tolerance)
        assert sum(a) == pytest.approx(1.0, rel=1e-15)
        assert _gain(a, t, 1.3) == pytest.approx(tolerance, rel=1e-12)
        h = 1e-5  # central difference: the slope is zero to O(h²)
        assert abs(_gain(a, t, 1.3 + h) - _gain(a, t, 1.3 - h)) / (2 * h) < 1e-8


def test_zvdd_is_zv_convolved_three_times_and_cancels_a_damped_mode():
    omega, zeta = 0.9, 0.05
    zv_a, zv_t = shaper_impulses("zv", omega, zeta)
    a, t = shaper_impulses("zvdd", omega, zeta)
    # Convolution of impulse trains: amplitudes multiply, times add.
    conv = {}
    for a1, t1 in zip(zv_a, zv_t, strict=True):
        for a2, t2 in zip(zv_a, zv_t, strict=True):
            for a3, t3 in zip(zv_a, zv_t, strict=True):
                key = round(t1 + t2 + t3, 9)
                conv[key] = conv.get(key, 0.0) + a1 * a2 * a3
    np.testing.assert_allclose(t, sorted(conv), rtol=1e-9)  # the keys are rounded to 1e-9 s
    np.testing.assert_allclose(a, [conv[k] for k in sorted(conv)], rtol=1e-12)
    # A damped mode exp(-ζωt) sin(ω_d t) excited by the impulses: no residual, also for the
    # first and second derivatives of the residual with respect to the frequency.
    w_d = omega * math.sqrt(1 - zeta**2)
    decay = np.exp(zeta * omega * t)
    residual = np.sum(a * decay * np.exp(1j * w_d * t))
    assert abs(residual) < 1e-14
    for power in (1, 2):
        assert abs(np.sum(a * decay * t**power * np.exp(1j * w_d * t))) < 1e-12 * t[-1] ** power


def test_shaper_designed_for_a_cable_range_uses_the_band_centre():
    base = {"profile": "constant", "max_speed": 0.4, "accel_time": 3.0, "distance": 20.0}
    s = _crane({**base, "shaper": "ei", "shaper_cable_range": [8.0, 12.0]})
    centre = (math.sqrt(G / 8.0) + math.sqrt(G / 12.0)) / 2
    assert design_frequency(s) == pytest.approx(centre, rel=1e-15)
    assert band_centre_frequency(G, 8.0, 12.0) == pytest.approx(centre, rel=1e-15)
    motion = trolley_motion(s)
    np.testing.assert_allclose(motion.delays, [0, math.pi / centre, 2 * math.pi / centre])
    plain = _crane({**base, "shaper": "zv"})
    assert design_frequency(plain) == pytest.approx(math.sqrt(G / 10.0), rel=1e-15)
    with pytest.raises(cranedyn.ScenarioError, match="shaper_cable_range = \\[0.0, 12.0\\]"):
        _crane({**base, "shaper": "zv", "shaper_cable_range": [0.0, 12.0]})
    with pytest.raises(cranedyn.ScenarioError, match="shaper_damping = 0.1 is not allowed"):
        _crane({**base, "shaper": "ei", "shaper_damping": 0.1})
    with pytest.raises(cranedyn.ScenarioError, match="shaper_tolerance = 1.5"):
        _crane({**base, "shaper": "ei", "shaper_tolerance": 1.5})


def test_shaped_scurve_keeps_the_limits_and_cancels_the_swing():
    motion = {"profile": "scurve", "max_speed": 0.4, "max_accel": 0.1, "max_jerk": 0.05,
              "distance": 20.0}  # fmt: skip
    plain = cranedyn.simulate(_crane(motion, dt=0.005))
    for kind in ("zv", "zvd", "zvdd", "ei"):
        r = cranedyn.simulate(_crane({**motion, "shaper": kind}, dt=0.005))
        # Σ A_j = 1 with A_j > 0: the shaped acceleration is an average of the profile's.
        assert np.abs(r.trolley_acceleration).max() <= 0.1 * (1 + 1e-12)
        amp = free_swing_amplitude(r.swing_angle[-1], r.swing_rate[-1], 10.0, G)
        left = 0.05 if kind == "ei" else 1e-3  # EI keeps its 5 % at the design frequency
        first = free_swing_amplitude(plain.swing_angle[-1], plain.swing_rate[-1], 10.0, G)
        assert amp < left * first + 1e-6


# -- the free-swing amplitude ----------------------------------------------------------------


@pytest.mark.parametrize(("angle", "rate"), [(0.0, 0.05), (0.02, -0.03), (0.8, 0.9), (-1.2, 0.0)])
def test_free_swing_amplitude_is_the_nonlinear_pendulum_turning_angle(angle, rate):
    length = 7.0

    def rhs(t, y):
        return [y[1], -G / length * math.sin(y[0])]

    # The first turning point (θ̇ = 0) of the free nonlinear pendulum, by an event.
    turn = lambda t, y: y[1]  # noqa: E731
    turn.terminal, turn.direction = True, 0
    first = [angle, rate] if rate != 0 else [angle, 0.0]
    sol = solve_ivp(rhs, (1e-9, 60.0), first, events=turn, rtol=1e-12, atol=1e-14)
    expected = abs(sol.y_events[0][0][0]) if rate != 0 else abs(angle)
    assert free_swing_amplitude(angle, rate, length, G) == pytest.approx(expected, rel=1e-9)


def test_a_sequence_scenario_round_trips_and_replaces():
    moves = [{"distance": 6.0, "max_speed": 1.0, "accel_time": 2.0, "dwell": 1.0},
             {"profile": "scurve", "distance": -6.0, "max_speed": 1.0, "max_accel": 0.5,
              "max_jerk": 0.5}]  # fmt: skip
    s = _crane({"start": 1.0, "moves": moves, "shaper": "zvd"})
    assert cranedyn.load_scenario(s.to_dict()) == s
    coarse = s.replace({"simulation.dt": 0.02})
    assert coarse.motion == s.motion and coarse.simulation.dt == 0.02
