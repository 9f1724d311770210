"""Prescribed trolley motion: position, speed and acceleration as functions of time.

Profiles ``constant``, ``ramp`` and ``sine`` share the paper's symmetric layout: accelerate for
``t_a``, cruise for ``t_c``, decelerate for ``t_a`` (mirror image), rest. With
``a_0 = v_max / t_a``, each reaches ``v_max`` at ``t_a`` after covering ``v_max t_a / 2``, so the
travel ``D = v_max (t_a + t_c)`` is the same for all three. ``uniform`` runs at constant speed
for all time, and ``table`` interpolates a user time table with a cubic spline.

Every motion lists its *breakpoints*: times where the acceleration jumps or kinks. The time
grid puts step boundaries on them, and the integrator restarts the acceleration there from the
one-sided limit (``side=+1``), which keeps Newmark second order on every profile.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Kinematics:
    """Trolley position x (m), speed v (m/s) and acceleration a (m/s²); arrays of one shape."""

    x: np.ndarray
    v: np.ndarray
    a: np.ndarray


class TrolleyMotion:
    """Base class of the motion profiles.

    Attributes
    ----------
    breakpoints : ndarray, shape (k,)
        Times (s) where the acceleration is not smooth, sorted, including 0.
    end_time : float
        The move's natural end (s): the default simulated duration.
    stop_time : float or None
        Time (s) from which the trolley stays at rest, or None if it never stops.
    """

    breakpoints: np.ndarray
    end_time: float
    stop_time: float | None

    def evaluate(self, t: np.ndarray | float, side: int = -1) -> Kinematics:
        """Kinematics at times ``t`` (s).

        ``side`` picks the one-sided limit at a breakpoint: -1 from the left (the end of the
        step arriving there), +1 from the right (the start of the step leaving it).
        """
        raise NotImplementedError


def _accel_shape(profile: str, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Normalised acceleration phase for ``s = τ/t_a`` in [0, 1].

    Returns (α, ν, ξ) with a = a_0 α, v = v_max ν, x = v_max t_a ξ; ν(1) = 1, ξ(1) = 1/2.
    """
    if profile == "constant":
        return np.ones_like(s), s, s**2 / 2
    if profile == "ramp":
        first = s < 0.5
        alpha = np.where(first, 4 * s, 4 * (1 - s))
        nu = np.where(first, 2 * s**2, 4 * s - 2 * s**2 - 1)
        xi = np.where(first, 2 * s**3 / 3, 2 * s**2 - 2 * s**3 / 3 - s + 1 / 6)
        return alpha, nu, xi
    if profile == "sine":
        return (
            math.pi / 2 * np.sin(math.pi * s),
            (1 - np.cos(math.pi * s)) / 2,
            (s - np.sin(math.pi * s) / math.pi) / 2,
        )
    raise ValueError(profile)


#: peak acceleration of each profile in units of a_0 = v_max / t_a
PEAK_FACTOR = {"constant": 1.0, "ramp": 2.0, "sine": math.pi / 2}


