"""Drive sampling: the shortcut for motions that never turn back gives the same on-span flags
as evaluating the motion in the middle of every step, and a symmetric move evaluated on a
sorted grid (phases as slices) gives the same numbers as on the same times shuffled (phases as
masks)."""

from __future__ import annotations

import numpy as np
import pytest

import cranedyn
from cranedyn.motion import TimeGrid, trolley_motion
from cranedyn.motion.profiles import SymmetricMove
from cranedyn.solve.reference import Drive


@pytest.mark.parametrize(
    "changes",
    [
        {},
        {"motion.shaper": "zvd"},
        {"motion.profile": "sine", "motion.start": 0.0, "motion.distance": 31.0},
        {"motion.start": 29.0, "motion.distance": -29.0},
        # runs off the span at 31 m: the steps around the exit need their midpoints
        {"motion.profile": "uniform", "simulation.duration": 90.0},
    ],
)
def test_on_span_equals_the_midpoint_test(qd300, changes):
    scenario = qd300.replace({"simulation.dt": 0.01, **changes})
    motion = trolley_motion(scenario)
    assert motion.monotone
    duration = scenario.simulation.duration or motion.end_time
    grid = TimeGrid.build(motion.breakpoints, duration, scenario.simulation.dt)
    t = grid.points(0, grid.n_steps + 1)
    middle = motion.evaluate((t[:-1] + t[1:]) / 2).x
    expected = (middle > 0) & (middle < scenario.girder.length)
    on_span = Drive.sample(motion, t, scenario.girder.length).on_span
    np.testing.assert_array_equal(on_span, expected)
    if changes.get("motion.profile") == "uniform":
        assert not on_span.all() and on_span.any()


def test_a_table_move_is_not_taken_as_monotone(qd300):
    data = qd300.to_dict()
    data["motion"] = {"profile": "table", "times": [0.0, 10.0, 20.0], "positions": [2, 8, 4]}
    assert not trolley_motion(cranedyn.load_scenario(data)).monotone


@pytest.mark.parametrize("profile", ["constant", "ramp", "sine"])
@pytest.mark.parametrize("distance", [27.0, -20.0])
@pytest.mark.parametrize("side", [-1, 1])
def test_sorted_times_give_the_same_kinematics_as_shuffled(profile, distance, side):
    move = SymmetricMove(profile, 2.0, 0.4167, 5.0, distance)
    # every breakpoint twice (a grid point on it, and the one-sided limits), and times
    # before the start and after the end
    t = np.sort(
        np.concatenate(
            [np.linspace(-1.0, move.end_time + 3.0, 2001), move.breakpoints, move.breakpoints]
        )
    )
    order = np.random.default_rng(1).permutation(t.size)
    on_grid, shuffled = move.evaluate(t, side), move.evaluate(t[order], side)
    for name in ("x", "v", "a"):
        np.testing.assert_array_equal(getattr(on_grid, name)[order], getattr(shuffled, name))
