r"""The spherical swing on an elastic rope (``simulation.model = "elastic_pendulum"`` with
``simulation.swing = "spherical"``) against independent answers.

- solve_ivp on the separately written 3-D Lagrange equations of tests/spatial_reference.py
  (``elastic=True``): flexible girder in both planes, trolley, bridge and hoist moving;
- the compiled kernel against the reference integrator, events (slack, taut, lift-off) and a
  release included;
- planar input (no bridge, θy = 0) against the planar elastic rope, lift-off and slack included;
- on a rigid support without damping: the vertical angular momentum and the energy;
- lift-off on a rigid girder: F_max = m g + v √(k m);
- small motions on a rigid support: the load bounces at √(k/m) after a release, and the two
  swings are two planar pendulums of length l + m g / k.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import spatial_cranes
import spatial_reference as ref
from spatial_cranes import BASE, BRIDGE_DRIVE, CABLE, LATERAL, TROLLEY_DRIVE, merged

import cranedyn
from cranedyn.analysis import factors as std
from cranedyn.solve.kernel import integrate as kernel_integrate
from cranedyn.solve.simulate import prepare

G = 9.81
# the 12 m crane of tests/spatial_cranes.py (that of test_lateral_girder.py), damped, on an
# elastic rope: k = EA / l = 1e7 N/m at l = 6 m, the load bouncing at √(k/m_p) = 35 rad/s,
# about the girder's first vertical frequency (35.4 rad/s): strongly coupled
CRANE = dataclasses.replace(
    spatial_cranes.CRANE, g=G, zeta=0.02, zeta_z=0.02, EA=6.0e7, c_rope=2.0e3
)
THETA0, RATE0 = (0.05, -0.04), (0.0, 0.02)

# both drives, the lateral girder modes and a hoist
FLEXIBLE = merged(BASE, LATERAL, {
    "girder": {"damping_ratio": CRANE.zeta},
    "payload": {"rope_EA": CRANE.EA, "rope_damping": CRANE.c_rope, "initial_angle": THETA0[0],
                "initial_angle_y": THETA0[1], "initial_rate_y": RATE0[1]},
    "hoist": {"profile": "constant", "speed": 0.2, "accel_time": 0.5, "distance": 1.0,
              "start_time": 1.0},
    "simulation": {"model": "elastic_pendulum", "gravity": G},
})  # fmt: skip
_with = merged


def _release_stretch(k, angle, angle_y, rate_y):
    """The stretch (m) in radial balance at the release, k s = m_p (g cosθx cosθy + (l + s)
    θ̇y²), for θ̇x = 0."""
    return (
        CRANE.m_p
        * (G * np.cos(angle) * np.cos(angle_y) + CABLE * rate_y**2)
        / (k - CRANE.m_p * rate_y**2)
    )


@pytest.fixture(scope="module")
def solve_ivp_answer():
    t = np.linspace(0.0, 6.0, 301)
    trolley, bridge = TROLLEY_DRIVE, BRIDGE_DRIVE
    rope = ref.delayed(ref.trapezoid(CABLE, 0.2, 0.5, -1.0), 1.0)  # the rope shortens by 1 m
    breaks = ref.breakpoints(trolley, bridge, rope)
    stretch0 = _release_stretch(CRANE.EA / CABLE, THETA0[0], *THETA0[1:], RATE0[1])
    return ref.solve(
        CRANE, 2, 2, trolley, bridge, rope, t, breakpoints=breaks, theta0=THETA0, rate0=RATE0,
        elastic=True, stretch0=stretch0,
    )  # fmt: skip


#: output -> the reference's history of it
OUTPUTS = {
    "midspan_deflection": "midspan_deflection",
    "trolley_deflection": "trolley_deflection",
    "swing_angle": "theta_x",
    "swing_rate": "theta_x_rate",
    "swing_angle_y": "theta_y",
    "swing_rate_y": "theta_y_rate",
    "wheel_load": "wheel_load",
    "rope_tension": "rope_tension",
    "drive_force": "drive_force",
    "lateral_midspan_deflection": "lateral_midspan_deflection",
    "lateral_wheel_force": "lateral_wheel_force",
}


def test_against_solve_ivp_flexible_girder_both_axes_and_the_hoist(solve_ivp_answer):
    """Flexible girder (2 vertical, 2 lateral modes, ζ = 0.02), the load on a damped elastic
    rope bouncing near the girder's first frequency, trolley and bridge accelerating, the hoist
    reeling in 1 m, the swing in both planes; against DOP853 (rtol 1e-10) on the sympy
    equations of tests/spatial_reference.py.

    cranedyn's error is Newmark's, O(dt²): every output's largest difference falls about 4x
    per halving of dt (asserted: 3.4-4.6x from dt = 1 to 0.5 ms), and at 0.5 ms is below twice
    the error measured there (the bounds below)."""
    sol = solve_ivp_answer
    t = sol.t
    # the drive force m_c a jumps with a at the trolley's breakpoints, where the two take
    # different one-sided limits: it is compared away from them
    far = ref.away_from(t, TROLLEY_DRIVE.breakpoints, 1e-3)
    errors = {}
    for dt in (1e-3, 5e-4):
        run = cranedyn.simulate(_with(FLEXIBLE, {"simulation": {"dt": dt}}))
        errors[dt] = {}
        for name, attr in OUTPUTS.items():
            diff = np.abs(np.interp(t, run.time, run[name]) - getattr(sol, attr))
            errors[dt][name] = np.max(diff[far] if name == "drive_force" else diff)
    assert np.ptp(sol.stretch) > 2e-3  # the load bounces on the rope
    assert np.max(np.abs(sol.lateral_midspan_deflection)) > 1e-3  # the girder bends sideways
    assert np.max(np.abs(sol.theta_y)) > 0.03
    # twice the differences measured at dt = 0.5 ms (scales: midspan 0.1 m, rope force
    # 8e4 N, lateral midspan 5e-3 m, lateral wheel force 2e3 N)
    bounds = {
        "midspan_deflection": 4.6e-5,
        "trolley_deflection": 2.9e-5,
        "swing_angle": 5.3e-7,
        "swing_rate": 2.8e-5,
        "swing_angle_y": 6.6e-7,
        "swing_rate_y": 1.1e-5,
        "wheel_load": 370.0,
        "rope_tension": 410.0,
        "drive_force": 29.0,
        "lateral_midspan_deflection": 4.6e-6,
        "lateral_wheel_force": 8.3,
    }
    for name in OUTPUTS:
        assert 3.4 < errors[1e-3][name] / errors[5e-4][name] < 4.6, name
        assert errors[5e-4][name] < bounds[name], name


#: a grounded load on 1 cm of slack rope lifted off while the trolley and the bridge move, then
#: 5 of its 8 t released: the rope goes slack and taut again in the air
EVENTS = {
    "payload": {"initial": "grounded", "slack": 0.01, "initial_angle": 0.0,
                "initial_angle_y": 0.0, "initial_rate_y": 0.0, "release_mass": 5000.0,
                "release_time": 1.5},
    "hoist": {"speed": 0.2, "accel_time": 0.1, "distance": 1.0, "start_time": 0.0},
    "simulation": {"duration": 2.5},
}  # fmt: skip


def _both(data: dict) -> tuple[cranedyn.Result, cranedyn.Result]:
    runs = [
        cranedyn.simulate(_with(data, {"simulation": {"integrator": name}}))
        for name in ("reference", "kernel")
    ]
    return runs[0], runs[1]


@pytest.mark.parametrize("case", ["hanging", "events"])
def test_kernel_equals_reference(case):
    """Every history, the events and the summary: to 1e-10 of their scale (round-off over
    2000-2500 steps and the event location's bisection, measured 1.4e-14)."""
    data = FLEXIBLE if case == "hanging" else _with(FLEXIBLE, EVENTS)
    if case == "hanging":
        data = _with(data, {"simulation": {"duration": 2.0}, "girder": {"damping_ratio": 0.03},
                            "payload": {"release_mass": 2000.0, "release_time": 1.2}})  # fmt: skip
    a, b = _both(data)
    assert set(a.histories) == set(b.histories)
    for name, values in a.histories.items():
        scale = np.max(np.abs(values)) + 1e-300
        assert np.max(np.abs(b[name] - values)) <= 1e-10 * scale, name
    names = [name for _, name in a.stats["events"]]
    assert names == [name for _, name in b.stats["events"]]
    if case == "events":
        assert names[:2] == ["taut", "lift_off"] and "slack" in names[2:]
        assert np.max(np.abs(a.swing_angle_y)) > 1e-3  # the bridge swings it after lift-off
    for (ta, _), (tb, _) in zip(a.stats["events"], b.stats["events"], strict=True):
        assert tb == pytest.approx(ta, rel=1e-10)
    sa, sb = a.summary(), b.summary()
    for key, value in sa.items():
        if isinstance(value, float):
            assert sb[key] == pytest.approx(value, rel=1e-10, abs=1e-12), key
        else:
            assert sb[key] == value, key


@pytest.mark.parametrize("integrator", ["kernel", "reference"])
def test_planar_input_is_the_planar_elastic_rope(integrator):
    """No bridge and θy = 0: the spherical block's rows (s, θx) are the planar block's and the
    θy row holds identically, so lift-off, slack, taut and the release agree with the planar
    elastic rope to round-off: 1e-12 of each history's scale (measured 1.2e-14 kernel,
    2.6e-14 reference)."""
    simulation = {"swing": "planar", "lateral_modes": 0, "integrator": integrator}
    planar = _with(FLEXIBLE, {**EVENTS, "bridge": None})
    planar["simulation"].update(simulation)
    for section, key in (("payload", "initial_angle_y"), ("payload", "initial_rate_y"),
                         ("girder", "lateral_second_moment")):  # fmt: skip
        planar[section].pop(key)
    a = cranedyn.simulate(planar)
    b = cranedyn.simulate(_with(planar, {"simulation": {"swing": "spherical"}}))
    for name, values in a.histories.items():
        scale = np.max(np.abs(values)) + 1e-300
        assert np.max(np.abs(b[name] - values)) <= 1e-12 * scale, name
    assert np.all(b.swing_angle_y == 0.0)
    assert [n for _, n in a.stats["events"]] == [n for _, n in b.stats["events"]]
    for (ta, _), (tb, _) in zip(a.stats["events"], b.stats["events"], strict=True):
        assert tb == pytest.approx(ta, rel=1e-12)
    sa, sb = a.summary(), b.summary()
    for key in ("phi2_simulated", "phi2_first_peak", "lift_off_time_s", "phi3_simulated",
                "min_rope_force_N", "max_rope_tension_N", "max_midspan_deflection_m",
                "max_abs_swing_angle_rad", "phi5_simulated"):  # fmt: skip
        assert sb[key] == pytest.approx(sa[key], rel=1e-12, abs=1e-15), key
    assert sb["phi3_simulated"] == 0.0  # the rope went slack after the release
    assert sb["max_abs_swing_angle_y_rad"] == 0.0


#: the trolley on the girder's support (every mode shape 0 there): the payload hangs from a
#: rigid point on an undamped elastic rope (k = 1e6 N/m, static stretch m g / k = 7.8 cm)
RIGID_SUPPORT = {
    "girder": FLEXIBLE["girder"] | {"lateral_second_moment": None},
    "trolley": {"mass": CRANE.m_c},
    "payload": {"mass": CRANE.m_p, "cable_length": CABLE, "rope_stiffness": 1.0e6},
    "motion": {"profile": "table", "times": [0.0, 1.0], "positions": [0.0, 0.0]},
    "simulation": {"model": "elastic_pendulum", "swing": "spherical", "modes": 2, "dt": 2e-3,
                   "duration": 6.0, "gravity": G},
}  # fmt: skip
RIGID_SUPPORT["girder"].pop("lateral_second_moment")


def _trajectory(data: dict):
    """Stretch, angles and their rates of a kernel run, each shape (n,)."""
    model, drive, u0, v0, settings, _ = prepare(cranedyn.load_scenario(data))
    traj = kernel_integrate(model, drive, u0, v0, settings)
    n = model.N
    return (traj.u[:, n], traj.u[:, n + 1], traj.u[:, n + 2],
            traj.vel[:, n], traj.vel[:, n + 1], traj.vel[:, n + 2])  # fmt: skip


def _momentum_and_energy(k, s, tx, ty, sd, dx, dy):
    rho = CABLE + s
    sx, cx, sy, cy = np.sin(tx), np.cos(tx), np.sin(ty), np.cos(ty)
    pos = rho * np.stack([sx * cy, sy, -cx * cy])
    vel = sd * pos / rho + rho * np.stack(
        [cx * cy * dx - sx * sy * dy, cy * dy, sx * cy * dx + cx * sy * dy]
    )
    lz = CRANE.m_p * (pos[0] * vel[1] - pos[1] * vel[0])
    energy = CRANE.m_p / 2 * np.sum(vel**2, axis=0) + CRANE.m_p * G * pos[2] + k * s**2 / 2
    return lz, energy


def test_free_swing_on_a_rigid_support_keeps_its_momentum_and_energy():
    """Gravity and the rope act through the support's vertical line, so L_z = m_p (x ẏ − y ẋ)
    is conserved, and without damping the energy ½ m_p |v|² + m_p g z + ½ k s² too: Newmark's
    average acceleration keeps both to O(dt²), asserted as a drift falling 3.5-4.5x from
    dt = 2 to 1 ms, and below 1e-6 of the scales (|L_z|, m_p (l θ̇)²) at 1 ms."""
    k = 1.0e6
    payload = {"initial_angle": 0.4, "initial_rate": 0.1, "initial_angle_y": -0.2,
               "initial_rate_y": 0.5}  # fmt: skip
    drift = {}
    for dt in (2e-3, 1e-3):
        state = _trajectory(_with(RIGID_SUPPORT, {"payload": payload, "simulation": {"dt": dt}}))
        lz, energy = _momentum_and_energy(k, *state)
        assert np.ptp(state[0]) > 5e-3  # the load bounces as it swings
        drift[dt] = (np.ptp(lz) / np.max(np.abs(lz)), np.ptp(energy) / (CRANE.m_p * 3.0**2))
    for j in range(2):
        assert 3.5 < drift[2e-3][j] / drift[1e-3][j] < 4.5
        assert drift[1e-3][j] < 1e-6


def test_classical_lift_off_in_a_spherical_run():
    """A grounded load lifted at constant hook speed v by a rope of stiffness k from a girder
    1e6 times stiffer (tests/validation/test_lifting.py): F_max = m g + v √(k m), to 1e-5 (the
    sampled peak is low by (ω dt)²/8 ≈ 1e-6 of the swing part, the girder's compliance 5e-7)."""
    m, k, v = 10000.0, 1.0e7, 0.2
    data = {
        "girder": {"length": 20.0, "youngs_modulus": 2.1e11, "density": 7850.0, "area": 0.02,
                   "second_moment": 8.0e3},
        "trolley": {"mass": 5000.0},
        "payload": {"mass": m, "cable_length": 10.0, "rope_stiffness": k, "initial": "grounded"},
        "motion": {"profile": "none", "start": 10.0},
        "hoist": {"profile": "constant", "speed": v, "accel_time": 0.02, "distance": 1.0},
        "simulation": {"model": "elastic_pendulum", "swing": "spherical", "modes": 1,
                       "dt": 1e-4, "gravity": G, "duration": 0.3},
    }  # fmt: skip
    summary = cranedyn.simulate(data).summary()
    # the girder's compliance (k / k_girder = 1e-6) delays lift-off by m g / (k_girder v),
    # 8.2e-7 of the time (measured 8.1e-7); the bound is 2.5 times that
    assert summary["lift_off_time_s"] == pytest.approx(0.02 + (m * G / k - v * 0.01) / v, rel=2e-6)
    expected = std.lift_off_peak_force(m, G, k, v)
    assert summary["phi2_first_peak"] * m * G == pytest.approx(expected, rel=1e-5)
    assert summary["phi2_simulated"] * m * G == pytest.approx(expected, rel=1e-5)
    assert summary["max_abs_swing_angle_y_rad"] == 0.0


def test_small_swings_are_two_planar_pendulums_of_the_stretched_length():
    """θx0 = 5 mrad, θ̇y0 = ω θy_a: to first order θx = θx0 cos ωt and θy = θy_a sin ωt with
    ω² = g / (l + m g / k), the rope's static stretch included (it moves ω by 0.65 % here).
    Bound 2e-3 of θx0 over 5 periods (both planes): the spherical pendulum's precession
    (3/8) θx0 θy_a ω t = 1.5e-4 rad of phase and Newmark's (ω dt)²/12 ω t ~ 1e-5."""
    k = 1.0e6
    omega = np.sqrt(G / (CABLE + CRANE.m_p * G / k))
    ax, ay = 5e-3, 2.5e-3
    duration = 5 * 2 * np.pi / omega
    run = cranedyn.simulate(_with(RIGID_SUPPORT, {
        "payload": {"initial_angle": ax, "initial_rate_y": omega * ay},
        "simulation": {"duration": duration, "dt": 1e-3},
    }))  # fmt: skip
    t = run.time
    assert np.max(np.abs(run.swing_angle - ax * np.cos(omega * t))) < 2e-3 * ax
    assert np.max(np.abs(run.swing_angle_y - ay * np.sin(omega * t))) < 2e-3 * ax


def test_a_release_bounces_the_load_at_the_rope_frequency():
    """Releasing Δm of m at rest on a rigid support: the rope force is
    (m − Δm) g + Δm g cos(ω (t − t_r)) with ω = √(k / (m − Δm)), while the load swings in both
    planes at small amplitude (its O(θ²) share of the force, 1e-7 m g, is far below the bound).
    Bound 1.2e-4 Δm g: twice Newmark's phase error (ω dt)²/12 per radian at ω = 14.1 rad/s
    and dt = 0.5 ms over the 13.4 rad after the release (5.6e-5 rad)."""
    k, dm, t_r = 1.0e6, 3000.0, 0.05
    omega = np.sqrt(k / (CRANE.m_p - dm))
    run = cranedyn.simulate(_with(RIGID_SUPPORT, {
        "payload": {"release_mass": dm, "release_time": t_r, "initial_angle": 1e-3,
                    "initial_rate_y": 1e-3},
        "simulation": {"duration": 1.0, "dt": 5e-4},
    }))  # fmt: skip
    after = run.time > t_r
    t = run.time[after]
    expected = (CRANE.m_p - dm) * G + dm * G * np.cos(omega * (t - t_r))
    assert np.max(np.abs(run.rope_tension[after] - expected)) < 1.2e-4 * dm * G
    assert run.summary()["phi3_simulated"] == pytest.approx(
        (CRANE.m_p - 2 * dm) / CRANE.m_p, rel=1e-4
    )


def test_bad_input_names_the_key():
    grounded = {
        "payload": {
            "initial": "grounded",
            "initial_angle": 0.0,
            "initial_rate_y": 0.0,
            "initial_angle_y": 0.1,
        }
    }
    with pytest.raises(cranedyn.ScenarioError, match="payload.initial_angle_y = 0.1 is not") as e:
        cranedyn.load_scenario(_with(FLEXIBLE, grounded))
    assert "\n" not in str(e.value) and "(unit: rad)" in str(e.value)
    mass = _with(FLEXIBLE, {"simulation": {"model": "mass", "lateral_modes": 0}, "hoist": None})
    with pytest.raises(cranedyn.ScenarioError, match="allowed models: pendulum, elastic_pendulum"):
        cranedyn.load_scenario(mass)
