"""Motion design on two axes (``cranedyn design-motion`` with a ``[bridge]`` that travels).

Independent answers: the planar closed form of the residual swing of a constant-acceleration
move, written here, ``(2a/g)|sin(ωt_a/2)| · 2|sin(ωD/(2v))|`` with ``a = v/t_a``, on each axis
with that axis's own move, against the spherical simulation on a rigid support; ZV/ZVD-shaped
moves on both axes leave next to nothing in either plane; the lateral swing frequency against
the characteristic polynomial of the two-degree-of-freedom system (one lateral mode).

Broken once each, and the tests failed: designing only the trolley's move (the bridge left
unshaped) fails ``test_shaped_moves_leave_no_swing_in_either_plane`` in θy (2.3e-2 rad left);
swapping the two axes' theory (the bridge's move at θx) fails
``test_unshaped_move_leaves_the_planar_closed_form_in_each_plane``; dropping the payload's
coupling term ``m_p l φ`` from the lateral mass matrix fails
``test_lateral_swing_frequency_is_the_two_degree_of_freedom_root``; designing the bridge's
shaper at √(g/l) on a laterally flexible girder fails
``test_laterally_flexible_girder_designs_the_bridge_for_the_lower_swing_frequency``.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import cranedyn
from cranedyn.analysis import (
    lateral_swing_frequency,
    swing_frequencies,
    two_axis_options,
    two_axis_sensitivity,
)
from cranedyn.cli import main

G, CABLE = 9.81, 4.0
#: trolley and bridge moves of different speeds, accelerations and distances, so that a swap
#: of the axes shows; the distances keep away from the zeros of 2|sin(ωD/(2v))|, where the
#: residual is most sensitive to the nonlinear pendulum's frequency shift
TROLLEY = {"max_speed": 0.15, "accel_time": 1.5, "distance": 3.3}
BRIDGE = {"max_speed": 0.2, "accel_time": 2.3, "distance": 5.0}

SCENARIO = {
    "girder": {  # I = 0.2 m^4 on 12 m: the girder's fundamental is ~40 Hz, a rigid support
        "length": 12.0,
        "youngs_modulus": 2.1e11,
        "density": 7850.0,
        "area": 0.02,
        "second_moment": 0.2,
    },
    "trolley": {"mass": 2000.0},
    "payload": {"mass": 8000.0, "cable_length": CABLE},
    "motion": {"profile": "constant", "start": 2.0, **TROLLEY},
    "bridge": {"profile": "constant", "start_time": 1.0, **BRIDGE},
    "simulation": {"modes": 2, "dt": 2e-3, "swing": "spherical", "gravity": G},
}


def planar_closed_form(
    max_speed: float, accel_time: float, distance: float, cable: float = CABLE
) -> float:
    """Residual swing (rad) of a constant-acceleration rest-to-rest move, rigid support, small
    angles (docs/model.md: (2a/g)|sin(ωτ/2)| per phase, the deceleration D/v later)."""
    omega = math.sqrt(G / cable)
    phase = 2 * (max_speed / accel_time) / G * abs(math.sin(omega * accel_time / 2))
    return phase * 2 * abs(math.sin(omega * distance / (2 * max_speed)))


@pytest.fixture(scope="module")
def options():
    scenario = cranedyn.load_scenario(SCENARIO)
    return {o.shaper: o for o in two_axis_options(scenario, profiles=("constant",))}


def test_unshaped_move_leaves_the_planar_closed_form_in_each_plane(options):
    """θx from the trolley's move, θy from the bridge's, each the planar closed form. The
    simulation is nonlinear: the swings (≤ 0.04 rad) shift the pendulum's frequency by
    ~θ²/16 and couple the planes at O(θ²), a few 1e-4 relative here (measured 1.2e-3 in θx,
    7e-5 in θy), so 5e-3 relative; the theory column is the closed form to round-off."""
    none = options["none"]
    x, y = planar_closed_form(**TROLLEY), planar_closed_form(**BRIDGE)
    assert none.residual_swing_theory_rad == pytest.approx(x, rel=1e-12)
    assert none.residual_swing_theory_y_rad == pytest.approx(y, rel=1e-12)
    assert none.residual_swing_amplitude_rad == pytest.approx(x, rel=5e-3)
    assert none.residual_swing_amplitude_y_rad == pytest.approx(y, rel=5e-3)


@pytest.mark.parametrize("shaper", ["zv", "zvd"])
def test_shaped_moves_leave_no_swing_in_either_plane(options, shaper):
    """A shaper designed at √(g/l) cancels the linear residual exactly (theory 0 to
    round-off); in the simulation what is left is the nonlinear and the Newmark error, below
    0.1 % of the unshaped swing in each plane (measured 2e-5)."""
    shaped, none = options[shaper], options["none"]
    assert shaped.residual_swing_theory_rad < 1e-15
    assert shaped.residual_swing_theory_y_rad < 1e-15
    assert shaped.residual_swing_amplitude_rad < 1e-3 * none.residual_swing_amplitude_rad
    assert shaped.residual_swing_amplitude_y_rad < 1e-3 * none.residual_swing_amplitude_y_rad
    # shaping lengthens each axis's move by Δ (ZV) or 2Δ (ZVD), Δ = half a swing period
    half_period = math.pi / math.sqrt(G / CABLE)
    extra = {"zv": 1, "zvd": 2}[shaper] * half_period
    assert shaped.move_time_s == pytest.approx(none.move_time_s + extra, rel=1e-9)


def test_the_two_axes_get_their_own_peak_accelerations(options):
    none = options["none"]
    assert none.peak_acceleration_m_s2 == pytest.approx(0.15 / 1.5, rel=1e-12)
    assert none.peak_acceleration_y_m_s2 == pytest.approx(0.2 / 2.3, rel=1e-12)


def test_lateral_swing_frequency_is_the_two_degree_of_freedom_root():
    """One lateral mode, trolley at midspan (φ = 1): the support y_s (mass m_b + m_c, spring
    k = m_b ω_1²) carries the pendulum. T = ½(m_b + m_c)ẏ_s² + ½m_p(ẏ_s + lθ̇)²,
    V = ½k y_s² + ½m_p g l θ², so det(K − ω²M) = 0 is
    (k − ω²(m_b + m_c + m_p))(g − ω²l) − ω⁴ m_p l = 0, a quadratic in ω²."""
    span, rigidity, mu, m_c, m_p, l = 20.0, 4e8, 600.0, 5000.0, 20000.0, 8.0
    m_b = mu * span / 2
    k = m_b * (math.pi / span) ** 4 * rigidity / mu
    m = m_b + m_c + m_p
    # (m l − m_p l) w^2 ... expand: (k − w m)(g − w l) − w² m_p l = 0, w = ω²
    a, b, c = m * l - m_p * l, -(k * l + m * G), k * G
    lowest = (-b - math.sqrt(b * b - 4 * a * c)) / (2 * a)
    found = lateral_swing_frequency(span, rigidity, mu, 1, span / 2, m_c, m_p, l, G)
    assert found == pytest.approx(math.sqrt(lowest), rel=1e-12)
    assert found < math.sqrt(G / l)  # a flexible support slows the swing
    stiff = lateral_swing_frequency(span, 1e6 * rigidity, mu, 3, span / 2, m_c, m_p, l, G)
    assert stiff == pytest.approx(math.sqrt(G / l), rel=1e-6)


def test_laterally_rigid_girder_swings_at_the_pendulum_frequency_on_both_axes():
    along_x, along_y = swing_frequencies(cranedyn.load_scenario(SCENARIO))
    assert along_x == along_y == pytest.approx(math.sqrt(G / CABLE), rel=1e-15)


def test_design_motion_command_reports_both_planes(capsys):
    main(["design-motion", str(_example()), "--json"])
    data = json.loads(capsys.readouterr().out)
    assert data["two_axis"] is True
    assert {"residual_swing_amplitude_rad", "residual_swing_amplitude_y_rad"} <= set(
        data["options"][0]
    )
    assert len(data["options"]) == 9
    for option in data["options"]:
        if option["shaper"] != "none":
            assert option["residual_swing_amplitude_y_rad"] < 1e-3
    assert np.isclose(data["swing_frequency_y_rad_s"], data["swing_frequency_rad_s"])


def _example():
    from cranedyn.paper.studies import example_path

    return example_path("spatial_move.toml")


def test_shipped_spatial_example_is_a_diagonal_move_with_both_drives_shaped():
    """examples/spatial_move.toml: the same profile and timing on both axes, so the trolley's
    displacement equals the bridge's at every step (the diagonal); both ZV-shaped, so the swing
    left in each plane is below 0.1 % of the unshaped move's closed form, (2a/g)|sin(ωt_a/2)| ·
    2|sin(ωD/(2v))| with v = 0.4 m/s, t_a = 4 s, D = 12 m, l = 10 m, g = 9.8 m/s²."""
    scenario = cranedyn.load_scenario(_example())
    assert scenario.motion.shaper == scenario.bridge.shaper == "zv"
    result = cranedyn.simulate(scenario)
    along_x = result["trolley_position"] - scenario.motion.start
    assert np.max(np.abs(along_x - result["bridge_position"])) < 1e-12 * 12.0
    omega = math.sqrt(9.8 / 10.0)
    unshaped = 2 * (0.4 / 4.0) / 9.8 * abs(math.sin(omega * 2.0)) * 2 * abs(math.sin(omega * 15))
    summary = result.summary()
    assert summary["residual_swing_amplitude_rad"] < 1e-3 * unshaped
    assert summary["residual_swing_amplitude_y_rad"] < 1e-3 * unshaped
    assert summary["max_abs_swing_angle_y_rad"] > 0.3 * unshaped  # it does swing on the way


class _Overlay:
    """A scenario section (or scenario) with some attributes added or replaced: the lateral
    keys ``simulation.lateral_modes`` and ``girder.lateral_second_moment`` of a laterally
    flexible girder, for the design rule alone (no simulation)."""

    def __init__(self, inner, **extra):
        self._inner, self._extra = inner, extra

    def __getattr__(self, name):
        return self._extra[name] if name in self._extra else getattr(self._inner, name)


def test_laterally_flexible_girder_designs_the_bridge_for_the_lower_swing_frequency():
    """With lateral modes the swing across the girder is the coupled mode with the trolley
    where it stops, and the bridge's shaper is designed there: the linear residual across
    the girder vanishes at that frequency, while a shaper designed at √(g/l) leaves
    |cos(πω_y/(2ω_n))| of the unshaped swing (ZV)."""
    real = cranedyn.load_scenario(SCENARIO)
    flexible = _Overlay(
        real,
        simulation=_Overlay(real.simulation, lateral_modes=3),
        girder=_Overlay(real.girder, lateral_second_moment=2e-5),
    )
    along_x, along_y = swing_frequencies(flexible)
    g = real.girder
    stop = 2.0 + TROLLEY["distance"]
    expected = lateral_swing_frequency(
        g.length, g.youngs_modulus * 2e-5, g.density * g.area, 3, stop, 2000.0, 8000.0, CABLE, G
    )
    assert along_x == pytest.approx(math.sqrt(G / CABLE), rel=1e-15)
    assert along_y == pytest.approx(expected, rel=1e-12)
    assert along_y < 0.99 * along_x  # a soft girder: more than 1 % lower
    options = {o.shaper: o for o in two_axis_options(flexible, False, profiles=("constant",))}
    assert options["zv"].residual_swing_theory_y_rad < 1e-15
    assert options["zvd"].residual_swing_theory_y_rad < 1e-15
    none = options["none"].residual_swing_theory_y_rad
    at_pendulum = none * abs(math.cos(math.pi * along_y / (2 * along_x)))
    assert at_pendulum > 1e-3 * none  # what designing at sqrt(g/l) would have left


def test_options_are_the_shapers_asked_for():
    """``shapers=`` picks the shaper families tried on both axes, theory only."""
    scenario = cranedyn.load_scenario(SCENARIO)
    options = two_axis_options(scenario, False, profiles=("constant",), shapers=("zvd",))
    assert [o.shaper for o in options] == ["zvd"]


RATIOS = np.array([0.7, 0.85, 1.0, 1.2, 1.4])


def test_cable_length_sensitivity_is_the_shaper_residual_closed_form():
    """Each axis's residual swing when the cable is l' = r l and its shaper is designed for l:
    the planar closed form of its own move at ω' = √(g/l') times the shaper's residual
    fraction V(ω'), for the undamped ZV |cos(πω'/(2ω))| = |cos(π/(2√r))| and for ZVD its
    square (the convolution of two ZVs), both written here; to round-off."""
    data = two_axis_sensitivity(cranedyn.load_scenario(SCENARIO), RATIOS)
    np.testing.assert_allclose(data["cable_length_m"], RATIOS * CABLE, rtol=1e-15)
    np.testing.assert_allclose(data["swing_frequency_rad_s"], np.sqrt(G / (RATIOS * CABLE)))
    assert (
        data["design_frequency_rad_s"] == data["design_frequency_y_rad_s"] == math.sqrt(G / CABLE)
    )
    zv = np.abs(np.cos(np.pi / (2 * np.sqrt(RATIOS))))
    for plane, move in (("x", TROLLEY), ("y", BRIDGE)):
        unshaped = np.array([planar_closed_form(**move, cable=r * CABLE) for r in RATIOS])
        got = data[plane]
        np.testing.assert_allclose(got["none"]["residual_rad"], unshaped, rtol=1e-12)
        np.testing.assert_allclose(got["zv"]["fraction"], zv, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(got["zv"]["residual_rad"], unshaped * zv, rtol=1e-12, atol=1e-17)
        np.testing.assert_allclose(
            got["zvd"]["residual_rad"], unshaped * zv**2, rtol=1e-12, atol=1e-17
        )
    # the design length: nothing left but cos(π/2) = 6e-17 of round-off
    assert data["x"]["zv"]["residual_rad"][2] < 1e-15


@pytest.mark.parametrize("shaper", ["zv", "zvd"])
def test_cable_length_sensitivity_against_the_spherical_simulation(shaper):
    """The cable 20 % longer than the shapers' design (ω = √(g/l) set on both sections): the
    spherical simulation's residual swing in each plane is the sensitivity table's, within
    0.1 % of the unshaped swing at that length (the nonlinear and Newmark error, as in
    test_shaped_moves_leave_no_swing_in_either_plane; measured 3e-7 rad in θx, 5e-7 in θy)."""
    scenario = cranedyn.load_scenario(SCENARIO)
    table = two_axis_sensitivity(scenario, [1.2])
    omega = math.sqrt(G / CABLE)
    changes = {"payload.cable_length": 1.2 * CABLE, "motion.shaper": shaper,
               "bridge.shaper": shaper, "motion.shaper_frequency": omega,
               "bridge.shaper_frequency": omega}  # fmt: skip
    real = scenario.replace(changes)
    stop = cranedyn.motion.crane_motion(real).stop_time
    summary = cranedyn.simulate(real.replace({"simulation.duration": stop})).summary()
    for plane, key in (
        ("x", "residual_swing_amplitude_rad"),
        ("y", "residual_swing_amplitude_y_rad"),
    ):
        unshaped = table[plane]["none"]["residual_rad"][0]
        expected = table[plane][shaper]["residual_rad"][0]
        assert expected > 1e-2 * unshaped  # off design: the shaper leaves some
        assert summary[key] == pytest.approx(expected, abs=1e-3 * unshaped), plane


def test_cable_length_sensitivity_across_a_laterally_flexible_girder():
    """With lateral girder modes the bridge's shaper is designed at the coupled swing
    frequency ω_y(l) with the trolley where it stops, and the real frequency at l' is
    ω_y(l') of the same two-degree-of-freedom problem (lateral_swing_frequency, checked
    against its characteristic polynomial above): the ZV fraction across the girder is
    |cos(π ω_y(l')/(2 ω_y(l)))|, zero at l; along the girder it stays the rigid one."""
    flexible = cranedyn.load_scenario(
        {**SCENARIO, "girder": {**SCENARIO["girder"], "lateral_second_moment": 2e-5},
         "simulation": {**SCENARIO["simulation"], "lateral_modes": 3}}
    )  # fmt: skip
    data = two_axis_sensitivity(flexible, RATIOS)
    g, stop = flexible.girder, 2.0 + TROLLEY["distance"]

    def omega_y(cable):
        return lateral_swing_frequency(
            g.length, g.youngs_modulus * 2e-5, g.density * g.area, 3, stop, 2000.0, 8000.0,
            cable, G,
        )  # fmt: skip

    design = omega_y(CABLE)
    assert design < 0.99 * math.sqrt(G / CABLE)
    assert data["design_frequency_y_rad_s"] == pytest.approx(design, rel=1e-12)
    real = np.array([omega_y(r * CABLE) for r in RATIOS])
    np.testing.assert_allclose(data["swing_frequency_y_rad_s"], real, rtol=1e-12)
    expected = np.abs(np.cos(np.pi * real / (2 * design)))
    np.testing.assert_allclose(data["y"]["zv"]["fraction"], expected, rtol=1e-9, atol=1e-15)
    assert data["y"]["zv"]["residual_rad"][2] < 1e-15
    rigid = np.abs(np.cos(np.pi / (2 * np.sqrt(RATIOS))))
    np.testing.assert_allclose(data["x"]["zv"]["fraction"], rigid, rtol=1e-12, atol=1e-15)


def test_design_motion_reports_and_draws_the_cable_length_sensitivity(tmp_path, capsys):
    main(["design-motion", str(_example()), "--no-simulate", "--json", "--plot", str(tmp_path)])
    data = json.loads(capsys.readouterr().out)
    table = data["cable_sensitivity"]
    assert len(table["length_ratio"]) == len(table["x"]["zv"]["residual_rad"]) == 101
    # the shipped example: l = 10 m, both shapers at √(g/l), so the planes agree, and ZV leaves
    # |cos(π/(2√0.9))| = 8.5 % at −10 % cable length (the closed form)
    assert data["sensitivity_at_10_percent"]["y"]["zv"]["0.9"] == pytest.approx(
        abs(math.cos(math.pi / (2 * math.sqrt(0.9)))), rel=1e-9
    )
    assert data["sensitivity_at_10_percent"]["x"] == data["sensitivity_at_10_percent"]["y"]
    figure = tmp_path / "two_axis_sensitivity.png"
    assert str(figure) in data["plots"] and figure.stat().st_size > 10_000
    main(["design-motion", str(_example()), "--no-simulate"])
    out = capsys.readouterr().out
    assert "cable-length sensitivity" in out and "x zv" in out and "y zvd" in out
