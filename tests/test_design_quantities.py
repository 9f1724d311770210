"""Design quantities: dynamic amplification, corrected bending moment, stress, deflection limit,
self-weight."""

from __future__ import annotations

import math

import numpy as np
import pytest
from beams import EI, MU, L, P, fryba_crossing

import cranedyn
from cranedyn.model.design import (
    corrected_moment,
    design_histories,
    modal_static_moment,
    self_weight_midspan,
    static_midspan_deflection,
    static_moment,
)
from cranedyn.model.girder import ModalGirder


# The moving-force beam of Frýba's tables (Vibration of Solids and Structures under Moving
# Loads, §1.3): DAF = max dynamic / static midspan deflection ≈ 1.258 at α = 0.25 and 1.705
# at α = 0.5, α = v / v_cr, v_cr = ω_1 L / π (the beam and constants: tests/beams.py).
def beam_scenario(model="force", alpha=0.25, modes=9, steps_per_period=800, exits=1.5):
    return cranedyn.load_scenario(
        fryba_crossing(
            alpha, model=model, modes=modes, steps_per_period=steps_per_period, exits=exits
        )
    )


@pytest.mark.parametrize(("alpha", "published"), [(0.25, 1.258), (0.5, 1.705)])
def test_daf_reproduces_frybas_moving_force(alpha, published):
    summary = cranedyn.simulate(beam_scenario(alpha=alpha)).summary()
    # The quasi-static maximum is the closed form P L³ / 48 EI (the load passes midspan).
    assert summary["quasi_static_midspan_deflection_m"] == pytest.approx(
        P * L**3 / (48 * EI), rel=1e-12
    )
    assert summary["dynamic_amplification_factor"] == pytest.approx(published, abs=1e-3)


def test_daf_of_a_slow_crane_move_is_one(qd300):
    # Frýba's α → 0 limit: a crawling force is quasi-static (α = 7e-4 here).
    scenario = qd300.replace(
        {"simulation.model": "force", "simulation.dt": 0.02, "simulation.modes": 9}
    )
    summary = cranedyn.simulate(scenario).summary()
    # 9 modes miss Σ_{odd j > 9} 1/j⁴ / (π⁴/96) ≈ 1.6e-4 of the static midspan deflection.
    assert summary["dynamic_amplification_factor"] == pytest.approx(1.0, abs=1e-3)


def test_static_closed_forms_against_the_converged_modal_series():
    # The modal series with 2001 modes is an independent evaluation of Roark's formulas.
    girder = ModalGirder(L, EI, MU, 2001)
    for a in (3.0, 10.0, 14.5):
        q = girder.static_coordinates(P, a)
        assert girder.deflection(q, L / 2) == pytest.approx(
            static_midspan_deflection(L, EI, P, a), rel=1e-9
        )
        for x in (2.0, a, 10.0, 17.0):
            assert girder.moment(q, x) == pytest.approx(float(static_moment(L, P, a, x)), rel=2e-3)
    assert float(static_moment(L, P, 5.0, 5.0)) == pytest.approx(P * 5.0 * 15.0 / L)  # P a b / L


def test_modal_moment_needs_many_modes_and_the_correction_needs_none():
    # Under a midspan load the N-mode midspan moment misses about 4 / (π² N) of P L / 4.
    exact = P * L / 4
    for n in (11, 41, 161):
        girder = ModalGirder(L, EI, MU, n)
        missing = 1 - float(modal_static_moment(girder, P, L / 2, L / 2)) / exact
        assert missing == pytest.approx(4 / (math.pi**2 * n), rel=0.1)
        q = girder.static_coordinates(P, L / 2)[None, :]
        corrected = corrected_moment(girder, q, L / 2, np.array([P]), np.array([L / 2]))
        assert corrected[0] == pytest.approx(exact, rel=1e-12)


def test_corrected_moment_under_a_crawling_load_is_pab_over_l(qd300):
    scenario = qd300.replace(
        {"simulation.model": "force", "simulation.dt": 0.02, "simulation.modes": 5}
    )
    result = cranedyn.simulate(scenario)
    girder = ModalGirder.from_scenario(scenario)
    x_c = result.trolley_position
    weight = (qd300.trolley.mass + qd300.payload.mass) * qd300.simulation.gravity
    span = qd300.girder.length
    # Under the load and at midspan: Roark's P a b / L and P min(a, b) / 2.
    under = corrected_moment(girder, result.modal_coordinates, x_c, result.wheel_load, x_c)
    pab = weight * x_c * (span - x_c) / span
    assert np.abs(under / pab - 1).max() < 1e-3
    mid = design_histories(result)["midspan_moment_corrected"]
    expected_mid = weight * np.minimum(x_c, span - x_c) / 2
    assert np.abs(mid - expected_mid).max() < 1e-3 * expected_mid.max()
    # Without the correction 5 modes are 6.7 % short at midspan: the series of P L / 4 is
    # (8 / π²) Σ_{odd i <= N} 1 / i² of it.
    plain = result.midspan_moment.max() / expected_mid.max()
    assert plain == pytest.approx(8 / math.pi**2 * (1 + 1 / 9 + 1 / 25), abs=1e-3)
    summary = result.summary()
    assert summary["max_midspan_moment_corrected_Nm"] == pytest.approx(weight * span / 4, rel=1e-3)


