"""Fatigue of a move: section histories, rainflow counting, EN 1993-1-9 S–N curves, Miner.

Every expected number is written out from its source (ASTM E1049-85 for the counting,
EN 1993-1-9 7.1 for the curves, Roark table 8.1 for the static moments) in the test itself.
"""

from __future__ import annotations

import math
from collections import defaultdict

import numpy as np
import pytest
import rainflow
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import cranedyn
from cranedyn.model.fatigue import (
    SNCurve,
    rainflow_cycles,
    stress_history_class,
    stress_history_parameter,
)

MPA = 1e6


def totals(ranges, counts, digits=9) -> dict[float, float]:
    """Cycle counts summed per (rounded) range."""
    out: dict[float, float] = defaultdict(float)
    for r, c in zip(ranges, counts, strict=True):
        out[round(float(r), digits)] += float(c)
    return dict(out)


# -- rainflow counting --------------------------------------------------------------------
def test_rainflow_on_the_astm_e1049_example():
    # ASTM E1049-85, figure 6 / table X3: ranges 3 (1/2), 4 (1 1/2), 6 (1/2), 8 (1), 9 (1/2)
    ranges, counts = rainflow_cycles([-2, 1, -3, 5, -1, 3, -4, 4, -2])
    assert totals(ranges, counts) == {3.0: 0.5, 4.0: 1.5, 6.0: 0.5, 8.0: 1.0, 9.0: 0.5}


@settings(derandomize=True, max_examples=200, deadline=None)
@given(
    st.lists(
        st.one_of(st.integers(-5, 5).map(float), st.floats(-1e3, 1e3, allow_nan=False)),
        min_size=2,
        max_size=60,
    )
)
def test_turning_points_first_count_the_same_cycles_as_the_library_on_every_sample(series):
    # rainflow_cycles picks the reversals with numpy before handing them to the library;
    # the library on the raw series is the reference. Zero ranges (a flat history) carry no
    # damage and are left out of the comparison. A history that is one ramp is left to the
    # test below: the library drops the end point of a two-point series.
    assume(len(series) >= 3)
    ours = totals(*rainflow_cycles(series))
    reference = defaultdict(float)
    for rng, _, count, _, _ in rainflow.extract_cycles(series):
        reference[round(float(rng), 9)] += count
    drop = {0.0}
    assert {k: v for k, v in ours.items() if k not in drop} == {
        k: v for k, v in reference.items() if k not in drop
    }


def test_a_single_ramp_is_a_half_cycle():
    # ASTM E1049-85 5.4.4: the residue counts as half cycles, so 0 -> 1 is a half cycle of 1
    assert totals(*rainflow_cycles([0.0, 1.0])) == {1.0: 0.5}
    assert totals(*rainflow_cycles([0.0, 0.0, 1.0, 1.0])) == {1.0: 0.5}
    ranges, _ = rainflow_cycles([2.0, 2.0, 2.0])  # flat: no cycle of any size
    assert not np.any(ranges > 0)


# -- S–N curves -----------------------------------------------------------------------------
# EN 1993-1-9, 7.1: Δσ_D = (2/5)^(1/3) Δσ_C at 5e6 cycles, Δσ_L = (5/100)^(1/5) Δσ_D at 1e8.
def en1993_cycles(delta, category):
    """N of a constant-amplitude range, written out from EN 1993-1-9 figure 7.1 (MPa)."""
    d_limit = (2 / 5) ** (1 / 3) * category
    cut = (5 / 100) ** (1 / 5) * d_limit
    if delta >= d_limit:
        return 2e6 * (category / delta) ** 3
    if delta >= cut:
        return 5e6 * (d_limit / delta) ** 5
    return math.inf


def test_the_check_value_of_category_71():
    # fatigue.md: category 71, 1e6 cycles at 80 MPa: D = 1e6 / (2e6 (71/80)^3) = 0.71526
    assert SNCurve(71).damage([80 * MPA], [1e6]) == pytest.approx(0.71526, rel=1e-4)


