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
from .jit_cache import follow_dependencies
from .reference import Drive

#: ids of the motions with a compiled twin
UNIFORM, CONSTANT, RAMP, SINE = range(4)
_PROFILE_IDS = {"constant": CONSTANT, "ramp": RAMP, "sine": SINE}

#: cached; division by zero gives inf as numpy does; no fast-math, so that the arithmetic is
#: numpy's, operation by operation. ``fastmath=False`` is said explicitly: numba lets a
#: function that leaves it unset inherit the fast-math flags of a compiled caller (the kernel's
#: ``_run_case`` calls these), and its grid points then differed from numpy's in the last bit.
_JIT = {"cache": True, "error_model": "numpy", "fastmath": False}
#: the helpers of the step loops: copied into their caller (numba IR inlining), so that the
#: compiler hoists what does not change from step to step (v_max/t_a, ...) out of the loop
#: and a step calls nothing; the operations, and so the bits, are the same
_INLINE = {**_JIT, "inline": "always"}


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


@njit(**_INLINE)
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


@njit(**_INLINE)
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
    """``TimeGrid.points(first, first + len(t))`` into ``t``, with the same arithmetic.

    One interval at a time: its inner points in a loop of their own (one multiply-add a point,
    which the compiler vectorises), then its end, exactly ``hi``."""
    p, before = 0, 0  # interval p, and the steps before it
    i, size = 0, t.size
    while i < size:
        while first + i > before + counts[p]:
            before += counts[p]
            p += 1
        lo, hi = edges[p], edges[p + 1]
        h = (hi - lo) / counts[p]  # the step of interval p: one division per interval
        last = min(size, before + counts[p] - first)  # the interval's end is t[last]
        for q in range(i, last):
            t[q] = (first + q - before) * h + lo
        i = max(i, last)
        if i < size:
            t[i] = hi
            i += 1


@njit(**_INLINE)
def _start_row(kind, par, t, k, start, restarts):
    """The trolley's columns of the start row of step ``k``: the motion at ``t[k]`` from the
    left (the end of the step before), but at a restart the acceleration from the right,
    after its jump."""
    x, v, a = _kinematics(kind, par, t[k], -1)
    start[k, D_X], start[k, D_V] = x, v
    start[k, D_A] = _kinematics(kind, par, t[k], 1)[2] if restarts else a


@njit(**_JIT)
def _fill(kind, par, breakpoints, span, monotone, first, t, start, end, on_span, restart,
          full=True):  # fmt: skip
    """The drive of the steps between the points ``t`` (already filled, increasing) into
    ``start``, ``end`` (shape (n, C)), ``on_span`` and ``restart`` (shape (n,)), as
    ``Drive.sample`` makes them; ``first`` is the grid index of ``t[0]``.

    With ``full`` every column of every row is written. Without, only what the kernel's step
    loop reads of the reused chunk arrays, whose other columns are zero already: the
    trolley's (x, v, a) in every end row, and in the start rows of the restarts only
    (``kernel._run`` reads a step's start row only when the step restarts; the other start
    rows keep what they held). Writing the zeros and the unread start rows was about half of
    the sampling's time.
    """
    n, columns = t.size - 1, start.shape[1]
    if full:
        for k in range(n):  # the inputs other than the trolley's: nothing happens
            for col in range(columns):
                start[k, col] = 0.0
                end[k, col] = 0.0
    # The end of every step, and whether the trolley is on the girder during it
    # (_on_span of reference.py: a motion that never turns back is between its step-end
    # positions; otherwise, or with an end off the open span, the midpoint decides).
    x0 = _kinematics(kind, par, t[0], -1)[0]
    inside0 = (0 < x0) & (x0 < span)
    for k in range(n):
        x1, v1, a1 = _kinematics(kind, par, t[k + 1], -1)
        end[k, D_X], end[k, D_V], end[k, D_A] = x1, v1, a1
        inside1 = (0 < x1) & (x1 < span)
        on = monotone & inside0 & inside1
        if not on:
            middle = _kinematics(kind, par, (t[k] + t[k + 1]) / 2, -1)[0]
            on = (0 < middle) & (middle < span)
        on_span[k] = on
        inside0 = inside1
    # np.isin(t, breakpoints): a step that starts on one restarts (the run's first always).
    # Both increase: each breakpoint is looked up in t (bisection), not each t[k] among them.
    restart[:] = False
    if full:
        for k in range(n):
            _start_row(kind, par, t, k, start, False)
    if first == 0 and n > 0:
        restart[0] = True
        _start_row(kind, par, t, 0, start, True)
    for b in breakpoints:
        k = np.searchsorted(t[:n], b)
        if k < n and t[k] == b:
            restart[k] = True
            _start_row(kind, par, t, k, start, True)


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


# The cache of the functions above follows what is compiled into them, not this file alone.
follow_dependencies(__name__)
