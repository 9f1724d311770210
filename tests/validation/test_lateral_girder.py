"""Lateral girder bending (``girder.lateral_second_moment``, ``simulation.lateral_modes``).

Independent answers: the static deflection of a simply supported beam under a uniform load
and a point load (closed forms), the beam's natural frequencies ``(jπ/L)²√(EI_z/ρA)`` through
Newmark's exact discrete frequency, the 3-D Lagrange equations of tests/spatial_reference.py
(vertical and lateral modes, spherical swing) integrated by ``solve_ivp``, and the compiled
kernel against the reference integrator.
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np
import pytest
import spatial_reference as ref
from spatial_cranes import (
    BASE,
    BRIDGE_DRIVE,
    CABLE,
    CRANE,
    GIRDER_31M,
    LATERAL,
    SPATIAL,
    TROLLEY_DRIVE,
    merged,
)

import cranedyn
from cranedyn.errors import ScenarioError
from cranedyn.solve.simulate import INTEGRATORS, prepare

G = 9.81
# the 31 m girder of tests/spatial_cranes.py (docs/model.md's example section), laterally a
# quarter as stiff as vertically
GIRDER = {**GIRDER_31M, "lateral_second_moment": 0.08}
M_C, M_P, L_CABLE = 8.0e3, 3.0e4, 10.0


def _scenario(trolley_at: float, bridge: dict, payload=None, simulation=None, girder=None):
    return {
        "girder": {**GIRDER, **(girder or {})},
        "trolley": {"mass": M_C},
        "payload": {"mass": M_P, "cable_length": L_CABLE, **(payload or {})},
        # the trolley stands still on the girder while the bridge travels
        "motion": {"profile": "table", "times": [0.0, 1.0], "positions": [trolley_at] * 2},
        "bridge": bridge,
        "simulation": {
            "swing": "spherical",
            "gravity": G,
            "modes": 4,
            "dt": 2e-3,
            **(simulation or {}),
        },
    }


def _series_tail(n_modes: int, power: int) -> float:
    """Σ_{j odd > n_modes} j^-power, the part of a sine series that n_modes leave out."""
    j = np.arange(n_modes + 1, 200_001, dtype=float)
    j = j[j % 2 == 1]
    return float(np.sum(j**-power))


#: the settled girder's bridge acceleration (m/s²) and lateral damping ratio
SETTLE_ACCELERATION, SETTLE_DAMPING = 0.25, 0.2


def _settled(trolley_at: float, lateral_modes: int):
    """7 s of a constant bridge acceleration, the payload released at its steady angle, the
    lateral modes damped: the girder settles in static equilibrium (see below)."""
    b = SETTLE_ACCELERATION
    bridge = {"profile": "constant", "max_speed": 8 * b, "accel_time": 8.0, "distance": 16.0}
    return cranedyn.simulate(
        _scenario(
            trolley_at,
            bridge,
            payload={"initial_angle_y": -np.arctan(b / G)},
            simulation={"lateral_modes": lateral_modes, "duration": 7.0},
            girder={"damping_ratio": SETTLE_DAMPING},
        )
    )


@pytest.mark.parametrize("trolley_at", [10.0, 15.5])
def test_static_deflection_under_a_constant_bridge_acceleration(trolley_at):
    """The bridge accelerates at a constant b for 8 s with the payload released at its steady
    angle tan θy = −b/g; the lateral modes are damped (ζ = 0.2: the girder's transient is
    e^(−ζω₁t) ≈ 1e-18 of its start at t = 7 s), so there the girder is in static equilibrium
    under

    - its own inertia, the uniform load w = −ρA b: midspan 5wL⁴/(384 EI_z);
    - the trolley's inertia and the rope's pull, the point load H at x_c = a: midspan
      H a (3L² − 4a²)/(48 EI_z) for a ≤ L/2. For the payload hanging steadily,
      H = −m_c b + T sin θy = −(m_c + m_p) b.

    The girder's transient moves the trolley sideways by up to the lateral deflection δ within
    a fraction of the swing period, which leaves the payload swinging by about δ/l and H
    varying by m_p g δ/l around −(m_c + m_p) b (bound: twice that). The deflection is compared
    with the closed forms for the H of that instant: the girder follows the slow variation of
    H quasi-statically, within (2ζ ω_p/ω₁ + (ω_p/ω₁)²) of its amplitude (ω_p = √(g/l), the
    lag and the dynamic amplification of a damped mode). Each mode's static deflection is
    exact, so the rest of the bound is what N_l = 25 modes leave out of the two sine series:
    mode j holds −4 ρA b L⁴/(π⁵ EI_z j⁵) of the uniform load and 2 H L³ sin(jπa/L)/(π⁴ EI_z j⁴)
    of the point load, so the tails are at most those coefficients times Σ_{j>25, odd} j⁻⁵
    and j⁻⁴.
    """
    b, n_l, zeta = SETTLE_ACCELERATION, 25, SETTLE_DAMPING
    run = _settled(trolley_at, n_l)
    L, ei_z, rho_a = GIRDER["length"], 2.06e11 * 0.08, 7850.0 * 0.24
    a = min(trolley_at, L - trolley_at)
    force = run.lateral_wheel_force
    swing = 2 * M_P * G * np.max(np.abs(run.lateral_midspan_deflection)) / L_CABLE
    assert np.max(np.abs(force[-2000:] + (M_C + M_P) * b)) < swing
    influence = a * (3 * L**2 - 4 * a**2) / (48 * ei_z)  # midspan deflection per newton at a
    uniform = 5 * (-rho_a * b) * L**4 / (384 * ei_z)
    ratio = np.sqrt(G / L_CABLE) / ((np.pi / L) ** 2 * np.sqrt(ei_z / rho_a))
    bound = (2 * zeta * ratio + ratio**2) * swing * influence
    bound += 4 * rho_a * b * L**4 / (np.pi**5 * ei_z) * _series_tail(n_l, 5)
    bound += 2 * (M_C + M_P) * b * L**3 / (np.pi**4 * ei_z) * _series_tail(n_l, 4)
    for k in (-1, -250, -500):  # over a quarter of a swing period
        expected = uniform + force[k] * influence
        assert run.lateral_midspan_deflection[k] == pytest.approx(expected, abs=bound)
    summary = run.summary()
    assert summary["max_lateral_midspan_deflection_m"] >= abs(run.lateral_midspan_deflection[-1])
    # The bridge drive pushes everything at b once the girder has settled: its rigid-body
    # limit (m_girder + m_c + m_p) b, within the residual swing's H variation (the girder's
    # vibration inertia m_b Σ c_j r̈_j is down to e^(−ζω₁t) of its start, below a newton).
    total = (rho_a * L + M_C + M_P) * b
    np.testing.assert_allclose(run.bridge_drive_force[-2000:], total, rtol=0, atol=swing)


@pytest.mark.parametrize(("n_l", "trolley_at"), [(1, 15.5), (25, 15.5), (1, 21.0), (25, 21.0)])
def test_static_moment_under_a_constant_bridge_acceleration(n_l, trolley_at):
    """The settled girder of the test above, trolley at midspan and past it (a = 21 m): the
    lateral midspan moment is the closed form wL²/8 + H min(a, L − a)/2 (w = −ρA b the
    girder's inertia, H ≈ −(m_c + m_p) b the trolley's and the payload's at a, at that
    instant), for any number of lateral modes: the static correction adds what the modes
    leave out (the mode-acceleration method, as for the vertical moment). The modes alone
    converge slowly: one mode's static moment is ``−ρA b 4L²/π³ + H sin(πa/L) 2L/π²`` (the
    first terms of the two sine series), at midspan 3 % above wL²/8 and 19 % short of HL/4
    (for N modes the point load's shortfall is about 4/(π² N)); the run's one-mode deflection
    gives exactly that modal moment, EI_z (π/L)² v_mid. The bound is the deflection test's
    quasi-static lag, (2ζ ω_p/ω₁ + (ω_p/ω₁)²) of the H variation's moment at midspan (L/4 per
    newton, the most a point load gives there); measured 0.66 N m of 1.3e5 N m, for 1 and 25
    modes alike. Without the uniform load's correction the one-mode moment is 3 % of wL²/8
    (1.8 kN m) off and fails; the point load's correction taken as H a/2 for a past midspan
    (in place of H (L − a)/2) is 52 kN m off at a = 21 m and fails."""
    b, zeta = SETTLE_ACCELERATION, SETTLE_DAMPING
    run = _settled(trolley_at, n_l)
    L, ei_z, rho_a = GIRDER["length"], 2.06e11 * 0.08, 7850.0 * 0.24
    a = trolley_at
    force, moment = run.lateral_wheel_force[-500:], run.lateral_midspan_moment[-500:]
    expected = -rho_a * b * L**2 / 8 + force * min(a, L - a) / 2
    swing = 2 * M_P * G * np.max(np.abs(run.lateral_midspan_deflection)) / L_CABLE
    ratio = np.sqrt(G / L_CABLE) / ((np.pi / L) ** 2 * np.sqrt(ei_z / rho_a))
    bound = (2 * zeta * ratio + ratio**2) * swing * L / 4
    np.testing.assert_allclose(moment, expected, rtol=0, atol=bound)
    assert np.max(np.abs(expected)) > 1e5
    summary = run.summary()
    assert summary["max_lateral_midspan_moment_Nm"] >= np.max(np.abs(moment))
    if n_l == 1:
        modal = ei_z * (np.pi / L) ** 2 * run.lateral_midspan_deflection[-500:]
        point = force * np.sin(np.pi * a / L) * 2 * L / np.pi**2
        one_mode = -rho_a * b * 4 * L**2 / np.pi**3 + point
        np.testing.assert_allclose(modal, one_mode, rtol=0, atol=bound)
        if a == L / 2:  # 19 % of HL/4 less 3 % of wL²/8: 12.0 of 130 kN m
            assert np.min(np.abs(modal - expected)) > 0.08 * np.max(np.abs(expected))


def test_lateral_and_biaxial_stress_at_midspan():
    """``max_lateral_midspan_stress_Pa`` is the largest |lateral moment| over W_z, and
    ``max_midspan_biaxial_stress_Pa`` the largest |M_v|/W + |M_l|/W_z at one instant (the
    corner of the midspan section where both add), M_v the corrected vertical moment plus the
    self-weight's wL²/8 (Roark); both null without W_z, the biaxial one without W; and a
    laterally rigid girder leaves the lateral keys null."""
    changes = {**LATERAL, "simulation": {**LATERAL["simulation"], "duration": 3.0}}
    girder = {"lateral_second_moment": CRANE.I_z, "section_modulus": 2e-3,
              "lateral_section_modulus": 1e-3, "include_self_weight": True}  # fmt: skip
    run = cranedyn.simulate(_with({**changes, "girder": girder}))
    s = run.summary()
    lateral = run.lateral_midspan_moment
    assert s["max_lateral_midspan_moment_Nm"] == pytest.approx(np.max(np.abs(lateral)), rel=1e-12)
    assert s["max_lateral_midspan_stress_Pa"] == pytest.approx(
        s["max_lateral_midspan_moment_Nm"] / 1e-3, rel=1e-12
    )
    self_weight = CRANE.rho * CRANE.A * CRANE.g * CRANE.L**2 / 8
    vertical = run.midspan_moment_corrected() + self_weight
    biaxial = np.max(np.abs(vertical) / 2e-3 + np.abs(lateral) / 1e-3)
    assert s["max_midspan_biaxial_stress_Pa"] == pytest.approx(biaxial, rel=1e-12)
    assert s["max_lateral_midspan_stress_Pa"] < biaxial
    assert biaxial < s["max_midspan_bending_stress_Pa"] + s["max_lateral_midspan_stress_Pa"]
    plain = cranedyn.simulate(
        _with({**changes, "girder": {"lateral_second_moment": CRANE.I_z}})
    ).summary()
    assert plain["max_lateral_midspan_stress_Pa"] is None
    assert plain["max_midspan_biaxial_stress_Pa"] is None
    short = {"swing": "spherical", "duration": 1.0}
    rigid = cranedyn.simulate(_with({**SPATIAL, "simulation": short})).summary()
    assert rigid["max_lateral_midspan_moment_Nm"] is None
    assert rigid["max_lateral_midspan_stress_Pa"] is None


def test_natural_frequencies():
    """The trolley stands on the support (ψ = 0 there: it does not load the lateral modes), a
    short bridge move sets the girder vibrating, and after it each lateral modal coordinate
    vibrates freely. A free undamped mode under Newmark's average acceleration is the exact
    sinusoid of the discrete frequency ω̃ = (2/Δt) arctan(ωΔt/2) (the trapezoidal rule's
    rotation), so x_{k+1} + x_{k−1} = 2 cos(ω̃Δt) x_k on its steps: fitted over 2000 steps,
    each ω̃ agrees with (jπ/L)²√(EI_z/ρA) to 1e-9 (round-off of the fit). The bridge's uniform
    inertia load has no even component (∫ψ_j = 0), so the even modes stay at zero."""
    dt = 1e-3
    bridge = {"profile": "constant", "max_speed": 0.1, "accel_time": 0.2, "distance": 0.05}
    scenario = cranedyn.load_scenario(
        _scenario(0.0, bridge, simulation={"lateral_modes": 6, "duration": 2.6, "dt": dt})
    )
    model, drive, u0, v0, settings, _ = prepare(scenario)
    traj = INTEGRATORS["kernel"](model, drive, u0, v0, settings)
    lateral = traj.u[:, model.N + 2 :]
    free = drive.t >= 0.75  # the bridge has stopped at 0.7 s
    L, ei_z, rho_a = GIRDER["length"], 2.06e11 * 0.08, 7850.0 * 0.24
    for j in range(1, 7):
        x = lateral[free, j - 1]
        if j % 2 == 0:
            assert np.all(x == 0.0), j
            continue
        assert np.max(np.abs(x)) > 1e-7  # the mode does vibrate
        cos_w = np.sum((x[2:] + x[:-2]) * x[1:-1]) / (2 * np.sum(x[1:-1] ** 2))
        omega = (j * np.pi / L) ** 2 * np.sqrt(ei_z / rho_a)
        expected = (2 / dt) * np.arctan(omega * dt / 2)
        assert np.arccos(cos_w) / dt == pytest.approx(expected, rel=1e-9), j


def test_rayleigh_damping_of_the_lateral_modes():
    """The free vibration of test_natural_frequencies with Rayleigh damping C = αM + βK: each
    lateral mode takes ζ_j = α/(2ω_zj) + βω_zj/2 at its own frequency ω_zj = (jπ/L)²√(EI_z/ρA)
    (Chopra, 11.4; α dominates mode 1, β mode 3). Newmark's average acceleration is the
    trapezoidal rule on (r, ṙ), so a free damped mode steps exactly as
    x_{k+1} = 2 Re(z) x_k − |z|² x_{k−1} with z = (1 + λΔt/2)/(1 − λΔt/2),
    λ = ω(−ζ + i√(1 − ζ²)); both coefficients fitted over 1850 steps agree with that to 1e-9
    (round-off of the fit; measured 7e-16). The vertical I in the lateral modes' damping
    frequencies (ζ_j at twice ω_zj) fails it."""
    dt, alpha, beta = 1e-3, 0.5, 5e-5
    bridge = {"profile": "constant", "max_speed": 0.1, "accel_time": 0.2, "distance": 0.05}
    scenario = cranedyn.load_scenario(
        _scenario(
            0.0,
            bridge,
            simulation={"lateral_modes": 3, "duration": 2.6, "dt": dt},
            girder={"rayleigh_alpha": alpha, "rayleigh_beta": beta},
        )
    )
    model, drive, u0, v0, settings, _ = prepare(scenario)
    traj = INTEGRATORS["kernel"](model, drive, u0, v0, settings)
    free = drive.t >= 0.75  # the bridge has stopped at 0.7 s
    L, ei_z, rho_a = GIRDER["length"], 2.06e11 * 0.08, 7850.0 * 0.24
    for j in (1, 3):
        x = traj.u[free, model.N + 2 + j - 1]
        assert np.max(np.abs(x)) > 1e-8  # the mode does vibrate
        omega = (j * np.pi / L) ** 2 * np.sqrt(ei_z / rho_a)
        zeta = alpha / (2 * omega) + beta * omega / 2
        lam = omega * complex(-zeta, np.sqrt(1 - zeta**2))
        z = (1 + lam * dt / 2) / (1 - lam * dt / 2)
        rows = np.stack([x[1:-1], -x[:-2]], axis=1)
        (c1, c2), *_ = np.linalg.lstsq(rows, x[2:], rcond=None)
        assert c1 == pytest.approx(2 * z.real, rel=1e-9), j
        assert c2 == pytest.approx(abs(z) ** 2, rel=1e-9), j
        assert 1 - abs(z) > 1e-6  # the damping is seen: |z| = 1 undamped


def test_bridge_drive_force_carries_the_lateral_vibration():
    """The trolley stands on the support (ψ = 0: no load on the lateral modes, V̈ = 0) and one
    lateral mode vibrates freely after a short bridge move. The drive then pushes only the
    girder's vibrating mass and the rope's pull: F = ∫ρA v̈ dx − T sin θy with
    ∫ρA ψ₁ dx = 2ρAL/π (the modal participation of mode 1, written here) and the undamped free
    mode's r̈₁ = −ω₁² r₁, ω₁ = (π/L)²√(EI_z/ρA) — which Newmark's step satisfies at every grid
    point to the Newton tolerance: measured 4e-12 N of 9.5 kN. A laterally rigid drive force
    (m_girder + m_c) Ÿ − T sin θy is 0 + the rope's pull there; dropping the vibration term from
    the kernel's drive force fails this test."""
    bridge = {"profile": "constant", "max_speed": 0.1, "accel_time": 0.2, "distance": 0.05}
    run = cranedyn.simulate(
        _scenario(0.0, bridge, simulation={"lateral_modes": 1, "duration": 2.6, "dt": 1e-3})
    )
    L, ei_z, rho_a = GIRDER["length"], 2.06e11 * 0.08, 7850.0 * 0.24
    omega = (np.pi / L) ** 2 * np.sqrt(ei_z / rho_a)
    free = run.time >= 0.75  # the bridge has stopped at 0.7 s
    vibration = -(2 * rho_a * L / np.pi) * omega**2 * run.lateral_midspan_deflection[free]
    assert np.max(np.abs(vibration)) > 5e3
    pull = run.rope_tension[free] * np.sin(run.swing_angle_y[free])
    np.testing.assert_allclose(
        run.bridge_drive_force[free], vibration - pull, rtol=0, atol=1e-9 * 1e4
    )


