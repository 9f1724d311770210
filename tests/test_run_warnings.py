"""Warnings of a run (lift-off, slack rope, coarse dt, deflection limit) and the memory budget."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import cranedyn
from cranedyn import ScenarioError
from cranedyn.cli import main
from cranedyn.model.checks import largest_step, newmark_period_error

# -- Newmark's period error -------------------------------------------------------------------


def measured_period_error(omega_dt: float, gamma: float, beta: float) -> float:
    """Period error of Newmark(γ, β) on ü + u = 0 (ω = 1), measured by stepping it: written
    here from the Newmark update, apart from the package's integrators."""
    dt, n = omega_dt, int(400 * 2 * math.pi / omega_dt)
    u, v, a = 1.0, 0.0, -1.0
    crossings = []
    for k in range(n):
        # solve a_new = -u_new with u_new = u + dt v + dt²((½ − β) a + β a_new)
        pred = u + dt * v + dt**2 * (0.5 - beta) * a
        a_new = -pred / (1 + beta * dt**2)
        u_new = pred + beta * dt**2 * a_new
        v = v + dt * ((1 - gamma) * a + gamma * a_new)
        if u > 0 >= u_new:  # downward zero crossing, interpolated
            crossings.append((k + u / (u - u_new)) * dt)
        u, a = u_new, a_new
    periods = np.diff(crossings)
    return float(periods.mean() / (2 * math.pi) - 1)


@pytest.mark.parametrize("omega_dt", [0.05, 0.3, 1.0, 2.5])
def test_trapezoidal_period_error_is_the_closed_form(omega_dt):
    # γ = ½, β = ¼: Ω̄ = 2 arctan(Ω/2) (Hughes, The Finite Element Method, 9.3)
    exact = (omega_dt / 2) / math.atan(omega_dt / 2) - 1
    assert float(newmark_period_error(omega_dt)) == pytest.approx(exact, rel=1e-12)


@pytest.mark.parametrize(("gamma", "beta"), [(0.5, 0.25), (0.6, 0.3025), (0.5, 0.3)])
@pytest.mark.parametrize("omega_dt", [0.2, 0.8])
def test_period_error_matches_a_stepped_oscillator(gamma, beta, omega_dt):
    # the mean over ~400 periods of interpolated zero crossings: the interpolation error is
    # O(Ω²) per crossing but averages out over the mean of the differences to < 1e-4 relative
    measured = measured_period_error(omega_dt, gamma, beta)
    assert float(newmark_period_error(omega_dt, gamma, beta)) == pytest.approx(
        measured, rel=2e-3, abs=1e-6
    )


def test_largest_step_gives_exactly_the_accuracy():
    for accuracy in (1e-4, 1e-2, 0.3):
        dt = largest_step(10.0, accuracy, 0.5, 0.25)
        w = 10.0 * dt
        assert (w / 2) / math.atan(w / 2) - 1 == pytest.approx(accuracy, rel=1e-9)


# -- warnings of a run ------------------------------------------------------------------------


def codes(scenario) -> list[str]:
    result = cranedyn.simulate(scenario)
    found = result.summary()["warnings"]
    assert found == [w.code for w in result.warnings]
    assert all("\n" not in w.message and w.message for w in result.warnings)
    return found


def test_modes_too_fast_for_dt(qd300):
    coarse = qd300.replace({"simulation.modes": 10, "simulation.duration": 0.5})
    # mode i: ω_i = i² ω_1 with ω_1 = (π/L)² √(EI/ρA) = 60.9 rad/s; Ω_3 = 0.548 at dt = 1 ms
    # gives (Ω/2)/arctan(Ω/2) − 1 = 2.5 % > 1 %, Ω_2 = 0.244 gives 0.5 %
    result = cranedyn.simulate(coarse)
    (warning,) = [w for w in result.warnings if w.code == "dt_too_coarse_modes"]
    assert "modes 3 to 10 of 10" in warning.message and "simulation.modes = 2" in warning.message
    assert "dt_too_coarse_modes" not in codes(coarse.replace({"simulation.modes": 2}))
    loose = coarse.replace({"simulation.accuracy": 2.0})  # mode 10: Ω = 6.1, error 1.43
    assert "dt_too_coarse_modes" not in codes(loose)


