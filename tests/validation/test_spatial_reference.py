"""The 3-D reference equations of tests/spatial_reference.py, checked on their own.

They are the independent answer for spatial moves (bridge travel, spherical swing, lateral
girder modes), so they are checked here against answers that do not come from them: the
planar coupled model of cranedyn in the plane, and two exact properties of the spherical
pendulum on a girder that bends only vertically.
"""

from __future__ import annotations

import numpy as np
import pytest
import spatial_reference as ref
from spatial_cranes import BASE, CABLE, CRANE, TROLLEY_DRIVE, merged

import cranedyn


def _static_q(crane: ref.Crane, modes: int, x: float, load: float) -> np.ndarray:
    """Modal coordinates of the girder at rest under a point load (N) at x (m)."""
    i = np.arange(1, modes + 1)
    omega2 = (i * np.pi / crane.L) ** 4 * crane.E * crane.I / (crane.rho * crane.A)
    return np.sin(i * np.pi * x / crane.L) * load / (crane.rho * crane.A * crane.L / 2 * omega2)


def test_in_the_plane_it_is_the_planar_coupled_model():
    """A flexible girder under a heavy swinging payload on an accelerating move, in the plane.

    The two are written independently (sympy Lagrange here, the payload block in cranedyn).
    The reference (DOP853, rtol 1e-10, atol 1e-12) is exact at these bounds; cranedyn's error
    is Newmark's, O(dt²): measured at dt = 0.4 ms and 0.2 ms, 4.07x..3.94x smaller per halving
    (midspan 1.29e-4 -> 3.18e-5 m of 0.118 m, trolley 1.89e-5 -> 4.80e-6 m, swing 3.07e-7 ->
    7.71e-8 rad, wheel load 1.65e3 -> 407 N, rope tension 1.32e3 -> 326 N). Each bound below
    is about twice its output's error at dt = 0.2 ms.
    """
    move = TROLLEY_DRIVE
    t = np.linspace(0.0, 8.0, 401)
    sol = ref.solve(
        CRANE, 2, 0, move, ref.constant(0.0), ref.constant(CABLE), t,
        breakpoints=move.breakpoints, theta0=(0.05, 0.0),
    )  # fmt: skip
    scenario = cranedyn.load_scenario(
        merged(BASE, {"simulation": {"dt": 2e-4, "duration": 8.0}})  # the 12 m crane's move
    )
    run = cranedyn.simulate(scenario)
    assert np.max(np.abs(sol.midspan_deflection)) > 0.1  # a strongly coupled case
    for name, expected, bound in [
        ("midspan_deflection", sol.midspan_deflection, 6.5e-5),
        ("trolley_deflection", sol.trolley_deflection, 1e-5),
        ("swing_angle", sol.theta_x, 1.6e-7),
        ("wheel_load", sol.wheel_load, 850.0),
        ("rope_tension", sol.rope_tension, 700.0),
    ]:
        got = np.interp(t, run.time, getattr(run, name))
        assert np.max(np.abs(got - expected)) < bound, name
    assert np.max(np.abs(sol.theta_y)) == 0.0


def test_conical_pendulum_is_steady_on_the_flexible_girder():
    """A payload circling at the polar angle α with Ω² = g / (l cos α) keeps a constant tension
    m_p g / cos α, so the girder stays at its static deflection under (m_c + m_p) g and the
    polar angle stays α. Both to 10 rtol of the reference (DOP853 at rtol 1e-10, atol 1e-12,
    over 3 periods): measured 2.1e-13 rad on α, 5.2e-11 of q₁, 4.6e-11 of the tension."""
    alpha, x = 0.3, 5.0
    omega = np.sqrt(CRANE.g / (CABLE * np.cos(alpha)))
    q0 = _static_q(CRANE, 1, x, (CRANE.m_c + CRANE.m_p) * CRANE.g)
    t = np.linspace(0.0, 3 * 2 * np.pi / omega, 61)
    sol = ref.solve(
        CRANE, 1, 0, ref.constant(x), ref.constant(0.0), ref.constant(CABLE), t,
        q0=q0, theta0=(alpha, 0.0), rate0=(0.0, omega * np.sin(alpha)),
    )  # fmt: skip
    polar = np.arccos(np.cos(sol.theta_x) * np.cos(sol.theta_y))
    assert np.max(np.abs(polar - alpha)) < 1e-9
    assert np.max(np.abs(sol.q[:, 0] - q0[0])) < 1e-9 * abs(q0[0]) + 1e-12
    assert sol.rope_tension == pytest.approx(CRANE.m_p * CRANE.g / np.cos(alpha), rel=1e-9)


def test_spherical_swing_keeps_its_vertical_angular_momentum_and_energy():
    """Gravity and the rope's pull act through the vertical line of a trolley that moves only
    vertically, so the payload's angular momentum about that line is conserved; with no
    damping and no prescribed motion the total energy is conserved too. Both to 10 rtol of the
    reference (DOP853 at rtol 1e-10, atol 1e-12, over 6 s): measured drifts 9.9e-15 of |L_z|
    and 2.2e-13 of the energy scale."""
    x = 4.0
    t = np.linspace(0.0, 6.0, 121)
    sol = ref.solve(
        CRANE, 2, 0, ref.constant(x), ref.constant(0.0), ref.constant(CABLE), t,
        theta0=(0.4, -0.2), rate0=(0.1, 0.5),
    )  # fmt: skip
    c, m_b = CRANE, CRANE.rho * CRANE.A * CRANE.L / 2
    thx, thy, dx, dy = sol.theta_x, sol.theta_y, sol.theta_x_rate, sol.theta_y_rate
    sx, cx, sy, cy = np.sin(thx), np.cos(thx), np.sin(thy), np.cos(thy)
    # the payload relative to the trolley, (x, y), and its velocity in the world
    px, py = CABLE * sx * cy, CABLE * sy
    vx = CABLE * (cx * cy * dx - sx * sy * dy)
    vy = CABLE * cy * dy
    lz = c.m_p * (px * vy - py * vx)
    assert np.max(np.abs(lz)) > 1e3
    assert np.ptp(lz) < 1e-9 * np.max(np.abs(lz))

    i = np.arange(1, 3)
    phi = np.sin(i * np.pi * x / c.L)
    omega2 = (i * np.pi / c.L) ** 4 * c.E * c.I / (c.rho * c.A)
    w, w_rate = sol.q @ phi, sol.q_rate @ phi
    vz = -w_rate + CABLE * (sx * cy * dx + cx * sy * dy)
    energy = (
        m_b / 2 * np.sum(sol.q_rate**2 + omega2 * sol.q**2, axis=1)
        + c.m_c / 2 * w_rate**2
        + c.m_p / 2 * (vx**2 + vy**2 + vz**2)
        - c.m_c * c.g * w
        + c.m_p * c.g * (-w - CABLE * cx * cy)
    )
    assert np.max(np.abs(sol.theta_y)) > 0.1
    # relative to the swing's kinetic energy scale m_p (l θ̇)², about 1e4 J here
    assert np.ptp(energy) < 1e-9 * c.m_p * (CABLE * 0.5) ** 2
