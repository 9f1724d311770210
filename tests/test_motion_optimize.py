"""optimize-motion: the closed forms it screens with, the optimality and feasibility of its
answer, the limits on the shaped motion, the CLI contract and its bad-input messages."""

from __future__ import annotations

import json
import logging
import math
import tomllib

import numpy as np
import pytest

import cranedyn
from cranedyn.analysis import residual_swing_of_motion
from cranedyn.analysis.motion_optimize import (
    Limits,
    Move,
    optimize_family,
    residual_closed_form,
    shaped_peaks,
    shortest_move,
)
from cranedyn.analysis.motion_optimize import _problem as family_problem
from cranedyn.cli import main
from cranedyn.motion import (
    SCurveMove,
    ShapedMotion,
    SymmetricMove,
    free_swing_amplitude,
    shaper_impulses,
)

G = 9.81


def _crane(**changes) -> cranedyn.Scenario:
    """A short move of a stiff crane on a coarse step: each simulation takes milliseconds."""
    data = {
        "title": "test crane",
        "girder": {"length": 20.0, "youngs_modulus": 2.06e11, "density": 7850.0,
                   "area": 0.24, "second_moment": 0.3238},
        "trolley": {"mass": 8e4},
        "payload": {"mass": 3e5, "cable_length": 6.0},
        "motion": {"profile": "constant", "start": 2.0, "max_speed": 0.5, "accel_time": 4.0,
                   "distance": 12.0},
        "simulation": {"model": "pendulum", "modes": 3, "dt": 0.005, "gravity": G},
    }  # fmt: skip
    return (
        cranedyn.load_scenario(data).replace(changes) if changes else cranedyn.load_scenario(data)
    )


# -- the closed forms ------------------------------------------------------------------------


def _stiff(scenario):
    """The girder made 10⁶ times stiffer: a rigid support, as the closed form assumes."""
    return scenario.replace({"girder.youngs_modulus": 2.06e17, "simulation.dt": 0.002})


@pytest.mark.parametrize(("tau", "lead"), [(3.0, 27.0), (4.9, 31.2), (6.0, 30.0)])
def test_trapezoid_residual_closed_form_against_simulation(tau, lead):
    # The closed form for a symmetric trapezoid, small angles, rigid support:
    # θ_res = 4 (a/g) |sin(ωτ/2) sin(ωt_c/2)|, t_c = D / v.
    distance, length = 12.0, 6.0
    v = distance / lead
    a = v / tau
    s = _stiff(_crane(**{"motion.max_speed": v, "motion.accel_time": tau}))
    omega = math.sqrt(G / length)
    expected = 4 * a / G * abs(math.sin(omega * tau / 2) * math.sin(omega * lead / 2))
    r = cranedyn.simulate(s)
    simulated = free_swing_amplitude(r.swing_angle[-1], r.swing_rate[-1], length, G)
    # Nonlinear pendulum vs linear theory: the frequency falls by A²/16 at amplitude A, so
    # over the cruise (A <= 2a/g ~ 0.03, ~35 rad of phase) the phase drifts by <= 2e-3 rad;
    # Newmark at dt = 2 ms: (ω dt)²/12 ~ 5e-7 per radian. 2e-3 relative covers both.
    assert simulated == pytest.approx(expected, rel=2e-3, abs=2e-6)
    assert float(residual_closed_form(tau, 0.0, lead, distance, np.array([omega]), G)[0]) == (
        pytest.approx(expected, rel=1e-12)
    )


def test_trapezoid_residual_vanishes_at_whole_periods():
    length = 6.0
    omega = math.sqrt(G / length)
    period = 2 * math.pi / omega
    for tau, lead in ((period, 23.0), (3.0, 5 * period)):
        v = 12.0 / lead
        s = _stiff(_crane(**{"motion.max_speed": v, "motion.accel_time": tau}))
        r = cranedyn.simulate(s)
        # Zero in linear theory. The nonlinear pendulum's frequency is lower by A²/16 at the
        # cruise amplitude A = (2a/g)|sin(ωτ/2)|, which shifts the phase of the stop by
        # A²/16 · ω t_c and leaves about A times that.
        cruise = 2 * v / tau / G * abs(math.sin(omega * tau / 2))
        bound = cruise * cruise**2 / 16 * omega * lead + 1e-5
        assert free_swing_amplitude(r.swing_angle[-1], r.swing_rate[-1], length, G) < bound
        assert (
            cranedyn.simulate(
                _stiff(_crane(**{"motion.max_speed": v, "motion.accel_time": 0.9 * tau}))
            ).swing_angle.max()
            > 10 * bound
        )