class SymmetricMove(TrolleyMotion):
    """Accelerate / cruise / decelerate with the constant, ramp or sine acceleration curve.

    Parameters
    ----------
    profile : {"constant", "ramp", "sine"}
    start : float
        Position at t = 0 (m).
    max_speed : float
        Cruise speed v_max (m/s).
    accel_time : float
        Duration t_a of the acceleration (and of the deceleration) phase (s).
    distance : float
        Travel D (m), |D| >= v_max t_a; negative for a move toward x = 0 (the mirror image:
        position, speed and acceleration change sign, the times do not).
    """

    def __init__(
        self, profile: str, start: float, max_speed: float, accel_time: float, distance: float
    ):
        self.profile = profile
        self.start = start
        self.max_speed = max_speed
        self.accel_time = accel_time
        self.direction = -1.0 if distance < 0 else 1.0
        distance = abs(distance)
        self.cruise_time = max(distance / max_speed - accel_time, 0.0)
        self.distance = distance
        t_a, t_c = accel_time, self.cruise_time
        self.end_time = 2 * t_a + t_c
        self.stop_time = self.end_time
        self.peak_acceleration = PEAK_FACTOR[profile] * max_speed / accel_time
        points = [0.0, t_a, t_a + t_c, self.end_time]
        if profile == "ramp":
            points += [t_a / 2, t_a + t_c + t_a / 2]
        self.breakpoints = np.unique(np.array(points))

    def evaluate(self, t, side=-1):
        t = np.asarray(t, dtype=float)
        t_a, t_c, v_max = self.accel_time, self.cruise_time, self.max_speed
        a0 = v_max / t_a
        edges = np.array([t_a, t_a + t_c, self.end_time])
        # Phase 0 accelerate, 1 cruise, 2 decelerate, 3 rest; at an edge the side decides.
        phase = np.searchsorted(edges, t, side="right" if side > 0 else "left")
        phase = np.where(t < 0, 0, phase)
        x = np.full(t.shape, float(self.distance))  # phase 3: at rest at the end
        v = np.zeros(t.shape)
        a = np.zeros(t.shape)
        x_cruise = v_max * t_a / 2
        # Each phase's formula only where it applies: sampling long grids stays cheap.
        for p in (0, 1, 2):
            here = phase == p
            if not here.any():
                continue
            tp = t[here]
            if p == 0:
                s = np.clip(tp / t_a, 0.0, 1.0)
                alpha, nu, xi = _accel_shape(self.profile, s)
                x[here], v[here], a[here] = v_max * t_a * xi, v_max * nu, a0 * alpha
            elif p == 1:
                x[here], v[here] = x_cruise + v_max * (tp - t_a), v_max
            else:
                s = np.clip((tp - t_a - t_c) / t_a, 0.0, 1.0)
                alpha, nu, xi = _accel_shape(self.profile, s)
                x[here] = x_cruise + v_max * t_c + v_max * t_a * (s - xi)
                v[here], a[here] = v_max * (1 - nu), -a0 * alpha
        d = self.direction
        return Kinematics(self.start + d * x, d * v, d * a)


class UniformMotion(TrolleyMotion):
    """Constant speed from ``start`` for all time; the load may run off the span.

    The default duration ends when ``start + distance`` is reached; a negative distance runs
    toward x = 0 (at the speed -|speed|). ``span`` (m) is used only to place breakpoints where
    the trolley enters or leaves the girder.
    """

    def __init__(self, start: float, speed: float, distance: float, span: float):
        speed = -abs(speed) if distance < 0 else abs(speed)
        self.start, self.speed = start, speed
        self.end_time = abs(distance) / abs(speed)
        self.stop_time = None
        self.peak_acceleration = 0.0
        crossings = [(edge - start) / speed for edge in (0.0, span)]
        self.breakpoints = np.unique([0.0] + [c for c in crossings if c > 0])

    def evaluate(self, t, side=-1):
        t = np.asarray(t, dtype=float)
        return Kinematics(
            self.start + self.speed * t, np.full_like(t, self.speed), np.zeros_like(t)
        )


class TableMotion(TrolleyMotion):
    """A user time table of positions, interpolated by a cubic spline.

    Velocity and acceleration are the spline's first and second derivatives, so the three
    are consistent. Before the first and after the last time the trolley rests at the first
    and last position.

    Parameters
    ----------
    times : array, shape (n,)
        Strictly increasing times (s), n >= 2.
    positions : array, shape (n,)
        Trolley positions (m).
    spline : {"clamped", "natural", "not-a-knot"}
        End conditions; ``clamped`` sets zero speed at both ends.
    """

    def __init__(self, times, positions, spline: str = "clamped"):
        from scipy.interpolate import CubicSpline

        self.times = np.asarray(times, dtype=float)
        self.positions = np.asarray(positions, dtype=float)
        self.spline = spline
        self._x = CubicSpline(self.times, self.positions, bc_type=spline)
        self._v = self._x.derivative(1)
        self._a = self._x.derivative(2)
        self.end_time = float(self.times[-1])
        self.stop_time = self.end_time
        self.breakpoints = np.unique([0.0, float(self.times[0]), self.end_time])
        # A cubic's acceleration is linear on each interval, so its extremes sit on the rows.
        self.peak_acceleration = float(np.max(np.abs(self._a(self.times))))

    def evaluate(self, t, side=-1):
        t = np.asarray(t, dtype=float)
        t0, t1 = self.times[0], self.times[-1]
        inside = (t > t0) & (t < t1) | ((t == t0) & (side > 0)) | ((t == t1) & (side < 0))
        tc = np.clip(t, t0, t1)
        x = self._x(tc)
        v = np.where(inside, self._v(tc), 0.0)
        a = np.where(inside, self._a(tc), 0.0)
        return Kinematics(x, v, a)
