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
from cranedyn.analysis import lateral_swing_frequency, swing_frequencies, two_axis_options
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


def planar_closed_form(max_speed: float, accel_time: float, distance: float) -> float:
    """Residual swing (rad) of a constant-acceleration rest-to-rest move, rigid support, small
    angles (docs/model.md: (2a/g)|sin(ωτ/2)| per phase, the deceleration D/v later)."""
    omega = math.sqrt(G / CABLE)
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