@pytest.mark.parametrize("category", [160, 71, 36])
@pytest.mark.parametrize("share", [1.6, 1.0, 0.8, 0.6, 0.45, 0.3])
def test_constant_amplitude_damage_on_both_slopes_and_below_the_cut_off(category, share):
    n = 12345.0
    delta = share * category  # shares chosen on the m = 3 slope, the m = 5 slope and below
    closed = n / en1993_cycles(delta, category)
    if share >= 0.74:  # Δσ_D = 0.737 Δσ_C: the m = 3 slope, n Δσ³ / (2e6 Δσ_C³)
        assert closed == pytest.approx(n * delta**3 / (2e6 * category**3), rel=1e-12)
    elif share >= 0.41:  # Δσ_L = 0.405 Δσ_C: the m = 5 slope, n Δσ⁵ / (5e6 Δσ_D⁵)
        assert closed == pytest.approx(
            n * delta**5 / (5e6 * ((2 / 5) ** (1 / 3) * category) ** 5), rel=1e-12
        )
    else:
        assert closed == 0.0
    assert SNCurve(category).damage([delta * MPA], [n]) == pytest.approx(closed, rel=1e-12)
    # single slope: m = 3 everywhere, no endurance limit
    single = SNCurve(category, curve="single_slope").damage([delta * MPA], [n])
    assert single == pytest.approx(n * delta**3 / (2e6 * category**3), rel=1e-12)


def test_the_curve_is_continuous_at_the_knees():
    curve = SNCurve(90)
    knee = curve.constant_amplitude_limit_Pa
    cut = curve.cut_off_Pa
    assert curve.cycles_to_failure([knee])[0] == pytest.approx(5e6, rel=1e-12)
    assert curve.cycles_to_failure([knee * (1 - 1e-12)])[0] == pytest.approx(5e6, rel=1e-9)
    assert curve.cycles_to_failure([cut])[0] == pytest.approx(1e8, rel=1e-12)
    assert curve.cycles_to_failure([cut * (1 - 1e-9)])[0] == math.inf
    assert knee == pytest.approx(0.7368 * 90 * MPA, rel=1e-4)
    assert cut == pytest.approx(0.4048 * 90 * MPA, rel=1e-3)


def test_partial_factors():
    # γ_Ff multiplies the range, γ_Mf divides the strength: on the m = 3 slope both scale
    # the damage by γ³.
    base = SNCurve(71).damage([100 * MPA], [1.0])
    assert SNCurve(71, gamma_Ff=1.1).damage([100 * MPA], [1.0]) == pytest.approx(
        base * 1.1**3, rel=1e-12
    )
    assert SNCurve(71, gamma_Mf=1.35).damage([100 * MPA], [1.0]) == pytest.approx(
        base * 1.35**3, rel=1e-12
    )
    # a factored range below the cut-off stays harmless
    assert SNCurve(71, gamma_Mf=1.0).damage([28 * MPA], [1e9]) == 0.0
    assert SNCurve(71, gamma_Ff=1.1).damage([28 * MPA], [1.0]) > 0.0


