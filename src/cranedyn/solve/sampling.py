"""The drive of a kernel chunk, sampled straight into the batch's arrays.

The kernel runs the cases of a batch one chunk of steps at a time (:func:`kernel.run_many`);
for each chunk every case needs its grid points and the drive rows at the start and the end of
every step, exactly as :meth:`cranedyn.solve.reference.Drive.sample` makes them. Sampled in
numpy into fresh arrays, one case at a time, and then joined into the compiled call's arrays,
that cost about a fifth of the kernel's own time. Here the grid points and, for the motions
with a compiled twin (the ``constant``, ``ramp`` and ``sine`` moves and ``uniform`` motion,
the profiles of :mod:`cranedyn.motion.profiles`), the whole drive are written by one compiled
call into arrays the kernel reuses; any other motion is sampled by ``Drive.sample`` and copied
in.

The twins use the same formulas in the same order as the numpy ``evaluate`` of each motion:
the grid points are the same bits, the kinematics the same to round-off (numpy's and the C
library's sine may differ in the last bits). ``tests/test_drive_sampling.py`` compares them.
numba is imported only where a kernel run is asked for (from :mod:`cranedyn.solve.kernel`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..model.drive import D_A, D_V, D_X
from ..motion.profiles import SymmetricMove, UniformMotion
from .reference import Drive

#: ids of the motions with a compiled twin
UNIFORM, CONSTANT, RAMP, SINE = range(4)
_PROFILE_IDS = {"constant": CONSTANT, "ramp": RAMP, "sine": SINE}

#: cached; division by zero gives inf as numpy does; no fast-math, so that the arithmetic is
#: numpy's, operation by operation. ``fastmath=False`` is said explicitly: numba lets a
#: function that leaves it unset inherit the fast-math flags of a compiled caller (the kernel's
#: ``_run_case`` calls these), and its grid points then differed from numpy's in the last bit.
_JIT = {"cache": True, "error_model": "numpy", "fastmath": False}


def compiled_motion(motion) -> tuple[int, tuple[float, ...]] | None:
    """``(id, parameters)`` of a motion that has a compiled twin, or None.

    The parameters, a tuple of 7 floats (not an array: numba reference-counts an array at
    every call of a helper that takes it): for a symmetric move its start (m), direction
    (±1), v_max (m/s), t_a, t_c, the end time (s) and the travel |D| (m); for uniform motion
    its start (m) and signed speed (m/s). Only these exact classes qualify: a subclass may
    evaluate differently.
    """
    if type(motion) is SymmetricMove:
        m = motion
        par = (m.start, m.direction, m.max_speed, m.accel_time, m.cruise_time, m.end_time)
        return _PROFILE_IDS[m.profile], tuple(float(p) for p in (*par, m.distance))
    if type(motion) is UniformMotion:
        return UNIFORM, (float(motion.start), float(motion.speed), 0.0, 0.0, 0.0, 0.0, 0.0)
    return None


@njit(**_JIT)
def _shape(kind, s):
    """``_accel_shape`` of :mod:`cranedyn.motion.profiles`: (α, ν, ξ) at s = τ/t_a."""
    if kind == CONSTANT:
        return 1.0, s, s * s / 2
    if kind == RAMP:
        if s < 0.5:
            return 4 * s, 2 * (s * s), 2 * math.pow(s, 3.0) / 3
        return (
            4 * (1 - s),
            4 * s - 2 * (s * s) - 1,
            2 * (s * s) - 2 * math.pow(s, 3.0) / 3 - s + 1 / 6,
        )
    return (
        math.pi / 2 * math.sin(math.pi * s),
        (1 - math.cos(math.pi * s)) / 2,
        (s - math.sin(math.pi * s) / math.pi) / 2,
    )


@njit(**_JIT)
def _kinematics(kind, par, t, side):
    """(x, v, a) of the motion at time ``t`` (s); ``side`` as in ``TrolleyMotion.evaluate``."""
    start = par[0]
    if kind == UNIFORM:
        return start + par[1] * t, par[1], 0.0
    direction, v_max, t_a, t_c, end, distance = par[1], par[2], par[3], par[4], par[5], par[6]
    a0 = v_max / t_a
    # phase 0 accelerate, 1 cruise, 2 decelerate, 3 rest; at an edge the side decides
    phase = 0
    for edge in (t_a, t_a + t_c, end):
        if edge < t or (side > 0 and edge == t):
            phase += 1
    if t < 0:
        phase = 0
    x, v, a = distance, 0.0, 0.0
    x_cruise = v_max * t_a / 2
    if phase == 0:
        s = min(max(t / t_a, 0.0), 1.0)
        alpha, nu, xi = _shape(kind, s)
        x, v, a = v_max * t_a * xi, v_max * nu, a0 * alpha
    elif phase == 1:
        x, v = x_cruise + v_max * (t - t_a), v_max
    elif phase == 2:
        s = min(max((t - t_a - t_c) / t_a, 0.0), 1.0)
        alpha, nu, xi = _shape(kind, s)
        x = x_cruise + v_max * t_c + v_max * t_a * (s - xi)
        v, a = v_max * (1 - nu), -a0 * alpha
    return start + direction * x, direction * v, direction * a


@njit(**_JIT)
def _grid_points(edges, counts, first, t):
    """``TimeGrid.points(first, first + len(t))`` into ``t``, with the same arithmetic."""
    p, before = 0, 0  # interval p, and the steps before it
    lo, hi = edges[0], edges[1]
    h = (hi - lo) / counts[0]  # the step of interval p: one division per interval
    for i in range(t.size):
        j = first + i
        while j > before + counts[p]:
            before += counts[p]
            p += 1
            lo, hi = edges[p], edges[p + 1]
            h = (hi - lo) / counts[p]
        local = j - before
        t[i] = hi if local == counts[p] else local * h + lo


@njit(**_JIT)
def _fill(kind, par, breakpoints, span, monotone, first, t, start, end, on_span, restart,
          clear=True):  # fmt: skip
    """The drive of the steps between the points ``t`` (already filled) into ``start``,
    ``end`` (shape (n, C)), ``on_span`` and ``restart`` (shape (n,)), as ``Drive.sample``
    makes them; ``first`` is the grid index of ``t[0]``. With ``clear`` every column is
    written; without, only the trolley's (x, v, a), the others being zero already (the
    kernel's reused chunk arrays: a third of the sampling's time is these zeros)."""
    n, columns = t.size - 1, start.shape[1]
    x0, v0, a0 = _kinematics(kind, par, t[0], -1)
    j = 0  # the first breakpoint not before t[k] (t increases)
    for k in range(n):
        x1, v1, a1 = _kinematics(kind, par, t[k + 1], -1)
        # np.isin(t, breakpoints): a step that starts on one restarts (the run's first always)
        while j < breakpoints.size and breakpoints[j] < t[k]:
            j += 1
        restart[k] = (k == 0 and first == 0) or (j < breakpoints.size and breakpoints[j] == t[k])
        if clear:
            for col in range(columns):  # the inputs other than the trolley's: nothing happens
                start[k, col] = 0.0
                end[k, col] = 0.0
        start[k, D_X], start[k, D_V] = x0, v0
        start[k, D_A] = _kinematics(kind, par, t[k], 1)[2] if restart[k] else a0
        end[k, D_X], end[k, D_V], end[k, D_A] = x1, v1, a1
        # _on_span of reference.py: a motion that never turns back is between its step-end
        # positions; otherwise (or with an end off the open span) the midpoint decides
        on = monotone and 0 < x0 < span and 0 < x1 < span
        if not on:
            middle = _kinematics(kind, par, (t[k] + t[k + 1]) / 2, -1)[0]
            on = 0 < middle < span
        on_span[k] = on
        x0, v0, a0 = x1, v1, a1


def sample_into(motion, grid, span: float, first: int, t, start, end, on_span, restart) -> None:
    """Sample the drive of grid points ``first .. first + len(t) - 1`` into the given arrays.

    Parameters
    ----------
    motion : TrolleyMotion
    grid : TimeGrid
    span : float
        Girder length L (m).
    first : int
        Grid index of the first point.
    t : ndarray, shape (n + 1,)
        Receives the grid points (s).
    start, end : ndarray, shape (n, C)
        Receive the drive rows at the start and the end of each step.
    on_span, restart : ndarray of bool, shape (n,)
        Receive whether the trolley is on the girder during each step and whether the step
        starts at a breakpoint (the run's first step always does; a chunk's first only on a
        breakpoint).
    """
    _grid_points(grid.edges, grid.counts, first, t)
    compiled = compiled_motion(motion)
    if compiled is not None:
        kind, par = compiled
        breakpoints = np.ascontiguousarray(motion.breakpoints, dtype=float)
        monotone = bool(getattr(motion, "monotone", False))
        _fill(kind, par, breakpoints, float(span), monotone, first, t, start, end, on_span, restart)
        return
    drive = Drive.sample(motion, t, span)
    start[:], end[:], on_span[:] = drive.start, drive.end, drive.on_span
    restart[:] = drive.restart
    # Drive.sample marks its first step as a restart; only a real breakpoint is one.
    restart[0] = first == 0 or bool(np.isin(t[0], motion.breakpoints))