# The both-axes case of test_spatial_moves.py, on a girder that also bends sideways: the 12 m
# crane of tests/spatial_cranes.py, changed section by section.
_with = functools.partial(merged, BASE)


@pytest.mark.parametrize(
    ("start", "distance"),
    [(2.0, 8.0), (9.0, -8.0)],
    ids=["before-midspan", "past-midspan"],
)
def test_kernel_equals_reference(start, distance):
    """More lateral modes than vertical ones (the kernel's shape recurrence runs on past the
    vertical modes), damping, and the static start under the payload released across the
    girder: every history and the summary agree to 1e-10 of their scale (round-off over 1500
    steps; measured 5.5e-14 and 5.1e-14, the load height's). The trolley before midspan (x from
    2 m) and past it (from 9 m toward x = 0: x >= 8.55 m > L/2 = 6 m for all 1.5 s), where the
    lateral moment's point-load correction is H (L − a)/2, not H a/2: the kernel's taken as
    H a/2 passes the first case and fails the second."""
    changes = {
        **LATERAL,
        "girder": {"lateral_second_moment": CRANE.I_z, "damping_ratio": 0.03},
        "motion": {**BASE["motion"], "start": start, "distance": distance},
        "simulation": {"swing": "spherical", "lateral_modes": 3, "duration": 1.5,
                       "initial_girder": "static"},
    }  # fmt: skip
    runs = {
        name: cranedyn.simulate(_with({**changes, "simulation": {**changes["simulation"],
                                                                 "integrator": name}}))
        for name in ("reference", "kernel")
    }  # fmt: skip
    a, b = runs["reference"], runs["kernel"]
    assert set(a.histories) == set(b.histories)
    assert np.max(np.abs(a.lateral_midspan_deflection)) > 1e-3
    past = a.trolley_position > CRANE.L / 2
    assert past.all() if start > CRANE.L / 2 else not past.any()
    for name, values in a.histories.items():
        scale = np.max(np.abs(values)) + 1e-300
        assert np.max(np.abs(b[name] - values)) <= 1e-10 * scale, name
    sa, sb = a.summary(), b.summary()
    for key in (
        "max_lateral_midspan_deflection_m",
        "max_abs_swing_angle_y_rad",
        "phi5_bridge_simulated",
        "max_wheel_load_N",
        "max_midspan_deflection_m",
    ):
        assert sb[key] == pytest.approx(sa[key], rel=1e-10), key


