"""Time tables of trolley positions: reading the CSV file and checking the table and its
spline against the span."""

from __future__ import annotations

import csv
import re
from pathlib import Path

import numpy as np

from ..errors import ScenarioError
from .profiles import TableMotion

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
    field = f"motion.file = {_short(repr(str(path)), 300)}"
    if "\x00" in str(path):
        raise ScenarioError(
            f"{field} is not allowed: a file name cannot hold a null (NUL) character; expected "
            f"{_TABLE_FORMAT}"
        )
    try:
        is_dir, is_file = path.is_dir(), path.is_file()
    except (OSError, ValueError) as exc:
        # A name too long for the file system.
        reason = getattr(exc, "strerror", None) or str(exc)
        raise ScenarioError(
            f"{field} cannot be read ({reason}); expected {_TABLE_FORMAT}"
        ) from None
    if is_dir:
        raise ScenarioError(f"{field} is a directory; expected {_TABLE_FORMAT}")
    if not is_file:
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
    span: float | None,
    where: str,
    rows: list[str] | None = None,
) -> None:
    """Raise ScenarioError unless the time table is usable.

    Parameters
    ----------
    times, positions : ndarray, shape (n,)
        Times (s) and positions (m).
    span : float or None
        Girder length L (m): the positions must lie on [0, L]. Only the table's own positions
        are checked here; the spline between the rows is checked by :func:`trolley_motion`.
        None: any finite position (the bridge's runway, whose origin is arbitrary).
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
    outside = (positions < 0) | (positions > span) if span is not None else ()
    if np.any(outside):
        k = int(np.argmax(outside))
        raise ScenarioError(
            f"{where}: position {float(positions[k])!r} on {name[k]} is not allowed: must "
            f"lie on the span [0, {span:g}] (unit: m)"
        )


def table_motion(times, positions, spline: str, where: str) -> TableMotion:
    """The TableMotion of a checked table; a spline that is not finite (times so close
    together that its slopes overflow) is a ScenarioError naming the closest rows."""
    try:
        with np.errstate(all="ignore"):
            motion = TableMotion(times, positions, spline)
            finite = bool(np.isfinite(motion._x.c).all())
    except ValueError:
        finite = False
    if not finite:
        steps = np.diff(np.asarray(times, float))
        k = int(np.argmin(steps))
        raise ScenarioError(
            f"{where}: times {float(times[k])!r} and {float(times[k + 1])!r} s (rows {k + 1} and "
            f"{k + 2}) are {float(steps[k]):.3g} s apart, too close for the cubic spline (its "
            "speed would not be finite); must be farther apart (unit: s)"
        )
    return motion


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
    ends_later = duration is not None and duration > float(motion.times[-1])
    check_rest_edges(motion, "motion.spline", "the trolley", ends_later)


def check_rest_edges(motion: TableMotion, key: str, mover: str, ends_later: bool) -> None:
    """A table's mover rests before the first and after the last row: arriving there with
    speed would stop it dead (a jump in speed, an unbounded acceleration that no step sees).
    The start at t = 0 may have speed (nothing comes before it); the end is checked when the
    run may go on past the last row (``ends_later``: a duration is given, or another axis
    may move longer); a run that ends at or before it never sees the stop."""
    t0, t1 = float(motion.times[0]), float(motion.times[-1])
    edges = [t0] if t0 > 0 else []
    if ends_later:
        edges.append(t1)
    scale = max(float(np.ptp(motion.positions)) / (t1 - t0), 1e-300)
    for edge in edges:
        speed = float(motion._v(edge))
        if abs(speed) > 1e-9 * scale:
            raise ScenarioError(
                f"{key} = '{motion.spline}' is not allowed for this table: the spline's "
                f"speed at t = {edge:.6g} s is {speed:.3g} m/s, but {mover} rests before the "
                "first and after the last row; use spline = 'clamped' (unit: m/s)"
            )
