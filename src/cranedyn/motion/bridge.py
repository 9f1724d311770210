"""The bridge's travel along the runway, and the crane's motion on both axes.

The bridge (``[bridge]``) moves with the trolley's own machinery: the same profiles
(:func:`.build.single_move`), time tables (:mod:`.tables`) and input shapers
(:func:`.shapers.shaped_motion`); ``start_time`` delays the move by a one-impulse "shaper"
(:class:`.shapers.ShapedMotion` with ``A = [1]``, ``t = [start_time]``). The bridge's position Y
is measured from where it stands at t = 0 (Y(0) = 0 unless a table says otherwise).

:class:`CraneMotion` carries both axes for the integrators: it *is* the trolley's motion
(``evaluate`` returns the trolley's kinematics, so everything that reads a trolley motion is
unchanged) with the bridge's beside it, and the union of their breakpoints, their common end
and the time both have stopped.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from .build import run_duration, single_move, trolley_motion
from .profiles import Kinematics, TrolleyMotion
from .shapers import ShapedMotion, design_frequency, shaped_motion
from .tables import check_rest_edges, check_table, table_motion

if TYPE_CHECKING:
    from ..scenario import Scenario


class CraneMotion(TrolleyMotion):
    """The trolley's motion and the bridge's, on one clock.

    Parameters
    ----------
    trolley, bridge : TrolleyMotion
        Position along the girder x_c(t) (m) and along the runway Y(t) (m).

    ``breakpoints`` is the union of both; ``end_time`` the later end; ``stop_time`` the time
    from which both rest (None if either never stops). A bridge that never moves (a table of
    one position) adds none of its times: the run is then the trolley's alone, step for step.
    """

    def __init__(self, trolley: TrolleyMotion, bridge: TrolleyMotion):
        self.trolley, self.bridge = trolley, bridge
        still = getattr(bridge, "peak_acceleration", None) == 0.0
        axes = (trolley,) if still else (trolley, bridge)
        self.breakpoints = np.unique(np.concatenate([m.breakpoints for m in axes]))
        self.end_time = max(m.end_time for m in axes)
        stops = [m.stop_time for m in axes]
        self.stop_time = None if None in stops else max(stops)
        self.monotone = trolley.monotone
        self.peak_acceleration = getattr(trolley, "peak_acceleration", None)

    def evaluate(self, t, side=-1) -> Kinematics:
        """The trolley's kinematics (the bridge's: :meth:`evaluate_bridge`)."""
        return self.trolley.evaluate(t, side)

    def evaluate_bridge(self, t, side=-1) -> Kinematics:
        """The bridge's Y (m), Ẏ (m/s), Ÿ (m/s²) at times ``t`` (s)."""
        return self.bridge.evaluate(t, side)


def bridge_motion(scenario: Scenario) -> TrolleyMotion | None:
    """The bridge's motion of a scenario's ``[bridge]`` section (None without one), input-shaped
    if ``bridge.shaper`` asks and delayed by ``bridge.start_time``."""
    b = scenario.bridge
    if b is None:
        return None
    if b.profile == "table":
        times, positions = np.array(b.times, float), np.array(b.positions, float)
        where = "bridge.times/positions"
        # the model knows no end of the runway, and Y's origin is arbitrary (only Ẏ and Ÿ
        # enter the equations): any finite position, of either sign, as a profile's move
        check_table(times, positions, None, where)
        return table_motion(times, positions, b.spline, where)
    base = single_move(b, 0.0, b.distance)
    if b.shaper != "none":
        frequency = design_frequency(scenario, base, b)
        base = shaped_motion(base, b.shaper, frequency, b.shaper_damping, b.shaper_tolerance)
    if b.start_time > 0:
        base = ShapedMotion(base, [1.0], [b.start_time])
    return base


def crane_motion(scenario: Scenario) -> TrolleyMotion:
    """The motion the integrators are given: the trolley's (:func:`.build.trolley_motion`),
    or, with a ``[bridge]`` section, a :class:`CraneMotion` of both axes."""
    trolley = trolley_motion(scenario)
    bridge = bridge_motion(scenario)
    if bridge is None:
        return trolley
    motion = CraneMotion(trolley, bridge)
    if scenario.bridge.profile == "table":
        # as the trolley's table: the bridge may not arrive at rest with speed, when the run
        # goes on past its last row (a duration, or the trolley or the hoist moving longer)
        end = run_duration(scenario, motion)
        ends_later = end is not None and end > float(bridge.times[-1])
        check_rest_edges(bridge, "bridge.spline", "the bridge", ends_later)
    return motion