def test_against_solve_ivp_with_both_axes_accelerating():
    """The case of test_spatial_moves (flexible girder, heavy payload, trolley and bridge
    accelerating, swing in both planes) on a girder that also bends sideways (two lateral
    modes, f₁ = 4 Hz) and is damped (ζ = 0.02, vertical and lateral), against the
    sympy-Lagrange equations of tests/spatial_reference.py integrated by DOP853 (rtol 1e-10).

    cranedyn's error is Newmark's, O(dt²): measured at dt = 1 and 0.5 ms, every output's
    largest difference falls 4.0x per halving (lateral midspan 9.1e-6, 2.3e-6 m of 0.016 m;
    lateral wheel force 6.5, 1.6 N of 8.8e3 N; θy 1.3e-6, 3.2e-7 rad; midspan 3.3e-5,
    8.1e-6 m of 0.10 m; the bridge drive force 6.7, 1.7 N of 9.9 kN); the bounds are twice
    the error measured at 0.5 ms for each output, and the ratio between 1 and 0.5 ms must be
    4 ± 0.4 (measured 3.97-4.03). The reference's bridge drive force is the
    rate of change of the carried y-momentum, derived by sympy; on this girder the lateral
    vibration's inertia is 5.8 kN of it (a laterally rigid drive force misses that).
    """
    t = np.linspace(0.0, 6.0, 301)
    trolley, bridge = TROLLEY_DRIVE, BRIDGE_DRIVE
    breaks = ref.breakpoints(trolley, bridge)
    damped = dataclasses.replace(CRANE, zeta=0.02, zeta_z=0.02)
    sol = ref.solve(
        damped, 2, 2, trolley, bridge, ref.constant(CABLE), t, breakpoints=breaks,
        theta0=(0.05, -0.04), rate0=(0.0, 0.02),
    )  # fmt: skip
    girder = {**LATERAL["girder"], "damping_ratio": 0.02}
    assert np.max(np.abs(sol.lateral_midspan_deflection)) > 0.015  # the girder bends sideways
    expected = [
        ("midspan_deflection", sol.midspan_deflection, 1.7e-5),
        ("trolley_deflection", sol.trolley_deflection, 1.3e-5),
        ("swing_angle", sol.theta_x, 2.7e-7),
        ("swing_rate", sol.theta_x_rate, 3e-6),
        ("swing_angle_y", sol.theta_y, 6.5e-7),
        ("swing_rate_y", sol.theta_y_rate, 9.6e-6),
        ("wheel_load", sol.wheel_load, 96.0),
        ("rope_tension", sol.rope_tension, 86.0),
        ("lateral_midspan_deflection", sol.lateral_midspan_deflection, 4.6e-6),
        ("lateral_wheel_force", sol.lateral_wheel_force, 3.3),
        ("bridge_drive_force", sol.bridge_drive_force, 3.4),
    ]
    # The forces jump with a and Ÿ at the drives' breakpoints (t = 0 among them), where the
    # two take different one-sided limits (43 N of rope tension at t = 0, whatever dt): the
    # convergence rate is taken away from them, the bounds everywhere.
    far = ref.away_from(t, breaks, 1e-3)
    errors, rates = {}, {}
    for dt in (1e-3, 5e-4):  # the finer run is kept for the summary's checks below
        simulation = {**LATERAL["simulation"], "dt": dt}
        run = cranedyn.simulate(_with({**LATERAL, "girder": girder, "simulation": simulation}))
        for name, want, _ in expected:
            diff = np.abs(np.interp(t, run.time, getattr(run, name)) - want)
            errors.setdefault(name, []).append(np.max(diff))
            rates.setdefault(name, []).append(np.max(diff[far]))
    for name, _, bound in expected:
        assert errors[name][1] < bound, name
        coarse, fine = rates[name]
        assert coarse / fine == pytest.approx(4.0, abs=0.4), name
    # both peaks fall at t = 6 s, the run's last row and one of the reference's samples, so
    # the maxima differ by the histories' difference: the bounds above, 3e-4 and 3.4e-4 of
    # 0.016 m and 9.9 kN; rel=1e-3 is three times that
    assert run.summary()["max_lateral_midspan_deflection_m"] == pytest.approx(
        np.max(np.abs(sol.lateral_midspan_deflection)), rel=1e-3
    )
    rigid = (CRANE.rho * CRANE.A * CRANE.L + CRANE.m_c) * run.bridge_acceleration
    rigid -= run.rope_tension * np.sin(run.swing_angle_y)
    assert np.max(np.abs(run.bridge_drive_force - rigid)) > 5e3  # the vibration counts
    peak = np.max(np.abs(sol.bridge_drive_force))
    assert run.summary()["max_bridge_drive_force_N"] == pytest.approx(peak, rel=1e-3)
    moving = CRANE.rho * CRANE.A * CRANE.L + CRANE.m_c + CRANE.m_p
    assert run.summary()["phi5_bridge_simulated"] == pytest.approx(
        peak / (moving * 0.6 / 1.5), rel=1e-3
    )


