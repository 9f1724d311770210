r"""The residual swing amplitude: the free swing after the stop, whatever the duration.

Source: energy conservation of the nonlinear pendulum on a support at rest. After the stop
(a = 0) the payload obeys ``l θ̈ + (g − Ẅ) sin θ = 0``; with Ẅ = 0 the energy
``½ l θ̇² + g (1 − cos θ)`` is constant and equals ``g (1 − cos A)`` at the turning points, so
the state at the stop gives the amplitude exactly: ``1 − cos A = 1 − cos θ + l θ̇²/(2g)``.

While the girder still vibrates, de/dt = θ̇ Ẅ sin θ. Integrating by parts,
``e − Ẇ θ̇ sin θ`` changes only by ``−∫ Ẇ d(θ̇ sin θ)/dt dt``, which for a girder vibration of
amplitude w̃ far faster than the swing is a relative ``O(2 w̃ ω²/g)`` (ω = √(g/l)): about 3e-4
for the undamped rest start below (w̃ ≈ 2 mm, ω² ≈ 0.7 s⁻², g = 9.8 m/s²). The summary keeps
that cross term (``free_swing_amplitude``); without it the same case is 3e-3 off.

The reference is a long run's largest |θ| after the stop (150 s, 10 to 20 swing periods),
sampled every 2 ms: near a turning point θ = A cos(ω δ) with |δ| <= dt/2, so sampling costs at
most (ω dt)²/8 = 4e-7 of A; and the average-acceleration rule keeps a linear oscillator's
energy exactly (Hughes, *The Finite Element Method*, §9.3), so the run does not drift.
"""

from __future__ import annotations

import numpy as np
import pytest

import cranedyn

TAIL = 150.0  # s simulated after the stop for the reference maximum


def move(qd300, cable: float, start: str, integrator: str = "kernel") -> cranedyn.Scenario:
    """The example crane's move (assumed parameters), 10 modes at dt = 2 ms."""
    return qd300.replace(
        {
            "payload.cable_length": cable,
            "simulation.initial_girder": start,
            "simulation.dt": 0.002,
            "simulation.integrator": integrator,
        }
    )


@pytest.mark.parametrize(
    "cable, start",
    # static start: the girder is nearly at rest at the stop (|Ẇ| ~ 6e-6 m/s); undamped rest
    # start: it still vibrates with |Ẇ| ~ 0.07 m/s and for ever (ζ = 0).
    [(14.0, "static"), (22.0, "static"), (14.0, "rest"), (22.0, "rest")],
)
def test_amplitude_is_the_largest_swing_of_a_long_run(qd300, cable, start):
    short = cranedyn.simulate(move(qd300, cable, start))
    summary = short.summary()
    stop = summary["trolley_stop_time_s"]
    assert summary["duration_s"] == pytest.approx(stop)  # the default run ends at the stop
    long_run = cranedyn.simulate(
        move(qd300, cable, start).replace({"simulation.duration": stop + TAIL})
    )
    after = long_run.time >= stop - 1e-9
    largest = np.max(np.abs(long_run.swing_angle[after]))
    if start == "rest":  # the case is one with a vibrating girder at the stop
        assert abs(summary["trolley_deflection_rate_at_stop_m_s"]) > 0.01
    # 1e-3: the requirement; the error budget above is below 3e-4
    assert summary["residual_swing_amplitude_rad"] == pytest.approx(largest, rel=1e-3)
    # the old quantity, |θ| at the stop, is not the amplitude (0.0164 vs 0.0272 rad at 14 m)
    assert summary["max_abs_swing_after_stop_rad"] < 0.9 * largest
    assert long_run.summary()["max_abs_swing_after_stop_rad"] == pytest.approx(largest)


