"""Hoisting, lift-off, release and drive acceleration against independent answers.

- lift-off on a rigid girder: F_max = m g + v_h √(k m) (docs/factors.md, the classical result);
- lift-off on a flexible girder with slack rope: a separately written Newton's-law model
  integrated by solve_ivp with its own events (tests/lifting_equations.py);
- sudden release on a rigid girder: F_min = m g − 2 Δm g, and the free flight of a slack rope;
- step acceleration of a pendulum on a rigid support: φ5 closed forms;
- event location: φ2 independent of where the grid falls.

"Rigid girder" is a girder 1e6 times stiffer than the rope: it changes the rope frequency by
k / (2 k_girder) = 5e-7 relative, which the tolerances below cover.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import cranedyn
from cranedyn.analysis import factors as std

G = 9.81


def crane(**changes) -> cranedyn.Scenario:
    """A 20 m crane (trolley 5 t, load 10 t on a 10 m rope of k = 1e7 N/m) standing at
    midspan; ``rigid=True`` (default) makes the girder 1e6 times stiffer than the rope."""
    rigid = changes.pop("rigid", True)
    # k_girder = 48 E I / L³: I = 8e3 m⁴ gives 1.0e13 N/m, 1.0e6 times the rope's 1e7 N/m
    data = {
        "girder": {"length": 20.0, "youngs_modulus": 2.1e11, "density": 7850.0, "area": 0.02,
                   "second_moment": 8.0e3 if rigid else 0.005},
        "trolley": {"mass": 5000.0},
        "payload": {"mass": 10000.0, "cable_length": 10.0, "rope_stiffness": 1.0e7},
        "motion": {"profile": "none", "start": 10.0},
        "simulation": {"model": "elastic_pendulum", "modes": 1 if rigid else 3, "dt": 1e-4,
                       "gravity": G, "duration": 0.3},
    }  # fmt: skip
    scenario = cranedyn.load_scenario(data)
    return scenario.replace(changes) if changes else scenario


def lift_off(speed=0.2, **changes):
    """Grounded load, hoist at ``speed`` after a 0.02 s acceleration, 0.3 s of run."""
    return crane(**{
        "payload.initial": "grounded", "hoist.profile": "constant", "hoist.speed": speed,
        "hoist.accel_time": 0.02, "hoist.distance": 1.0, "simulation.duration": 0.3, **changes,
    })  # fmt: skip


def test_classical_lift_off_on_a_rigid_girder():
    m, k, v = 10000.0, 1.0e7, 0.2
    summary = cranedyn.simulate(lift_off(v)).summary()
    # The rope pulls at k times the reel-in, v t_a / 2 during the acceleration, then v t:
    # F = m g when the reel-in is m g / k.
    expected_time = 0.02 + (m * G / k - v * 0.02 / 2) / v
    assert summary["lift_off_time_s"] == pytest.approx(expected_time, rel=2e-6)
    expected = std.lift_off_peak_force(m, G, k, v)  # m g + v √(k m)
    # dt = 1e-4 s: the sampled peak is low by ~(ω dt)²/8 ≈ 1e-6 of the swing part, and the
    # girder's compliance lowers it by ~5e-7: 1e-5 covers both
    assert summary["phi2_first_peak"] * m * G == pytest.approx(expected, rel=1e-5)
    assert summary["phi2_simulated"] * m * G == pytest.approx(expected, rel=1e-5)


def test_lift_off_peak_grows_with_the_square_root_of_the_stiffness():
    m, v = 10000.0, 0.2
    for k in (2.5e6, 4.0e7):
        run = cranedyn.simulate(lift_off(v, **{"payload.rope_stiffness": k,
                                               "simulation.duration": 0.6}))  # fmt: skip
        assert run.summary()["phi2_first_peak"] == pytest.approx(
            1 + v * math.sqrt(k / m) / G, rel=1e-5
        )


@pytest.mark.parametrize(
    ("second_moment", "duration", "events"),
    # I = 0.005 m⁴: girder (6.3e6 N/m) and rope (8e6 N/m) alike; I = 0.001 m⁴: the girder
    # (1.3e6 N/m) is the softer spring: the load's first peak comes after one period of the
    # rope alone (0.22 s), and the girder, pulled down when the slack is taken up at 0.1 s,
    # springs back and slackens the rope once before the lift-off
    [(0.005, 0.8, ["taut", "lift_off"]), (0.001, 1.2, ["taut", "slack", "taut", "lift_off"])],
)
def test_flexible_girder_with_slack_rope_against_solve_ivp(second_moment, duration, events):
    from lifting_equations import VerticalCrane

    scenario = lift_off(0.2, rigid=False, **{
        "girder.second_moment": second_moment,
        "payload.rope_stiffness": None, "payload.rope_EA": 2.0e7, "payload.rope_falls": 4,
        "payload.slack": 0.01, "hoist.accel_time": 0.1, "simulation.duration": duration,
    })  # fmt: skip
    run = cranedyn.simulate(scenario)
    girder = scenario.girder
    reference = VerticalCrane(
        span=girder.length, EI=girder.youngs_modulus * girder.second_moment,
        rho_A=girder.density * girder.area, modes=3, x0=10.0, m_c=5000.0, m_p=10000.0, g=G,
        l0=10.0, speed=0.2, accel_time=0.1, EA=2.0e7, falls=4, slack=0.01,
    )  # fmt: skip
    # max_step 0.5 ms: the reference's own rows then sample its first peak to ~1e-5
    t, _, force, lift = reference.solve(duration, max_step=5e-4)
    # Newmark is second order: at dt = 1e-4 s and the girder's third mode (~470 rad/s) the
    # phase error is ~(ω dt)²/12 per radian, the rope force differs by a few 1e-5 of its scale
    summary = run.summary()
    assert summary["lift_off_time_s"] == pytest.approx(lift, rel=1e-6)
    simulated = np.interp(t, run.time, run["rope_tension"])
    assert np.abs(simulated - force).max() <= 2e-4 * force.max()
    assert summary["phi2_simulated"] == pytest.approx(force.max() / (1e4 * G), rel=1e-4)
    # The first peak: the largest force within one bounce of the load after lift-off, the
    # bounce period 2π √(m_p (l / (n EA) + Σ 2 L³ sin²(iπ x/L) / (EI (iπ)⁴))) with the rope
    # at its lift-off length in series with the girder's 3-mode static flexibility at x.
    i = np.arange(1, 4)
    shapes = np.sin(i * np.pi * 10.0 / girder.length) ** 2
    girder_flexibility = np.sum(2 * girder.length**3 * shapes / (reference.EI * (i * np.pi) ** 4))
    flexibility = reference.length(lift)[0] / (4 * 2.0e7) + girder_flexibility
    bounce = 2 * np.pi * np.sqrt(1e4 * flexibility)
    first = (t >= lift) & (t <= lift + bounce)
    assert summary["phi2_first_peak"] == pytest.approx(force[first].max() / (1e4 * G), rel=1e-4)
    assert [name for _, name in run.stats["events"]][: len(events)] == events
    # the slack (0.01 m) is reeled in by v t² / (2 t_a) at t = √(2 t_a 0.01 / v) = 0.1 s
    assert run.stats["events"][0][0] == pytest.approx(0.1, rel=1e-9)


def test_the_report_of_a_lift_off_sets_the_closed_form_and_the_standard_beside_the_run():
    from cranedyn.analysis.factor_report import factor_report

    run = cranedyn.simulate(lift_off(0.2, rigid=False, **{"simulation.duration": 0.6}))
    m, k, girder = 10000.0, 1.0e7, run.scenario.girder
    # rope in series with the 3-mode girder under the trolley at midspan (x = 10 m):
    # Σ 2 L³ sin²(iπ/2) / (EI (iπ)⁴), the modal series of L³ / 48 EI
    i = np.arange(1, 4)
    ei = girder.youngs_modulus * girder.second_moment
    flexibility = np.sum(
        2 * girder.length**3 * np.sin(i * np.pi / 2) ** 2 / (ei * (i * np.pi) ** 4)
    )
    series = 1 / (1 / k + flexibility)
    report = factor_report(run, drive_class="HD2")["phi2"]
    assert report["classical_rigid_support"] == pytest.approx(
        1 + 0.2 * math.sqrt(series / m) / G, rel=1e-12
    )
    # HD2: the creep speed, here the hook's 0.2 m/s at lift-off (after the 0.02 s ramp);
    # HC2 (β2 0.34, φ2,min 1.10): 1.10 + 0.34 × 0.2 = 1.168
    assert report["hoisting_speed_used_m_s"] == pytest.approx(0.2, rel=1e-12)
    rows = {r["hoisting_class"]: r["phi2"] for r in report["standard"]}
    assert rows["HC2"] == pytest.approx(1.168, abs=1e-12)
    # CMAA 70: HLF = 0.005 × 0.2 m/s in ft/min (39.37) = 0.19685, within [0.15, 0.5]
    assert report["cmaa_hoist_load_factor"] == pytest.approx(1.19685, rel=1e-5)
    # one class, named in any case, as on the command line
    (row,) = factor_report(run, "hc2", "hd2")["phi2"]["standard"]
    assert row["hoisting_class"] == "HC2" and row["phi2"] == pytest.approx(1.168, abs=1e-12)


def test_a_lift_off_after_the_hoist_stopped_has_the_closed_form_of_zero_speed():
    from cranedyn.analysis.factor_report import factor_report

    # The hoist stops after reeling in 90 % of the stretch m g / k_s that lifts the load
    # (k_s: rope 1e7 N/m in series with 48 EI / L³ = 6.3e6 N/m); the girder, still springing
    # down, pulls the rest, and the load leaves the floor while the hook stands still:
    # F_max = m g + 0 · √(k m), φ2 = 1 by the closed form (the simulated φ2 above it is the
    # girder's own swing).
    series = 1 / (1 / 1.0e7 + 20.0**3 / (48 * 2.1e11 * 0.005))
    run = cranedyn.simulate(lift_off(0.2, rigid=False, **{
        "hoist.distance": 0.9 * 10000.0 * G / series, "simulation.duration": 0.8,
    }))  # fmt: skip
    report = factor_report(run)["phi2"]
    assert report["lift_off_time_s"] > 0.02 + 0.9 * 10000.0 * G / series / 0.2  # hoist stopped
    assert report["hoisting_speed_at_lift_off_m_s"] == 0.0
    assert report["classical_rigid_support"] == pytest.approx(1.0, abs=1e-12)


def test_the_report_of_a_release_sets_the_standard_beside_the_run():
    from cranedyn.analysis.factor_report import factor_report

    run = cranedyn.simulate(crane(**{
        "payload.release_mass": 3000.0, "payload.release_time": 0.05, "simulation.duration": 0.4,
    }))  # fmt: skip
    phi3 = factor_report(run)["phi3"]
    # φ3 = 1 − (Δm/m)(1 + β3) with Δm/m = 0.3: slow (β3 = 0.5) 0.55, rapid (β3 = 1) 0.4; the
    # instant release of a spring gives 1 − 2 × 0.3 = 0.4
    assert phi3["standard"] == pytest.approx({"slow (grab)": 0.55, "rapid (magnet)": 0.4})
    assert phi3["closed_form_instant_release"] == pytest.approx(0.4, abs=1e-12)
    assert phi3["simulated"] == pytest.approx(0.4, rel=1e-5)


def test_sudden_release_on_a_rigid_girder():
    m, dm = 10000.0, 3000.0
    run = cranedyn.simulate(crane(**{
        "payload.release_mass": dm, "payload.release_time": 0.05, "simulation.duration": 0.4,
    }))  # fmt: skip
    summary = run.summary()
    expected = std.release_min_force(m, dm, G)  # m g − 2 Δm g
    # the sampled minimum is high by ~(ω dt)²/8 ≈ 2e-6 of the swing Δm g; rigid girder 5e-7
    assert summary["min_rope_force_N"] == pytest.approx(expected, rel=1e-5)
    assert summary["phi3_simulated"] == pytest.approx(std.phi3_standard(dm, m, 1.0), rel=1e-5)


def test_release_of_most_of_the_load_slackens_the_rope_for_the_free_flight():
    m, dm, k = 10000.0, 7000.0, 1.0e7
    run = cranedyn.simulate(crane(**{
        "payload.release_mass": dm, "payload.release_time": 0.05, "simulation.duration": 0.4,
    }))  # fmt: skip
    assert run.summary()["phi3_simulated"] == 0.0
    assert run.summary()["min_rope_force_N"] == pytest.approx(0.0, abs=1e-9)
    (t_slack, first), (t_taut, second) = run.stats["events"][:2]
    assert (first, second) == ("slack", "taut")
    # The rest m' = m − Δm swings about its new rest with amplitude A = Δm g / k and goes
    # slack at cos(ω' t) = −m'/Δm with the speed v0 = A ω' √(1 − (m'/Δm)²); it then flies
    # freely (the hook is still) and comes back after 2 v0 / g.
    rest = m - dm
    omega = math.sqrt(k / rest)
    amplitude = dm * G / k
    assert t_slack - 0.05 == pytest.approx(math.acos(-rest / dm) / omega, rel=1e-5)
    v0 = amplitude * omega * math.sqrt(1 - (rest / dm) ** 2)
    # events are located to ~1e-12 dt; Newmark's period error (ω dt)²/12 ≈ 3e-6 before it
    assert t_taut - t_slack == pytest.approx(2 * v0 / G, rel=1e-5)


def pendulum_move(accel_time, cruise_time, profile="constant", a=0.05):
    """The trolley (5 t) with a 10 t pendulum on a 5 m rope on the rigid girder: one move
    with acceleration a (m/s²) for ``accel_time``, cruise, deceleration."""
    speed = a * accel_time if profile == "constant" else a * accel_time / 2
    return crane(**{
        "simulation.model": "pendulum", "payload.rope_stiffness": None,
        "payload.cable_length": 5.0, "motion.profile": profile, "motion.start": 2.0,
        "motion.max_speed": speed, "motion.accel_time": accel_time,
        "motion.distance": speed * (accel_time + cruise_time), "simulation.dt": 2e-3,
        "simulation.duration": None,
    })  # fmt: skip


PERIOD = 2 * math.pi * math.sqrt(5.0 / G)
#: small-angle closed forms: the swing reaches 4 a / g = 0.02 rad; sin θ ≈ θ and T ≈ m_p g
#: hold to ~θ² = 4e-4 relative, so 2e-3 covers them
SMALL_ANGLE = 2e-3


def test_phi5_through_the_acceleration_and_over_a_whole_move_of_whole_periods():
    scenario = pendulum_move(2 * PERIOD, PERIOD)
    run = cranedyn.simulate(scenario)
    expected = std.phi5_step_acceleration(5000.0, 10000.0)  # (m_c + 2 m_p) / (m_c + m_p)
    accelerating = run.time <= 2 * PERIOD
    through = np.abs(run["drive_force"][accelerating]).max() / (15000.0 * 0.05)
    assert through == pytest.approx(expected, rel=SMALL_ANGLE)
    assert run.summary()["phi5_simulated"] == pytest.approx(expected, rel=SMALL_ANGLE)


def test_phi5_when_the_swing_left_by_the_acceleration_adds_in_the_deceleration():
    # half a period of acceleration leaves the full swing 2a/g; a whole period of cruise
    # brings it back to the same phase, and the deceleration adds to it
    run = cranedyn.simulate(pendulum_move(PERIOD / 2, PERIOD))
    expected = std.phi5_step_move_worst(5000.0, 10000.0)  # (m_c + 4 m_p) / (m_c + m_p)
    assert run.summary()["phi5_simulated"] == pytest.approx(expected, rel=SMALL_ANGLE)


def test_phi5_of_a_long_ramp_tends_to_one():
    # A triangle ramp of accel_time t_a has the jerk J = 2 a_max / t_a; each jerk step leaves a
    # swing whose inertia adds m_p J / ω to the drive force, so φ5 − 1 falls like 1 / t_a.
    # With t_a / 2 a whole number of periods plus a quarter the swing's phase at the peak
    # acceleration is the same for every t_a, and (φ5 − 1) t_a is a constant.
    step = std.phi5_step_acceleration(5000.0, 10000.0)
    excess = {
        n: cranedyn.simulate(pendulum_move(n * PERIOD, PERIOD, "ramp", a=0.01)).summary()[
            "phi5_simulated"
        ]
        - 1
        for n in (2.5, 8.5)
    }
    assert step - 1 > excess[2.5] > excess[8.5] > 0
    assert excess[8.5] * 8.5 == pytest.approx(excess[2.5] * 2.5, rel=0.02)


def test_event_location_makes_phi2_independent_of_the_grid():
    scenario = cranedyn.load_scenario(
        __import__("scenario_keys").EXAMPLES / "lift_off.toml"
    ).replace({"simulation.duration": 1.2, "simulation.dt": 5e-4})
    coarse = cranedyn.simulate(scenario).summary()
    fine = cranedyn.simulate(scenario.replace({"simulation.dt": 2.5e-4})).summary()
    assert fine["phi2_first_peak"] == pytest.approx(coarse["phi2_first_peak"], rel=1e-4)
    assert fine["phi2_simulated"] == pytest.approx(coarse["phi2_simulated"], rel=1e-4)
    # the lift-off time itself carries Newmark's O(dt²) error of the rise before it
    assert fine["lift_off_time_s"] == pytest.approx(coarse["lift_off_time_s"], rel=1e-4)


def test_a_tolerance_bounds_the_error_of_phi2():
    """simulation.tolerance controls φ2 of a lift-off too (solve/accuracy.CONTROLLED): the
    chosen run's first peak is within the tolerance of a run at a step 40 times finer, and
    a φ2 that changes between the runs raises the estimate even when nothing else does."""
    from cranedyn.solve.accuracy import estimated_error

    data = cranedyn.load_scenario(__import__("scenario_keys").EXAMPLES / "lift_off.toml").to_dict()
    data["simulation"].pop("dt")
    data["simulation"].update(duration=1.2, tolerance=1e-4)
    chosen = cranedyn.simulate(data).summary()
    data["simulation"].update(tolerance=None, dt=chosen["dt_s"] / 40)
    fine = cranedyn.simulate(data).summary()
    # the fine run's own error is 1/1600 of the chosen run's (second order)
    assert chosen["phi2_first_peak"] == pytest.approx(fine["phi2_first_peak"], rel=1e-4)
    # Runs at h, h/2, h/4 that agree on everything but φ2, which changes as C h²
    runs = [{"max_midspan_deflection_m": 0.03, "phi2_first_peak": 1.2 + 1e-3 / 4**i}
            for i in range(3)]  # fmt: skip
    # the module's estimate: SAFETY (3) times the finest difference d_h = 1e-3 (1/4 − 1/16)
    expected = 3.0 * 1e-3 * (1 / 4 - 1 / 16) / runs[-1]["phi2_first_peak"]
    assert estimated_error(runs) == pytest.approx(expected, rel=1e-12)


def midspan_static_deflection(force, span, ei, modes):
    """Static midspan deflection (m) of the simply supported girder under ``force`` (N) at
    midspan, N-mode series: Σ 2 F L³ sin²(iπ/2) / (EI (iπ)⁴) (it converges to F L³ / 48 EI)."""
    i = np.arange(1, modes + 1)
    return float(np.sum(2 * force * span**3 * np.sin(i * np.pi / 2) ** 2 / (ei * (i * np.pi) ** 4)))


@pytest.mark.parametrize("slack", [0.02, 0.0])
def test_a_static_girder_carries_the_trolley_alone_while_the_load_is_grounded(slack):
    scenario = cranedyn.load_scenario(
        __import__("scenario_keys").EXAMPLES / "lift_off.toml"
    ).replace({"simulation.duration": 0.6, "payload.slack": slack})
    g, span = scenario.girder, scenario.girder.length
    ei, modes = g.youngs_modulus * g.second_moment, scenario.simulation.modes
    run = cranedyn.simulate(scenario)
    trolley = midspan_static_deflection(8000.0 * 9.81, span, ei, modes)
    # at rest on the static girder: the modal series of the same N modes, to round-off
    assert run["midspan_deflection"][0] == pytest.approx(trolley, rel=1e-12)
    # with slack the rope carries nothing until it tightens: the girder stays still
    if slack:
        before = run.time < run.stats["events"][0][0]
        np.testing.assert_allclose(run["midspan_deflection"][before], trolley, rtol=1e-12)
    # the same load hanging: trolley and load
    hanging = cranedyn.simulate(scenario.replace({
        "payload.initial": "hanging", "payload.slack": 0.0, "hoist.profile": "none",
        "hoist.speed": None, "hoist.accel_time": None, "hoist.distance": None,
    }))  # fmt: skip
    loaded = midspan_static_deflection(28000.0 * 9.81, span, ei, modes)
    assert hanging["midspan_deflection"][0] == pytest.approx(loaded, rel=1e-12)