def test_laterally_rigid_has_no_lateral_deflection_and_the_rope_force():
    """Without lateral modes the lateral deflection is 0 and null in the summary, the
    lateral wheel force is the trolley's inertia and the rope's pull, T sin θy − m_c Ÿ, and the
    bridge drive force is ρAL Ÿ minus it."""
    run = cranedyn.simulate(_with(SPATIAL))
    assert np.all(run.lateral_midspan_deflection == 0.0)
    assert run.summary()["max_lateral_midspan_deflection_m"] is None
    expected = run.rope_tension * np.sin(run.swing_angle_y) - CRANE.m_c * run.bridge_acceleration
    np.testing.assert_allclose(run.lateral_wheel_force, expected, rtol=0, atol=1e-9)
    # and the bridge drive pushes the girder at Ÿ on top of the trolley's horizontal force
    carried = CRANE.rho * CRANE.A * CRANE.L * run.bridge_acceleration
    np.testing.assert_allclose(run.bridge_drive_force, carried - expected, rtol=0, atol=1e-8)


def test_bad_input_names_the_key():
    with pytest.raises(ScenarioError, match="girder.lateral_second_moment = 0.0001 m\\^4"):
        cranedyn.load_scenario(_with({**SPATIAL, "girder": {"lateral_second_moment": 1e-4}}))
    with pytest.raises(ScenarioError, match="girder.lateral_second_moment: missing"):
        cranedyn.load_scenario(_with({**SPATIAL, "simulation": {"swing": "spherical",
                                                                "lateral_modes": 2}}))  # fmt: skip
    with pytest.raises(ScenarioError, match="girder.lateral_section_modulus = 0.001 m\\^3"):
        cranedyn.load_scenario(_with({**SPATIAL, "girder": {"lateral_section_modulus": 1e-3}}))
    with pytest.raises(ScenarioError, match="girder.lateral_section_modulus"):
        bad = {"lateral_second_moment": 1e-4, "lateral_section_modulus": -1.0}
        cranedyn.load_scenario(_with({**LATERAL, "girder": bad}))
    with pytest.raises(ScenarioError, match="simulation.lateral_modes = 2 is not allowed"):
        cranedyn.load_scenario(
            _with({"girder": {"lateral_second_moment": 1e-4}, "simulation": {"lateral_modes": 2}})
        )
    for changes in (
        {"girder": {"lateral_second_moment": -1.0}},
        {"simulation": {"lateral_modes": -1}},
    ):
        with pytest.raises(ScenarioError) as info:
            cranedyn.load_scenario(_with({**LATERAL, **changes}))
        assert "\n" not in str(info.value)