def test_lateral_modes_too_fast_for_dt(short_qd300):
    """The lateral girder modes get their own warning, beside the vertical one. With
    I_z = 0.08 m^4 on the 31 m girder ω_z,j = (jπ/L)² √(EI_z/ρA) = 30.4 j² rad/s; at
    dt = 2 ms the trapezoidal rule's period error (Ω/2)/arctan(Ω/2) − 1 (the closed form,
    written here) exceeds 1 % from mode 3 (Ω_3 = 0.547: 2.5 %) and stays below it for mode 2
    (Ω_2 = 0.243: 0.5 %); the one vertical mode (Ω_1 = 0.12) is resolved."""
    L, rho_a, ei_z = 31.0, 7850.0 * 0.24, 2.06e11 * 0.08
    dt = 2e-3
    omega = (np.arange(1, 11) * np.pi / L) ** 2 * math.sqrt(ei_z / rho_a)
    half = omega * dt / 2
    errors = half / np.arctan(half) - 1
    assert list(errors > 0.01) == [False, False] + [True] * 8
    spatial = short_qd300.replace(
        {"simulation.swing": "spherical", "simulation.modes": 1, "simulation.dt": dt,
         "simulation.duration": 0.2, "simulation.lateral_modes": 10,
         "girder.lateral_second_moment": 0.08}
    )  # fmt: skip
    result = cranedyn.simulate(spatial)
    (warning,) = [w for w in result.warnings if w.code == "dt_too_coarse_lateral_modes"]
    assert "lateral girder modes 3 to 10 of 10" in warning.message
    assert "simulation.lateral_modes = 2" in warning.message
    assert f"is {errors[-1]:.2g}," in warning.message
    assert "dt_too_coarse_modes" not in result.summary()["warnings"]
    assert "\n" not in warning.message
    assert "dt_too_coarse_lateral_modes" not in codes(
        spatial.replace({"simulation.lateral_modes": 2})
    )
    # the vertical warning keeps its own code and wording
    both = codes(spatial.replace({"simulation.modes": 4}))
    assert {"dt_too_coarse_modes", "dt_too_coarse_lateral_modes"} <= set(both)


def test_swing_too_fast_for_dt(short_qd300):
    # l = 0.05 m: ω = 14 rad/s, Ω = 0.7 at dt = 0.05 s: error 4 %
    short = short_qd300.replace(
        {"payload.cable_length": 0.05, "simulation.dt": 0.05, "simulation.modes": 1}
    )
    assert "dt_too_coarse_swing" in codes(short)
    assert "dt_too_coarse_swing" not in codes(short.replace({"simulation.dt": 0.005}))
    assert "dt_too_coarse_swing" not in codes(short.replace({"simulation.model": "mass"}))


def test_wheel_lift_off(short_qd300):
    # A payload whirling over the top: at θ = 3 rad, θ̇ = 3 rad/s the rope pulls up with
    # T cos θ = m_p (g cos θ + l θ̇²) cos θ = -2.4e7 N on a rigid support, beyond m_c g = 7.8e5 N.
    whirl = short_qd300.replace({"payload.initial_angle": 3.0, "payload.initial_rate": 3.0})
    mp, l, g, th, rate = 3e5, 10.0, 9.81, 3.0, 3.0
    assert mp * (g * math.cos(th) + l * rate**2) * math.cos(th) + 8e4 * g < 0
    assert "wheel_lift_off" in codes(whirl)
    assert "wheel_lift_off" not in codes(short_qd300)


def test_slack_rope(short_qd300):
    # released at rest at θ = 2 rad: T = m_p g cos θ < 0 on a rigid support
    high = short_qd300.replace({"payload.initial_angle": 2.0, "simulation.model": "pendulum"})
    assert "slack_rope" in codes(high)
    assert "slack_rope" not in codes(high.replace({"payload.initial_angle": 0.5}))


def test_an_elastic_rope_goes_slack_instead_of_pushing(short_qd300):
    # the same release on the unilateral elastic rope: it goes slack (an event), never pushes
    high = short_qd300.replace(
        {"payload.initial_angle": 2.0, "simulation.model": "elastic_pendulum",
         "payload.rope_EA": 2e9}
    )  # fmt: skip
    result = cranedyn.simulate(high)
    assert "slack" in [name for _, name in result.stats["events"]]
    assert result.summary()["min_rope_tension_N"] >= 0.0


def test_deflection_limit_exceeded(short_qd300):
    # L / δ ≈ 31 / 0.0347 ≈ 890 at midspan; this short move stays near x = 2-5 m
    result = cranedyn.simulate(short_qd300)
    ratio = result.summary()["deflection_ratio"]
    assert "deflection_limit_exceeded" in codes(
        short_qd300.replace({"girder.deflection_limit_ratio": ratio * 1.01})
    )
    assert "deflection_limit_exceeded" not in codes(
        short_qd300.replace({"girder.deflection_limit_ratio": ratio * 0.99})
    )


