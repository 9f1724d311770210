"""Drive sampling: the shortcut for motions that never turn back gives the same on-span flags
as evaluating the motion in the middle of every step, and a symmetric move evaluated on a
sorted grid (phases as slices) gives the same numbers as on the same times shuffled (phases as
masks)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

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


# -- the compiled sampling of a kernel chunk (cranedyn.solve.sampling) ----------------------
CHUNKS = [
    {},
    {"motion.profile": "ramp"},
    {"motion.profile": "sine", "motion.start": 0.0, "motion.distance": 31.0},
    {"motion.start": 29.0, "motion.distance": -29.0},
    # no cruise: |D| = v_max t_a, the two inner breakpoints coincide
    {"motion.profile": "ramp", "motion.distance": 0.4167 * 5.0},
    # at rest after the move: the fourth phase
    {"motion.profile": "sine", "simulation.duration": 80.0},
    # runs off the span at 31 m: the steps around the exit need their midpoints
    {"motion.profile": "uniform", "simulation.duration": 90.0},
    # no compiled twin: sampled by Drive.sample and copied in
    {
        "motion.profile": "scurve",
        "motion.accel_time": None,
        "motion.max_accel": 0.2,
        "motion.max_jerk": 0.5,
    },
    {"motion.shaper": "zvd"},
]


def _sampled_into(motion, grid, span, first, stop):
    from cranedyn.model.drive import DRIVE_COLUMNS, PLANAR_WIDTH
    from cranedyn.solve.sampling import sample_into

    n = stop - first
    t = np.full(n + 1, np.nan)
    # the kernel's width: the bridge's columns only for a motion with a bridge
    width = len(DRIVE_COLUMNS) if hasattr(motion, "evaluate_bridge") else PLANAR_WIDTH
    start, end = np.full((n, width), np.nan), np.full((n, width), np.nan)
    on_span, restart = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
    sample_into(motion, grid, span, first, t, start, end, on_span, restart)
    return t, start, end, on_span, restart


@pytest.mark.parametrize("changes", CHUNKS)
def test_a_chunk_sampled_in_place_equals_drive_sample(qd300, changes):
    """Grid points, drive rows, on-span and restart flags of a kernel chunk against
    Drive.sample of the same points (numpy), for chunks that start at 0, on a breakpoint and
    between breakpoints."""
    scenario = qd300.replace({"simulation.dt": 0.01, **changes})
    motion = trolley_motion(scenario)
    duration = scenario.simulation.duration or motion.end_time
    grid = TimeGrid.build(motion.breakpoints, duration, scenario.simulation.dt)
    span = scenario.girder.length
    offsets = np.concatenate([[0], np.cumsum(grid.counts)])
    # from 0; from the first inner breakpoint to the end; from just after it, for 700 steps
    for first, stop in ((0, grid.n_steps), (offsets[1], grid.n_steps), (offsets[1] + 3, None)):
        stop = min(grid.n_steps, first + 700) if stop is None else stop
        t, start, end, on_span, restart = _sampled_into(motion, grid, span, first, stop)
        expected_t = grid.points(first, stop + 1)
        np.testing.assert_array_equal(t, expected_t)
        drive = Drive.sample(motion, expected_t, span)
        expected_restart = drive.restart.copy()
        # a chunk's first step restarts only on a breakpoint (the run's first always)
        expected_restart[0] = first == 0 or bool(np.isin(expected_t[0], motion.breakpoints))
        np.testing.assert_array_equal(restart, expected_restart)
        np.testing.assert_array_equal(on_span, drive.on_span)
        for mine, theirs in ((start, drive.start), (end, drive.end)):
            # the same formulas: equal but for numpy's vectorised sine and power against the
            # C library's, a few units in the last place of the column's largest value
            scale = np.max(np.abs(theirs), axis=0)
            assert np.all(np.abs(mine - theirs) <= 8 * np.finfo(float).eps * scale)


def test_restarts_take_the_right_limit_of_a_jump(qd300):
    """At the breakpoints of a constant-acceleration move the acceleration jumps: the step
    leaving one starts from the new value, the step arriving ends with the old one."""
    scenario = qd300.replace({"simulation.dt": 0.01})
    motion = trolley_motion(scenario)
    grid = TimeGrid.build(motion.breakpoints, motion.end_time, 0.01)
    t, start, end, _, restart = _sampled_into(motion, grid, scenario.girder.length, 0, grid.n_steps)
    a0 = 0.4167 / 5.0  # v_max / t_a of the example's move
    k = int(np.flatnonzero(np.isclose(t, 5.0))[0])  # the end of the acceleration
    assert restart[k] and not restart[k - 1]
    assert end[k - 1, 2] == pytest.approx(a0, rel=1e-12) and start[k, 2] == 0.0
    assert start[0, 2] == pytest.approx(a0, rel=1e-12)


# the motions with a compiled twin (no S-curve, no shaper)
TWINS = [c for c in CHUNKS if "motion.max_jerk" not in c and "motion.shaper" not in c]


@pytest.mark.parametrize("changes", TWINS)
def test_the_kernel_rows_of_a_chunk_equal_the_full_ones(qd300, changes):
    """Without ``full`` (inside the kernel call) the fill writes the end rows, the flags and
    the start rows of the restarts (the only start rows the kernel reads) exactly as with it,
    and leaves the other start rows as they were."""
    from cranedyn.model.drive import D_A, D_X, PLANAR_WIDTH
    from cranedyn.solve.sampling import _fill, _grid_points, compiled_motion

    scenario = qd300.replace({"simulation.dt": 0.01, **changes})
    motion = trolley_motion(scenario)
    duration = scenario.simulation.duration or motion.end_time
    grid = TimeGrid.build(motion.breakpoints, duration, scenario.simulation.dt)
    kind, par = compiled_motion(motion)
    breakpoints = np.asarray(motion.breakpoints, dtype=float)
    span, offsets = scenario.girder.length, np.concatenate([[0], np.cumsum(grid.counts)])
    for first, stop in ((0, grid.n_steps), (offsets[1], grid.n_steps), (offsets[1] + 3, None)):
        stop = min(grid.n_steps, first + 700) if stop is None else stop
        n = stop - first
        t = np.empty(n + 1)
        _grid_points(grid.edges, grid.counts, first, t)
        rows = []
        for full in (True, False):
            start, end = np.zeros((n, PLANAR_WIDTH)), np.zeros((n, PLANAR_WIDTH))
            start[:, : D_A + 1] = end[:, : D_A + 1] = np.nan  # what a chunk before left there
            on_span, restart = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
            _fill(kind, par, breakpoints, span, motion.monotone, first, t, start, end, on_span,
                  restart, full)  # fmt: skip
            rows.append((start, end, on_span, restart))
        (start, end, on_span, restart), (k_start, k_end, k_on, k_restart) = rows
        np.testing.assert_array_equal(k_end, end)
        np.testing.assert_array_equal(k_on, on_span)
        np.testing.assert_array_equal(k_restart, restart)
        np.testing.assert_array_equal(k_start[restart], start[restart])
        assert np.isnan(k_start[~restart, D_X]).all()


@settings(max_examples=60)
@given(
    steps=st.lists(st.floats(0.05, 3.0), min_size=1, max_size=5),
    dt=st.floats(0.004, 0.3),
    window=st.tuples(st.floats(0.0, 1.0), st.integers(1, 400)),
)
def test_grid_points_in_place_equal_the_grid(steps, dt, window):
    """The compiled grid points of any window of a grid are the bits of TimeGrid.points,
    whichever interval ends it starts and ends on."""
    from cranedyn.solve.sampling import _grid_points

    breakpoints = np.cumsum(steps)
    grid = TimeGrid.build(breakpoints, float(breakpoints[-1]), dt)
    first = int(window[0] * grid.n_steps)
    stop = min(grid.n_steps + 1, first + window[1])
    t = np.full(stop - first, np.nan)
    _grid_points(grid.edges, grid.counts, first, t)
    np.testing.assert_array_equal(t, grid.points(first, stop))
