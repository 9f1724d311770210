"""Prescribed trolley motion: position, speed and acceleration as functions of time.

Profiles ``constant``, ``ramp`` and ``sine`` share the paper's symmetric layout: accelerate for
``t_a``, cruise for ``t_c``, decelerate for ``t_a`` (mirror image), rest. With
``a_0 = v_max / t_a``, each reaches ``v_max`` at ``t_a`` after covering ``v_max t_a / 2``, so the
travel ``D = v_max (t_a + t_c)`` is the same for all three. ``scurve`` is the jerk-limited
seven-segment profile of industrial drives (:class:`SCurveMove`). ``uniform`` runs at constant
speed for all time, and ``table`` interpolates a user time table with a cubic spline.
:class:`MoveSequence` chains moves, each with its own profile and signed distance, with rests
between them.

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
    #: True if the trolley never turns back: x(t) is monotone, so between two times it lies
    #: between its positions at them (the drive sampling uses it)
    monotone: bool = False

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

    The speed never changes sign (every curve's acceleration phase is >= 0), so the move is
    :attr:`~TrolleyMotion.monotone`.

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
        self.monotone = True

    def evaluate(self, t, side=-1):
        t = np.asarray(t, dtype=float)
        t_a, t_c, v_max = self.accel_time, self.cruise_time, self.max_speed
        a0 = v_max / t_a
        edges = np.array([t_a, t_a + t_c, self.end_time])
        # Phase 0 accelerate, 1 cruise, 2 decelerate, 3 rest; at an edge the side decides.
        if t.ndim == 1 and t.size > 1 and not (t[1:] < t[:-1]).any():
            # Sorted times (a time grid): each phase is a slice, found by bisection.
            cuts = np.searchsorted(t, edges, side="left" if side > 0 else "right").tolist()
            bounds = [0, *cuts]
            phases = [slice(bounds[p], bounds[p + 1]) for p in (0, 1, 2)]
        else:
            phase = np.searchsorted(edges, t, side="right" if side > 0 else "left")
            phase = np.where(t < 0, 0, phase)
            phases = [phase == p for p in (0, 1, 2)]
        x = np.full(t.shape, float(self.distance))  # phase 3: at rest at the end
        v = np.zeros(t.shape)
        a = np.zeros(t.shape)
        x_cruise = v_max * t_a / 2
        # Each phase's formula only where it applies: sampling long grids stays cheap.
        for p, here in enumerate(phases):
            tp = t[here]
            if tp.size == 0:
                continue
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
        self.monotone = True

    def evaluate(self, t, side=-1):
        t = np.asarray(t, dtype=float)
        return Kinematics(
            self.start + self.speed * t, np.full_like(t, self.speed), np.zeros_like(t)
        )


class RestMotion(TrolleyMotion):
    """The trolley stands still at ``start`` (m): for hoisting, lift-off and release alone.

    It has no natural end (``end_time`` 0: the run's length comes from the hoist or from
    ``simulation.duration``) and rests from t = 0.
    """

    def __init__(self, start: float):
        self.start = start
        self.end_time = 0.0
        self.stop_time = 0.0
        self.peak_acceleration = 0.0
        self.breakpoints = np.array([0.0])

    def evaluate(self, t, side=-1):
        t = np.asarray(t, dtype=float)
        return Kinematics(np.full(t.shape, float(self.start)), np.zeros(t.shape), np.zeros(t.shape))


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


@dataclass(frozen=True)
class SCurveTimes:
    """Segment times of a seven-segment (jerk-limited) move, closed form.

    The acceleration phase is jerk +j for ``jerk_time``, zero jerk at the peak acceleration for
    ``hold_time``, jerk −j for ``jerk_time``; then a cruise of ``cruise_time`` at
    ``peak_speed``; the deceleration phase mirrors the acceleration phase.

    Attributes
    ----------
    jerk_time, hold_time, cruise_time : float
        T_j, T_a, T_c (s).
    peak_speed, peak_accel, jerk : float
        Reached speed (m/s), acceleration (m/s²) and the jerk used (m/s³).
    """

    jerk_time: float
    hold_time: float
    cruise_time: float
    peak_speed: float
    peak_accel: float
    jerk: float

    @property
    def accel_phase(self) -> float:
        """T_1 = 2 T_j + T_a (s), the duration of the acceleration (and deceleration) phase."""
        return 2 * self.jerk_time + self.hold_time

    @property
    def move_time(self) -> float:
        """2 T_1 + T_c (s)."""
        return 2 * self.accel_phase + self.cruise_time


def scurve_times(distance: float, max_speed: float, max_accel: float, max_jerk: float):
    """The fastest seven-segment move over ``distance`` (m) within the three limits.

    With ``T_j = A/J`` and ``T_a = V/A − A/J`` when ``V J >= A²`` (else ``T_j = √(V/J)``,
    ``T_a = 0``), the acceleration phase lasts ``T_1 = 2T_j + T_a`` and covers ``V T_1 / 2``.
    A distance shorter than ``V T_1`` cannot reach V; the peak speed v then solves
    ``D = v T_1(v)``: ``v = (−A²/J + √(A⁴/J² + 4AD))/2`` if that is >= A²/J (the peak
    acceleration is still A), else ``v = (D√J/2)^(2/3)``.
    """
    d, vmax, amax, jmax = float(distance), float(max_speed), float(max_accel), float(max_jerk)

    def phase(v: float) -> tuple[float, float]:
        if v * jmax >= amax * amax:
            return amax / jmax, v / amax - amax / jmax
        return math.sqrt(v / jmax), 0.0

    tj, ta = phase(vmax)
    if d >= vmax * (2 * tj + ta):
        v = vmax
    else:
        ratio = amax * amax / jmax
        v = (-ratio + math.sqrt(ratio * ratio + 4 * amax * d)) / 2
        if v < ratio:
            v = (d * math.sqrt(jmax) / 2) ** (2 / 3)
        tj, ta = phase(v)
    t1 = 2 * tj + ta
    cruise = max(d / v - t1, 0.0)
    return SCurveTimes(tj, ta, cruise, v, jmax * tj, jmax)


class SCurveMove(TrolleyMotion):
    """The jerk-limited seven-segment move (:func:`scurve_times`): the fastest move over
    ``distance`` (m) from ``start`` (m) with speed, acceleration and jerk at most
    ``max_speed`` (m/s), ``max_accel`` (m/s²) and ``max_jerk`` (m/s³). The acceleration is
    continuous and piecewise linear; its breakpoints are the segment boundaries. A negative
    distance is the mirror image, toward x = 0 (``distance`` keeps the size, ``direction``
    the sign)."""

    def __init__(
        self, start: float, max_speed: float, max_accel: float, max_jerk: float, distance: float
    ):
        self.direction = -1.0 if distance < 0 else 1.0
        distance = abs(distance)
        self.start, self.distance = start, distance
        self.segments = scurve_times(distance, max_speed, max_accel, max_jerk)
        tt = self.segments
        self.max_speed = tt.peak_speed
        t1 = tt.accel_phase
        self.end_time = self.stop_time = tt.move_time
        self.peak_acceleration = tt.peak_accel
        self.peak_jerk = tt.jerk if tt.jerk_time > 0 else 0.0
        inner = [0.0, tt.jerk_time, tt.jerk_time + tt.hold_time, t1]
        self.breakpoints = np.unique(np.array(inner + [t1 + tt.cruise_time + b for b in inner]))

    def _phase(self, tau: np.ndarray):
        """(x, v, a) of the acceleration phase at ``tau`` in [0, T_1]."""
        tt = self.segments
        j, tj, ta = tt.jerk, tt.jerk_time, tt.hold_time
        ap, v1, x1 = j * tj, j * tj**2 / 2, j * tj**3 / 6
        v2, x2 = v1 + ap * ta, x1 + v1 * ta + ap * ta**2 / 2
        u1 = np.clip(tau, 0.0, tj)
        u2 = np.clip(tau - tj, 0.0, ta)
        u3 = np.clip(tau - tj - ta, 0.0, tj)
        first, hold = tau <= tj, tau <= tj + ta
        a = np.where(first, j * u1, np.where(hold, ap, ap - j * u3))
        v = np.where(
            first, j * u1**2 / 2, np.where(hold, v1 + ap * u2, v2 + ap * u3 - j * u3**2 / 2)
        )
        x = np.where(
            first,
            j * u1**3 / 6,
            np.where(
                hold,
                x1 + v1 * u2 + ap * u2**2 / 2,
                x2 + v2 * u3 + ap * u3**2 / 2 - j * u3**3 / 6,
            ),
        )
        return x, v, a

    def evaluate(self, t, side=-1):
        # The acceleration is continuous, so the side of a breakpoint does not matter.
        t = np.asarray(t, dtype=float)
        tt = self.segments
        t1, vp = tt.accel_phase, tt.peak_speed
        decel = t1 + tt.cruise_time  # the deceleration starts here
        xa, va, aa = self._phase(np.clip(t, 0.0, t1))
        xd, vd, ad = self._phase(np.clip(t - decel, 0.0, t1))
        # Past the acceleration phase: its distance v_p T_1 / 2, then the peak speed, minus
        # what the mirrored deceleration phase has taken off.
        after = vp * t1 / 2 + vp * (np.clip(t, t1, None) - t1) - xd
        accelerating, cruising = t <= t1, t <= decel
        x = np.where(accelerating, xa, after)
        v = np.where(accelerating, va, np.where(cruising, vp, vp - vd))
        a = np.where(accelerating, aa, np.where(cruising, 0.0, -ad))
        x = np.where(t >= tt.move_time, self.distance, x)
        v = np.where(t >= tt.move_time, 0.0, v)
        a = np.where(t >= tt.move_time, 0.0, a)
        d = self.direction
        return Kinematics(self.start + d * x, d * v, d * a)


def local_time(t: np.ndarray, delay: float, breakpoints: np.ndarray, scale: float) -> np.ndarray:
    """``t − delay`` (s), snapped onto a breakpoint of the delayed motion within ``scale`` (s).

    ``delay + b − delay`` is not always ``b`` in floating point, and the one-sided limit at an
    acceleration jump must be taken on the right side of it.
    """
    tau = t - delay
    near = np.abs(np.subtract.outer(tau, breakpoints))
    if near.size:
        hit = near.min(axis=-1) <= scale
        if np.any(hit):
            tau = np.where(hit, breakpoints[near.argmin(axis=-1)], tau)
    return tau


class MoveSequence(TrolleyMotion):
    """Moves one after the other, each from rest to rest, with a rest (``dwell``) after each.

    Parameters
    ----------
    start : float
        Position at t = 0 (m).
    moves : list of TrolleyMotion
        Each starts at rest at t = 0 from position 0 and stops (``stop_time`` not None) after
        travelling ``|distance|`` in +x.
    signs : list of {+1, -1}
        The direction of each move.
    dwells : list of float
        Rest after each move (s); the last one extends the default duration.
    """

    def __init__(self, start: float, moves, signs, dwells):
        self.start = float(start)
        self.moves, self.signs = list(moves), [float(s) for s in signs]
        self.dwells = [float(d) for d in dwells]
        starts, clock = [], 0.0
        for move, dwell in zip(self.moves, self.dwells, strict=True):
            starts.append(clock)
            clock += move.stop_time + dwell
        self.starts = np.array(starts)
        self.stop_time = float(self.starts[-1] + self.moves[-1].stop_time)
        self.end_time = self.stop_time + self.dwells[-1]
        self.breakpoints = np.unique(
            np.concatenate(
                [[0.0, self.end_time]]
                + [t0 + m.breakpoints for t0, m in zip(self.starts, self.moves, strict=True)]
            )
        )
        self.distance = sum(s * m.distance for s, m in zip(self.signs, self.moves, strict=True))
        self.peak_acceleration = max(m.peak_acceleration for m in self.moves)
        ends = np.cumsum([s * m.distance for s, m in zip(self.signs, self.moves, strict=True)])
        #: position (m) after each move
        self.stops = self.start + ends

    def evaluate(self, t, side=-1):
        t = np.asarray(t, dtype=float)
        x, v, a = np.full(t.shape, self.start), np.zeros(t.shape), np.zeros(t.shape)
        scale = 1e-9 * max(1.0, self.end_time)
        for t0, move, sign in zip(self.starts, self.moves, self.signs, strict=True):
            tau = local_time(t, t0, move.breakpoints, scale)
            before = (tau < 0) | ((tau == 0) & (side < 0))
            k = move.evaluate(np.where(before, 0.0, tau), side=side)
            x += sign * np.where(before, 0.0, k.x)
            v += sign * np.where(before, 0.0, k.v)
            a += sign * np.where(before, 0.0, k.a)
        return Kinematics(x, v, a)
