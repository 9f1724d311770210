"""Measured convergence rates: Newmark order in dt, and the modal series in N.

Sources: the average-acceleration Newmark method (γ = 1/2, β = 1/4) is second order in dt
(Newmark 1959; Hughes, *The Finite Element Method*, §9.1); the static deflection of a simply
supported beam under a midspan point load is PL³/48EI, and its sine series
``(2PL³/π⁴EI) Σ_{odd j} 1/j⁴`` (Σ_{odd j} 1/j⁴ = π⁴/96) leaves after N modes the tail
``Σ_{odd j > N} 1/j⁴ ≈ 1/(6(N+1)³)`` (odd N), i.e. an error falling like N⁻³.

The dt study measures the successive differences ``d(h) = max_t |u_h − u_{h/2}|`` on nested
grids; for an order-p method ``d(h) ≈ C hᵖ (1 − 2⁻ᵖ)``, so the log-log slope of d against h is
p. The constant profile's acceleration jumps at its breakpoints: the grid puts step boundaries
there and the integrator restarts ü from the one-sided limit. Built by hand on a uniform grid
that misses the breakpoints, the same run is only first order; that is shown too.
"""

from __future__ import annotations

import numpy as np
import pytest

import cranedyn
from cranedyn.model.crane import build_model
from cranedyn.motion import trolley_motion
from cranedyn.solve.reference import Drive, NewmarkSettings, integrate

DTS = (0.04, 0.02, 0.01, 0.005)


def crane(profile: str, accel_time: float = 2.0, cruise_time: float = 1.0):
    """The QD-300t/31m crane with E/10 and one mode: its loaded fundamental frequency
    (~5 rad/s) gives ω dt <= 0.2 over DTS, the asymptotic range; the payload swings on 10 m.
    Accelerate to 0.4 m/s, cruise, decelerate, then 3 s of free swing."""
    return cranedyn.load_scenario(
        {
            "girder": {
                "length": 31.0,
                "youngs_modulus": 2.06e10,
                "density": 7850.0,
                "area": 0.24,
                "second_moment": 0.3238,
            },
            "trolley": {"mass": 80e3},
            "payload": {"mass": 300e3, "cable_length": 10.0, "initial_angle": 0.01},
            "motion": {
                "profile": profile,
                "start": 10.0,
                "max_speed": 0.4,
                "accel_time": accel_time,
                "distance": 0.4 * (accel_time + cruise_time),
            },
            "simulation": {
                "model": "pendulum",
                "modes": 1,
                "dt": DTS[0],
                "duration": 2 * accel_time + cruise_time + 3.0,
                "gravity": 9.81,
            },
        }
    )


def slope(dts, differences) -> float:
    """Log-log slope of the successive differences against the coarser dt of each pair."""
    return float(np.polyfit(np.log(dts[: len(differences)]), np.log(differences), 1)[0])


@pytest.mark.parametrize("profile", ["constant", "sine", "ramp"])
def test_newmark_is_second_order_with_breakpoints(profile):
    runs = [cranedyn.simulate(crane(profile).replace({"simulation.dt": dt})) for dt in DTS]
    for name in ("swing_angle", "midspan_deflection"):
        diffs = []
        for coarse, fine in zip(runs[:-1], runs[1:], strict=True):
            # breakpoints (0, 2, 3, 5 s) are multiples of every dt: the grids nest
            np.testing.assert_allclose(fine.time[::2], coarse.time, atol=1e-12)
            diffs.append(np.max(np.abs(getattr(fine, name)[::2] - getattr(coarse, name))))
        assert 1.85 < slope(DTS, diffs) < 2.15, (name, diffs)


def _uniform_grid_run(dt: float, scenario):
    """The naive integrator: a uniform grid blind to the breakpoints, ü restarted only at 0."""
    motion = trolley_motion(scenario)
    t = dt * np.arange(round(scenario.simulation.duration / dt) + 1)
    assert not np.any(np.isin(motion.breakpoints[1:], t))  # really misaligned
    drive = Drive.sample(motion, t, scenario.girder.length)
    model = build_model(scenario)
    u0, v0 = model.initial_state(float(drive.x[0]), True, 0.01, 0.0)
    traj = integrate(model, drive, u0, v0, NewmarkSettings())
    return traj.u[:, model.N]


