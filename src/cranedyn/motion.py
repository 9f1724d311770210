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

import csv
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .errors import ScenarioError

if TYPE_CHECKING:
    from .scenario import Scenario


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
        Travel D (m); must be >= v_max t_a.
    """

    def __init__(
        self, profile: str, start: float, max_speed: float, accel_time: float, distance: float
    ):
        self.profile = profile
        self.start = start
        self.max_speed = max_speed
        self.accel_time = accel_time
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
        s_acc = np.clip(t / t_a, 0.0, 1.0)
        s_dec = np.clip((t - t_a - t_c) / t_a, 0.0, 1.0)
        al_a, nu_a, xi_a = _accel_shape(self.profile, s_acc)
        al_d, nu_d, xi_d = _accel_shape(self.profile, s_dec)
        x_cruise = v_max * t_a / 2
        x = np.select(
            [phase == 0, phase == 1, phase == 2],
            [
                v_max * t_a * xi_a,
                x_cruise + v_max * (t - t_a),
                x_cruise + v_max * t_c + v_max * t_a * (s_dec - xi_d),
            ],
            default=self.distance,
        )
        v = np.select(
            [phase == 0, phase == 1, phase == 2], [v_max * nu_a, v_max, v_max * (1 - nu_d)], 0.0
        )
        a = np.select([phase == 0, phase == 1, phase == 2], [a0 * al_a, 0.0, -a0 * al_d], 0.0)
        return Kinematics(self.start + x, v, a)


class UniformMotion(TrolleyMotion):
    """Constant speed from ``start`` for all time; the load may run off the span.

    The default duration ends when ``start + distance`` is reached. ``span`` (m) is used
    only to place breakpoints where the trolley enters or leaves the girder.
    """

    def __init__(self, start: float, speed: float, distance: float, span: float):
        self.start, self.speed = start, speed
        self.end_time = distance / speed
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
        self._x = CubicSpline(self.times, self.positions, bc_type=spline)
        self._v = self._x.derivative(1)
        self._a = self._x.derivative(2)
        self.end_time = float(self.times[-1])
        self.stop_time = self.end_time
        self.breakpoints = np.unique([0.0, float(self.times[0]), self.end_time])
        fine = np.linspace(self.times[0], self.times[-1], 20 * len(self.times) + 1)
        self.peak_acceleration = float(np.max(np.abs(self._a(fine))))

    def evaluate(self, t, side=-1):
        t = np.asarray(t, dtype=float)
        t0, t1 = self.times[0], self.times[-1]
        inside = (t > t0) & (t < t1) | ((t == t0) & (side > 0)) | ((t == t1) & (side < 0))
        tc = np.clip(t, t0, t1)
        x = self._x(tc)
        v = np.where(inside, self._v(tc), 0.0)
        a = np.where(inside, self._a(tc), 0.0)
        return Kinematics(x, v, a)


def read_table(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Read a CSV time table with a header row naming the columns ``time`` and ``position``.

    Returns times (s) and positions (m) as float arrays.
    """
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(f"motion.file: file '{path}' not found")
    try:
        with path.open(newline="") as fh:
            rows = [row for row in csv.reader(fh) if row and not row[0].lstrip().startswith("#")]
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"motion.file: cannot read '{path}': {exc}") from None
    if not rows:
        raise ScenarioError(f"motion.file: '{path}' is empty; expected columns time, position")
    header = [h.strip().lower() for h in rows[0]]
    if "time" not in header or "position" not in header:
        raise ScenarioError(
            f"motion.file: header {rows[0]!r} of '{path}' must name the columns 'time' (s) and "
            "'position' (m)"
        )
    it, ix = header.index("time"), header.index("position")
    times, positions = [], []
    for number, row in enumerate(rows[1:], start=2):
        try:
            times.append(float(row[it]))
            positions.append(float(row[ix]))
        except (ValueError, IndexError):
            raise ScenarioError(
                f"motion.file: line {number} of '{path}' ({','.join(row)!r}) is not two numbers "
                "time (s), position (m)"
            ) from None
    return np.array(times), np.array(positions)


def check_table(times: np.ndarray, positions: np.ndarray, span: float, where: str) -> None:
    """Raise ScenarioError unless the table is usable on a girder of length ``span`` (m)."""
    if len(times) < 2 or len(times) != len(positions):
        raise ScenarioError(
            f"{where}: needs at least 2 rows of equal length (got {len(times)} times and "
            f"{len(positions)} positions)"
        )
    bad = ~np.isfinite(times) | ~np.isfinite(positions)
    if bad.any():
        k = int(np.argmax(bad))
        raise ScenarioError(
            f"{where}: row {k + 1} (time {times[k]!r} s, position {positions[k]!r} m) is not "
            "finite; every value must be a finite number"
        )
    if times[0] < 0:
        raise ScenarioError(f"{where}: time = {times[0]!r} is not allowed: must be >= 0 (unit: s)")
    steps = np.diff(times)
    if (steps <= 0).any():
        k = int(np.argmax(steps <= 0))
        raise ScenarioError(
            f"{where}: time must be strictly increasing, but row {k + 2} has time "
            f"{times[k + 1]!r} after {times[k]!r} (unit: s)"
        )


def trolley_motion(scenario: Scenario) -> TrolleyMotion:
    """Build the trolley motion a scenario describes, input-shaped if ``motion.shaper`` asks.

    Raises ScenarioError if the motion would leave the span [0, L] (all profiles except
    ``uniform``) or if a time table is unusable.
    """
    base = _base_motion(scenario)
    kind = getattr(scenario.motion, "shaper", "none")
    if kind == "none":
        return base
    from .shaping import design_frequency, shaped_motion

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
        times, positions = read_table(m.file)
        where = f"motion.file '{m.file}'"
    else:
        times, positions = np.array(m.times, float), np.array(m.positions, float)
        where = "motion.times/positions"
    check_table(times, positions, span, where)
    motion = TableMotion(times, positions, m.spline)
    fine = np.linspace(times[0], times[-1], 20 * len(times) + 1)
    x = motion.evaluate(np.concatenate([times, fine])).x
    if x.min() < 0 or x.max() > span:
        worst = x.min() if x.min() < 0 else x.max()
        raise ScenarioError(
            f"{where}: the interpolated position reaches {worst:.6g}, outside the span "
            f"[0, {span}]; every position must stay on the girder (unit: m)"
        )
    return motion


def time_grid(breakpoints: np.ndarray, duration: float, dt: float) -> np.ndarray:
    """Step boundaries (s) from 0 to ``duration`` with every breakpoint on a boundary.

    Each interval between consecutive breakpoints is split into equal steps no longer than
    ``dt`` (s), so the steps are ``dt`` except for a slight shortening next to breakpoints.

    Returns
    -------
    ndarray, shape (n_steps + 1,)
    """
    edges = np.unique(
        np.concatenate([[0.0, duration], breakpoints[(breakpoints > 0) & (breakpoints < duration)]])
    )
    pieces = [np.array([0.0])]
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        # The tolerance keeps a breakpoint that is an exact multiple of dt from costing a step.
        count = max(1, math.ceil((hi - lo) / dt - 1e-9))
        pieces.append(np.linspace(lo, hi, count + 1)[1:])
    return np.concatenate(pieces)
