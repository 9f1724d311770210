"""cranedyn.simulate_many: the same Results as simulate, case by case, in one call."""

from __future__ import annotations

import pytest

import cranedyn


@pytest.fixture
def cases(short_qd300):
    return [
        short_qd300.replace({"payload.mass": mass, "motion.max_speed": speed})
        for mass, speed in ((1e5, 0.25), (2e5, 0.3), (3e5, 0.35))
    ]


def test_every_case_equals_simulate(cases):
    many = cranedyn.simulate_many(cases)
    assert len(many) == len(cases)
    for scenario, result in zip(cases, many, strict=True):
        alone = cranedyn.simulate(scenario)
        assert result.summary() == alone.summary()
        assert (result.midspan_deflection == alone.midspan_deflection).all()


def test_summary_only_keeps_the_summary_and_drops_the_rows(cases):
    full = cranedyn.simulate_many(cases)
    lean = cranedyn.simulate_many(cases, summary_only=True)
    for a, b in zip(full, lean, strict=True):
        assert b.summary() == a.summary()
        assert len(b.time) <= len(a.time)
        assert b.time[-1] == a.time[-1]


def test_accepts_what_load_scenario_accepts(cases):
    (result,) = cranedyn.simulate_many([cases[0].to_dict()])
    assert result.summary() == cranedyn.simulate(cases[0]).summary()
    assert cranedyn.simulate_many([]) == []


def test_a_failing_case_is_named(cases):
    bad = cases[1].replace({"simulation.max_newton_iter": 1, "simulation.newton_tol": 1e-15})
    with pytest.raises(cranedyn.SimulationError, match="^case 1: Newton did not converge"):
        cranedyn.simulate_many([cases[0], bad])


def test_mixed_models_modes_and_integrators_each_equal_simulate(short_qd300):
    """Cases are grouped by payload model and modes for the kernel; the rest run alone."""
    mixed = [
        short_qd300,
        short_qd300.replace({"simulation.model": "mass"}),
        short_qd300.replace({"simulation.modes": 6}),
        short_qd300.replace({"simulation.integrator": "reference", "simulation.duration": 0.5}),
        short_qd300.replace({"payload.cable_length": 12.0}),
        # the spherical block beside the planar one, with and without a bridge
        short_qd300.replace({"simulation.swing": "spherical", "payload.initial_angle_y": 0.01}),
        short_qd300.replace(
            {
                "simulation.swing": "spherical",
                "bridge.profile": "constant",
                "bridge.max_speed": 0.3,
                "bridge.accel_time": 1.0,
                "bridge.distance": 1.0,
            }
        ),
    ]
    for scenario, result in zip(mixed, cranedyn.simulate_many(mixed), strict=True):
        assert result.summary() == cranedyn.simulate(scenario).summary()


def test_a_failing_case_leaves_the_others_of_its_batch(cases):
    from cranedyn.solve.simulate import run_cases

    bad = cases[1].replace({"simulation.max_newton_iter": 1, "simulation.newton_tol": 1e-15})
    outcomes = run_cases([cases[0], bad, cases[2]])
    assert isinstance(outcomes[1], cranedyn.SimulationError)
    for i in (0, 2):
        assert outcomes[i].summary() == cranedyn.simulate(cases[i]).summary()


def test_hoisting_lift_off_and_release_cases_in_a_batch_each_equal_simulate(short_qd300):
    """Cases with a hoist, a release or an elastic rope (events) run alone inside the batch
    of their model and modes; the others of the batch are batched as before. Each equals
    simulate, summary and histories."""
    from scenario_keys import EXAMPLES

    lift = cranedyn.load_scenario(EXAMPLES / "lift_off.toml").replace(
        {"simulation.duration": 0.9, "simulation.modes": 4}
    )
    hoist = {"hoist.profile": "constant", "hoist.speed": 0.3, "hoist.accel_time": 0.5,
             "hoist.distance": 0.6}  # fmt: skip
    mixed = [
        short_qd300.replace({"simulation.modes": 4}),
        short_qd300.replace({"simulation.modes": 4, **hoist}),
        lift,
        cranedyn.load_scenario(EXAMPLES / "grab_release.toml").replace(
            {"simulation.duration": 0.9, "simulation.modes": 4}
        ),
        lift.replace({"payload.rope_EA": 2.5e7}),
        short_qd300.replace({"simulation.modes": 4, "payload.cable_length": 12.0}),
    ]  # fmt: skip
    for scenario, result in zip(mixed, cranedyn.simulate_many(mixed), strict=True):
        alone = cranedyn.simulate(scenario)
        assert result.summary() == alone.summary()
        assert result.stats["events"] == alone.stats["events"]
        for name, values in alone.histories.items():
            assert (result[name] == values).all(), name
    lean = cranedyn.simulate_many(mixed, summary_only=True)
    for scenario, result in zip(mixed, lean, strict=True):
        assert result.summary() == cranedyn.simulate(scenario).summary()


def test_sampling_inside_the_compiled_call_changes_no_bit(short_qd300):
    """A motion with a compiled twin is sampled inside the compiled call, chunk after chunk
    of the whole case; sampled chunk by chunk before each call instead (and with progress
    reports, every case chunk by chunk) the runs are the same bits. Chunks of 37 steps put
    breakpoints, the stop and the failure of the third case inside later chunks; the S-curve
    case has no twin and is sampled outside the call in every mode."""
    from cranedyn.solve import kernel
    from cranedyn.solve.simulate import _setup

    scenarios = [
        short_qd300,
        short_qd300.replace({"motion.profile": "sine", "payload.mass": 1e5}),
        short_qd300.replace({"simulation.max_newton_iter": 1, "simulation.newton_tol": 1e-15}),
        short_qd300.replace(
            {
                "motion.profile": "scurve",
                "motion.accel_time": None,
                "motion.max_accel": 0.2,
                "motion.max_jerk": 0.5,
            }
        ),  # fmt: skip
    ]

    def jobs():
        out = []
        for s in scenarios:
            model, motion, grid, u0, v0, settings = _setup(s)
            out.append(kernel.Job(model, motion, grid, s.girder.length, u0, v0, settings, 3,
                                  motion.stop_time))  # fmt: skip
        return out

    inside = kernel.run_many(jobs(), chunk_steps=37)
    reported = []
    variants = [
        kernel.run_many(jobs(), chunk_steps=37, sample_in_kernel=False),
        kernel.run_many(jobs(), lambda done, total: reported.append(done), chunk_steps=37),
    ]
    assert reported and reported[-1] < sum(j.grid.n_steps for j in jobs())  # one case failed
    assert isinstance(inside[2], cranedyn.SimulationError)
    for other in variants:
        assert isinstance(other[2], cranedyn.SimulationError)
        assert str(other[2]) == str(inside[2])
        for c in (0, 1, 3):
            a, b = inside[c], other[c]
            assert a.extremes == b.extremes
            assert a.newton_iterations == b.newton_iterations
            assert (a.u == b.u).all() and (a.time == b.time).all()
            for name, values in a.histories.items():
                assert (b.histories[name] == values).all(), name