def test_a_grid_blind_to_the_breakpoints_is_first_order():
    """Same crane, breakpoints (2.0013, 3.0024, 5.0037 s) off every grid: the jump of a(t)
    inside a step makes the trapezoidal velocity update first order, as the module docstring
    of cranedyn.solve.reference says; the breakpoint-aligned grid above is second order."""
    scenario = crane("constant", accel_time=2.0013, cruise_time=1.0011).replace(
        {"simulation.duration": 8.0}
    )
    runs = [_uniform_grid_run(dt, scenario) for dt in DTS]
    diffs = [np.max(np.abs(f[::2] - c)) for c, f in zip(runs[:-1], runs[1:], strict=True)]
    assert 0.8 < slope(DTS, diffs) < 1.2, diffs


def test_static_midspan_deflection_converges_with_modes():
    """N-mode static midspan deflection under P at midspan vs PL³/48EI: the error never
    grows as modes are added, equals the series tail exactly, and falls like N⁻³."""
    from cranedyn.model.girder import ModalGirder

    length, ei, force = 31.0, 2.06e11 * 0.3238, 3.724e6
    exact = force * length**3 / (48 * ei)
    errors = []
    for n in range(1, 62):
        girder = ModalGirder(length, ei, 7850.0 * 0.24, n)
        w = girder.deflection(girder.static_coordinates(force, length / 2), length / 2)
        errors.append(exact - float(w))
    errors = np.array(errors)
    assert np.all(errors > 0) and np.all(np.diff(errors) <= 1e-15 * exact)
    odd = np.arange(1, 62, 2)
    tail = np.array([np.sum(1.0 / np.arange(n + 2, 200_001, 2) ** 4) for n in odd])
    np.testing.assert_allclose(
        errors[odd - 1], 2 * force * length**3 / (np.pi**4 * ei) * tail, rtol=1e-6
    )
    big = odd >= 11
    # Σ_{odd j > N} j⁻⁴ ≈ ∫_{N+1}^∞ x⁻⁴ dx / 2 = 1 / (6 (N + 1)³) for odd N
    rate = np.polyfit(np.log(odd[big] + 1), np.log(errors[odd[big] - 1]), 1)[0]
    assert -3.1 < rate < -2.9, rate


def test_dynamic_midspan_deflection_converges_with_modes():
    """The representative crane's maximum midspan deflection (mass model, coarse dt) settles
    as modes are added: each doubling of N shrinks the change, and the result approaches the
    static closed form 34.65 mm from below (only odd modes contribute at midspan)."""
    base = cranedyn.load_scenario(
        {
            "girder": {
                "length": 31.0,
                "youngs_modulus": 2.06e11,
                "density": 7850.0,
                "area": 0.24,
                "second_moment": 0.3238,
            },
            "trolley": {"mass": 80e3},
            "payload": {"mass": 300e3, "cable_length": 10.0},
            "motion": {
                "profile": "constant",
                "start": 13.0,
                "max_speed": 0.4167,
                "accel_time": 2.0,
                "distance": 5.0,
            },
            "simulation": {"model": "mass", "dt": 0.02, "gravity": 9.8},
        }
    )
    peaks = np.array(
        [
            cranedyn.simulate(base.replace({"simulation.modes": n})).summary()[
                "max_midspan_deflection_m"
            ]
            for n in (1, 3, 5, 9, 17)
        ]
    )
    changes = np.abs(np.diff(peaks))
    assert np.all(changes[1:] < 0.5 * changes[:-1]), changes
    static = 3.724e6 * 31.0**3 / (48 * 2.06e11 * 0.3238)
    assert abs(peaks[-1] - static) < 1e-4 * static
