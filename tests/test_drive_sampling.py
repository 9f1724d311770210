"""Drive sampling: the shortcut for motions that never turn back gives the same on-span flags
as evaluating the motion in the middle of every step."""

from __future__ import annotations

import numpy as np
import pytest

import cranedyn
from cranedyn.motion import TimeGrid, trolley_motion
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
