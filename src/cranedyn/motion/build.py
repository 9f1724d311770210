"""The trolley motion a scenario describes: its profile, input-shaped if asked."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .profiles import SymmetricMove, TrolleyMotion, UniformMotion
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
    kind = getattr(scenario.motion, "shaper", "none")
    if kind == "none":
        return base
    return shaped_motion(base, kind, design_frequency(scenario), scenario.motion.shaper_damping)


def _base_motion(scenario: Scenario) -> TrolleyMotion:
    """The profile's motion before any input shaping."""
    m, span = scenario.motion, scenario.girder.length
    start = m.start or 0.0
    if m.profile in ("constant", "ramp", "sine"):
        return SymmetricMove(m.profile, start, m.max_speed, m.accel_time, m.distance)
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
