"""Hoisting with the spherical swing: the rigid rope's length l(t) varies while the payload
swings in two planes (``simulation.swing = "spherical"`` with ``[hoist]``, and a release).

Independent answers: the planar hoisting model for planar input; the 3-D Lagrange equations
of tests/spatial_reference.py (with l(t)) integrated by ``solve_ivp``, with hoisting, both
axes accelerating and a girder bending in both planes, and Newmark's second order in the
difference; the compiled kernel against the reference integrator; two exact laws of a
central force, the vertical angular momentum and the energy balance with the hoist's work
(to the integrator's order); and the adiabatic law θ ∝ l^(−3/4) (Landau & Lifshitz,
Mechanics, §49) in both planes. The symbolic derivation of the block's equations with l(t) is
in test_spatial_symbolic.py.
"""

from __future__ import annotations

import dataclasses
import functools

import numpy as np
import pytest
import spatial_cranes
import spatial_reference as ref
from hoist_work import hoist_work
from spatial_cranes import BRIDGE_DRIVE, CABLE, CRANE, LATERAL, TROLLEY_DRIVE, merged

import cranedyn
from cranedyn.model.drive import D_DL, D_LD
from cranedyn.solve.simulate import INTEGRATORS, prepare

# The 12 m crane of tests/spatial_cranes.py (that of test_spatial_moves.py and
# test_lateral_girder.py), hoisting: raise 2 m (6 m -> 4 m of rope) at 0.5 m/s, from 0.3 s to
# 5.3 s. SPATIAL: the bridge's travel, the spherical swing and the lateral girder modes.
HOIST = {"profile": "constant", "speed": 0.5, "accel_time": 1.0, "distance": 2.0,
         "start_time": 0.3}  # fmt: skip
BASE = merged(spatial_cranes.BASE, {"hoist": HOIST})
SPATIAL = LATERAL
#: a grab drops a quarter of the load at 3.2 s, while hoisting
RELEASE = {"release_mass": 2000.0, "release_time": 3.2}
_with = functools.partial(merged, BASE)


@pytest.mark.parametrize("integrator", ["reference", "kernel"])
def test_planar_input_reproduces_planar_hoisting(integrator):
    """No bridge, θy = 0: the spherical block's θx row, load and tension are the planar
    pendulum's with cos θy = 1 (the hoist's 2 l̇ θ̇ and −l̈ included) and its θy row holds
    identically, so a hoisting move with a release agrees with the planar run to round-off
    (1e-12 of each output's scale), the summary's hoisting and release keys too."""
    sim = {"integrator": integrator, "duration": 4.0, "dt": 2e-3}
    planar = cranedyn.simulate(_with({"simulation": sim, "payload": RELEASE}))
    spherical = cranedyn.simulate(
        _with({"simulation": {**sim, "swing": "spherical"}, "payload": RELEASE})
    )
    assert np.ptp(planar["rope_length"]) > 1.0  # the hoist moves
    for name in planar.histories:
        scale = np.max(np.abs(planar[name])) + 1e-300
        assert np.max(np.abs(spherical[name] - planar[name])) <= 1e-12 * scale, name
    assert np.max(np.abs(spherical["swing_angle_y"])) == 0.0
    a, b = planar.summary(), spherical.summary()
    assert a["phi3_simulated"] is not None and a["phi2_simulated"] is None
    for key in ("phi2_simulated", "phi2_first_peak", "phi3_simulated", "phi5_simulated",
                "min_rope_force_N", "max_drive_force_N", "max_wheel_load_N"):  # fmt: skip
        if a[key] is None:
            assert b[key] is None, key
        else:
            assert b[key] == pytest.approx(a[key], rel=1e-12), key


