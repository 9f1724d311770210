"""The prescribed hoist motion: the unstretched rope length l(t) and its rates.

A hoist reels rope in (raising, ``l`` shortens) or pays it out (lowering). Its profiles are the
trolley's: ``constant``, ``ramp`` and ``sine`` accelerate for ``accel_time``, run at ``speed``
and decelerate (the same :class:`~cranedyn.motion.profiles.SymmetricMove` shapes, started at
``start_time``); ``table`` is a clamped cubic spline through a time table of lengths (the same
:class:`~cranedyn.motion.profiles.TableMotion`); ``none`` holds the length.

Speeds and distances are the hook's, i.e. the load's: with several rope falls the drum turns
faster, but ``l`` is the hook-to-trolley length the payload hangs on.

:meth:`RopeLength.evaluate` returns a :class:`~cranedyn.motion.profiles.Kinematics` whose
``x, v, a`` are ``l`` (m), ``l̇`` (m/s) and ``l̈`` (m/s²). Nothing here knows which payload
model hangs on the rope: any model with a rope length reads the same three numbers per step.
"""

from __future__ import annotations

import numpy as np

from .profiles import Kinematics, SymmetricMove, TableMotion


class RopeLength:
    """The unstretched rope length l(t) (m) of a scenario's hoist.

    Attributes
    ----------
    breakpoints : ndarray, shape (k,)
        Times (s) where l̈ jumps or kinks; the time grid puts step boundaries on them.
    end_time : float
        When the hoist stops for good (s); 0 for a hoist that never moves.
    initial : float
        l(0) (m).
    """

    def __init__(self, initial: float):
        self.initial = float(initial)
        self.breakpoints = np.array([0.0])
        self.end_time = 0.0

    @property
    def moves(self) -> bool:
        """Whether the length changes at all."""
        return False

    def evaluate(self, t, side: int = -1) -> Kinematics:
        """``l, l̇, l̈`` at times ``t`` (s); ``side`` picks the one-sided limit at a breakpoint
        (-1 from the left, +1 from the right), as :meth:`TrolleyMotion.evaluate`."""
        t = np.asarray(t, dtype=float)
        return Kinematics(np.full(t.shape, self.initial), np.zeros(t.shape), np.zeros(t.shape))

    def extremes(self) -> tuple[float, float]:
        """Shortest and longest rope length (m) over all time."""
        return self.initial, self.initial

    @property
    def max_speed(self) -> float:
        """The largest hook speed |l̇| (m/s): the steady hoisting speed v_h,max."""
        return 0.0


class ProfileHoist(RopeLength):
    """A symmetric hoist move (constant, ramp or sine acceleration) from ``start_time``.

    Parameters
    ----------
    profile : {"constant", "ramp", "sine"}
    initial : float
        l(0) (m).
    speed : float
        Hook speed (m/s) at cruise, positive when raising (the rope shortens).
    accel_time : float
        Acceleration (and deceleration) time (s).
    distance : float
        Rope reeled in (m), of the sign of ``speed``.
    start_time : float
        When the hoist starts (s); it rests before.
    """

    def __init__(self, profile, initial, speed, accel_time, distance, start_time=0.0):
        super().__init__(initial)
        self.start_time = float(start_time)
        self.sign = 1.0 if speed > 0 else -1.0
        self.move = SymmetricMove(profile, 0.0, abs(speed), accel_time, abs(distance))
        self.breakpoints = np.unique(
            np.concatenate([[0.0], self.start_time + self.move.breakpoints])
        )
        self.end_time = self.start_time + self.move.end_time
        self.reeled = self.sign * abs(distance)

    @property
    def moves(self) -> bool:
        return True

    def evaluate(self, t, side=-1):
        t = np.asarray(t, dtype=float)
        tau = t - self.start_time
        # Before the start the hoist rests; the move's own formulas hold from tau = 0 on.
        before = (tau < 0) | ((tau == 0) & (side < 0))
        k = self.move.evaluate(np.where(before, 0.0, tau), side=side)
        reeled = np.where(before, 0.0, k.x)
        return Kinematics(
            self.initial - self.sign * reeled,
            np.where(before, 0.0, -self.sign * k.v),
            np.where(before, 0.0, -self.sign * k.a),
        )

    def extremes(self):
        final = self.initial - self.reeled
        return min(self.initial, final), max(self.initial, final)

    @property
    def max_speed(self):
        return self.move.max_speed


class TableHoist(RopeLength):
    """Rope lengths (m) at times (s) through a clamped cubic spline (at rest at both ends).

    Before the first and after the last row the length rests at the first and last value.
    """

    def __init__(self, times, lengths):
        self.table = TableMotion(times, lengths, "clamped")
        super().__init__(float(self.table.evaluate(np.array([0.0])).x[0]))
        self.breakpoints = self.table.breakpoints
        self.end_time = self.table.end_time

    @property
    def moves(self) -> bool:
        return True

    def evaluate(self, t, side=-1):
        return self.table.evaluate(t, side)

    def extremes(self):
        # The spline's extremes lie on the rows or where its speed is zero.
        turns = self.table._v.roots(extrapolate=False)
        t = np.concatenate([self.table.times, turns[np.isfinite(turns)]])
        values = self.table._x(t)
        return float(values.min()), float(values.max())

    @property
    def max_speed(self):
        # |l̇| of a cubic spline peaks on the rows or where l̈ = 0.
        turns = self.table._a.roots(extrapolate=False)
        t = np.concatenate([self.table.times, turns[np.isfinite(turns)]])
        return float(np.abs(self.table._v(t)).max())


def rope_length(scenario) -> RopeLength:
    """The rope length a scenario's ``[hoist]`` section prescribes (checked by the scenario)."""
    h, l0 = scenario.hoist, scenario.payload.cable_length
    if h.profile == "none":
        return RopeLength(l0)
    if h.profile == "table":
        return TableHoist(np.array(h.times, float), np.array(h.lengths, float))
    return ProfileHoist(h.profile, l0, h.speed, h.accel_time, h.distance, h.start_time or 0.0)
