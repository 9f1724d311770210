"""Moving mass: the source paper's §4.1.1 validation case against an independent solution.

Case (the paper's §4.1.1): a 70 kg mass crossing a simply supported steel beam at a constant
3.34 m/s, L = 10 m, A = 9e-4 m², I = 1.04e-6 m⁴; E and ρ are not preserved in the paper's text
and are taken as 2.07e11 Pa and 7800 kg/m³ (docs/model.md). Independent answer: the moving-mass
equations of docs/model.md, written out below and integrated by scipy's DOP853 at rtol 1e-10,

    (m_b I + m φφᵀ) q̈ = −m_b ω² q + m φ (g − 2v φ'ᵀq̇ − v² φ''ᵀq),

with φ = sin(iπx/L) at x = v t and the beam at rest at t = 0. The package's residual is not
called: the two solutions share only the equations.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from beams import crossing
from scipy.integrate import solve_ivp

import cranedyn

L, E, RHO, A, I = 10.0, 2.07e11, 7800.0, 9e-4, 1.04e-6
MASS, SPEED, G = 70.0, 3.34, 9.81
MODES = 3


@functools.cache
def reference_solution():
    """Dense solution of the moving-mass ODE over the crossing (solve_ivp, DOP853)."""
    k = np.arange(1, MODES + 1) * np.pi / L
    m_b = RHO * A * L / 2
    omega2 = k**4 * E * I / (RHO * A)

    def rhs(t, y):
        q, qd = y[:MODES], y[MODES:]
        x = SPEED * t
        phi, dphi, ddphi = np.sin(k * x), k * np.cos(k * x), -(k**2) * np.sin(k * x)
        mass = m_b * np.eye(MODES) + MASS * np.outer(phi, phi)
        force = -m_b * omega2 * q + MASS * phi * (G - 2 * SPEED * dphi @ qd - SPEED**2 * ddphi @ q)
        return np.concatenate([qd, np.linalg.solve(mass, force)])

    sol = solve_ivp(
        rhs,
        (0.0, L / SPEED),
        np.zeros(2 * MODES),
        method="DOP853",
        rtol=1e-10,
        atol=1e-14,
        dense_output=True,
    )
    assert sol.success, sol.message
    return sol


def reference_modal_coordinates(t: np.ndarray) -> np.ndarray:
    """q(t) (m), shape (len(t), MODES), from the dense DOP853 solution."""
    return reference_solution().sol(t)[:MODES].T


def simulate_mass(dt: float, integrator: str = "kernel"):
    """The code's moving-mass run over the whole crossing."""
    return cranedyn.simulate(
        crossing(
            length=L,
            youngs_modulus=E,
            density=RHO,
            area=A,
            second_moment=I,
            load_mass=MASS,
            speed=SPEED,
            model="mass",
            modes=MODES,
            dt=dt,
            gravity=G,
            integrator=integrator,
        )
    )


@pytest.mark.parametrize("integrator", ["kernel", "reference"])
def test_moving_mass_matches_solve_ivp(integrator):
    """Midspan and under-the-mass deflection agree with the DOP853 solution, and the error
    of the Newmark run falls as dt² (the mass is as heavy as the beam, so the time-varying
    mass matrix matters: m = 70 kg, ρAL = 70.2 kg). dt = 1 ms resolves the third mode
    (ω₃ ≈ 155 rad/s) well enough for the asymptotic rate."""
    coarse, fine = simulate_mass(1e-3, integrator), simulate_mass(5e-4, integrator)
    errors = []
    for result in (coarse, fine):
        q = reference_modal_coordinates(result.time)
        k = np.arange(1, MODES + 1) * np.pi / L
        midspan = q @ np.sin(k * L / 2)
        under = np.sum(q * np.sin(np.outer(SPEED * result.time, k)), axis=1)
        scale = np.max(np.abs(midspan))
        errors.append(np.max(np.abs(result.midspan_deflection - midspan)) / scale)
        assert np.max(np.abs(result.trolley_deflection - under)) / scale < 3 * errors[-1]
    assert errors[1] < 1e-4, errors
    assert 3.5 < errors[0] / errors[1] < 4.5, errors


def test_moving_mass_differs_from_moving_force():
    """The inertia of the mass matters in this case, so the check above could not pass on a
    force-like solution: the peaks differ by about 0.8 % of the static deflection, 80 times
    the 1e-4 accuracy of that comparison."""
    result = simulate_mass(2e-3)
    static = MASS * G * L**3 / (48 * E * I)
    force = cranedyn.simulate(
        result.scenario.replace({"simulation.model": "force", "simulation.modes": MODES})
    )
    peak_mass = result.midspan_deflection.max()
    peak_force = force.midspan_deflection.max()
    assert peak_mass > static
    assert abs(peak_mass - peak_force) > 2e-3 * static