def test_corrected_moment_converges_fast_in_a_dynamic_run():
    # A moving force at α = 0.25: the midspan moment history with 7 corrected modes matches
    # 41 corrected modes, while the plain 7-mode history is several percent off (where the
    # load passes midspan).
    runs = {n: cranedyn.simulate(beam_scenario(modes=n, steps_per_period=400)) for n in (7, 41)}
    moment = {n: design_histories(r)["midspan_moment_corrected"] for n, r in runs.items()}
    scale = np.abs(moment[41]).max()
    assert np.abs(moment[7] - moment[41]).max() < 2e-3 * scale  # measured 5e-4
    assert np.abs(runs[7].midspan_moment - moment[41]).max() > 0.03 * scale


def test_self_weight_against_the_modal_series_of_a_uniform_load(qd300):
    scenario = qd300.replace({"girder.include_self_weight": True})
    delta, moment = self_weight_midspan(scenario)
    g = scenario.girder
    w = g.density * g.area * scenario.simulation.gravity
    girder = ModalGirder.from_scenario(scenario.replace({"simulation.modes": 401}))
    i = np.arange(1, 402)
    force = w * g.length * (1 - np.cos(i * np.pi)) / (i * np.pi)  # ∫ w sin(iπx/L) dx
    q = force / (girder.modal_mass * girder.omega**2)
    assert girder.deflection(q, g.length / 2) == pytest.approx(delta, rel=1e-9)
    assert girder.moment(q, g.length / 2) == pytest.approx(moment, rel=1e-4)
    assert delta == pytest.approx(5 * w * g.length**4 / (384 * g.youngs_modulus * g.second_moment))


def test_summary_design_keys(qd300):
    base = qd300.replace({"simulation.dt": 0.02, "simulation.modes": 5})
    plain = cranedyn.simulate(base).summary()
    for key in ("max_midspan_bending_stress_Pa", "deflection_limit_exceeded",
                "self_weight_midspan_deflection_m", "deflection_limit_ratio"):  # fmt: skip
        assert plain[key] is None
    assert plain["deflection_ratio"] == pytest.approx(
        qd300.girder.length / plain["max_design_deflection_m"]
    )
    section = 0.3238 / 1.0  # W = I / z_max for a girder 2 m deep
    s = base.replace(
        {
            "girder.include_self_weight": True,
            "girder.section_modulus": section,
            "girder.deflection_limit_ratio": 900.0,
        }
    )
    summary = cranedyn.simulate(s).summary()
    sw_delta, sw_moment = self_weight_midspan(s)
    assert summary["max_design_deflection_m"] == pytest.approx(
        plain["max_design_deflection_m"] + sw_delta
    )
    assert summary["max_midspan_bending_stress_Pa"] == pytest.approx(
        (summary["max_midspan_moment_corrected_Nm"] + sw_moment) / section
    )
    ratio = summary["deflection_ratio"]
    assert ratio == pytest.approx(qd300.girder.length / summary["max_design_deflection_m"])
    # closed forms: δ = PL³/48EI (load at midspan, the moving load's largest static effect)
    # plus 5wL⁴/384EI for the self-weight; the run's dynamic increment and the 5-mode
    # truncation (−0.072 % of the static value, docs/validation.md §6) stay within 0.2 %
    gd = qd300.girder
    load = (qd300.trolley.mass + qd300.payload.mass) * qd300.simulation.gravity
    ei = gd.youngs_modulus * gd.second_moment
    weight = gd.density * gd.area * qd300.simulation.gravity
    closed = load * gd.length**3 / (48 * ei) + 5 * weight * gd.length**4 / (384 * ei)
    assert ratio == pytest.approx(gd.length / closed, rel=2e-3)
    assert summary["deflection_limit_exceeded"] is True
    ok = cranedyn.simulate(s.replace({"girder.deflection_limit_ratio": 700.0})).summary()
    assert ok["deflection_limit_exceeded"] is False