def test_kernel_equals_reference_hoisting_with_both_axes_and_a_release():
    """Hoisting, a release, both axes accelerating, vertical and lateral modes and the static
    start: every history and the summary agree to 1e-10 of their scale (round-off over 1500
    steps)."""
    short = {"duration": 3.6, "dt": 2.4e-3, "initial_girder": "static"}
    changes = (SPATIAL, {"payload": RELEASE}, {"simulation": short})
    runs = {
        name: cranedyn.simulate(_with(*changes, {"simulation": {"integrator": name}}))
        for name in ("reference", "kernel")
    }
    a, b = runs["reference"], runs["kernel"]
    assert set(a.histories) == set(b.histories)
    assert np.ptp(a["rope_length"]) > 1.0 and np.max(np.abs(a["swing_angle_y"])) > 0.03
    for name, values in a.histories.items():
        scale = np.max(np.abs(values)) + 1e-300
        assert np.max(np.abs(b[name] - values)) <= 1e-10 * scale, name
    sa, sb = a.summary(), b.summary()
    for key in ("phi3_simulated", "min_rope_force_N", "max_abs_swing_angle_y_rad",
                "max_lateral_midspan_deflection_m", "phi5_bridge_simulated",
                "max_wheel_load_N", "max_drive_force_N"):  # fmt: skip
        assert sb[key] == pytest.approx(sa[key], rel=1e-10), key


def test_against_solve_ivp_hoisting_with_both_axes_on_a_girder_bending_both_ways():
    """The rope shortens from 6 m to 4 m while the trolley and the bridge accelerate and the
    payload swings in both planes, on a damped girder (ζ = 0.02) with two vertical and two
    lateral modes, against the sympy-Lagrange equations of tests/spatial_reference.py with
    l(t) integrated by DOP853 (rtol 1e-10).

    cranedyn's error is Newmark's, O(dt²): measured at dt = 1, 0.5 and 0.25 ms, every output's
    largest difference falls 4.0x per halving (midspan 3.4e-5, 8.4e-6, 2.1e-6 m of 0.105 m;
    θy 2.2e-6, 5.6e-7, 1.4e-7 rad; rope tension 158, 40, 9.9 N of 1.4e5 N; lateral wheel
    force 6.4, 1.6, 0.40 N of 8.9e3 N). The bounds are twice the error at 0.5 ms, and the
    ratio between 1 and 0.5 ms must be 4 ± 0.4. The forces jump with l̈, a and Ÿ at the
    drives' breakpoints, so they are compared away from those.
    """
    t = np.linspace(0.0, 6.0, 301)
    trolley, bridge = TROLLEY_DRIVE, BRIDGE_DRIVE
    rope = ref.delayed(ref.trapezoid(CABLE, 0.5, 1.0, -2.0), 0.3)
    breaks = ref.breakpoints(trolley, bridge, rope)
    damped = dataclasses.replace(CRANE, zeta=0.02, zeta_z=0.02)
    sol = ref.solve(
        damped, 2, 2, trolley, bridge, rope, t, breakpoints=breaks,
        theta0=(0.05, -0.04), rate0=(0.0, 0.02),
    )  # fmt: skip
    far = ref.away_from(t, breaks, 1e-3)
    expected = [
        ("midspan_deflection", sol.midspan_deflection, 1.7e-5),
        ("trolley_deflection", sol.trolley_deflection, 1.3e-5),
        ("swing_angle", sol.theta_x, 5.3e-7),
        ("swing_rate", sol.theta_x_rate, 5.4e-6),
        ("swing_angle_y", sol.theta_y, 1.1e-6),
        ("swing_rate_y", sol.theta_y_rate, 1.5e-5),
        ("wheel_load", sol.wheel_load, 99.0),
        ("rope_tension", sol.rope_tension, 79.0),
        ("lateral_midspan_deflection", sol.lateral_midspan_deflection, 5.4e-6),
        ("lateral_wheel_force", sol.lateral_wheel_force, 3.2),
        ("drive_force", sol.drive_force, 6.3),
    ]
    girder = {**SPATIAL["girder"], "damping_ratio": 0.02}
    errors = {}
    for dt in (1e-3, 5e-4):
        run = cranedyn.simulate(_with(SPATIAL, {"girder": girder, "simulation": {"dt": dt}}))
        np.testing.assert_allclose(run["rope_length"], [rope(x)[0] for x in run.time], atol=1e-12)
        for name, want, _ in expected:
            got = np.interp(t, run.time, run[name])
            errors.setdefault(name, []).append(np.max(np.abs(got - want)[far]))
    assert np.max(np.abs(sol.theta_y)) > 0.07 and np.max(np.abs(sol.midspan_deflection)) > 0.1
    assert np.max(np.abs(sol.lateral_midspan_deflection)) > 0.015
    for name, _, bound in expected:
        coarse, fine = errors[name]
        assert fine < bound, name
        assert coarse / fine == pytest.approx(4.0, abs=0.4), name


