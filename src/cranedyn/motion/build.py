"""The trolley motion a scenario describes: its profile, input-shaped if asked."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .hoist import rope_length
from .profiles import (
    MoveSequence,
    RestMotion,
    SCurveMove,
    SymmetricMove,
    TrolleyMotion,
    UniformMotion,
)
from .shapers import design_frequency, shaped_motion
from .tables import _check_table_path, check_table, read_table, table_motion

if TYPE_CHECKING:
    from ..scenario import Scenario


def trolley_motion(scenario: Scenario) -> TrolleyMotion:
    """Build the trolley motion a scenario describes, input-shaped if ``motion.shaper`` asks.

    Raises ScenarioError if the motion would leave the span [0, L] (all profiles except
    ``uniform``) or if a time table is unusable.
    """
    base = _base_motion(scenario)
    m = scenario.motion
    if m.shaper == "none":
        return base
    frequency = design_frequency(scenario, base)
    return shaped_motion(base, m.shaper, frequency, m.shaper_damping, m.shaper_tolerance)


def single_move(m, start: float, distance: float) -> TrolleyMotion:
    """One rest-to-rest move of profile ``m.profile`` (constant, ramp, sine or scurve) with
    the speed, acceleration time or limits of ``m`` (``motion`` or a ``motion.moves`` entry)
    over ``distance`` (m; negative toward x = 0) from ``start`` (m)."""
    if m.profile == "scurve":
        return SCurveMove(start, m.max_speed, m.max_accel, m.max_jerk, distance)
    return SymmetricMove(m.profile, start, m.max_speed, m.accel_time, distance)


def _base_motion(scenario: Scenario) -> TrolleyMotion:
    """The profile's motion before any input shaping."""
    m, span = scenario.motion, scenario.girder.length
    start = m.start or 0.0
    if m.moves is not None:
        moves = [single_move(move, 0.0, abs(move.distance)) for move in m.moves]
        signs = [1.0 if move.distance > 0 else -1.0 for move in m.moves]
        return MoveSequence(start, moves, signs, [move.dwell for move in m.moves])
    if m.profile == "none":
        return RestMotion(start)
    if m.profile in ("constant", "ramp", "sine", "scurve"):
        return single_move(m, start, m.distance)
    if m.profile == "uniform":
        return UniformMotion(start, m.max_speed, m.distance, span)
    if m.file is not None:
        times, positions, rows = read_table(m.file)
        where = f"motion.file = '{m.file}'"
    else:
        times, positions = np.array(m.times, float), np.array(m.positions, float)
        rows = [f"row {k + 1}" for k in range(len(times))]
        where = "motion.times/positions"
    check_table(times, positions, span, where, rows)
    motion = table_motion(times, positions, m.spline, where)
    _check_table_path(motion, span, where, scenario.simulation.duration)
    return motion


def run_duration(scenario, trolley: TrolleyMotion | None = None) -> float | None:
    """The simulated time (s): ``simulation.duration``, or by default until both the trolley
    and the hoist have stopped; None when nothing moves and no duration is given."""
    if scenario.simulation.duration is not None:
        return scenario.simulation.duration
    trolley = trolley_motion(scenario) if trolley is None else trolley
    end = max(trolley.end_time, rope_length(scenario).end_time)
    return end if end > 0 else None


def grid_breakpoints(scenario, trolley: TrolleyMotion | None = None) -> np.ndarray:
    """Every time (s) a step must end on: the trolley's and the hoist's breakpoints and the
    release of part of the load (``payload.release_time``)."""
    trolley = trolley_motion(scenario) if trolley is None else trolley
    times = [trolley.breakpoints, rope_length(scenario).breakpoints]
    if scenario.payload.release_time is not None:
        times.append(np.array([scenario.payload.release_time]))
    return np.unique(np.concatenate(times))