@pytest.mark.parametrize("kind", [None, "zv", "zvd", "ei"])
def test_scurve_and_shaped_closed_form_against_quadrature(kind):
    # The optimiser's product formula against the quadrature of (ω/g)|∫ a e^{iωt} dt| over
    # the actual (shaped) motion, an independent computation.
    omega = np.array([0.8, 1.1, 1.45])
    v, a, j, d = 0.4, 0.1, 0.07, 15.0
    move = SCurveMove(0.0, v, a, j, d)
    t = move.segments
    tau, tj, lead = t.jerk_time + t.hold_time, t.jerk_time, d / t.peak_speed
    shaper = None
    motion = move
    if kind is not None:
        amps, delays = shaper_impulses(kind, 1.0)
        shaper = (amps, delays)
        motion = ShapedMotion(move, amps, delays)
    closed = residual_closed_form(tau, tj, lead, d, omega, G, shaper)
    quad = [residual_swing_of_motion(motion, w, G) for w in omega]
    np.testing.assert_allclose(closed, quad, rtol=1e-9, atol=1e-15)


@pytest.mark.parametrize("kind", ["zv", "zvd", "ei"])
@pytest.mark.parametrize("jerk_time", [0.0, 0.7])
def test_shaped_peaks_against_the_sampled_motion(kind, jerk_time):
    d, tau, lead = 12.0, 2.5, 20.0
    amps, delays = shaper_impulses(kind, 1.3)
    peak_a, peak_j = shaped_peaks(tau, jerk_time, lead, d, amps, delays)
    v = d / lead
    a = v / tau
    if jerk_time > 0:
        base = SCurveMove(0.0, v, a, a / jerk_time, d)
    else:
        base = SymmetricMove("constant", 0.0, v, tau, d)
    motion = ShapedMotion(base, amps, delays)
    t = np.union1d(np.linspace(0, motion.stop_time, 40001), motion.breakpoints)
    acc = np.maximum(*(np.abs(motion.evaluate(t, side=s).a) for s in (-1, 1)))
    assert peak_a[0] == pytest.approx(acc.max(), rel=1e-12)
    if jerk_time == 0:
        assert np.isinf(peak_j[0])
    else:
        k = motion.evaluate(t).a
        wide = np.diff(t) > 1e-6
        jerk = np.abs(np.diff(k)[wide] / np.diff(t)[wide]).max()
        assert peak_j[0] == pytest.approx(jerk, rel=1e-6)


# -- optimality and feasibility --------------------------------------------------------------


def _limits(**kw):
    base = {"max_residual": 0.004, "cable_range": (4.8, 7.2), "max_speed": 0.5,
            "max_accel": 0.125}  # fmt: skip
    return Limits(**(base | kw))


def test_trapezoid_is_optimal_within_one_percent_of_a_dense_closed_form_search():
    scenario = _crane()
    limits = _limits()
    found = optimize_family(scenario, "trapezoid", limits)
    assert found.feasible
    best = found.move_time_s
    # Dense search written here: every trapezoid (τ, t_c) on a 10 ms grid with a move time
    # below 0.99 × the optimiser's, the residual 4(a/g)|sin(ωτ/2) sin(ωt_c/2)| on 301
    # frequencies of the band, a = D/(t_c τ) <= A, v = D/t_c <= V, τ <= t_c.
    d = 12.0
    w = np.linspace(math.sqrt(G / 7.2), math.sqrt(G / 4.8), 301)
    lead = np.arange(d / 0.5, 0.99 * best, 0.01)
    faster = []
    for tc in lead:
        tau = np.arange(0.01, min(tc, 0.99 * best - tc), 0.01)
        tau = tau[d / (tc * tau) <= 0.125]
        if not len(tau):
            continue
        a = d / (tc * tau)
        res = 4 * a[:, None] / G * np.abs(np.sin(np.outer(tau, w) / 2) * np.sin(w * tc / 2))
        ok = res.max(axis=1) <= 0.004
        faster.extend(tc + tau[ok])
    assert faster == [], f"a trapezoid of {min(faster):.4g} s beats {best:.4g} s by > 1 %"
    # ... and the answer itself is feasible by the same dense closed form (to its margin).
    m = found.move
    res = 4 * m.accel / G * np.abs(np.sin(w * m.accel_time / 2) * np.sin(w * m.lead_time / 2))
    assert res.max() <= 0.004 * 1.02