def test_lateral_outputs_survive_the_netcdf_file(tmp_path):
    """The lateral histories and the summary key are written and read back, decimated too."""
    changes = {**LATERAL, "simulation": {**LATERAL["simulation"], "duration": 1.5,
                                         "output_every": 7}}  # fmt: skip
    run = cranedyn.simulate(_with(changes))
    back = cranedyn.open_result(run.to_netcdf(tmp_path / "lateral.nc"))
    for name in ("lateral_midspan_deflection", "lateral_wheel_force", "bridge_drive_force",
                 "lateral_midspan_moment"):  # fmt: skip
        np.testing.assert_array_equal(back[name], run[name])
    # every step counts, not only the kept rows
    for key, name in [("max_lateral_midspan_deflection_m", "lateral_midspan_deflection"),
                      ("max_lateral_midspan_moment_Nm", "lateral_midspan_moment")]:  # fmt: skip
        kept = np.max(np.abs(run[name]))
        assert back.summary()[key] == run.summary()[key] >= kept
    header = run.to_csv(tmp_path / "lateral.csv").read_text().splitlines()[0]
    assert "lateral_wheel_force_N" in header and "lateral_midspan_deflection_m" in header


def test_simulate_many_mixes_rigid_and_lateral_cases():
    """Cases with and without lateral modes (two numbers of them) in one batch each run as
    alone: the kernel batches only cases of one number of lateral modes."""
    short = {"duration": 1.0}
    cases = [
        _with({**SPATIAL, "simulation": {**SPATIAL["simulation"], **short}}),
        _with({**LATERAL, "simulation": {**LATERAL["simulation"], **short}}),
        _with({**LATERAL, "simulation": {**LATERAL["simulation"], **short, "lateral_modes": 3}}),
    ]
    batch = cranedyn.simulate_many(cases)
    for case, got in zip(cases, batch, strict=True):
        alone = cranedyn.simulate(case)
        np.testing.assert_array_equal(
            got.lateral_midspan_deflection, alone.lateral_midspan_deflection
        )
        assert got.summary() == alone.summary()


