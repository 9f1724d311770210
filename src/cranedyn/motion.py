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
import re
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


_TABLE_FORMAT = "a CSV file with a header row naming the columns time (s) and position (m)"


def _column_name(header: str) -> str:
    """``" Time (s)"`` -> ``time``: case, spaces and a unit in brackets do not matter."""
    return re.sub(r"\s*[\(\[].*$", "", header.strip().lower())


def read_table(path: str | Path) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Read a CSV time table.

    The first row that is not blank and not a ``#`` comment is the header; it names the
    columns ``time`` (s) and ``position`` (m), in any order and case, optionally with a unit in
    brackets (``time (s)``). Other columns are ignored.

    Returns
    -------
    times, positions : ndarray, shape (n,)
        Times (s) and positions (m).
    lines : list of str, length n
        Where each row came from (``"line 3"``), for error messages.
    """
    path = Path(path)
    field = f"motion.file = '{path}'"
    if path.is_dir():
        raise ScenarioError(f"{field} is a directory; expected {_TABLE_FORMAT}")
    if not path.is_file():
        raise ScenarioError(
            f"{field}: file not found; expected {_TABLE_FORMAT} (a relative path is taken "
            "from the scenario file's folder)"
        )
    rows: list[tuple[int, list[str]]] = []
    try:
        # utf-8-sig: spreadsheet programs often start a CSV file with a byte-order mark.
        with path.open(newline="", encoding="utf-8-sig") as fh:
            reader = csv.reader(fh)
            for row in reader:
                if any(cell.strip() for cell in row) and not row[0].lstrip().startswith("#"):
                    rows.append((reader.line_num, row))
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise ScenarioError(f"{field} cannot be read ({exc}); expected {_TABLE_FORMAT}") from None
    if not rows:
        raise ScenarioError(f"{field} is empty; expected {_TABLE_FORMAT}")
    line, header = rows[0]
    names = [_column_name(h) for h in header]
    if "time" not in names or "position" not in names:
        raise ScenarioError(
            f"{field}: header {_short(','.join(header))!r} on line {line} is not allowed: must "
            "name the columns 'time' (s) and 'position' (m), e.g. 'time,position'"
        )
    it, ix = names.index("time"), names.index("position")
    times, positions, lines = [], [], []
    for line, row in rows[1:]:
        try:
            times.append(float(row[it]))
            positions.append(float(row[ix]))
        except (ValueError, IndexError):
            raise ScenarioError(
                f"{field}: line {line} {_short(','.join(row))!r} is not allowed: must hold two "
                "numbers, time (s) and position (m)"
            ) from None
        lines.append(f"line {line}")
    return np.array(times), np.array(positions), lines


def _short(text: str, limit: int = 40) -> str:
    return text if len(text) <= limit else text[: limit - 3] + "..."


def check_table(
    times: np.ndarray,
    positions: np.ndarray,
    span: float,
    where: str,
    rows: list[str] | None = None,
) -> None:
    """Raise ScenarioError unless the time table is usable.

    Parameters
    ----------
    times, positions : ndarray, shape (n,)
        Times (s) and positions (m).
    span : float
        Girder length L (m). Only the table's own positions are checked here; the spline
        between the rows is checked by :func:`trolley_motion`.
    where : str
        The table's name in messages, e.g. ``motion.file = 'path'``.
    rows : list of str, optional
        Each row's name in messages (default ``row 1``, ``row 2``, ...).
    """
    times, positions = np.asarray(times, float), np.asarray(positions, float)
    if len(times) != len(positions):
        raise ScenarioError(
            f"{where}: {len(times)} times and {len(positions)} positions is not allowed: must "
            "have one position (m) for every time (s)"
        )
    if len(times) < 2:
        raise ScenarioError(
            f"{where}: {len(times)} row(s) is not allowed: must have at least 2 rows of time (s) "
            "and position (m)"
        )
    name = rows if rows is not None else [f"row {k + 1}" for k in range(len(times))]
    bad = ~np.isfinite(times) | ~np.isfinite(positions)
    if bad.any():
        k = int(np.argmax(bad))
        raise ScenarioError(
            f"{where}: {name[k]} (time {float(times[k])!r} s, position {float(positions[k])!r} m) "
            "is not allowed: must be finite numbers"
        )
    if times[0] < 0:
        raise ScenarioError(
            f"{where}: time {float(times[0])!r} on {name[0]} is not allowed: must be >= 0 (unit: s)"
        )
    steps = np.diff(times)
    if (steps <= 0).any():
        k = int(np.argmax(steps <= 0))
        raise ScenarioError(
            f"{where}: time {float(times[k + 1])!r} on {name[k + 1]} after "
            f"{float(times[k])!r} on {name[k]} is not allowed: times must be strictly "
            "increasing (unit: s)"
        )
    outside = (positions < 0) | (positions > span)
    if outside.any():
        k = int(np.argmax(outside))
        raise ScenarioError(
            f"{where}: position {float(positions[k])!r} on {name[k]} is not allowed: must lie "
            f"on the span [0, {span:g}] (unit: m)"
        )


def _check_table_path(motion: TableMotion, span: float, where: str, duration: float | None):
    """The spline between the rows must stay on the span, and must not jump at rest."""
    # Between rows the position's extremes are where the spline's speed is zero.
    turns = motion._v.roots(extrapolate=False)
    t = np.concatenate([motion.times, turns[np.isfinite(turns)]])
    x = motion._x(t)
    k = int(np.argmin(x)) if x.min() < 0 else int(np.argmax(x))
    if x[k] < 0 or x[k] > span:
        raise ScenarioError(
            f"{where}: the spline through the rows reaches x = {x[k]:.6g} m at t = {t[k]:.6g} s, "
            f"which is not allowed: the path must stay on the span [0, {span:g}] (unit: m); add "
            "rows where it overshoots"
        )
    # The trolley rests before the first and after the last row; arriving there with speed
    # would stop it dead (an unbounded acceleration).
    t0, t1 = float(motion.times[0]), float(motion.times[-1])
    edges = [t0] if t0 > 0 else []
    if duration is not None and duration > t1:
        edges.append(t1)
    scale = max(float(np.ptp(motion.positions)) / (t1 - t0), 1e-300)
    for edge in edges:
        speed = float(motion._v(edge))
        if abs(speed) > 1e-9 * scale:
            raise ScenarioError(
                f"motion.spline = '{motion.spline}' is not allowed for this table: the spline's "
                f"speed at t = {edge:.6g} s is {speed:.3g} m/s, but the trolley rests before the "
                "first and after the last row; use spline = 'clamped' (unit: m/s)"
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
        times, positions, rows = read_table(m.file)
        where = f"motion.file = '{m.file}'"
    else:
        times, positions = np.array(m.times, float), np.array(m.positions, float)
        rows = [f"row {k + 1}" for k in range(len(times))]
        where = "motion.times/positions"
    check_table(times, positions, span, where, rows)
    motion = TableMotion(times, positions, m.spline)
    _check_table_path(motion, span, where, scenario.simulation.duration)
    return motion


#: the most steps one run may take: beyond this the time histories alone need gigabytes
MAX_STEPS = 20_000_000


def check_step_count(breakpoints: np.ndarray, duration: float, dt: float) -> None:
    """Raise ScenarioError if a ``duration`` (s) at step ``dt`` (s) needs over MAX_STEPS steps."""
    count = duration / dt + len(breakpoints)
    if not count <= MAX_STEPS:
        raise ScenarioError(
            f"simulation.dt = {dt!r} is not allowed for a duration of {duration:.6g} s: it needs "
            f"{count:.3g} steps, more than {MAX_STEPS}; must be >= {duration / MAX_STEPS:.3g} "
            "(unit: s), or shorten simulation.duration"
        )


@dataclass(frozen=True)
class TimeGrid:
    """Step boundaries from 0 to the duration with every breakpoint on a boundary, each
    interval between breakpoints split into equal steps no longer than ``dt``. The points are
    not stored: any slice of them is made on demand, so a long run never holds all of its step
    boundaries at once.

    Attributes
    ----------
    edges : ndarray, shape (p + 1,)
        0, the breakpoints inside the run, and the duration (s).
    counts : ndarray of int, shape (p,)
        Equal steps between consecutive edges.
    """

    edges: np.ndarray
    counts: np.ndarray

    @classmethod
    def build(cls, breakpoints: np.ndarray, duration: float, dt: float) -> TimeGrid:
        """The grid from 0 to ``duration`` (s) with steps <= ``dt`` (s) and every breakpoint
        on a boundary; raises ScenarioError beyond :data:`MAX_STEPS` steps."""
        check_step_count(breakpoints, duration, dt)
        edges = np.unique(
            np.concatenate(
                [[0.0, duration], breakpoints[(breakpoints > 0) & (breakpoints < duration)]]
            )
        )
        # The tolerance keeps a breakpoint that is an exact multiple of dt from costing a step.
        counts = [
            max(1, math.ceil((hi - lo) / dt - 1e-9))
            for lo, hi in zip(edges[:-1], edges[1:], strict=True)
        ]
        return cls(edges, np.array(counts, dtype=np.int64))

    @property
    def n_steps(self) -> int:
        return int(self.counts.sum())

    @property
    def duration(self) -> float:
        return float(self.edges[-1])

    def points(self, first: int, stop: int) -> np.ndarray:
        """Grid points ``first .. stop - 1`` (s), shape (stop - first,).

        Point ``i`` of an interval ``[lo, hi]`` of ``c`` steps is ``lo + i (hi - lo)/c``
        (the formula of ``np.linspace``), and exactly ``hi`` at ``i = c``.
        """
        offsets = np.concatenate([[0], np.cumsum(self.counts)])
        out = np.empty(stop - first)
        j = first
        while j < stop:  # one interval at a time: point j >= 1 lies in (offsets[p], offsets[p+1]]
            p = max(int(np.searchsorted(offsets, j, side="left")) - 1, 0)
            end = min(stop, int(offsets[p + 1]) + 1)
            lo, hi, count = self.edges[p], self.edges[p + 1], self.counts[p]
            local = np.arange(j - offsets[p], end - offsets[p])
            values = local * ((hi - lo) / count) + lo
            if local[-1] == count:
                values[-1] = hi
            out[j - first : end - first] = values
            j = end
        return out
