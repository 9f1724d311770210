"""The hoist's rope length l(t): the trolley's profile shapes, delayed and signed, and tables."""

from __future__ import annotations

import numpy as np
import pytest

from cranedyn.motion.hoist import ProfileHoist, RopeLength, TableHoist


def constant_hoist_by_hand(t, l0, v, ta, d, t0):
    """l(t) of a constant-acceleration hoist written out phase by phase (a0 = v/ta)."""
    a0 = v / ta
    tc = d / v - ta
    tau = np.asarray(t, float) - t0
    reeled = np.select(
        [tau <= 0, tau <= ta, tau <= ta + tc, tau <= 2 * ta + tc],
        [
            0.0,
            a0 * tau**2 / 2,
            v * ta / 2 + v * (tau - ta),
            d - a0 * (2 * ta + tc - tau) ** 2 / 2,
        ],
        d,
    )
    return l0 - reeled


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_constant_profile_is_the_phase_by_phase_formula(sign):
    hoist = ProfileHoist("constant", 12.0, sign * 0.5, 2.0, sign * 3.0, start_time=1.5)
    t = np.linspace(0.0, 12.0, 481)
    expected = 12.0 - sign * (12.0 - constant_hoist_by_hand(t, 12.0, 0.5, 2.0, 3.0, 1.5))
    np.testing.assert_allclose(hoist.evaluate(t).x, expected, rtol=0, atol=1e-12)
    # breakpoints: the move's phase ends, shifted by the start time, and t = 0
    np.testing.assert_allclose(
        hoist.breakpoints, [0.0, 1.5, 3.5, 7.5, 9.5]
    )  # t_c = d/v - t_a = 4 s
    assert hoist.end_time == pytest.approx(9.5)
    assert hoist.extremes() == pytest.approx(sorted([12.0, 12.0 - sign * 3.0]))


@pytest.mark.parametrize("profile", ["constant", "ramp", "sine"])
def test_rates_are_the_derivatives_of_the_length(profile):
    hoist = ProfileHoist(profile, 8.0, 0.4, 1.0, 2.0, start_time=0.5)
    t = np.linspace(0.01, 6.0, 300)
    h = 1e-5  # central differences: error ~ h^2 |l'''| ~ 1e-10
    k = hoist.evaluate(t)
    dl = (hoist.evaluate(t + h).x - hoist.evaluate(t - h).x) / (2 * h)
    dv = (hoist.evaluate(t + h).v - hoist.evaluate(t - h).v) / (2 * h)
    smooth = np.min(np.abs(np.subtract.outer(t, hoist.breakpoints)), axis=1) > 2 * h
    np.testing.assert_allclose(k.v, dl, atol=1e-8)
    np.testing.assert_allclose(k.a[smooth], dv[smooth], atol=1e-6)
    # raising: the rope shortens at up to the hook speed
    assert k.v.min() == pytest.approx(-0.4) and k.v.max() <= 0


def test_one_sided_limits_at_the_start():
    hoist = ProfileHoist("constant", 8.0, 0.4, 1.0, 2.0, start_time=0.5)
    assert hoist.evaluate(0.5, side=-1).a == 0.0
    assert hoist.evaluate(0.5, side=+1).a == pytest.approx(-0.4)


def test_table_rests_outside_its_rows_and_finds_its_extremes():
    hoist = TableHoist([1.0, 3.0, 5.0], [10.0, 6.0, 9.0])
    k = hoist.evaluate(np.array([0.0, 1.0, 5.0, 7.0]))
    np.testing.assert_allclose(k.x, [10.0, 10.0, 9.0, 9.0])
    np.testing.assert_allclose(k.v, 0.0, atol=1e-12)
    shortest, longest = hoist.extremes()
    fine = hoist.evaluate(np.linspace(1, 5, 40001)).x
    assert shortest == pytest.approx(fine.min(), abs=1e-8) and longest == pytest.approx(10.0)


def test_no_hoist_holds_the_length():
    rope = RopeLength(7.0)
    k = rope.evaluate(np.array([0.0, 3.0]))
    assert list(k.x) == [7.0, 7.0] and not k.v.any() and not k.a.any() and not rope.moves