def _free_hoisting(dt: float) -> cranedyn.Scenario:
    """A 10 t payload swinging in both planes at up to 0.66 rad under a 5 t trolley that
    stands still on a flexible 20 m girder (3 modes, undamped), raised 4 m (12 m -> 8 m of
    rope) at 0.5 m/s from 0.5 s; no bridge, no lateral modes: the support moves only
    vertically."""
    return cranedyn.load_scenario(
        {
            "girder": {"length": 20.0, "youngs_modulus": 2.1e11, "density": 7850.0,
                       "area": 0.02, "second_moment": 0.005},
            "trolley": {"mass": 5000.0},
            "payload": {"mass": 10000.0, "cable_length": 12.0, "initial_angle": 0.3,
                        "initial_rate": 0.1, "initial_angle_y": -0.1, "initial_rate_y": 0.5},
            "motion": {"profile": "none", "start": 8.0},
            "hoist": {"profile": "constant", "speed": 0.5, "accel_time": 1.0, "distance": 4.0,
                      "start_time": 0.5},
            "simulation": {"swing": "spherical", "modes": 3, "dt": dt, "duration": 10.0},
        }
    )  # fmt: skip


def _momentum_and_energy(dt: float):
    """``(L_z, E − E₀ − W, W)`` over the run of :func:`_free_hoisting` at step ``dt``: the
    payload's angular momentum about the trolley's vertical (kg m²/s), the change of the
    crane's energy less the hoist's work (J), and the work (J), each shape (n + 1,)."""
    scenario = _free_hoisting(dt)
    model, drive, u0, v0, settings, _ = prepare(scenario)
    traj = INTEGRATORS["kernel"](model, drive, u0, v0, settings)
    N, g = model.N, model.g
    phi, _, _ = model.girder.shapes(8.0)
    q, qd = traj.u[:, :N], traj.vel[:, :N]
    tx, ty, dx, dy = traj.u[:, N], traj.u[:, N + 1], traj.vel[:, N], traj.vel[:, N + 1]
    rows = np.concatenate([drive.start[:1], drive.end])
    l, ld = model.block.l + rows[:, D_DL], rows[:, D_LD]
    sx, cx, sy, cy = np.sin(tx), np.cos(tx), np.sin(ty), np.cos(ty)
    # the payload relative to the trolley, l (sx cy, sy, −cx cy), and its velocity
    px, py = l * sx * cy, l * sy
    vx = ld * sx * cy + l * (cx * cy * dx - sx * sy * dy)
    vy = ld * sy + l * cy * dy
    lz = model.m_p * (px * vy - py * vx)
    w, w_rate = q @ phi, qd @ phi
    vz = -w_rate - ld * cx * cy + l * (sx * cy * dx + cx * sy * dy)
    energy = (
        0.5 * model.m_b * np.sum(qd**2 + (model.omega * q) ** 2, axis=1)
        + 0.5 * model.m_c * w_rate**2
        - model.m_c * g * w
        + 0.5 * model.m_p * (vx**2 + vy**2 + vz**2)
        + model.m_p * g * (-w - l * cx * cy)
    )

    work = hoist_work(model, drive, traj)  # ∫ −T l̇ dt
    assert np.max(np.abs(ty)) > 0.6 and l[-1] == pytest.approx(8.0)
    return lz, energy - energy[0] - work, work