def test_partial_factors_on_the_lower_slope_and_the_cut_off():
    # EN 1993-1-9: the whole curve is divided by γ_Mf, so the knee and the cut-off move with
    # it: category 71 and γ_Mf = 1.35 give Δσ_D = 0.7368 × 71 / 1.35 = 38.75 MPa and
    # Δσ_L = 0.4048 × 71 / 1.35 = 21.29 MPa.
    d_limit = 0.4 ** (1 / 3) * 71 / 1.35
    cut = 0.05 ** (1 / 5) * d_limit
    assert (d_limit, cut) == pytest.approx((38.75, 21.29), abs=0.01)
    curve = SNCurve(71, gamma_Mf=1.35)
    # 30 MPa: on the m = 5 slope, N = 5e6 (Δσ_D / 30)⁵ with the factored knee
    assert curve.damage([30 * MPA], [1.0]) == pytest.approx(30**5 / (5e6 * d_limit**5), rel=1e-12)
    # 45 MPa: above the factored knee, on the m = 3 slope: 45³ / (2e6 (71 / 1.35)³)
    assert curve.damage([45 * MPA], [1.0]) == pytest.approx(
        45**3 / (2e6 * (71 / 1.35) ** 3), rel=1e-12
    )
    # 21 MPa: below the factored cut-off, harmless; 22 MPa is not
    assert curve.damage([21 * MPA], [1e9]) == 0.0
    assert curve.damage([22 * MPA], [1.0]) == pytest.approx(22**5 / (5e6 * d_limit**5))
    # γ_Ff on the lower slope: 40 MPa and 44 MPa both lie on the m = 5 slope of category 71
    # (28.8 .. 52.3 MPa), so γ_Ff = 1.1 scales the damage by 1.1⁵
    assert SNCurve(71, gamma_Ff=1.1).damage([40 * MPA], [1.0]) == pytest.approx(
        SNCurve(71).damage([40 * MPA], [1.0]) * 1.1**5, rel=1e-12
    )


def test_one_synthetic_history_by_hand():
    # Reversals 0, 100, 60, 100, 80, 100, 75, 100, 0 MPa. ASTM E1049 three-point rule, by hand:
    # 100-60-100 closes a full 40; 100-80-100 a full 20; 100-75-100 a full 25; then 0-100 and
    # 100-0 are half cycles of 100 (the start point and the residue).
    history = np.array([0, 50, 100, 60, 100, 80, 100, 75, 100, 30, 0], dtype=float) * MPA
    ranges, counts = rainflow_cycles(history)
    assert totals(ranges / MPA, counts) == {100.0: 1.0, 40.0: 1.0, 20.0: 1.0, 25.0: 1.0}
    # Category 71: Δσ_D = 52.31, Δσ_L = 28.76 MPa. 100 on the m = 3 slope, 40 on m = 5,
    # 25 and 20 below the cut-off.
    d_limit = 0.4 ** (1 / 3) * 71
    by_hand = 1.0 * 100**3 / (2e6 * 71**3) + 1.0 * 40**5 / (5e6 * d_limit**5)
    assert by_hand == pytest.approx(1.397e-6 + 0.0523e-6, rel=2e-3)
    assert SNCurve(71).damage(ranges, counts) == pytest.approx(by_hand, rel=1e-12)


def test_stress_history_parameter_and_class():
    # s_m = Σ n (Δσ / Δσ̂)³ / 2e6: 1e5 cycles at the full range and 8e5 at half of it give
    # (1e5 + 8e5 / 8) / 2e6 = 0.1, class S4 (0.063 < s_m <= 0.125).
    s_m = stress_history_parameter([100.0, 50.0], [1e5, 8e5])
    assert s_m == pytest.approx(0.1, rel=1e-12)
    assert stress_history_class(s_m) == "S4"
    # fatigue.md (EN 13001-1, as commonly tabulated): the upper bound of each class S0 .. S9
    bounds = (0.008, 0.016, 0.032, 0.063, 0.125, 0.25, 0.5, 1.0, 2.0, 4.0)
    for k, bound in enumerate(bounds):
        assert stress_history_class(bound) == f"S{k}"
        above = f"S{k + 1}" if k < 9 else "above S9"
        assert stress_history_class(bound * 1.001) == above
    assert stress_history_class(0.0) == "S0"


# -- section histories ----------------------------------------------------------------------
def at_rest(qd300, model: str, sections, **changes) -> cranedyn.Result:
    """The crane with the load at rest at x = 11 m: a uniform creep of 1 µm/s for 0.05 s."""
    return cranedyn.simulate(
        qd300.replace(
            {
                "simulation.model": model,
                "motion.profile": "uniform",
                "motion.start": 11.0,
                "motion.max_speed": 1e-6,
                "motion.distance": 1e-6,
                "simulation.duration": 0.05,
                "simulation.dt": 0.01,
                "outputs.sections": sections,
                **changes,
            }
        )
    )


