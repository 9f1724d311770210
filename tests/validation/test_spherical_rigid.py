r"""The spherical swing on a rigid support against the spherical pendulum's exact properties.

The trolley rests at the girder's support (x = 0, where every mode shape vanishes), so the
girder carries nothing and the payload hangs from a rigid point: a spherical pendulum, or, with
the bridge travelling, a pendulum on a support accelerating along y.

- Conical pendulum: at the polar angle α the payload circles at Ω² = g / (l cos α), the polar
  angle and the rope tension m_p g / cos α stay constant.
- Free swing: gravity and the rope act through the vertical line of the support, so the
  angular momentum about it, L_z = m_p (x ẏ − y ẋ), and the energy are conserved; Newmark's
  average acceleration keeps both to O(dt²) (measured below at two steps).
- Small angles: the two planes decouple into two planar pendulums θ_i(t) = θ_i0 cos ωt,
  ω² = g / l.
- Bridge-only move: θy follows the planar two-pulse closed form of docs/validation.md, section
  4, ``(4 a₀/g) |sin(ω t_a/2) sin(ω (t_a + t_c)/2)|`` (derivation: tests/validation/
  test_pendulum.py).
"""

from __future__ import annotations

import numpy as np
import pytest
from spatial_cranes import GIRDER_31M

import cranedyn

G, CABLE, M_P = 9.81, 10.0, 3.0e4
OMEGA = np.sqrt(G / CABLE)


def run(duration, dt, payload=None, bridge=None, integrator="kernel"):
    scenario = {
        "girder": dict(GIRDER_31M),
        "trolley": {"mass": 8.0e3},
        "payload": {"mass": M_P, "cable_length": CABLE, **(payload or {})},
        # the trolley stands on the support: the payload hangs from a rigid point
        "motion": {"profile": "table", "times": [0.0, 1.0], "positions": [0.0, 0.0]},
        "simulation": {
            "modes": 2,
            "dt": dt,
            "duration": duration,
            "gravity": G,
            "swing": "spherical",
            "integrator": integrator,
        },
    }
    if bridge is not None:
        scenario["bridge"] = bridge
    return cranedyn.simulate(scenario)


def _relative_position(r):
    """The payload relative to the support (m), and its velocity (m/s), shape (n, 3) each."""
    tx, ty, dx, dy = r.swing_angle, r.swing_angle_y, r.swing_rate, r.swing_rate_y
    sx, cx, sy, cy = np.sin(tx), np.cos(tx), np.sin(ty), np.cos(ty)
    pos = CABLE * np.stack([sx * cy, sy, -cx * cy], axis=1)
    vel = CABLE * np.stack(
        [cx * cy * dx - sx * sy * dy, cy * dy, sx * cy * dx + cx * sy * dy], axis=1
    )
    return pos, vel


def test_conical_pendulum():
    """Starting on the cone (θx = α, θy = 0, θ̇y = Ω sin α, the circle's speed Ω l sin α over
    l), the payload goes round it at Ω. Newmark's phase error (Ω dt)²/12 = 1e-7 and the
    polar angle's error of the same order: the bounds 1e-6 are ten times that."""
    alpha = 0.4
    omega = np.sqrt(G / (CABLE * np.cos(alpha)))
    turns = 3
    duration = turns * 2 * np.pi / omega
    r = run(duration, 1e-3, {"initial_angle": alpha, "initial_rate_y": omega * np.sin(alpha)})
    pos, _ = _relative_position(r)
    polar = np.arccos(-pos[:, 2] / CABLE)
    assert np.max(np.abs(polar - alpha)) < 1e-6
    azimuth = np.unwrap(np.arctan2(pos[:, 1], pos[:, 0]))
    assert azimuth[-1] / r.time[-1] == pytest.approx(omega, rel=1e-6)
    assert r.rope_tension == pytest.approx(M_P * G / np.cos(alpha), rel=1e-6)


def _invariants(r):
    pos, vel = _relative_position(r)
    lz = M_P * (pos[:, 0] * vel[:, 1] - pos[:, 1] * vel[:, 0])
    energy = M_P * (0.5 * np.sum(vel**2, axis=1) + G * pos[:, 2])
    return lz, energy


def test_free_swing_conserves_vertical_angular_momentum_and_energy():
    """A swing in both planes at 0.5 rad over 20 s: the drifts of L_z and of the energy fall
    4.0x when dt is halved (second order; measured 18.9, 4.73, 1.18 at dt = 10, 5, 2.5 ms for
    both), and at dt = 5 ms they are 2.6e-6 and 1.3e-5 of their scales m_p l² θ̇y0 and
    m_p g l (1 − cos 0.5); the bounds are twice that."""
    start = {"initial_angle": 0.5, "initial_angle_y": -0.2, "initial_rate": 0.1,
             "initial_rate_y": 0.6}  # fmt: skip
    drifts = []
    for dt in (1e-2, 5e-3):
        lz, energy = _invariants(run(20.0, dt, start))
        drifts.append((np.ptp(lz), np.ptp(energy)))
        scale_l = M_P * CABLE**2 * 0.6
        scale_e = M_P * G * CABLE * (1 - np.cos(0.5))
    (l1, e1), (l2, e2) = drifts
    assert l2 < 5e-6 * scale_l and e2 < 3e-5 * scale_e
    assert 3.0 < l1 / l2 < 5.0
    assert 3.0 < e1 / e2 < 5.0