def test_vertical_angular_momentum_and_energy_with_the_hoist_work():
    """The rope's pull and gravity act through the trolley's vertical line, which moves only
    vertically: the payload's angular momentum about it stays constant however the rope's
    length changes (a central force), and the crane's energy changes by the hoist's work
    ∫ −T l̇ dt alone. Newmark conserves neither exactly; both errors are second order,
    measured 2.0, 0.50, 0.13 kg m²/s of L_z = 2.3e5 and 2.05, 0.51, 0.13 J of W = 4.4e5 J
    at dt = 4, 2, 1 ms: here each ratio between 2 and 1 ms must be 4 ± 0.4."""
    lz_coarse, balance_coarse, work = _momentum_and_energy(2e-3)
    lz_fine, balance_fine, _ = _momentum_and_energy(1e-3)
    assert np.max(np.abs(lz_coarse)) > 2e5
    assert np.ptp(lz_coarse) < 1e-5 * np.max(np.abs(lz_coarse))
    assert np.ptp(lz_coarse) / np.ptp(lz_fine) == pytest.approx(4.0, abs=0.4)
    # the swinging payload pulls harder than its weight (centripetal force): W > m g Δl
    assert work[-1] > 10000 * 9.81 * 4.0
    coarse, fine = np.abs(balance_coarse).max(), np.abs(balance_fine).max()
    assert coarse < 1e-5 * work[-1]
    assert coarse / fine == pytest.approx(4.0, abs=0.4)


def test_slow_hoisting_swing_amplitude_follows_l_to_the_minus_three_quarters_in_both_planes():
    """A payload released at rest from (θx, θy) = (0.05, 0.03) swings in one vertical plane
    (its angular momentum about the vertical is 0 and stays so), diagonal to the axes, on a
    rigid girder; the rope is raised slowly from 20 m to 10 m. The action J = E/ω is an
    adiabatic invariant, so the amplitude in each plane grows as l^(−3/4): by 2^(3/4) = 1.682.
    l̇ T / l <= 0.005 x 6.3 / 10 = 0.3 % per period, and the planes' angles are the swing
    angle's projections to O(θ²) ~ 3e-3: the law holds to 1 %."""
    run = cranedyn.simulate(
        {
            "girder": {"length": 20.0, "youngs_modulus": 2.1e11, "density": 7850.0,
                       "area": 0.02, "second_moment": 8.0e3},
            "trolley": {"mass": 5000.0},
            "payload": {"mass": 10000.0, "cable_length": 20.0, "initial_angle": 0.05,
                        "initial_angle_y": 0.03},
            "motion": {"profile": "none", "start": 10.0},
            "hoist": {"profile": "constant", "speed": 0.005, "accel_time": 1.0,
                      "distance": 10.0, "start_time": 30.0},
            "simulation": {"swing": "spherical", "modes": 1, "dt": 0.01, "duration": 2080.0},
        }
    )  # fmt: skip
    t, length = run.time, run["rope_length"]
    assert length[-1] == pytest.approx(10.0)
    for name in ("swing_angle", "swing_angle_y"):
        theta = run[name]
        before = np.abs(theta[t < 30.0]).max()
        after = np.abs(theta[t > 2035.0]).max()  # the hoist stops at 2031 s; 7 periods
        assert after / before == pytest.approx((10.0 / 20.0) ** -0.75, rel=0.01), name


