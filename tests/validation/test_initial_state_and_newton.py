"""Initial girder state, Newton controls and the residual-swing rule of the summary.

Sources: the static deflection of a simply supported beam under a point load P at midspan in
N sine modes, ``w = (2PL³/π⁴EI) Σ_{odd j <= N} 1/j⁴`` (modal balance m_b ω_j² q_j = P φ_j(L/2)
with m_b = ρAL/2, ω_j² = (jπ/L)⁴ EI/ρA); and the average-acceleration Newmark rule applied to
an undamped oscillator, which is the trapezoidal rule and advances it by the phase
``Ω h = 2 arctan(ω h / 2)`` per step with the energy kept exactly (Hughes, *The Finite Element
Method*, 2000, §9.3). A step load applied to a girder at rest therefore gives
``q(t_n) = q_s (1 − cos Ω t_n)`` to round-off.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import cranedyn

L, E, RHO, A, I = 31.0, 2.06e11, 7850.0, 0.24, 0.3238
M_C, M_P, G = 80e3, 300e3, 9.8
INTEGRATORS = ("kernel", "reference")


def crane(**changes) -> cranedyn.Scenario:
    """The QD-300t/31m crane (assumed parameters) with the trolley parked at midspan: a
    ``uniform`` creep of 1 µm/s for 2 s moves φ_j(x_c) by < 1e-13, so the load is constant."""
    base = cranedyn.load_scenario(
        {
            "girder": {
                "length": L,
                "youngs_modulus": E,
                "density": RHO,
                "area": A,
                "second_moment": I,
            },
            "trolley": {"mass": M_C},
            "payload": {"mass": M_P, "cable_length": 10.0},
            "motion": {
                "profile": "uniform",
                "start": L / 2,
                "max_speed": 1e-6,
                "distance": 2e-6,
            },
            "simulation": {"model": "pendulum", "modes": 3, "dt": 0.002, "gravity": G},
        }
    )
    return base.replace(changes)


def static_midspan(modes: int) -> float:
    """Closed-form N-mode static midspan deflection (m) under (m_c + m_p) g at midspan."""
    p = (M_C + M_P) * G
    return 2 * p * L**3 / (math.pi**4 * E * I) * sum(1 / j**4 for j in range(1, modes + 1, 2))


@pytest.mark.parametrize("integrator", INTEGRATORS)
@pytest.mark.parametrize("model", ["force", "mass", "pendulum"])
def test_static_initial_girder_stays_in_equilibrium(model, integrator):
    """``initial_girder = "static"`` (the default) starts at the closed-form static
    deflection, and the parked load leaves it there."""
    result = cranedyn.simulate(
        crane(**{"simulation.model": model, "simulation.integrator": integrator})
    )
    assert result.scenario.simulation.initial_girder == "static"
    w = result.midspan_deflection
    np.testing.assert_allclose(w, static_midspan(3), rtol=1e-9)
    assert np.max(np.abs(result.swing_angle)) < 1e-12


#: a payload released at θ₀ = 0.5 rad with θ̇₀ = 0.3 rad/s, on an elastic rope of k = 2e8 N/m
RELEASE = {"payload.initial_angle": 0.5, "payload.initial_rate": 0.3, "payload.rope_stiffness": 2e8}


def release_load(model: str) -> float:
    """The wheel load (N) at the release, trolley at rest and girder still (Ẅ = 0): the
    payload's radial balance gives the rope tension T = m_p (g cos θ₀ + ρ θ̇₀²) (ρ = l for a
    rigid cable, l + s for the elastic rope with k s = T), and the trolley carries m_c g and
    the vertical part T cos θ₀. Without swing (force, mass) it is the weight."""
    th, rate, k, cable = 0.5, 0.3, 2e8, 10.0
    if model in ("force", "mass"):
        return (M_C + M_P) * G
    if model == "pendulum":
        tension = M_P * (G * math.cos(th) + cable * rate**2)
    else:  # k s = m_p (g cos θ + (l + s) θ̇²), linear in s
        stretch = M_P * (G * math.cos(th) + cable * rate**2) / (k - M_P * rate**2)
        tension = k * stretch
    return M_C * G + tension * math.cos(th)


@pytest.mark.parametrize("integrator", INTEGRATORS)
@pytest.mark.parametrize("model", ["force", "mass", "pendulum", "elastic_pendulum"])
def test_static_girder_under_a_payload_released_at_an_angle(model, integrator):
    """``initial_girder = "static"`` with θ₀ = 0.5 rad, θ̇₀ = 0.3 rad/s: the girder starts in
    static equilibrium under the wheel load of the release, so the equations of motion give it
    no acceleration at t = 0, and the wheel load there is that load."""
    from cranedyn.solve.simulate import INTEGRATORS as RUNNERS
    from cranedyn.solve.simulate import prepare

    scenario = crane(**{"simulation.model": model, "simulation.integrator": integrator}, **RELEASE)
    result = cranedyn.simulate(scenario)
    load = release_load(model)
    # the N-mode static deflection scales with the load (closed form, 1e-9 as above)
    assert result.midspan_deflection[0] == pytest.approx(
        static_midspan(3) * load / ((M_C + M_P) * G), rel=1e-9
    )
    assert result.wheel_load[0] == pytest.approx(load, rel=1e-9)
    model_, drive, u0, v0, settings, _ = prepare(scenario)
    traj = RUNNERS[integrator](model_, drive, u0, v0, settings)
    # q̈(0) against the girder's own acceleration scale ω₁² q₁(0): zero to round-off; the
    # weight m g would leave ω₁² (q_s(m g) − q_s(P)), 4 % of it at θ₀ = 0.5 for the pendulum
    scale = model_.omega[0] ** 2 * abs(u0[0])
    assert np.max(np.abs(traj.acc[0, : model_.N])) < 1e-9 * scale
    if model != "force" and model != "mass":
        # the payload starts as on a fixed support: l θ̈ = −g sin θ₀ (ρ for the elastic rope)
        rho = 10.0 + (u0[model_.N] if model == "elastic_pendulum" else 0.0)
        assert traj.acc[0, -1] == pytest.approx(-G * math.sin(0.5) / rho, rel=1e-9)


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_girder_at_rest_takes_the_step_load(integrator):
    """``initial_girder = "rest"``: undeformed at t = 0, then the step response
    q_s (1 − cos Ω t) of the one-mode girder under the moving force, to round-off."""
    result = cranedyn.simulate(
        crane(
            **{
                "simulation.model": "force",
                "simulation.modes": 1,
                "simulation.initial_girder": "rest",
                "simulation.integrator": integrator,
            }
        )
    )
    w = result.midspan_deflection
    assert w[0] == 0.0
    h = result.scenario.simulation.dt
    omega = (math.pi / L) ** 2 * math.sqrt(E * I / (RHO * A))
    discrete = 2 * math.atan(omega * h / 2) / h
    q_s = static_midspan(1)
    expected = q_s * (1 - np.cos(discrete * result.time))
    np.testing.assert_allclose(w, expected, rtol=0, atol=1e-9 * q_s)
    assert w.max() == pytest.approx(2 * q_s, rel=1e-4)  # it overshoots to twice the static


@pytest.mark.parametrize("integrator", INTEGRATORS)
@pytest.mark.parametrize("beta", [0.25, 0.4])
def test_newmark_beta_sets_the_discrete_frequency(beta, integrator):
    """With γ = ½ Newmark's displacements obey the recurrence whose phase per step is
    ``cos Ω h = 1 − ½ω²h² / (1 + βω²h²)`` and whose first step from rest is exactly
    ``q_1 = q_s(1 − cos Ω h)`` (Hughes 2000, §9.3), so ``simulation.newmark_beta`` is checked
    by the step response: β = 0.4 drifts by 0.14 rad of phase from β = ¼ over this run."""
    result = cranedyn.simulate(
        crane(
            **{
                "simulation.model": "force",
                "simulation.modes": 1,
                "simulation.initial_girder": "rest",
                "simulation.newmark_beta": beta,
                "simulation.integrator": integrator,
            }
        )
    )
    h = result.scenario.simulation.dt
    omega_h = (math.pi / L) ** 2 * math.sqrt(E * I / (RHO * A)) * h
    discrete = math.acos(1 - 0.5 * omega_h**2 / (1 + beta * omega_h**2)) / h
    q_s = static_midspan(1)
    expected = q_s * (1 - np.cos(discrete * result.time))
    np.testing.assert_allclose(result.midspan_deflection, expected, rtol=0, atol=1e-9 * q_s)


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_newmark_gamma_above_half_damps(integrator):
    """γ > ½ (here 0.6 with β = (γ + ½)²/4) adds numerical damping: the step response's swing
    about the static value decays, while γ = ½ keeps it (energy-conserving)."""
    swings = {}
    for gamma in (0.5, 0.6):
        result = cranedyn.simulate(
            crane(
                **{
                    "simulation.model": "force",
                    "simulation.modes": 1,
                    "simulation.initial_girder": "rest",
                    "simulation.newmark_gamma": gamma,
                    "simulation.newmark_beta": (gamma + 0.5) ** 2 / 4,
                    "simulation.integrator": integrator,
                }
            )
        )
        p = np.abs(result.midspan_deflection - static_midspan(1))
        half = len(p) // 2
        swings[gamma] = p[half:].max() / p[:half].max()
    assert swings[0.5] == pytest.approx(1.0, abs=1e-6)
    assert swings[0.6] < 0.9, swings


# -- Newton controls -----------------------------------------------------------------------------


def swinging_move(integrator: str) -> cranedyn.Scenario:
    """A nonlinear case: the payload released at 0.5 rad during a short constant-profile move."""
    return crane(
        **{
            "motion.profile": "constant",
            "motion.start": 10.0,
            "motion.max_speed": 0.4,
            "motion.accel_time": 2.0,
            "motion.distance": 2.0,
            "payload.initial_angle": 0.5,
            "simulation.dt": 0.02,
            "simulation.integrator": integrator,
        }
    )


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_newton_tolerance_is_used(integrator):
    """A looser ``simulation.newton_tol`` stops Newton earlier (fewer iterations) and moves
    the answer by about that tolerance; the default is tight enough that a tighter one does
    not change the swing beyond round-off."""
    base = swinging_move(integrator)
    runs = {
        tol: cranedyn.simulate(base.replace({"simulation.newton_tol": tol}))
        for tol in (1e-3, 1e-10, 1e-13)
    }
    iterations = {tol: run.stats["newton_iterations"] for tol, run in runs.items()}
    assert iterations[1e-3] < iterations[1e-10] <= iterations[1e-13], iterations
    theta = {tol: run.swing_angle for tol, run in runs.items()}
    loose = np.max(np.abs(theta[1e-3] - theta[1e-13]))
    tight = np.max(np.abs(theta[1e-10] - theta[1e-13]))
    assert 0 < loose < 1e-2 and tight < 1e-9, (loose, tight)


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_newton_iteration_cap_is_used(integrator):
    """The case above needs more than two iterations in some step: a cap of two fails it and
    says when, a cap of 25 (the default) does not."""
    base = swinging_move(integrator)
    assert cranedyn.simulate(base).stats["newton_iterations"] > 0
    with pytest.raises(cranedyn.SimulationError) as info:
        cranedyn.simulate(base.replace({"simulation.max_newton_iter": 2}))
    assert f"t = {info.value.time:.6g} s" in str(info.value)
    assert "2 iterations" in str(info.value)


# -- residual swing: null unless the trolley stops (tests/validation/test_residual_swing.py) ------


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_residual_swing_is_null_for_a_uniform_load(integrator):
    """A ``uniform`` load never stops: the summary says None (JSON null) on either path."""
    summary = cranedyn.simulate(crane(**{"simulation.integrator": integrator})).summary()
    assert summary["trolley_stop_time_s"] is None
    assert summary["residual_swing_amplitude_rad"] is None
    assert summary["max_abs_swing_after_stop_rad"] is None


# -- initial swing angle and rate --------------------------------------------------------------


def free_swing(angle: float, rate: float, integrator: str, dt: float) -> cranedyn.Result:
    """The parked crane on a rigid girder (E x 1e6, deflection ~1e-8 m, so Ẅ ≈ 0 and a = 0):
    the payload swings freely from the given initial angle (rad) and rate (rad/s)."""
    return cranedyn.simulate(
        crane(
            **{
                "girder.youngs_modulus": E * 1e6,
                "payload.initial_angle": angle,
                "payload.initial_rate": rate,
                "motion.distance": 2.5e-5,  # 25 s at 1 µm/s
                "simulation.modes": 2,
                "simulation.dt": dt,
                "simulation.integrator": integrator,
            }
        )
    )


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_initial_angle_and_rate_small_swing(integrator):
    """Small angles: the linear pendulum ``θ(t) = θ₀ cos Ωt + (θ̇₀/ω) sin Ωt``, ω = √(g/l),
    advanced by the trapezoidal rule at its discrete frequency Ω = 2 arctan(ωh/2)/h (Hughes
    2000, §9.3; the rule keeps ω²θ² + θ̇² exactly), to the sin θ ≈ θ correction: a phase
    error of about ωt A²/16 ≈ 1e-7 for the amplitude A = 2.2e-4 rad over 25 s."""
    theta0, rate0 = 1e-4, -2e-4
    result = free_swing(theta0, rate0, integrator, dt=0.005)
    omega = math.sqrt(G / 10.0)
    h = result.scenario.simulation.dt
    discrete = 2 * math.atan(omega * h / 2) / h
    t = result.time
    expected = theta0 * np.cos(discrete * t) + rate0 / omega * np.sin(discrete * t)
    amplitude = math.hypot(theta0, rate0 / omega)
    np.testing.assert_allclose(result.swing_angle, expected, rtol=0, atol=1e-6 * amplitude)
    assert result.swing_rate[0] == rate0 and result.swing_angle[0] == theta0


@pytest.mark.parametrize("integrator", INTEGRATORS)
def test_large_angle_period_is_the_elliptic_one(integrator):
    """Released from rest at 1 rad, the nonlinear pendulum's period is
    ``T = 4 K(sin²(θ₀/2)) / ω`` (complete elliptic integral of the first kind, e.g. Landau &
    Lifshitz, *Mechanics*, §11 problem 1), 6.6 % longer than the small-angle 2π/ω. The period
    is measured between downward zero crossings of θ (interpolated linearly, where θ'' = 0)."""
    from scipy.special import ellipk

    theta0 = 1.0
    result = free_swing(theta0, 0.0, integrator, dt=0.005)
    omega = math.sqrt(G / 10.0)
    period = 4 * ellipk(math.sin(theta0 / 2) ** 2) / omega
    t, th = result.time, result.swing_angle
    down = np.flatnonzero((th[:-1] > 0) & (th[1:] <= 0))
    crossings = t[down] - th[down] * (t[down + 1] - t[down]) / (th[down + 1] - th[down])
    assert len(crossings) >= 3
    measured = np.diff(crossings)
    np.testing.assert_allclose(measured, period, rtol=2e-5)
    assert period / (2 * math.pi / omega) == pytest.approx(1.066, abs=1e-3)
    # and the amplitude is kept: the energy-conserving rule on a conservative system
    assert np.max(np.abs(th)) == pytest.approx(theta0, rel=1e-4)
