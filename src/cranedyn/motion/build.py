"""The trolley motion a scenario describes: its profile, input-shaped if asked."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .profiles import MoveSequence, SCurveMove, SymmetricMove, TrolleyMotion, UniformMotion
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


#: the most steps one run may take: beyond this the time histories alone need gigabytes