@pytest.mark.parametrize("axis", ["motion", "bridge"])
def test_residual_swing_in_either_plane_uses_the_rope_length_at_the_stop(axis):
    """A 3 m move of one axis (the trolley's or the bridge's) with a 2 s acceleration to
    0.4 m/s, on a rigid girder, while the hoist raises 4 m (10 m -> 6 m) at 0.5 m/s; the
    hoist stops at 9 s, the axis at 9.5 s. The other plane's angle stays 0, so the swing is
    planar and, after the stop, free: its amplitude is the largest |θ| of the 20 s (four
    periods) that follow. The summary's residual amplitude, from the state at the stop, must
    use the 6 m there, not l(0) = 10 m (which would give 0.091 rad instead of 0.077)."""
    move = {"profile": "constant", "max_speed": 0.4, "accel_time": 2.0, "distance": 3.0}
    data = {
        "girder": {"length": 20.0, "youngs_modulus": 2.1e11, "density": 7850.0, "area": 0.02,
                   "second_moment": 8.0e3},
        "trolley": {"mass": 5000.0},
        "payload": {"mass": 10000.0, "cable_length": 10.0},
        "motion": {"profile": "none", "start": 10.0},
        "hoist": {"profile": "constant", "speed": 0.5, "accel_time": 1.0, "distance": 4.0},
        "simulation": {"swing": "spherical", "modes": 1, "dt": 2e-3, "duration": 30.0},
    }  # fmt: skip
    data[axis] = {**data.get(axis, {}), **move, **({"start": 2.0} if axis == "motion" else {})}
    run = cranedyn.simulate(data)
    summary = run.summary()
    assert summary["trolley_stop_time_s"] == pytest.approx(9.5)
    name, key = {
        "motion": ("swing_angle", "residual_swing_amplitude_rad"),
        "bridge": ("swing_angle_y", "residual_swing_amplitude_y_rad"),
    }[axis]
    other = "swing_angle_y" if axis == "motion" else "swing_angle"
    assert np.max(np.abs(run[other])) == 0.0
    after = np.abs(run[name][run.time >= 9.5]).max()
    assert after > 0.07
    # the sampled maximum is low by at most (ω dt)²/8 ≈ 1e-6 relative, and the 1e-8
    # compliance of the girder is far below it
    assert summary[key] == pytest.approx(after, rel=1e-5)
    assert summary["min_rope_force_N"] == pytest.approx(np.min(run["rope_tension"]), rel=1e-12)
    assert summary["phi2_simulated"] is None and summary["phi3_simulated"] is None


def test_factors_command_on_a_spherical_hoisting_scenario(tmp_path, capsys):
    """``cranedyn factors`` on a diagonal move while hoisting, with a release: φ3 and φ5 from
    the run, φ2 null (no lift-off: the rope is rigid)."""
    import json

    import tomli_w

    from cranedyn.cli import main

    data = _with(SPATIAL, {"payload": RELEASE, "simulation": {"duration": 4.0, "dt": 2e-3}})
    path = tmp_path / "spatial_hoist.toml"
    path.write_text(tomli_w.dumps(data))
    main(["factors", str(path), "--json"])
    report = json.loads(capsys.readouterr().out)
    s = report["summary"]
    assert s["phi2_simulated"] is None and s["phi2_first_peak"] is None
    assert 0.0 < s["phi3_simulated"] < 1.0 and s["phi5_simulated"] > 1.0
    # the rope's least force over the run is at most the least after the release
    assert 0.0 < s["min_rope_force_N"] <= s["phi3_simulated"] * 8000.0 * 9.81
    assert report["phi5"]["simulated"] == s["phi5_simulated"]


def test_the_spatial_hoist_example_leaves_little_swing_in_either_plane():
    """examples/spatial_hoist.toml: the diagonal move hoists 10 m -> 8 m during its cruise and
    both drives are ZVD-shaped over that band of rope lengths. The axes move alike, so the
    residual swing is the same in both planes (to 1e-3: the spherical coupling is O(θ²) at
    θ < 0.01), and it is under 1/20 of the same move's without shapers (measured 1.05e-4
    against 6.11e-3 rad)."""
    from scenario_keys import EXAMPLES

    scenario = cranedyn.load_scenario(EXAMPLES / "spatial_hoist.toml")
    shaped = cranedyn.simulate(scenario)
    assert shaped["rope_length"][-1] == pytest.approx(8.0)
    plain = cranedyn.simulate(scenario.replace({"motion.shaper": "none", "bridge.shaper": "none"}))
    s, u = shaped.summary(), plain.summary()
    assert s["warnings"] == []
    for key in ("residual_swing_amplitude_rad", "residual_swing_amplitude_y_rad"):
        assert s[key] < u[key] / 20, key
    assert s["residual_swing_amplitude_y_rad"] == pytest.approx(
        s["residual_swing_amplitude_rad"], rel=1e-3
    )
