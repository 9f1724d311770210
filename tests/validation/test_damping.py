"""Girder damping per mode and Rayleigh damping, against the closed-form free decay.

A constant force switched on at t = 0 on the girder at rest (``force`` model, trolley parked at
x0 by a time table that does not move) leaves every mode an independent damped oscillator about
its static value ``q_s,i = φ_i(x0) F / (m_b ω_i²)``::

    q_i(t) = q_s,i [1 − e^{−ζ_i ω_i t} (cos ω_d,i t + ζ_i / √(1 − ζ_i²) sin ω_d,i t)]

with ``ω_d,i = ω_i √(1 − ζ_i²)``, so successive maxima of ``q_i − q_s,i`` shrink by the
logarithmic decrement ``δ_i = 2π ζ_i / √(1 − ζ_i²)`` (Chopra, Dynamics of Structures, 2.2).
Everything expected here is computed in the test from the beam's numbers, not by the package.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import cranedyn
from cranedyn import ScenarioError

X0 = 9.3  # m: a point where modes 1-3 all take part (φ = 0.81, 0.95, 0.31 at L = 31 m)
DT = 2e-5  # s
END = 0.6  # s: about 6 periods of mode 1, 52 of mode 3


def parked(qd300, **girder) -> cranedyn.Scenario:
    data = qd300.to_dict()
    data["girder"].update(girder)
    data["motion"] = {"profile": "table", "times": [0.0, 1.0], "positions": [X0, X0]}
    data["simulation"].update(
        {"model": "force", "modes": 3, "dt": DT, "duration": END, "initial_girder": "rest"}
    )
    return cranedyn.load_scenario(data)


def beam(s):
    """ω_i (rad/s), m_b (kg) and q_s,i (m) from the scenario's numbers."""
    g = s.girder
    n = s.simulation.modes
    k = np.arange(1, n + 1) * math.pi / g.length
    omega = k**2 * math.sqrt(g.youngs_modulus * g.second_moment / (g.density * g.area))
    m_b = g.density * g.area * g.length / 2
    force = (s.trolley.mass + s.payload.mass) * s.simulation.gravity
    return omega, m_b, np.sin(k * X0) * force / (m_b * omega**2)


def closed_form(t, omega, zeta, q_s):
    wd = omega * np.sqrt(1 - zeta**2)
    envelope = np.exp(-zeta * omega * t)
    return q_s * (1 - envelope * (np.cos(wd * t) + zeta / np.sqrt(1 - zeta**2) * np.sin(wd * t)))


def log_decrement(t, x) -> float:
    """Mean ln(x_k / x_k+1) over the successive maxima of x, each located by a parabola
    through the three samples around it."""
    k = np.flatnonzero((x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:])) + 1
    y0, y1, y2 = x[k - 1], x[k], x[k + 1]
    peaks = y1 - (y2 - y0) ** 2 / (8 * (y2 - 2 * y1 + y0))
    peaks = peaks[peaks > 0]
    return float(np.mean(np.log(peaks[:-1] / peaks[1:])))


def check_decay(s, zeta: np.ndarray, integrator: str = "kernel") -> None:
    result = cranedyn.simulate(s.replace({"simulation.integrator": integrator}))
    t, q = result.time, result.modal_coordinates
    omega, _, q_s = beam(s)
    for i in range(s.simulation.modes):
        exact = closed_form(t, omega[i], zeta[i], q_s[i])
        # Newmark's trapezoidal rule is second order with no amplitude error on a linear
        # oscillator; its phase lags by about ω t (ωΔt)²/12, so the error stays below twice
        # that times the amplitude |q_s| (8e-4 |q_s| for mode 3 at the end)
        phase = omega[i] * t[-1] * (omega[i] * DT) ** 2 / 12
        np.testing.assert_allclose(q[:, i], exact, rtol=0, atol=2 * phase * abs(q_s[i]) + 1e-15)
        expected = 2 * math.pi * zeta[i] / math.sqrt(1 - zeta[i] ** 2)
        # the peaks are sampled 500-5000 times a period and refined by a parabola: the
        # decrement is the closed form's to 1 % (the Newmark phase error moves no peak ratio)
        assert log_decrement(t, q[:, i] - q_s[i]) == pytest.approx(expected, rel=1e-2), i


def test_one_ratio_for_every_mode_keeps_working(qd300):
    check_decay(parked(qd300, damping_ratio=0.03), np.full(3, 0.03))


def test_a_ratio_per_mode(qd300):
    zeta = np.array([0.02, 0.05, 0.01])
    check_decay(parked(qd300, modal_damping=list(zeta)), zeta)


def test_a_short_list_gives_the_higher_modes_its_last_ratio(qd300):
    s = parked(qd300, modal_damping=[0.02, 0.04])
    check_decay(s, np.array([0.02, 0.04, 0.04]))


