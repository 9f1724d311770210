r"""Payload swing on a (nearly) rigid girder against the closed-form pendulum response.

Source: the small-angle pendulum on a support with prescribed acceleration a(t),
``l θ̈ + g θ = −a(t)``, ω = √(g/l) (any dynamics text; the closed form is listed in
docs/model.md). From rest, a constant acceleration a for a time τ leaves, once a = 0,

    θ(τ) = −(a/g)(1 − cos ωτ),  θ̇(τ)/ω = −(a/g) sin ωτ
    amplitude √(θ² + (θ̇/ω)²) = (2a/g) |sin(ωτ/2)|.

The whole symmetric move (accelerate +a₀ on [0, t_a], cruise t_c, decelerate −a₀ for t_a) is
the superposition of two such pulses, the second started at t₁ = t_a + t_c with the opposite
sign. The free response after forcing is Im[Z e^{iωt}] with
``Z = −(ω/g) ∫ a(s) e^{−iωs} ds`` (Duhamel), so the pulses' contributions add as phasors:

    Z = Z₁ (1 − e^{−iω t₁}),  |Z| = (2a₀/g)|sin(ω t_a/2)| · 2|sin(ω t₁/2)|.

The residual swing after the move is therefore ``(4a₀/g)|sin(ω t_a/2) sin(ω (t_a + t_c)/2)|``;
it vanishes when t_a is a whole number of periods (each pulse leaves no swing) whatever t_c.

The girder's E is scaled by 1e6, which makes it rigid for the payload (its deflection is
~4e-8 m, so Ẅ ≈ 0), and a₀ = 0.01 m/s² keeps |θ| <= 2e-3 rad, where the nonlinear (sin θ)
correction is ~θ²/16 < 1e-6 of the amplitude.
"""

from __future__ import annotations

import numpy as np
import pytest

import cranedyn

G, CABLE = 9.81, 10.0
OMEGA = np.sqrt(G / CABLE)
PERIOD = 2 * np.pi / OMEGA
V_MAX = 0.05  # m/s


def run(accel_time: float, cruise_time: float, dt: float = 0.02, integrator: str = "kernel"):
    """The QD-300t/31m crane made rigid, on a constant-acceleration move; the run ends at the
    stop (the residual swing amplitude comes from the state there)."""
    base = cranedyn.load_scenario(
        {
            "girder": {
                "length": 31.0,
                "youngs_modulus": 2.06e17,  # 1e6 x steel: a rigid girder
                "density": 7850.0,
                "area": 0.24,
                "second_moment": 0.3238,
            },
            "trolley": {"mass": 80e3},
            "payload": {"mass": 300e3, "cable_length": CABLE},
            "motion": {
                "profile": "constant",
                "start": 2.0,
                "max_speed": V_MAX,
                "accel_time": accel_time,
                "distance": V_MAX * (accel_time + cruise_time),
            },
            "simulation": {
                "model": "pendulum",
                "modes": 2,
                "dt": dt,
                "gravity": G,
                "integrator": integrator,
            },
        }
    )
    return cranedyn.simulate(base)


def test_swing_after_the_acceleration_phase():
    """During the cruise (a = 0) the swing amplitude is the single-pulse closed form."""
    t_a, t_c = 5.0, 7.0
    a0 = V_MAX / t_a
    result = run(t_a, t_c)
    cruise = (result.time > t_a) & (result.time < t_a + t_c)
    amplitude = np.hypot(result.swing_angle, result.swing_rate / OMEGA)[cruise]
    expected = 2 * a0 / G * abs(np.sin(OMEGA * t_a / 2))
    # Newmark's error on the swing is of order (ω dt)² (its period error is (ω dt)²/12 and the
    # amplitude is read with the exact ω): 3.9e-4 at dt = 0.02 s; measured 1.0e-4
    np.testing.assert_allclose(amplitude, expected, rtol=(OMEGA * 0.02) ** 2)


@pytest.mark.parametrize("integrator", ["kernel", "reference"])
def test_residual_swing_after_the_whole_move(integrator):
    """``residual_swing_amplitude_rad`` against the two-pulse superposition."""
    t_a, t_c = 5.0, 7.0
    a0 = V_MAX / t_a
    summary = run(t_a, t_c, integrator=integrator).summary()
    expected = 4 * a0 / G * abs(np.sin(OMEGA * t_a / 2) * np.sin(OMEGA * (t_a + t_c) / 2))
    assert expected > 0.5 * a0 / G  # a case with a clearly non-zero residual swing
    # The amplitude comes from the state at the stop (exact for the pendulum on a support at
    # rest), so what is left is Newmark's phase error, second order in dt: 6.5e-4 at
    # dt = 0.02 s, 1.6e-4 at 0.01 s, 4.0e-5 at 0.005 s (measured). θ²/16 < 2e-7 is nonlinear.
    assert summary["residual_swing_amplitude_rad"] == pytest.approx(expected, rel=1e-3)


@pytest.mark.parametrize("periods", [1, 2])
def test_no_residual_swing_when_accel_time_is_whole_periods(periods):
    a0 = V_MAX / (periods * PERIOD)
    result = run(periods * PERIOD, 3.0)
    summary = result.summary()
    # the swing during the move is of order a0/g; after it, it must vanish
    assert summary["max_abs_swing_angle_rad"] > a0 / G
    assert summary["residual_swing_amplitude_rad"] < 1e-3 * 2 * a0 / G