def test_faster_moves_of_the_family_violate_a_limit_in_simulation():
    scenario = _crane()
    found = optimize_family(scenario, "trapezoid", _limits())
    m = found.move
    # 1 % faster at the same shape: both times scaled by 0.99, so v and a grow.
    fast = Move("trapezoid", 0.99 * m.accel_time, 0.0, 0.99 * m.lead_time, m.distance)
    from cranedyn.analysis.motion_optimize import move_scenario, simulate_metrics

    violations = []
    for length in (4.8, 6.0, 7.2, found.worst_cable_length_m):
        r = simulate_metrics(move_scenario(scenario, fast, cable_length=length))
        violations.append(r["residual"] > 0.004 or r["peak_accel"] > 0.125)
    assert any(violations)


def _run_cli(args, capsys):
    main(args)
    return capsys.readouterr().out


@pytest.fixture(scope="module")
def optimised(tmp_path_factory):
    """optimize-motion on the test crane with a jerk limit, run once for several tests."""
    folder = tmp_path_factory.mktemp("opt")
    path = folder / "crane.toml"
    path.write_text(_crane().to_toml())
    best = folder / "best.toml"
    args = ["optimize-motion", str(path), "--max-residual", "0.004", "--cable-range", "4.8",
            "7.2", "--max-accel", "0.125", "--max-jerk", "0.08", "--max-speed", "0.5",
            "--families", "trapezoid,scurve,zv,ei", "--json", "--out", str(best),
            "--plot", str(folder)]  # fmt: skip
    import contextlib
    import io

    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        main(args)
    return json.loads(buffer.getvalue()), best, folder


def test_json_keys_are_the_contract(optimised):
    data, best, folder = optimised
    keys = {"family", "move_time_s", "worst_residual_rad", "peak_accel_m_s2", "peak_jerk_m_s3",
            "max_deflection_ratio"}  # fmt: skip
    assert [f["family"] for f in data["families"]] == ["trapezoid", "scurve", "zv", "ei"]
    for f in data["families"]:
        assert keys <= set(f)
    assert keys | {"scenario"} <= set(data["best"])
    assert data["best"]["scenario"] == str(best)
    feasible = [f for f in data["families"] if f["feasible"]]
    assert data["best"]["move_time_s"] == min(f["move_time_s"] for f in feasible)
    # A trapezoid has acceleration steps: no jerk limit can hold.
    trapezoid = data["families"][0]
    assert not trapezoid["feasible"] and "max_jerk binds" in trapezoid["reason"]
    assert (folder / "pareto_front.png").stat().st_size > 10_000
    front = [p for p in data["pareto_front"] if p["on_front"]]
    assert front
    for p in front:
        # The robust range's ends are where the closed form reaches the limit; the simulation
        # agrees with it to 2e-3 (the trapezoid test above), so 1 % covers it.
        assert p["simulated_residual_rad"] <= 0.004 * 1.01
        lo, hi = p["robust_range_m"]
        assert hi - lo == pytest.approx(p["robustness_m"], rel=1e-12)


def test_the_limits_hold_on_the_actual_shaped_motion(optimised):
    data, _, _ = optimised
    for f in data["families"]:
        if f["feasible"]:
            assert f["worst_residual_rad"] <= 0.004
            assert f["peak_accel_m_s2"] <= 0.125 * (1 + 1e-9)
            assert f["peak_jerk_m_s3"] <= 0.08 * (1 + 1e-9)


