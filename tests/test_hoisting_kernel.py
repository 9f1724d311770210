"""The compiled kernel against the reference integrator on hoisting, lift-off and release.

Both integrate the same discrete equations and locate the same events with the same root
finder on their own steps, so they agree to round-off: 1e-10 relative to each history's
scale (as tests/test_kernel.py), and the event times to 1e-10 s.
"""

from __future__ import annotations

import numpy as np
import pytest
from scenario_keys import EXAMPLES

import cranedyn

RTOL = 1e-10


def _moving_pendulum(**changes):
    base = cranedyn.load_scenario(EXAMPLES / "qd300t31m.toml")
    return base.replace({
        "motion.distance": 3.0, "motion.accel_time": 2.0, "motion.max_speed": 0.5,
        "payload.initial_angle": 0.05, "simulation.modes": 4, "simulation.dt": 2e-3,
        **changes,
    })  # fmt: skip


CASES = {
    "pendulum raising (sine) while travelling": _moving_pendulum(**{
        "hoist.profile": "sine", "hoist.speed": 0.5, "hoist.accel_time": 1.0,
        "hoist.distance": 2.0, "hoist.start_time": 0.5,
    }),
    "pendulum lowering (ramp), drum limit": _moving_pendulum(**{
        "hoist.profile": "ramp", "hoist.speed": -0.4, "hoist.accel_time": 1.0,
        "hoist.distance": -1.0, "hoist.max_length": 12.0,
    }),
    "elastic rope, table hoist, falls": _moving_pendulum(**{
        "simulation.model": "elastic_pendulum", "payload.rope_EA": 4.0e8,
        "payload.rope_falls": 6, "payload.rope_damping": 2.0e4, "hoist.profile": "table",
        "hoist.times": [0.0, 1.0, 3.0], "hoist.lengths": [10.0, 9.5, 9.8],
    }),
    "lift-off with slack rope": cranedyn.load_scenario(EXAMPLES / "lift_off.toml").replace(
        {"simulation.duration": 1.2, "simulation.dt": 2e-3, "simulation.modes": 4}
    ),
    "pendulum: 100 t released during the move": _moving_pendulum(**{
        "payload.release_mass": 1.0e5, "payload.release_time": 2.5,
    }),
    "mass: release": _moving_pendulum(**{
        "simulation.model": "mass", "payload.initial_angle": 0.0,
        "payload.release_mass": 1.0e5, "payload.release_time": 2.5,
    }),
    "force: release": _moving_pendulum(**{
        "simulation.model": "force", "payload.initial_angle": 0.0,
        "payload.release_mass": 1.0e5, "payload.release_time": 2.5,
    }),
    "release: slack and taut again": cranedyn.load_scenario(
        EXAMPLES / "grab_release.toml"
    ).replace({"simulation.duration": 1.5, "simulation.dt": 2e-3, "simulation.modes": 4}),
}  # fmt: skip


@pytest.mark.parametrize("name", list(CASES))
def test_kernel_equals_reference(name):
    scenario = CASES[name]
    kernel = cranedyn.simulate(scenario)
    reference = cranedyn.simulate(scenario.replace({"simulation.integrator": "reference"}))
    np.testing.assert_array_equal(kernel.time, reference.time)
    for var, ref in reference.histories.items():
        scale = max(float(np.abs(ref).max()), 1e-300)
        np.testing.assert_allclose(kernel[var], ref, rtol=0, atol=RTOL * scale, err_msg=var)
    assert [n for _, n in kernel.stats["events"]] == [n for _, n in reference.stats["events"]]
    np.testing.assert_allclose(
        [t for t, _ in kernel.stats["events"]], [t for t, _ in reference.stats["events"]],
        rtol=0, atol=1e-10,
    )  # fmt: skip
    ks, rs = kernel.summary(), reference.summary()
    for key, value in rs.items():
        if isinstance(value, float):
            assert ks[key] == pytest.approx(value, rel=RTOL, abs=1e-12), key
        elif key not in ("integrator",):
            assert ks[key] == value, key


def test_the_cases_exercise_every_event():
    names = {n for s in CASES.values() for _, n in cranedyn.simulate(s).stats["events"]}
    assert names == {"taut", "lift_off", "slack"}


@pytest.mark.parametrize(
    ("case", "keys"),
    [
        (
            "lift-off with slack rope",
            ("lift_off_time_s", "max_drive_force_N", "min_rope_force_N", "phi2_simulated"),
        ),
        # a travelling trolley: the drive force's peak falls between kept rows
        ("pendulum raising (sine) while travelling", ("max_drive_force_N", "phi5_simulated")),
    ],
)
def test_decimated_output_keeps_the_factor_keys_of_every_step(case, keys):
    scenario = CASES[case]
    full = cranedyn.simulate(scenario).summary()
    for integrator in ("kernel", "reference"):
        thin = cranedyn.simulate(
            scenario.replace({"simulation.output_every": 7, "simulation.integrator": integrator})
        ).summary()
        for key in keys:
            assert thin[key] == pytest.approx(full[key], rel=1e-9), (integrator, key)


def test_summary_only_runs_keep_the_factor_keys():
    from cranedyn.solve.simulate import run_cases

    for name in ("lift-off with slack rope", "release: slack and taut again"):
        scenario = CASES[name]
        (thin,) = run_cases([scenario], summary_only=True)
        full = cranedyn.simulate(scenario).summary()
        for key in ("phi2_simulated", "phi2_first_peak", "lift_off_time_s", "phi3_simulated"):
            assert thin.summary()[key] == full[key], (name, key)
