"""Trolley motion profiles: kinematic consistency and the paper's peak accelerations.

Sources: the profile definitions of docs/model.md (the paper's equations (17)-(18) and its
Appendix B); the peak accelerations 0.0464, 0.0729 and 0.0928 m/s² (constant, sine, ramp) of
the paper's §4.2.2, obtained with the acceleration time equal to the swing period 2π√(l/g) for
v_max = 0.4167 m/s, l = 20 m, g = 9.8 m/s²; quadrature (scipy.integrate.quad) for v = ∫a and
x = ∫v.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

import cranedyn
from cranedyn.motion import trolley_motion

SYMMETRIC = ("constant", "ramp", "sine")


def _scenario(profile: str, start: float, v_max: float, t_a: float, distance: float):
    return cranedyn.load_scenario(
        {
            "girder": {
                "length": start + distance + 1.0,
                "youngs_modulus": 2.06e11,
                "density": 7850.0,
                "area": 0.24,
                "second_moment": 0.3238,
            },
            "trolley": {"mass": 8e4},
            "payload": {"mass": 3e5, "cable_length": 10.0},
            "motion": {
                "profile": profile,
                "start": start,
                "max_speed": v_max,
                "accel_time": t_a,
                "distance": distance,
            },
            "simulation": {"model": "force", "modes": 1, "dt": 0.05, "gravity": 9.8},
        }
    )


moves = st.tuples(
    st.floats(0.0, 5.0),  # start (m)
    st.floats(0.05, 3.0),  # max speed (m/s)
    st.floats(0.2, 20.0),  # acceleration time (s)
    st.floats(0.0, 3.0),  # cruise time / acceleration time
)


@settings(max_examples=25, deadline=None)
@given(moves)
def test_profiles_reach_the_same_speed_and_distance(move):
    start, v_max, t_a, cruise_ratio = move
    distance = v_max * t_a * (1 + cruise_ratio)  # D = v_max (t_a + t_c)
    for profile in SYMMETRIC:
        motion = trolley_motion(_scenario(profile, start, v_max, t_a, distance))
        t = np.linspace(0, motion.end_time, 2001)
        k = motion.evaluate(t)
        assert motion.evaluate(t_a).v == pytest.approx(v_max, rel=1e-12)
        assert k.v.max() <= v_max * (1 + 1e-12)
        assert k.v.min() >= -1e-12 * v_max
        end = motion.evaluate(motion.end_time)
        assert end.x - start == pytest.approx(distance, rel=1e-12)
        assert end.v == pytest.approx(0.0, abs=1e-12 * v_max)
        # at rest after the move
        after = motion.evaluate(motion.end_time + np.array([1e-9, 1.0, 100.0]), side=+1)
        np.testing.assert_allclose(after.x, start + distance, rtol=1e-12)
        np.testing.assert_array_equal(after.v, 0.0)
        np.testing.assert_array_equal(after.a, 0.0)


@settings(max_examples=10, deadline=None)
@given(moves, st.sampled_from(SYMMETRIC))
def test_velocity_and_position_are_integrals(move, profile):
    """v(t) = ∫₀ᵗ a and x(t) = x(0) + ∫₀ᵗ v by quadrature, split at the breakpoints; x and v
    continuous across every breakpoint."""
    start, v_max, t_a, cruise_ratio = move
    distance = v_max * t_a * (1 + cruise_ratio)
    motion = trolley_motion(_scenario(profile, start, v_max, t_a, distance))
    bps = np.append(motion.breakpoints, motion.end_time)
    times = np.linspace(0, motion.end_time * 1.1, 9)[1:]
    for t in times:
        pieces = [(lo, min(hi, t)) for lo, hi in zip(bps[:-1], bps[1:], strict=True) if lo < t]
        pieces.append((min(bps[-1], t), t))
        # A phase shorter than round-off (e.g. a 1e-15 s cruise) contributes below 1e-12 of
        # the tolerance, and QUADPACK rightly refuses to sample it.
        pieces = [(lo, hi) for lo, hi in pieces if hi - lo > 1e-12 * t_a]

        def acc(s):
            return float(motion.evaluate(s).a)

        def vel(s):
            return float(motion.evaluate(s).v)

        v_int = sum(quad(acc, lo, hi, epsabs=1e-13, epsrel=1e-12)[0] for lo, hi in pieces)
        x_int = sum(quad(vel, lo, hi, epsabs=1e-13, epsrel=1e-12)[0] for lo, hi in pieces)
        now = motion.evaluate(t)
        assert float(now.v) == pytest.approx(v_int, abs=1e-9 * v_max)
        assert float(now.x) == pytest.approx(start + x_int, abs=1e-9 * max(distance, 1.0))
    left, right = motion.evaluate(bps, side=-1), motion.evaluate(bps, side=+1)
    np.testing.assert_allclose(left.x, right.x, rtol=1e-14, atol=1e-14)
    np.testing.assert_allclose(left.v, right.v, rtol=1e-14, atol=1e-14)


@pytest.mark.parametrize(
    ("profile", "paper"), [("constant", 0.0464), ("sine", 0.0729), ("ramp", 0.0928)]
)
def test_paper_peak_accelerations(profile, paper):
    """The paper's §4.2.2 numbers to its 3 significant digits, from a simulated run's summary
    (accel time = swing period of a 20 m cable, g = 9.8 m/s², v_max = 0.4167 m/s)."""
    period = 2 * np.pi * np.sqrt(20.0 / 9.8)
    scenario = _scenario(profile, 2.0, 0.4167, period, 27.0).replace(
        {"simulation.duration": period, "simulation.dt": 0.01, "payload.cable_length": 20.0}
    )
    peak = cranedyn.simulate(scenario).summary()["max_abs_trolley_acceleration_m_s2"]
    assert f"{peak:.3g}" == f"{paper:.3g}"
    # and the closed form of docs/model.md: peak = (1, π/2, 2) × v_max / t_a
    factor = {"constant": 1.0, "sine": np.pi / 2, "ramp": 2.0}[profile]
    assert peak == pytest.approx(factor * 0.4167 / period, rel=1e-5)


def _smooth_move(t, start=1.0, distance=6.0, duration=12.0):
    """A rest-to-rest move x = x₀ + D (s − sin(2πs)/2π), s = t/T, with its v and a."""
    s = t / duration
    x = start + distance * (s - np.sin(2 * np.pi * s) / (2 * np.pi))
    v = distance / duration * (1 - np.cos(2 * np.pi * s))
    a = distance / duration**2 * 2 * np.pi * np.sin(2 * np.pi * s)
    return x, v, a


def test_table_reproduces_a_smooth_motion():
    """A table sampled from a known rest-to-rest move gives back x, v, a; the errors fall at
    the orders of a clamped cubic spline (x: h⁴, v: h³, a: h²)."""
    fine = np.linspace(0, 12.0, 3001)
    exact = _smooth_move(fine)
    errors = []
    for rows in (25, 49, 97):
        times = np.linspace(0, 12.0, rows)
        positions = _smooth_move(times)[0]
        scenario = _scenario("constant", 1.0, 1.0, 1.0, 6.0).replace(
            {
                "motion.profile": "table",
                "motion.start": None,
                "motion.times": times.tolist(),
                "motion.positions": positions.tolist(),
                "motion.max_speed": None,
                "motion.accel_time": None,
                "motion.distance": None,
            }
        )
        k = trolley_motion(scenario).evaluate(fine)
        got = (k.x, k.v, k.a)
        errors.append([np.max(np.abs(g - w)) for g, w in zip(got, exact, strict=True)])
    errors = np.array(errors)
    assert errors[-1, 0] < 1e-6 and errors[-1, 1] < 1e-5 and errors[-1, 2] < 1e-3, errors[-1]
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all(orders[:, 0] > 3.7), orders
    assert np.all(orders[:, 1] > 2.7), orders
    assert np.all(orders[:, 2] > 1.8), orders


def test_table_run_follows_the_table():
    """Through simulate(): the result's trolley histories are the table's smooth motion."""
    times = np.linspace(0, 12.0, 97)
    scenario = _scenario("constant", 1.0, 1.0, 1.0, 6.0).replace(
        {
            "motion.profile": "table",
            "motion.start": None,
            "motion.times": times.tolist(),
            "motion.positions": _smooth_move(times)[0].tolist(),
            "motion.max_speed": None,
            "motion.accel_time": None,
            "motion.distance": None,
            "simulation.duration": 13.0,
            "simulation.dt": 0.05,
        }
    )
    result = cranedyn.simulate(scenario)
    x, v, _ = _smooth_move(np.minimum(result.time, 12.0))
    v = np.where(result.time <= 12.0, v, 0.0)
    np.testing.assert_allclose(result.trolley_position, x, atol=1e-6)
    np.testing.assert_allclose(result.trolley_velocity, v, atol=1e-5)
    assert result.summary()["trolley_stop_time_s"] == pytest.approx(12.0)