def test_small_angles_decouple_into_two_planar_pendulums():
    """θx0 = 1e-3, θy0 = −2e-3: each plane swings as θ_i0 cos ωt. Left over: Newmark's phase
    error ω t (ω dt)²/12 ~ 2e-5 of θ_i0 over 25 s at dt = 5 ms, and the nonlinear frequency
    shift θ²/16 ~ 3e-7 times ω t ~ 1e-5: the bound is 1e-4 of θ_i0."""
    r = run(25.0, 5e-3, {"initial_angle": 1e-3, "initial_angle_y": -2e-3})
    wave = np.cos(OMEGA * r.time)
    assert np.max(np.abs(r.swing_angle - 1e-3 * wave)) < 1e-4 * 1e-3
    assert np.max(np.abs(r.swing_angle_y + 2e-3 * wave)) < 1e-4 * 2e-3


@pytest.mark.parametrize("integrator", ["kernel", "reference"])
def test_bridge_only_move_leaves_the_planar_closed_form_swing(integrator):
    """A constant-acceleration bridge move (a₀ = 0.01 m/s², t_a = 5 s, t_c = 7 s): the residual
    swing across the girder is the planar closed form; as for the planar test (section 4),
    Newmark's phase error at dt = 0.02 s is 6.5e-4 of it, within the bound 1e-3. The swing in
    the girder's plane stays exactly zero."""
    v_max, t_a, t_c = 0.05, 5.0, 7.0
    a0 = v_max / t_a
    bridge = {"profile": "constant", "max_speed": v_max, "accel_time": t_a,
              "distance": v_max * (t_a + t_c)}  # fmt: skip
    r = run(2 * t_a + t_c, 0.02, bridge=bridge, integrator=integrator)
    s = r.summary()
    expected = 4 * a0 / G * abs(np.sin(OMEGA * t_a / 2) * np.sin(OMEGA * (t_a + t_c) / 2))
    assert expected > 0.5 * a0 / G
    assert s["residual_swing_amplitude_y_rad"] == pytest.approx(expected, rel=1e-3)
    assert s["max_abs_swing_angle_rad"] == 0.0
    assert s["residual_swing_amplitude_rad"] == 0.0


def test_a_diagonal_move_is_the_planar_move_rotated():
    """Trolley and bridge on the same constant profile and timing, their speeds in the ratio
    cos φ : sin φ, move the support along the diagonal at φ: the swing is the planar model's
    for the move along the diagonal, turned by φ about the vertical. The girder is made rigid
    (E x 1e6: deflection ~1e-7 m, so Ẅ/g ~ 1e-6 at most) because the trolley travels along it
    in both runs, to different places; both runs have the same dt, so the difference is the
    girder's and round-off, bound 1e-8 rad of a 0.015 rad swing. (The rope tension is not
    compared: it carries m_p Ẅ of the stiff girder's step-to-step ripple, which differs between
    the runs.)"""
    phi, v_max, t_a, travel = 0.6, 0.5, 3.0, 6.0
    stiff = {"youngs_modulus": 2.06e17}
    planar = cranedyn.simulate(
        {
            "girder": {**GIRDER_31M, **stiff},
            "trolley": {"mass": 8.0e3},
            "payload": {"mass": M_P, "cable_length": CABLE},
            "motion": {"profile": "constant", "start": 2.0, "max_speed": v_max,
                       "accel_time": t_a, "distance": travel},
            "simulation": {"modes": 2, "dt": 5e-3, "duration": 20.0, "gravity": G},
        }
    )  # fmt: skip
    diagonal = cranedyn.simulate(
        {
            "girder": {**GIRDER_31M, **stiff},
            "trolley": {"mass": 8.0e3},
            "payload": {"mass": M_P, "cable_length": CABLE},
            "motion": {"profile": "constant", "start": 2.0, "max_speed": v_max * np.cos(phi),
                       "accel_time": t_a, "distance": travel * np.cos(phi)},
            "bridge": {"profile": "constant", "max_speed": v_max * np.sin(phi),
                       "accel_time": t_a, "distance": travel * np.sin(phi)},
            "simulation": {"modes": 2, "dt": 5e-3, "duration": 20.0, "gravity": G,
                           "swing": "spherical"},
        }
    )  # fmt: skip
    np.testing.assert_array_equal(diagonal.time, planar.time)
    pos, _ = _relative_position(diagonal)
    theta = planar.swing_angle
    assert np.max(np.abs(theta)) > 0.01
    along = pos[:, 0] * np.cos(phi) + pos[:, 1] * np.sin(phi)
    across = -pos[:, 0] * np.sin(phi) + pos[:, 1] * np.cos(phi)
    assert np.max(np.abs(np.arcsin(along / CABLE) - theta)) < 1e-8
    assert np.max(np.abs(across)) < 1e-8 * CABLE