def test_cli_prints_each_warning_on_one_stderr_line(tmp_path, short_qd300, capsys):
    path = tmp_path / "s.toml"
    path.write_text(
        short_qd300.replace(
            {"payload.initial_angle": 2.0, "girder.deflection_limit_ratio": 1e6}
        ).to_toml()
    )
    main(["run", str(path), "--json", "--quiet"])
    out, err = capsys.readouterr()
    summary = json.loads(out)
    lines = err.strip().splitlines()
    assert summary["warnings"] == [line.split(":")[1].strip() for line in lines]
    assert {"slack_rope", "deflection_limit_exceeded"} <= set(summary["warnings"])
    assert all(line.startswith("warning: ") for line in lines)


def test_warnings_survive_a_saved_file(tmp_path, short_qd300):
    result = cranedyn.simulate(short_qd300.replace({"payload.initial_angle": 2.0}))
    again = cranedyn.open_result(result.to_netcdf(tmp_path / "r.nc"))
    assert again.summary()["warnings"] == result.summary()["warnings"]


# -- the memory budget ------------------------------------------------------------------------


def test_the_reviews_tiny_step_is_refused_naming_output_every(qd300):
    # dt = 3.5e-6 s over the 70 s move: 2e7 steps, 8 GB estimated (it peaked at 5.9 GB)
    with pytest.raises(ScenarioError) as info:
        qd300.replace({"simulation.dt": 3.5e-6})
    text = str(info.value)
    assert text.startswith("simulation.output_every = 1 is not allowed for this run")
    assert "memory_budget = 2e+09 B" in text
    k = int(text.split("output_every >= ")[1].split()[0])
    assert qd300.replace({"simulation.dt": 3.5e-6, "simulation.output_every": k})
    with pytest.raises(ScenarioError):
        qd300.replace({"simulation.dt": 3.5e-6, "simulation.output_every": k - 1})


def test_the_budget_is_configurable(qd300):
    small = {"simulation.memory_budget": 1e6}
    with pytest.raises(ScenarioError, match="output_every >= 32"):
        # 69 795 steps + 5 breakpoints at 16 (14 + 11 + 3) B per kept row: k = 32 keeps 2183
        # rows (978 000 B), k = 31 2253 rows (1 009 500 B)
        qd300.replace(small)
    assert qd300.replace({**small, "simulation.output_every": 32})
    with pytest.raises(ScenarioError, match="^simulation.integrator = 'reference' is not"):
        qd300.replace({**small, "simulation.integrator": "reference"})
    with pytest.raises(ScenarioError, match="raise simulation.memory_budget$"):
        qd300.replace({"simulation.memory_budget": 100.0})


def test_slack_rope_is_seen_between_kept_rows(short_qd300):
    """The kernel takes the smallest rope tension over every step, so a decimated run (and a
    summary-only sweep case) warns as the full run does. Thrown from the bottom at 1.88 rad/s
    the payload rises to about 2.5 rad (l θ̇²/2 = g (1 − cos θ)), where T = m_p g cos θ < 0:
    the slack comes between kept rows, not at t = 0."""
    high = short_qd300.replace({"payload.initial_rate": 1.88})
    full = cranedyn.simulate(high).summary()
    sparse = cranedyn.simulate(high.replace({"simulation.output_every": 400})).summary()
    assert sparse["min_rope_tension_N"] == pytest.approx(full["min_rope_tension_N"], rel=1e-12)
    assert "slack_rope" in sparse["warnings"]
    reference = cranedyn.simulate(high.replace({"simulation.integrator": "reference"}))
    assert reference.summary()["min_rope_tension_N"] == pytest.approx(
        full["min_rope_tension_N"], rel=1e-9
    )


def test_the_summary_without_warnings_is_the_summary_but_its_warnings(short_qd300):
    """What a sweep stores: every key of the summary but the last, ``warnings``, in the same
    order with the same values; the warnings still come with summary() afterwards."""
    whirl = short_qd300.replace({"payload.initial_angle": 3.0, "payload.initial_rate": 3.0})
    for scenario in (short_qd300, whirl):
        result = cranedyn.simulate(scenario)
        numbers = result.summary_without_warnings()
        full = result.summary()
        assert list(full)[-1] == "warnings" and list(numbers) == list(full)[:-1]
        assert numbers == {key: full[key] for key in numbers}
        assert full["warnings"] == [w.code for w in result.warnings]
    assert "wheel_lift_off" in full["warnings"]