def test_best_toml_is_feasible_in_a_fresh_run(optimised, tmp_path, capsys):
    data, best, _ = optimised
    best_data = tomllib.loads(best.read_text())
    worst = data["best"]["worst_cable_length_m"]
    for length in (4.8, 7.2, worst, 6.0):
        best_data["payload"]["cable_length"] = length
        path = tmp_path / f"best_{length:.4f}.toml"
        import tomli_w

        path.write_text(tomli_w.dumps(best_data))
        nc = tmp_path / f"run_{length:.4f}.nc"
        summary = json.loads(_run_cli(["run", str(path), "--json", "-q", "--out", str(nc)], capsys))
        result = cranedyn.open_result(nc)
        residual = summary["residual_swing_amplitude_rad"]
        assert residual <= 0.004
        assert summary["max_abs_trolley_acceleration_m_s2"] <= 0.125 * (1 + 1e-9)
        a, t = np.asarray(result.trolley_acceleration), np.asarray(result.time)
        assert np.abs(np.diff(a) / np.diff(t)).max() <= 0.08 * (1 + 1e-9)
        if length == worst:  # the same numbers as the report
            assert residual == pytest.approx(data["best"]["worst_residual_rad"], rel=1e-9)


def test_text_report(tmp_path, capsys):
    path = tmp_path / "crane.toml"
    path.write_text(_crane().to_toml())
    out = _run_cli(
        ["optimize-motion", str(path), "--max-residual", "0.004", "--families", "trapezoid,zv"],
        capsys,
    )
    assert "family" in out and "trapezoid" in out and "best:" in out


# -- bad input -------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--max-jerk", "0.1"], "--max-jerk = 0.1 needs --max-accel"),
        (["--cable-range", "0", "7"], "--cable-range 0 7 is not allowed: both cable lengths "
         "must be > 0"),
        (["--cable-range", "-2", "7"], "--cable-range -2 7 is not allowed"),
        (["--max-deflection-ratio", "1e-5"], "--max-deflection-ratio = 1e-05 cannot be met by "
         "any move: the load alone, crawling, deflects the girder"),
        (["--families", "trapezoid,scurv"], "'scurv' is not a family; did you mean 'scurve'?"),
        (["--max-residual", "1e-7", "--cable-range", "3", "12", "--families", "trapezoid",
          "--max-speed", "0.5"], "max_residual = 1e-07 rad binds: the least worst residual of a "
         "trapezoid move"),
    ],
)  # fmt: skip
def test_bad_input_messages(extra, message, tmp_path, capsys):
    path = tmp_path / "crane.toml"
    path.write_text(_crane().to_toml())
    args = ["optimize-motion", str(path), "--max-residual", "0.004", *extra]
    with pytest.raises(SystemExit) as exc:
        main(args)
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0], err


def test_minimum_achievable_deflection_is_the_static_one():
    from cranedyn.analysis.motion_optimize import quasi_static_deflection_ratio

    s = _crane()
    # Simply supported beam, central point load P: δ = P L³ / (48 EI) (Roark, Table 8.1).
    p = (8e4 + 3e5) * G
    static = p * 20.0**3 / (48 * 2.06e11 * 0.3238)
    assert quasi_static_deflection_ratio(s) == pytest.approx(static / 20.0, rel=1e-12)


def test_scheduler_runs_the_same_simulations(tmp_path):
    from dask.distributed import LocalCluster

    scenario = _crane()
    with LocalCluster(
        n_workers=1,
        threads_per_worker=1,
        processes=True,
        dashboard_address=":0",
        silence_logs=logging.CRITICAL,
    ) as cluster:
        there = optimize_family(scenario, "zv", _limits(), scheduler=cluster.scheduler_address)
    here = optimize_family(scenario, "zv", _limits())
    assert there.move_time_s == here.move_time_s
    assert there.worst_residual_rad == pytest.approx(here.worst_residual_rad, rel=1e-12)


def test_shortest_move_reports_which_limit_binds():
    scenario = _crane()
    problem = family_problem("zv", scenario, _limits(max_accel=1e-4))
    move, reason = shortest_move(problem)
    assert move is None and "max_accel = 0.0001 m/s^2 binds" in reason