@pytest.mark.parametrize("model", ["force", "pendulum"])
def test_section_moment_of_a_static_load_against_pab_over_l(qd300, model):
    sections = [0.0, 3.0, 11.0, 15.5, 24.0, 31.0]
    result = at_rest(qd300, model, sections)
    g = qd300.girder
    load = (qd300.trolley.mass + qd300.payload.mass) * qd300.simulation.gravity
    a, L = 11.0, g.length
    # Roark table 8.1 case 1e: M = P a b / L under the load, P x b / L left of it, P a (L - x)
    # / L right of it (b = L - a).
    exact = np.array(
        [load * x * (L - a) / L if x <= a else load * a * (L - x) / L for x in sections]
    )
    assert exact[2] == pytest.approx(load * a * (L - a) / L)
    moment = result.section_moment
    assert moment.shape == (len(result.time), len(sections))
    # Row 0 is the static equilibrium (initial_girder = static): the corrected moment is exact
    # to round-off there (the 10-mode sum alone is 4 % low under the load).
    assert moment[0] == pytest.approx(exact, rel=1e-9, abs=1e-9 * exact.max())
    # Deflection, Roark case 1e: P b x (L² - b² - x²) / (6 L EI) left of the load. The modal
    # sum converges like Σ_{i>N} i⁻⁴ ≈ 1 / (3 N³), 3e-4 relative with 10 modes.
    ei = g.youngs_modulus * g.second_moment
    b = L - a
    deflection = [
        load * b * x * (L**2 - b**2 - x**2) / (6 * L * ei)
        if x <= a
        else load * a * (L - x) * (L**2 - a**2 - (L - x) ** 2) / (6 * L * ei)
        for x in sections
    ]
    assert result.section_deflection[0] == pytest.approx(deflection, rel=1e-3, abs=1e-9)


def test_self_weight_shifts_the_section_histories_by_the_closed_form(qd300):
    sections = [3.0, 15.5, 24.0]
    plain = at_rest(qd300, "force", sections, **{"girder.section_modulus": 0.3})
    heavy = at_rest(
        qd300,
        "force",
        sections,
        **{"girder.section_modulus": 0.3, "girder.include_self_weight": True},
    )
    g = qd300.girder
    w = g.density * g.area * qd300.simulation.gravity
    x = np.array(sections)
    # Roark table 8.1 case 2e: w x (L - x) / 2 and w x (L³ - 2 L x² + x³) / (24 EI)
    moment = w * x * (g.length - x) / 2
    deflection = (
        w
        * x
        * (g.length**3 - 2 * g.length * x**2 + x**3)
        / (24 * g.youngs_modulus * g.second_moment)
    )
    assert heavy.section_moment - plain.section_moment == pytest.approx(
        np.broadcast_to(moment, plain.section_moment.shape), rel=1e-12
    )
    assert heavy.section_deflection - plain.section_deflection == pytest.approx(
        np.broadcast_to(deflection, plain.section_deflection.shape), rel=1e-9
    )
    assert heavy.section_stress == pytest.approx(heavy.section_moment / 0.3, rel=1e-12)
    # the mean moves, the ranges do not
    assert heavy.summary()["max_stress_range_Pa"] == pytest.approx(
        plain.summary()["max_stress_range_Pa"], rel=1e-6
    )


def test_a_list_of_section_moduli_gives_each_section_its_stress(short_qd300):
    result = cranedyn.simulate(
        short_qd300.replace({"outputs.sections": [4.0, 15.5], "girder.section_modulus": [0.2, 0.4]})
    )
    assert result.section_stress[:, 0] == pytest.approx(result.section_moment[:, 0] / 0.2)
    assert result.section_stress[:, 1] == pytest.approx(result.section_moment[:, 1] / 0.4)
    summary = result.summary()
    # the midspan stress takes the modulus listed for the midspan section
    assert summary["max_midspan_bending_stress_Pa"] == pytest.approx(
        summary["max_design_midspan_moment_Nm"] / 0.4
    )