@pytest.mark.parametrize("integrator", ["kernel", "reference"])
def test_amplitude_does_not_depend_on_the_duration(qd300, integrator):
    """The same amplitude from a run that ends at the stop and one that goes on 30 s, on
    either integrator; the largest |θ| after the stop does depend on it."""
    scenario = move(qd300, 14.0, "static", integrator).replace(
        {"simulation.dt": 0.02, "simulation.modes": 4}
    )
    at_stop = cranedyn.simulate(scenario).summary()
    later = cranedyn.simulate(
        scenario.replace({"simulation.duration": at_stop["trolley_stop_time_s"] + 30.0})
    ).summary()
    assert later["residual_swing_amplitude_rad"] == at_stop["residual_swing_amplitude_rad"]
    assert later["max_abs_swing_after_stop_rad"] > 1.5 * at_stop["max_abs_swing_after_stop_rad"]


def test_amplitude_is_null_when_the_run_ends_before_the_stop(qd300):
    scenario = move(qd300, 14.0, "static").replace({"simulation.dt": 0.02})
    summary = cranedyn.simulate(scenario.replace({"simulation.duration": 30.0})).summary()
    assert summary["trolley_stop_time_s"] > 30.0
    for key in (
        "residual_swing_amplitude_rad",
        "max_abs_swing_after_stop_rad",
        "swing_angle_at_stop_rad",
        "swing_rate_at_stop_rad_s",
        "trolley_deflection_rate_at_stop_m_s",
    ):
        assert summary[key] is None, key


def test_a_swing_over_the_top_has_amplitude_pi():
    from cranedyn.motion.swing import free_swing_amplitude

    # 1 − cos A = l θ̇²/(2g) = 2 exactly at the top: θ̇ = 2√(g/l)
    assert free_swing_amplitude(0.0, 2.0 * np.sqrt(9.8 / 10.0), 10.0, 9.8) == pytest.approx(np.pi)
    assert free_swing_amplitude(0.0, 3.0, 10.0, 9.8) == np.pi
    assert free_swing_amplitude(0.5, 0.0, 10.0, 9.8) == pytest.approx(0.5, rel=1e-15)


@pytest.mark.parametrize("cable, trolley_at", [(14.0, 3.0), (22.0, 6.0)])
def test_amplitude_across_the_girder_keeps_the_girders_speed(qd300, cable, trolley_at):
    """``residual_swing_amplitude_y_rad`` of a bridge move (the example's profile over 20 m,
    the trolley standing at ``trolley_at``) on the undamped rest start: the girder still
    vibrates at the stop (|Ẇ| = 0.18 and 0.27 m/s), and with θx = 0 the swing across it has
    the planar energy with the cross term −m_p l Ẇ θ̇y sin θy, so the error budget is the
    module's, O(2 w̃ ω²/g) with w̃ = |Ẇ|/ω₁ (3 and 4 mm): below 1e-3 (measured 4.2e-4 and
    7.7e-4) against the largest |θy| of the 150 s after the stop. Without the Ẇ term the same
    cases are 2.9e-3 and 6.0e-3 off."""
    from cranedyn.motion.swing import free_swing_amplitude

    profile = {key: qd300.motion.model_dump()[key] for key in ("profile", "max_speed",
                                                                 "accel_time")}  # fmt: skip
    scenario = move(qd300, cable, "rest").replace(
        {
            "motion": {"profile": "none", "start": trolley_at},
            "bridge": {**profile, "distance": 20.0},
            "simulation.swing": "spherical",
        }
    )
    summary = cranedyn.simulate(scenario).summary()
    stop = summary["trolley_stop_time_s"]
    long_run = cranedyn.simulate(scenario.replace({"simulation.duration": stop + TAIL}))
    largest = np.max(np.abs(long_run.swing_angle_y[long_run.time >= stop - 1e-9]))
    assert abs(summary["trolley_deflection_rate_at_stop_m_s"]) > 0.1
    assert summary["residual_swing_amplitude_y_rad"] == pytest.approx(largest, rel=1e-3)
    assert summary["residual_swing_amplitude_rad"] == 0.0  # θx stays 0
    at_rest = free_swing_amplitude(
        summary["swing_angle_y_at_stop_rad"], summary["swing_rate_y_at_stop_rad_s"], cable,
        qd300.simulation.gravity,
    )  # fmt: skip
    assert abs(at_rest / largest - 1) > 2e-3  # the case needs the term
