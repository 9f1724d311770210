"""Hoisting a swinging load: the adiabatic law and the energy balance with the hoist's work.

- A pendulum whose length changes slowly keeps its action J = E / ω: with E ∝ m g l θ0² and
  ω = √(g/l), the amplitude θ0 grows as l^(−3/4) when the rope shortens (Landau & Lifshitz,
  Mechanics, §49). Raising from 20 m to 10 m multiplies it by 2^(3/4) = 1.682.
- The crane's energy (girder, trolley, payload) changes by the hoist's work ∫ −T l̇ dt only
  (trolley at rest, no damping), and Newmark's error in the balance falls as dt².
"""

from __future__ import annotations

import numpy as np
import pytest
from hoist_work import hoist_work
from spatial_cranes import HOISTING_PENDULUM, merged

import cranedyn
from cranedyn.model.drive import D_LD
from cranedyn.solve.simulate import INTEGRATORS, prepare

G = 9.81


def hoisting_pendulum(**changes) -> cranedyn.Scenario:
    """A 5 t trolley at midspan with a 10 t pendulum swinging at 0.05 rad on a 20 m rope; a
    rigid girder (k_girder / (m g / l) > 1e8) with one mode (tests/spatial_cranes.py)."""
    data = merged(HOISTING_PENDULUM, {
        "hoist": {"profile": "constant", "speed": 0.005, "accel_time": 1.0, "distance": 10.0,
                  "start_time": 30.0},
        "simulation": {"model": "pendulum", "modes": 1, "dt": 0.01, "gravity": G,
                       "duration": 2080.0},
    })  # fmt: skip
    scenario = cranedyn.load_scenario(data)
    return scenario.replace(changes) if changes else scenario


def test_slow_hoisting_swing_amplitude_follows_l_to_the_minus_three_quarters():
    run = cranedyn.simulate(hoisting_pendulum())
    t, theta, length = run.time, run["swing_angle"], run["rope_length"]
    before = np.abs(theta[t < 30.0]).max()
    after = np.abs(theta[t > 2035.0]).max()  # the hoist stops at 2031 s; 7 periods of 6.3 s
    assert length[-1] == pytest.approx(10.0)
    # l̇ T / l <= 0.005 x 6.3 / 10 = 0.3 % per period: the adiabatic law holds to that order
    assert after / before == pytest.approx((10.0 / 20.0) ** -0.75, rel=0.01)


def _energy_balance_error(dt: float) -> tuple[float, float]:
    """(ΔE − W_hoist, W_hoist) in J for a fast hoist (0.5 m/s over 4 m) of a pendulum swinging
    at 0.2 rad on a flexible girder, integrated with step ``dt``."""
    scenario = hoisting_pendulum(**{
        "girder.second_moment": 0.005, "simulation.modes": 3, "payload.initial_angle": 0.2,
        "hoist.speed": 0.5, "hoist.accel_time": 1.0, "hoist.distance": 4.0,
        "hoist.start_time": 0.5, "simulation.duration": 10.0, "simulation.dt": dt,
    })  # fmt: skip
    model, drive, u0, v0, settings, _ = prepare(scenario)
    traj = INTEGRATORS["kernel"](model, drive, u0, v0, settings)
    N = model.N
    phi, _, _ = model.girder.shapes(10.0)
    q, qd = traj.u[:, :N], traj.vel[:, :N]
    th, thd = traj.u[:, N], traj.vel[:, N]
    rows = np.concatenate([drive.start[:1], drive.end])
    lengths = model.block.l + rows[:, 3]  # D_DL
    ldot = rows[:, D_LD]
    W, Wd = q @ phi, qd @ phi
    m_b, omega = model.m_b, model.omega
    girder = 0.5 * m_b * np.sum(qd**2 + (omega * q) ** 2, axis=1)
    trolley = 0.5 * model.m_c * Wd**2 - model.m_c * G * W
    xd = ldot * np.sin(th) + lengths * thd * np.cos(th)
    zd = Wd + ldot * np.cos(th) - lengths * thd * np.sin(th)
    payload = 0.5 * model.m_p * (xd**2 + zd**2) - model.m_p * G * (W + lengths * np.cos(th))
    energy = girder + trolley + payload
    work = hoist_work(model, drive, traj)  # ∫ −T l̇ dt
    return float(np.abs(energy - energy[0] - work).max()), float(work[-1])


def test_energy_changes_by_the_hoisting_work_with_a_second_order_error():
    coarse, work = _energy_balance_error(2e-3)
    fine, _ = _energy_balance_error(1e-3)
    # raising 10 t by 4 m against gravity: about m g Δl = 3.9e5 J of work
    assert work == pytest.approx(10000 * G * 4.0, rel=0.05)
    assert coarse < 1e-4 * work
    # Newmark (average acceleration) and the trapezoidal work are second order
    assert coarse / fine == pytest.approx(4.0, rel=0.25)


def raise_during_a_move(**changes) -> cranedyn.Scenario:
    """The rigid-girder crane of :func:`hoisting_pendulum` (no initial swing) moving 3 m with
    a 2 s constant acceleration to 0.4 m/s while the hoist raises 4 m (10 m -> 6 m of rope)
    at 0.5 m/s; the hoist stops at 9 s, the trolley at 9.5 s."""
    return hoisting_pendulum(**{
        "payload.cable_length": 10.0, "payload.initial_angle": 0.0, "motion.profile": "constant",
        "motion.start": 2.0, "motion.max_speed": 0.4, "motion.accel_time": 2.0,
        "motion.distance": 3.0, "hoist.speed": 0.5, "hoist.distance": 4.0, "hoist.start_time": 0.0,
        "simulation.dt": 2e-3, "simulation.duration": 30.0, **changes,
    })  # fmt: skip


def test_residual_swing_uses_the_rope_length_at_the_stop():
    """After the stop the rope (6 m) and the trolley are still: the swing is free, and its
    amplitude is the largest |θ| of the 20 s (four periods) that follow. The summary's
    residual amplitude, from the state at the stop, must use that length, not l(0) = 10 m
    (which gives 0.091 rad instead of 0.077)."""
    summary = cranedyn.simulate(raise_during_a_move()).summary()
    assert summary["trolley_stop_time_s"] == pytest.approx(9.5)
    # the sampled maximum is low by at most (ω dt)²/8 ≈ 1e-6 relative, and the 1e-8
    # compliance of the girder is far below it
    assert summary["residual_swing_amplitude_rad"] == pytest.approx(
        summary["max_abs_swing_after_stop_rad"], rel=1e-5
    )


def test_a_shaper_is_designed_at_the_rope_length_at_the_stop():
    from cranedyn.motion import trolley_motion
    from cranedyn.motion.shapers import design_frequency

    scenario = raise_during_a_move()
    # the stop at 9.5 s is after the hoist's 9 s: 10 m − 4 m
    assert design_frequency(scenario, trolley_motion(scenario)) == pytest.approx(
        np.sqrt(G / 6.0), rel=1e-12
    )
