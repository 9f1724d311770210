"""Moving constant force on a simply supported beam against Frýba's closed-form series.

Source: L. Frýba, *Vibration of Solids and Structures under Moving Loads* (1972/1999), §1.3:
an undamped simply supported beam at rest, a force P entering at x = 0 at constant speed v.
Per mode j, ``m_b (q̈_j + ω_j² q_j) = P sin(jπvt/L)`` from rest gives, for 0 <= t <= L/v,

    w(x, t) = (2PL³ / π⁴EI) Σ_j sin(jπx/L) / (j⁴ (1 − α²/j²)) [sin(jπvt/L) − (α/j) sin(ω_j t)]

with the speed ratio ``α = v / v_cr``, ``v_cr = ω_1 L / π``. After the load leaves, each mode
vibrates freely from its state at t = L/v. The series is evaluated here, in the test. Frýba
tabulates the dynamic amplification (max dynamic / static midspan deflection, static
``PL³/48EI``) as about 1.258 at α = 0.25 and 1.705 at α = 0.5.
"""

from __future__ import annotations

import numpy as np
import pytest
from beams import EI, OMEGA_1, L, P, fryba_crossing

import cranedyn

STATIC = P * L**3 / (48 * EI)  # midspan deflection under P at midspan (closed form)


def fryba_midspan(t: np.ndarray, alpha: float, modes: int) -> np.ndarray:
    """Frýba's series for the midspan deflection (m) with modes 1..``modes``, at times t (s)."""
    v = alpha * OMEGA_1 * L / np.pi
    t_exit = L / v
    out = np.zeros_like(t)
    for j in range(1, modes + 1, 2):  # even modes have a node at midspan
        w_j, big_omega = j**2 * OMEGA_1, j * np.pi * v / L
        amp = 2 * P * L**3 / (np.pi**4 * EI * j**4) / (1 - (alpha / j) ** 2)
        tt = np.minimum(t, t_exit)
        q = amp * (np.sin(big_omega * tt) - alpha / j * np.sin(w_j * tt))
        q_exit = amp * (np.sin(big_omega * t_exit) - alpha / j * np.sin(w_j * t_exit))
        qd_exit = (
            amp * big_omega * (np.cos(big_omega * t_exit) - np.cos(w_j * t_exit))
        )  # α/j · ω_j = Ω_j
        free = q_exit * np.cos(w_j * (t - t_exit)) + qd_exit / w_j * np.sin(w_j * (t - t_exit))
        out += np.sin(j * np.pi / 2) * np.where(t <= t_exit, q, free)
    return out


def simulate_force(
    alpha: float, modes: int, steps_per_period: int, exits: float = 1.5, integrator="kernel"
):
    """The code's moving-force run: load enters at t = 0, duration ``exits`` crossing times."""
    return cranedyn.simulate(
        fryba_crossing(
            alpha,
            modes=modes,
            steps_per_period=steps_per_period,
            exits=exits,
            integrator=integrator,
        )
    )


@pytest.mark.parametrize(("alpha", "published"), [(0.25, 1.258), (0.5, 1.705)])
def test_series_reproduces_frybas_amplification(alpha, published):
    """The series itself (many modes, fine sampling, including the free vibration)."""
    v = alpha * OMEGA_1 * L / np.pi
    t = np.linspace(0, 2 * L / v, 40_001)
    many, more = fryba_midspan(t, alpha, 101), fryba_midspan(t, alpha, 201)
    assert np.max(np.abs(many - more)) < 1e-6 * STATIC  # the series has converged
    assert many.max() / STATIC == pytest.approx(published, abs=5e-4)


@pytest.mark.parametrize("integrator", ["kernel", "reference"])
@pytest.mark.parametrize(("alpha", "published"), [(0.25, 1.258), (0.5, 1.705)])
def test_midspan_history_and_amplification(alpha, published, integrator):
    """The code's midspan history (9 modes) against the 9-mode series, and its DAF.

    9 modes leave a truncation error of Σ_{odd j > 9} 1/j⁴ / (π⁴/96) ≈ 1.6e-4 of the static
    deflection; 800 steps per fundamental period keep the Newmark phase error of the modes that
    matter at midspan (1, 3, 5) near 1e-4.
    """
    result = simulate_force(alpha, modes=9, steps_per_period=800, integrator=integrator)
    series = fryba_midspan(result.time, alpha, 9)
    assert np.max(np.abs(result.midspan_deflection - series)) < 5e-4 * STATIC
    daf = result.summary()["max_midspan_deflection_m"] / STATIC
    assert daf == pytest.approx(published, abs=1e-3)


def test_newmark_is_second_order_on_the_moving_force():
    """The history error against the series falls 4x per halving of dt (3 modes)."""
    errors = []
    for steps in (200, 400, 800):
        result = simulate_force(0.25, modes=3, steps_per_period=steps)
        series = fryba_midspan(result.time, 0.25, 3)
        errors.append(np.max(np.abs(result.midspan_deflection - series)))
    slopes = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((slopes > 1.9) & (slopes < 2.1)), slopes