def test_section_histories_are_in_the_dataset(short_qd300):
    result = cranedyn.simulate(
        short_qd300.replace({"outputs.sections": [4.0, 9.0], "girder.section_modulus": 0.3})
    )
    ds = result.to_xarray()
    assert ds["section_moment"].dims == ("time", "section")
    assert list(ds["section"].values) == [4.0, 9.0]
    assert ds["section_stress"].attrs["units"] == "Pa"
    assert ds["section_deflection"].attrs["units"] == "m"
    # without a modulus there is no stress, and midspan is the default section
    plain = cranedyn.simulate(short_qd300)
    assert list(plain.sections) == [short_qd300.girder.length / 2]
    assert "section_stress" not in plain.to_xarray()
    assert plain.summary()["fatigue_damage"] is None


# -- damage of a move -----------------------------------------------------------------------
def test_summary_fatigue_keys_follow_from_the_section_stresses(short_qd300):
    result = cranedyn.simulate(
        short_qd300.replace(
            {
                "outputs.sections": [2.0, 4.0, 15.5],
                "girder.section_modulus": 0.05,
                "fatigue.detail_category": 90,
            }
        )
    )
    summary = result.summary()
    curve = SNCurve(90)
    damage = [curve.damage(*rainflow_cycles(result.section_stress[:, j])) for j in range(3)]
    worst = int(np.argmax(damage))
    assert summary["fatigue_damage"] == pytest.approx(damage[worst], rel=1e-12)
    assert summary["fatigue_worst_section_m"] == [2.0, 4.0, 15.5][worst]
    stress = result.section_stress
    assert summary["max_stress_range_Pa"] == pytest.approx(
        (stress.max(axis=0) - stress.min(axis=0)).max(), rel=1e-12
    )


@pytest.mark.parametrize(
    ("model", "curve", "stress", "m"),
    [
        ("force", "single_slope", 80.0, 3),
        # the big range on the m = 5 slope of category 71 (28.8 .. 52.3 MPa) before and after
        # scaling by 1.3; the small vibration cycles stay below the cut-off
        ("force", "en1993", 35.0, 5),
        ("pendulum", "single_slope", 80.0, 3),
    ],
)
def test_damage_scales_as_stress_to_the_m_when_the_load_scales(qd300, model, curve, stress, m):
    # Quasi-static move (a slow creep from 11 m to 20 m, symmetric about the section, so the
    # two half cycles of the pass have the same range): the stress is proportional to the
    # load, so the damage scales as k^m. The force model is linear in the load at any speed; in the
    # pendulum model the swing adds a part that does not scale, of relative size
    # (a / g)² ~ 1e-7 for a = 0.002 m/s² (and girder inertia (v / v_crit)², smaller still).
    slow = qd300.replace(
        {
            "simulation.model": model,
            "simulation.dt": 0.01,
            "motion.max_speed": 0.02,
            "motion.accel_time": 10.0,
            "motion.distance": 9.0,
            "motion.start": 11.0,
            "outputs.sections": [15.5],
            "girder.section_modulus": 1.0,
            "fatigue.curve": curve,
        }
    )
    first = cranedyn.simulate(slow)
    range_mpa = first.summary()["max_stress_range_Pa"]
    modulus = range_mpa / (stress * MPA)  # the largest range becomes `stress` MPa
    k = 1.3
    runs = [
        cranedyn.simulate(
            slow.replace(
                {
                    "girder.section_modulus": modulus,
                    "trolley.mass": factor * slow.trolley.mass,
                    "payload.mass": factor * slow.payload.mass,
                }
            )
        ).summary()["fatigue_damage"]
        for factor in (1.0, k)
    ]
    assert runs[0] > 0
    assert runs[1] / runs[0] == pytest.approx(k**m, rel=1e-5)