def test_a_trolley_off_the_span_loads_no_lateral_mode():
    """A ``uniform`` trolley move leaves the 12 m span at 2.5 s, before the bridge starts at
    3 s (θy = 0 until then: nothing pushes the girder sideways while the trolley is on it):
    from then on only the girder's own inertia −ρA Ÿ loads it, which has no even
    component (∫ψ₂ dx = 0), so the second lateral mode stays exactly 0 on both integrators,
    while the trolley's horizontal force (T sin θy − m_c Ÿ, not zeroed off the span) is
    kilonewtons; H applied there through sin(2πx/L), x > L, would move the mode."""
    data = _with(
        {
            **LATERAL,
            "motion": {"profile": "uniform", "start": 10.0, "max_speed": 0.8, "distance": 20.0},
            "bridge": {**SPATIAL["bridge"], "start_time": 3.0},
            "payload": {"initial_angle_y": 0.0, "initial_rate_y": 0.0},  # θy = 0 until 3 s
            "simulation": {**LATERAL["simulation"], "duration": 3.6, "dt": 2e-3},
        }
    )
    for integrator in ("kernel", "reference"):
        data["simulation"]["integrator"] = integrator
        model, drive, u0, v0, settings, _ = prepare(cranedyn.load_scenario(data))
        traj = INTEGRATORS[integrator](model, drive, u0, v0, settings)
        assert np.all(traj.u[:, model.N + 3] == 0.0), integrator  # r₂
        assert np.max(np.abs(traj.u[drive.t > 3.0, model.N + 2])) > 1e-4  # r₁ does move
    run = cranedyn.simulate(data)
    assert np.max(np.abs(run.lateral_wheel_force[run.time > 3.0])) > 1e3
