"""Spatial moves: the bridge travels while the trolley traverses, the payload swings in two
planes (``simulation.swing = "spherical"``, ``[bridge]``).

Independent answers: the planar model for planar input, the 3-D Lagrange equations of
tests/spatial_reference.py integrated by ``solve_ivp`` with both axes accelerating on a
flexible girder, and the compiled kernel against the reference integrator.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
import spatial_reference as ref
from spatial_cranes import BASE, BRIDGE_DRIVE, CABLE, CRANE, SPATIAL, TROLLEY_DRIVE, merged

import cranedyn
from cranedyn.errors import ScenarioError

# the 12 m crane of tests/spatial_cranes.py, changed section by section
_with = functools.partial(merged, BASE)


@pytest.mark.parametrize("integrator", ["reference", "kernel"])
def test_planar_input_reproduces_the_planar_model(integrator):
    """No bridge motion and θy = 0: the spherical block's θx row is the planar row times
    cos θy = 1 exactly, so the two runs agree to round-off (1e-12 of each output's scale)."""
    sim = {"integrator": integrator}
    planar = cranedyn.simulate(_with({"simulation": sim}))
    spherical = cranedyn.simulate(_with({"simulation": {**sim, "swing": "spherical"}}))
    for name in planar.histories:
        scale = np.max(np.abs(planar[name])) + 1e-300
        assert np.max(np.abs(spherical[name] - planar[name])) <= 1e-12 * scale, name
    assert np.max(np.abs(spherical["swing_angle_y"])) == 0.0
    s = spherical.summary()
    assert s["max_abs_swing_angle_y_rad"] == 0.0
    assert s["phi5_bridge_simulated"] is None  # the bridge never accelerates
    assert s["max_lateral_midspan_deflection_m"] is None


def test_a_bridge_that_stands_still_changes_nothing():
    """A ``[bridge]`` table that never moves, with the planar swing: the same numbers, bit for
    bit, as no ``[bridge]`` section (which is today's run)."""
    still = {"bridge": {"profile": "table", "times": [0.0, 1.0], "positions": [3.0, 3.0]}}
    plain = cranedyn.simulate(_with({"simulation": {"integrator": "kernel"}}))
    with_bridge = cranedyn.simulate(_with({**still, "simulation": {"integrator": "kernel"}}))
    for name in plain.histories:
        np.testing.assert_array_equal(with_bridge[name], plain[name])
    assert np.all(with_bridge["bridge_position"] == 3.0)
    assert "bridge_position" not in plain.histories
    assert "swing_angle_y" not in plain.summary() and "phi5_bridge_simulated" not in plain.summary()


def test_kernel_equals_reference_with_both_axes_accelerating():
    """The compiled spherical block and the reference one integrate the same equations; the
    bound 1e-10 of each output's scale is round-off accumulated over 6000 steps."""
    runs = {
        name: cranedyn.simulate(_with({**SPATIAL, "simulation": {"swing": "spherical",
                                                                 "integrator": name}}))
        for name in ("reference", "kernel")
    }  # fmt: skip
    ref_run, kernel_run = runs["reference"], runs["kernel"]
    assert set(ref_run.histories) == set(kernel_run.histories)
    for name, values in ref_run.histories.items():
        scale = np.max(np.abs(values)) + 1e-300
        assert np.max(np.abs(kernel_run[name] - values)) <= 1e-10 * scale, name
    a, b = ref_run.summary(), kernel_run.summary()
    for key in ("max_abs_swing_angle_y_rad", "phi5_bridge_simulated", "max_wheel_load_N"):
        assert b[key] == pytest.approx(a[key], rel=1e-10), key


def test_against_solve_ivp_with_both_axes_accelerating():
    """A flexible girder, a heavy payload, the trolley and the bridge accelerating at once
    (the bridge starting 0.5 s later), from a swing in both planes, against the sympy-Lagrange
    equations of tests/spatial_reference.py integrated by DOP853 (rtol 1e-10).

    cranedyn's error is Newmark's, O(dt²): measured here at dt = 1, 0.5 and 0.25 ms, every
    output's largest difference falls 4.0x per halving (midspan 2.6e-4, 6.7e-5, 1.7e-5 m of
    0.118 m; θy 6.4e-7, 1.6e-7, 4.0e-8 rad); the bounds are twice the error measured at
    0.5 ms for each output, and the ratio between 1 and 0.5 ms must be 4 ± 0.4 (measured
    3.81-4.04; the bridge's prescribed position and acceleration are exact to round-off at
    both).
    """
    t = np.linspace(0.0, 6.0, 301)
    trolley, bridge = TROLLEY_DRIVE, BRIDGE_DRIVE
    breaks = ref.breakpoints(trolley, bridge)
    sol = ref.solve(
        CRANE, 2, 0, trolley, bridge, ref.constant(CABLE), t, breakpoints=breaks,
        theta0=(0.05, -0.04), rate0=(0.0, 0.02),
    )  # fmt: skip
    assert np.max(np.abs(sol.midspan_deflection)) > 0.1  # a strongly coupled case
    assert np.max(np.abs(sol.theta_y)) > 0.07  # the bridge swings the payload across
    errors = {}
    for dt in (1e-3, 5e-4):
        run = cranedyn.simulate(_with({**SPATIAL, "simulation": {"swing": "spherical", "dt": dt}}))
        for name, expected, _ in _outputs(sol, t, bridge):
            got = np.interp(t, run.time, getattr(run, name))
            if name == "bridge_acceleration":  # a jump: compare away from the breakpoints
                far = ref.away_from(t, breaks, 1e-3)
                got, expected = got[far], expected[far]
            errors.setdefault(name, []).append(np.max(np.abs(got - expected)))
    for name, _, bound in _outputs(sol, t, bridge):
        coarse, fine = errors[name]
        assert fine < bound, name
        if not name.startswith("bridge_"):
            assert coarse / fine == pytest.approx(4.0, abs=0.4), name


def _outputs(sol, t, bridge):
    """(output, the reference's history, bound at dt = 0.5 ms) of the test above."""
    return [
        ("midspan_deflection", sol.midspan_deflection, 1.4e-4),
        ("trolley_deflection", sol.trolley_deflection, 3e-5),
        ("swing_angle", sol.theta_x, 6.2e-7),
        ("swing_rate", sol.theta_x_rate, 3.1e-5),
        ("swing_angle_y", sol.theta_y, 3.2e-7),
        ("swing_rate_y", sol.theta_y_rate, 1.1e-5),
        ("wheel_load", sol.wheel_load, 1.6e3),
        ("rope_tension", sol.rope_tension, 1.3e3),
        ("bridge_position", np.array([bridge(x)[0] for x in t]), 1e-12),
        ("bridge_acceleration", np.array([bridge(x)[2] for x in t]), 1e-12),
    ]


def test_bad_input_says_what_to_do():
    moving = {"bridge": SPATIAL["bridge"]}
    with pytest.raises(ScenarioError, match="simulation.swing = 'spherical'"):
        cranedyn.load_scenario(_with(moving))
    with pytest.raises(ScenarioError, match="allowed models: pendulum, elastic_pendulum"):
        cranedyn.load_scenario(_with({"simulation": {"swing": "spherical", "model": "mass"}}))
    with pytest.raises(ScenarioError, match="payload.initial_angle_y"):
        cranedyn.load_scenario(_with({"payload": {"initial_angle_y": 0.1}}))
    with pytest.raises(ScenarioError, match="bridge.max_speed: missing"):
        cranedyn.load_scenario(
            _with({**SPATIAL, "bridge": {"profile": "sine", "distance": 3.0, "accel_time": 1}})
        )
    with pytest.raises(ScenarioError, match="did you mean"):
        cranedyn.load_scenario(_with({**SPATIAL, "bridge": {**SPATIAL["bridge"], "distanse": 1}}))
    # a hoist and a release are allowed with the spherical swing, on the rigid rope
    # (test_spherical_hoist.py) and on the elastic one (test_spherical_elastic.py)
    hoist = {"profile": "constant", "speed": 0.1, "accel_time": 0.5, "distance": 0.5}
    release = {"release_mass": 1000.0, "release_time": 1.0}
    for model, rope in (("pendulum", {}), ("elastic_pendulum", {"rope_EA": 1e8})):
        cranedyn.load_scenario(
            _with({**SPATIAL, "hoist": hoist, "payload": {**release, **rope},
                   "simulation": {"swing": "spherical", "model": model}})
        )  # fmt: skip