def test_rayleigh_alpha_and_beta(qd300):
    alpha, beta = 1.0, 5e-5  # 1/s, s
    s = parked(qd300, rayleigh_alpha=alpha, rayleigh_beta=beta)
    omega, _, _ = beam(s)
    check_decay(s, alpha / (2 * omega) + beta * omega / 2)  # Chopra eq. 11.4.8


def test_rayleigh_from_two_frequencies_and_their_ratios(qd300):
    omega, _, _ = beam(parked(qd300))
    f1, f3 = omega[0] / (2 * math.pi), omega[2] / (2 * math.pi)
    s = parked(qd300, rayleigh_frequencies=[f1, f3], rayleigh_ratios=[0.02, 0.03])
    # α/(2ω) + βω/2 = ζ at ω_1 and ω_3, solved here as a linear system
    a = np.array([[1 / (2 * omega[0]), omega[0] / 2], [1 / (2 * omega[2]), omega[2] / 2]])
    alpha, beta = np.linalg.solve(a, [0.02, 0.03])
    zeta = alpha / (2 * omega) + beta * omega / 2
    assert zeta[0] == pytest.approx(0.02) and zeta[2] == pytest.approx(0.03)
    check_decay(s, zeta)


def test_per_mode_damping_in_the_reference_integrator(qd300):
    zeta = np.array([0.02, 0.05, 0.01])
    short = parked(qd300, modal_damping=list(zeta)).replace(
        {"simulation.duration": 0.12, "simulation.dt": 4 * DT}
    )
    result = cranedyn.simulate(short.replace({"simulation.integrator": "reference"}))
    omega, _, q_s = beam(short)
    for i in range(3):
        exact = closed_form(result.time, omega[i], zeta[i], q_s[i])
        phase = omega[i] * 0.12 * (omega[i] * 4 * DT) ** 2 / 12  # as in check_decay
        np.testing.assert_allclose(
            result.modal_coordinates[:, i], exact, atol=2 * phase * abs(q_s[i])
        )


def test_kernel_equals_reference_with_per_mode_damping_on_the_coupled_model(short_qd300):
    s = short_qd300.replace(
        {
            "girder.modal_damping": [0.01, 0.03, 0.002, 0.08],
            "simulation.initial_girder": "rest",
            "simulation.dt": 0.005,
            "payload.initial_angle": 0.1,
        }
    )
    fast = cranedyn.simulate(s)
    slow = cranedyn.simulate(s.replace({"simulation.integrator": "reference"}))
    # the same equations and steps: agreement to round-off (tests/test_kernel.py uses 1e-10)
    scale = np.abs(slow.modal_coordinates).max()
    np.testing.assert_allclose(fast.modal_coordinates, slow.modal_coordinates, atol=1e-10 * scale)
    np.testing.assert_allclose(fast.swing_angle, slow.swing_angle, atol=1e-10)


@pytest.mark.parametrize(
    ("girder", "words"),
    [
        ({"damping_ratio": 0.02, "modal_damping": [0.01]}, "girder.modal_damping conflicts"),
        ({"modal_damping": [0.01], "rayleigh_alpha": 1.0}, "girder.rayleigh_alpha/beta confl"),
        (
            {"rayleigh_beta": 1e-4, "rayleigh_frequencies": [1, 2], "rayleigh_ratios": [0, 0]},
            "girder.rayleigh_frequencies/ratios conflicts with girder.rayleigh_alpha/beta",
        ),
        ({"modal_damping": [0.01, 1.2]}, "entry 2 (mode 2) is 1.2"),
        ({"modal_damping": []}, "it is empty"),
        ({"modal_damping": [0.01, "x"]}, "girder.modal_damping[1] = 'x' is not allowed"),
        ({"rayleigh_frequencies": [1.0, 2.0]}, "girder.rayleigh_ratios: missing"),
        ({"rayleigh_frequencies": [3.0, 3.0], "rayleigh_ratios": [0.01, 0.02]}, "two different"),
        ({"rayleigh_frequencies": [1.0, 9.0], "rayleigh_ratios": [0.01, 1.0]}, "< 1"),
        ({"rayleigh_alpha": -1.0}, "girder.rayleigh_alpha = -1.0 is not allowed"),
        # ζ falling steeply between the two frequencies makes β < 0: the higher modes would
        # be negatively damped
        (
            {"rayleigh_frequencies": [9.0, 40.0], "rayleigh_ratios": [0.05, 0.001]},
            "negative damping ratio",
        ),
    ],
)
def test_bad_damping_is_one_line_naming_the_key(qd300, girder, words):
    data = qd300.to_dict()
    data["girder"].update(girder)
    with pytest.raises(ScenarioError) as info:
        cranedyn.load_scenario(data)
    assert words in str(info.value) and "\n" not in str(info.value)
