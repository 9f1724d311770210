"""Anti-sway motion design: residual-swing closed forms, ZV/ZVD shapers, the design report."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import cranedyn
from cranedyn.analysis import (
    phase_swing_amplitude,
    residual_swing_closed_form,
    residual_swing_of_motion,
    swing_zero_times,
)
from cranedyn.analysis.motion_design import design_options, residual_swing_map, sensitivity_curve
from cranedyn.cli import main
from cranedyn.motion import (
    ShapedMotion,
    SymmetricMove,
    shaper_gain,
    shaper_impulses,
    trolley_motion,
)

G, L_CABLE = 9.81, 8.0
OMEGA = math.sqrt(G / L_CABLE)
PERIOD = 2 * math.pi / OMEGA


def linear_swing_after(motion, t_end, omega=OMEGA, g=G):
    """Amplitude √(θ² + (θ̇/ω)²) at ``t_end`` of the linear pendulum on a rigid support,
    l θ̈ + g θ = −a(t), from rest: solve_ivp, restarted at every breakpoint of a(t)."""
    length = g / omega**2
    edges = np.union1d(motion.breakpoints[motion.breakpoints < t_end], [0.0, t_end])
    y = np.zeros(2)
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        mid = (lo + hi) / 2

        def rhs(t, state, mid=mid):
            a = motion.evaluate(np.array([t]), side=1 if t <= mid else -1).a[0]
            return [state[1], -(g * state[0] + a) / length]

        y = solve_ivp(rhs, (lo, hi), y, method="DOP853", rtol=1e-10, atol=1e-13).y[:, -1]
    return math.hypot(y[0], y[1] / omega)


@pytest.mark.parametrize("profile", ["constant", "ramp", "sine"])
@pytest.mark.parametrize("periods", [0.37, 1.0, 1.5, 2.6])
def test_phase_closed_forms_against_ode(profile, periods):
    v_max, t_a = 0.5, periods * PERIOD
    move = SymmetricMove(profile, 0.0, v_max, t_a, v_max * t_a)  # no cruise: accel + decel
    # Only the acceleration phase: the swing when it ends (the cruise swing).
    measured = linear_swing_after(move, t_a)
    assert phase_swing_amplitude(profile, v_max, t_a, OMEGA, G) == pytest.approx(
        measured, rel=1e-7, abs=1e-12
    )


def test_constant_profile_closed_form_is_the_known_one():
    # (2 a / g)|sin(ω τ / 2)| for a constant acceleration a held for τ (docs/model.md; e.g.
    # Singhose, Command shaping for flexible systems, 2009): zero at whole periods.
    t_a = np.linspace(0.1, 4 * PERIOD, 50)
    a = 0.4 / t_a
    np.testing.assert_allclose(
        phase_swing_amplitude("constant", 0.4, t_a, OMEGA, G),
        2 * a / G * np.abs(np.sin(OMEGA * t_a / 2)),
        rtol=1e-14,
    )


@pytest.mark.parametrize("profile", ["constant", "ramp", "sine"])
def test_whole_moves_and_their_zeros(profile):
    v_max, distance = 0.5, 14.0
    for t_a in (0.6 * PERIOD, 1.3 * PERIOD):
        move = SymmetricMove(profile, 0.0, v_max, t_a, distance)
        expected = linear_swing_after(move, move.stop_time + 1.0)
        assert residual_swing_closed_form(profile, v_max, t_a, distance, OMEGA, G) == pytest.approx(
            expected, rel=1e-7
        )
        assert residual_swing_of_motion(move, OMEGA, G) == pytest.approx(expected, rel=1e-9)
    # No residual swing when the acceleration time is at a zero of the phase spectrum:
    # constant k T, sine (k + 1/2) T, ramp 2 k T.
    for t_a in swing_zero_times(profile, OMEGA, count=2):
        amp = residual_swing_closed_form(profile, v_max, t_a, max(distance, v_max * t_a), OMEGA, G)
        assert amp < 1e-14


def test_table_motion_residual_against_ode():
    # A time table: the acceleration is a piecewise-linear spline with kinks at every row.
    path = Path(cranedyn.__file__).parent / "examples" / "table_move.toml"
    scenario = cranedyn.load_scenario(path)
    motion = trolley_motion(scenario)
    g = scenario.simulation.gravity
    omega = math.sqrt(g / scenario.payload.cable_length)
    expected = linear_swing_after(motion, motion.stop_time + 1.0, omega, g)
    assert residual_swing_of_motion(motion, omega, g) == pytest.approx(expected, rel=1e-6)
    # Shaped for a wrong frequency, the residual is |H(ω)| times the unshaped one (the
    # spectrum of a convolution is the product of the spectra).
    shaped = trolley_motion(
        scenario.replace({"motion.shaper": "zvd", "motion.shaper_frequency": 0.8 * omega})
    )
    assert residual_swing_of_motion(shaped, omega, g) == pytest.approx(
        float(shaper_gain("zvd", omega, 0.8 * omega)) * expected, rel=1e-6
    )


def test_map_minima_are_the_theoretical_zeros(qd300):
    data = residual_swing_map(qd300)
    for profile in ("constant", "ramp", "sine"):
        minima, zeros = data[profile]["minima"], data[profile]["zeros"]
        assert len(zeros) >= 2
        np.testing.assert_allclose(minima[: len(zeros)], zeros, rtol=1e-6)


def test_shaper_gains_are_the_known_sensitivity_curves():
    # Singer & Seering (1990): for an undamped mode a ZV shaper leaves |cos(π ω / 2ω_n)| of
    # the residual vibration and a ZVD shaper cos²(π ω / 2ω_n).
    omega_n = 1.3
    omega = np.linspace(0.3, 2.5, 101) * omega_n
    np.testing.assert_allclose(
        shaper_gain("zv", omega, omega_n), np.abs(np.cos(np.pi * omega / (2 * omega_n))), atol=1e-14
    )
    np.testing.assert_allclose(
        shaper_gain("zvd", omega, omega_n), np.cos(np.pi * omega / (2 * omega_n)) ** 2, atol=1e-14
    )
    np.testing.assert_allclose(shaper_gain("none", omega, omega_n), 1.0)
    # Damped design: the impulses cancel a damped mode, Σ A_j e^{ζω_n t_j} e^{iω_d t_j} = 0.
    for kind in ("zv", "zvd"):
        zeta = 0.1
        amps, times = shaper_impulses(kind, omega_n, zeta)
        assert amps.sum() == pytest.approx(1.0)
        omega_d = omega_n * math.sqrt(1 - zeta**2)
        vib = np.sum(amps * np.exp(zeta * omega_n * times) * np.exp(1j * omega_d * times))
        assert abs(vib) < 1e-14


def test_shaped_motion_kinematics():
    base = SymmetricMove("ramp", 3.0, 0.5, 2.0, 6.0)
    amps, times = shaper_impulses("zvd", OMEGA)
    shaped = ShapedMotion(base, amps, times)
    t = np.linspace(0.0, shaped.stop_time + 2.0, 5001)
    k = shaped.evaluate(t)
    assert k.x[0] == pytest.approx(3.0) and k.x[-1] == pytest.approx(9.0)
    assert k.v[-1] == 0.0 and k.a[-1] == 0.0 and k.v[0] == 0.0
    np.testing.assert_allclose(np.gradient(k.x, t), k.v, atol=2e-4)  # consistent kinematics
    assert shaped.stop_time == pytest.approx(base.stop_time + times[-1])
    expected = np.unique(np.add.outer(times, base.breakpoints))
    np.testing.assert_allclose(shaped.breakpoints, expected)
    assert k.x.min() >= 3.0 - 1e-12 and k.x.max() <= 9.0 + 1e-12  # never leaves the base range


def _crane(qd300, **changes):
    """The representative crane on a short move, coarse and fast (kernel, 2 modes)."""
    base = {
        "payload.cable_length": L_CABLE, "simulation.gravity": G, "simulation.modes": 2,
        "simulation.dt": 0.01, "motion.distance": 6.0, "motion.max_speed": 0.5,
        "motion.accel_time": 3.0, "simulation.integrator": "kernel",
    }  # fmt: skip
    base.update(changes)
    return qd300.replace(base)


def _residual(scenario):
    # the run ends at the stop: the amplitude comes from the state there
    return cranedyn.simulate(scenario).summary()["residual_swing_amplitude_rad"]


@pytest.mark.parametrize("profile", ["constant", "ramp", "sine"])
def test_shaped_moves_leave_little_swing_in_the_nonlinear_simulation(qd300, profile):
    unshaped = _residual(_crane(qd300, **{"motion.profile": profile}))
    assert unshaped > 5e-3  # a real swing to cancel (small angles: about 0.01 rad)
    for shaper in ("zv", "zvd"):
        shaped = _residual(_crane(qd300, **{"motion.profile": profile, "motion.shaper": shaper}))
        # Stated tolerance: below 0.1 % of the unshaped swing (measured: 0.002-0.007 %). What
        # remains comes from the pendulum's nonlinearity and the flexible girder.
        assert shaped < 1e-3 * unshaped, (shaper, shaped, unshaped)


def test_robustness_to_cable_length_error_follows_the_known_curves(qd300):
    design = {"motion.shaper_frequency": OMEGA}  # designed for l = 8 m
    rows = []
    for ratio in (0.9, 1.1):
        real = {"payload.cable_length": L_CABLE * ratio}
        unshaped = _residual(_crane(qd300, **real))
        omega = math.sqrt(G / (L_CABLE * ratio))
        for shaper, law in (("zv", abs(math.cos(math.pi * omega / (2 * OMEGA)))),
                            ("zvd", math.cos(math.pi * omega / (2 * OMEGA)) ** 2)):  # fmt: skip
            shaped = _residual(_crane(qd300, **real, **design, **{"motion.shaper": shaper}))
            rows.append((ratio, shaper, shaped / unshaped, law))
    for ratio, shaper, measured, law in rows:
        # Measured within 0.6 % of the closed-form sensitivity (e.g. ZV at 0.9 l: 0.0849).
        assert measured == pytest.approx(law, rel=0.01, abs=1e-4), (ratio, shaper)
    # ±10 % of cable length: ZV leaves ~7-8 %, ZVD below 1 % (its flat-bottomed curve).
    zv = [m for _, s, m, _ in rows if s == "zv"]
    zvd = [m for _, s, m, _ in rows if s == "zvd"]
    assert min(zv) > 0.05 and max(zvd) < 0.01
    # The reported curve has the same shape: |H_zvd| = |H_zv|², minimum 0 at the design length.
    curve = sensitivity_curve(_crane(qd300, **{"motion.shaper": "zv"}))
    np.testing.assert_allclose(curve["zvd"]["fraction"], curve["zv"]["fraction"] ** 2, atol=1e-14)
    at_design = np.argmin(np.abs(curve["length_ratio"] - 1.0))
    assert curve["zv"]["fraction"][at_design] < 1e-12


def test_shaped_move_keeps_second_order(qd300):
    # The shifted breakpoints are on the grid, so Newmark stays second order across the jumps
    # of a shaped constant-acceleration move (slope of the error against dt). One girder mode
    # keeps the girder's own time-step error out of the measurement.
    scenario = _crane(
        qd300, **{"motion.shaper": "zv", "simulation.duration": 5.0, "simulation.modes": 1}
    )
    fine = cranedyn.simulate(scenario.replace({"simulation.dt": 0.000625})).swing_angle[-1]
    steps = [0.04, 0.02, 0.01]
    errors = [
        abs(cranedyn.simulate(scenario.replace({"simulation.dt": dt})).swing_angle[-1] - fine)
        for dt in steps
    ]
    slope = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert 1.9 < slope < 2.1


def test_design_report_matches_theory_and_simulation(qd300, tmp_path, capsys):
    scenario = _crane(qd300)
    options = design_options(scenario, simulate=True)
    assert {(o.profile, o.shaper) for o in options} == {
        (p, s) for p in ("constant", "ramp", "sine") for s in ("none", "zv", "zvd")
    }
    for o in options:
        # Small angles on a stiff girder: simulation and linear theory agree to 1e-4 rad.
        assert o.residual_swing_simulated_rad == pytest.approx(
            o.residual_swing_theory_rad, abs=1e-4
        )
        if o.shaper == "none":
            peak = {"constant": 1.0, "ramp": 2.0, "sine": math.pi / 2}[o.profile] * 0.5 / 3.0
            assert o.peak_acceleration_m_s2 == pytest.approx(peak)
            assert o.move_time_s == pytest.approx(6.0 / 0.5 + 3.0)
        else:
            delay = {"zv": 0.5, "zvd": 1.0}[o.shaper] * PERIOD
            assert o.move_time_s == pytest.approx(6.0 / 0.5 + 3.0 + delay)
    path = tmp_path / "s.toml"
    path.write_text(scenario.to_toml())
    main(["design-motion", str(path), "--no-simulate", "--json", "--plot", str(tmp_path / "f")])
    data = json.loads(capsys.readouterr().out)
    assert len(data["options"]) == 9
    assert all(o["residual_swing_simulated_rad"] is None for o in data["options"])
    for name in ("residual_swing_map.png", "shaper_sensitivity.png"):
        assert (tmp_path / "f" / name).stat().st_size > 1000
    main(["design-motion", str(path), "--no-simulate"])
    assert "zero residual swing" in capsys.readouterr().out


def test_design_motion_refuses_a_move_that_never_stops(qd300, tmp_path, capsys):
    path = tmp_path / "u.toml"
    path.write_text(
        qd300.replace({"motion.profile": "uniform", "motion.accel_time": None}).to_toml()
    )
    with pytest.raises(SystemExit) as exc:
        main(["design-motion", str(path)])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "uniform" in err[0]


def test_shaper_scenario_errors(qd300):
    with pytest.raises(cranedyn.ScenarioError, match="motion.shaper"):
        qd300.replace({"motion.shaper": "zvx"})
    with pytest.raises(cranedyn.ScenarioError, match="uniform"):
        qd300.replace({"motion.profile": "uniform", "motion.shaper": "zv"})
