"""Built-in profiles with a negative distance: a move toward x = 0, no time table needed."""

from __future__ import annotations

import numpy as np
import pytest

import cranedyn
from cranedyn import ScenarioError
from cranedyn.motion import trolley_motion


@pytest.mark.parametrize("profile", ["constant", "ramp", "sine"])
def test_a_return_move_ends_distance_before_its_start(qd300, profile):
    back = qd300.replace(
        {"motion.profile": profile, "motion.start": 29.0, "motion.distance": -27.0}
    )
    motion = trolley_motion(back)
    t = np.linspace(0, motion.end_time, 2001)
    k = motion.evaluate(t)
    assert k.x[0] == 29.0 and k.x[-1] == pytest.approx(2.0, abs=1e-12)
    assert (k.v <= 0).all() and k.v.min() == pytest.approx(-qd300.motion.max_speed)
    assert np.all(np.diff(k.x) <= 1e-15)  # monotone toward x = 0
    # the travel time is |D| / v_max + t_a for all three profiles (module docstring)
    assert motion.end_time == pytest.approx(27.0 / qd300.motion.max_speed + 5.0)


def test_a_uniform_return_runs_at_minus_the_speed(qd300):
    back = qd300.replace(
        {"motion.profile": "uniform", "motion.start": 31.0, "motion.distance": -31.0}
    )
    for key in ("motion.accel_time",):
        back = back.replace({key: None})
    motion = trolley_motion(back)
    k = motion.evaluate(np.array([0.0, 10.0]))
    assert k.v.tolist() == [-qd300.motion.max_speed] * 2
    assert motion.end_time == pytest.approx(31.0 / qd300.motion.max_speed)


def test_a_return_move_mirrors_the_outward_move(short_qd300):
    """The girder is symmetric about midspan, so the move from L - x0 by -D is the mirror
    image of the move from x0 by +D: the same midspan deflection, the opposite swing angle.
    The code knows nothing of this symmetry, so it checks the signs in every coupling term."""
    span = short_qd300.girder.length
    out = short_qd300.replace({"motion.start": 2.0, "motion.distance": 3.0})
    back = short_qd300.replace({"motion.start": span - 2.0, "motion.distance": -3.0})
    a, b = cranedyn.simulate(out), cranedyn.simulate(back)
    scale = np.abs(a.midspan_deflection).max()
    # same equations on mirrored data: agreement to round-off (sin(iπ(L-x)/L) = ±sin(iπx/L))
    np.testing.assert_allclose(b.midspan_deflection, a.midspan_deflection, atol=1e-9 * scale)
    np.testing.assert_allclose(b.swing_angle, -a.swing_angle, atol=1e-9)
    np.testing.assert_allclose(b.wheel_load, a.wheel_load, rtol=1e-9)


def test_a_return_move_off_the_span_is_refused(qd300):
    with pytest.raises(ScenarioError, match=r"^motion.distance = -27.0 is not allowed.*>= -2"):
        qd300.replace({"motion.distance": -27.0})
    with pytest.raises(ScenarioError, match=r"^motion.distance = 0.0 is not allowed: must be a "):
        qd300.replace({"motion.distance": 0.0})
    with pytest.raises(ScenarioError, match=r"too short.*\|distance\| must be >= "):
        qd300.replace({"motion.start": 20.0, "motion.distance": -1.0})
