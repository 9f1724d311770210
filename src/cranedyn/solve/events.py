"""Locating an event inside a step: the first time an event function becomes positive.

Lift-off and a rope going slack or taut change the equations. The integrators test the
payload block's event functions ``c_i`` at the end of every step (``c_i <= 0`` while nothing
happens); when one is positive, :func:`locate` finds the sub-step length ``τ`` in ``(0, Δt]``
at which ``C(τ) = max_i c_i`` crosses zero, each trial being one Newmark step of length ``τ``
from the step's start. The step is then taken to the event, the block switches, and the rest
of the step restarts from the equations of motion, as at a motion breakpoint. The peak rope
force then does not depend on where the time grid falls.

The root is bracketed throughout (``C(lo) <= 0 < C(hi)``) and refined by the Illinois variant
of regula falsi (superlinear, never leaves the bracket); the event is placed at ``hi``, just
past the crossing, so that the switched block starts strictly inside its own region.
"""

from __future__ import annotations

from collections.abc import Callable

#: relative width (of the step) at which the bracket is small enough: an event time error of
#: 1e-12 Δt changes a force peak by ~1e-12 Δt ω relative, far below the integrator's error
RELATIVE_WIDTH = 1e-12
#: trial steps before giving up on refining (the bracket then still holds the root)
MAX_TRIALS = 200


def locate(condition: Callable[[float], float], dt: float, c_end: float) -> float:
    """The sub-step length τ (s), ``0 < τ <= dt``, just past the first zero of ``condition``.

    Parameters
    ----------
    condition : callable
        ``condition(τ)``: the largest event function after a step of length τ from the
        step's start (``<= 0`` there).
    dt : float
        The whole step (s).
    c_end : float
        ``condition(dt)``, ``> 0``.
    """
    lo, hi, c_lo, c_hi = 0.0, dt, None, c_end
    side = 0
    width = RELATIVE_WIDTH * dt
    for _ in range(MAX_TRIALS):
        if hi - lo <= width:
            break
        if c_lo is None or c_hi == c_lo:
            trial = 0.5 * (lo + hi)  # bisect until the start's side has a value
        else:
            trial = hi - c_hi * (hi - lo) / (c_hi - c_lo)
            # strictly inside the bracket, where regula falsi would stall on an end
            trial = min(max(trial, lo + 0.01 * (hi - lo)), hi - 0.01 * (hi - lo))
        c = condition(trial)
        if c > 0:
            hi, c_hi = trial, c
            if side == +1 and c_lo is not None:
                c_lo *= 0.5  # Illinois: the end kept twice has its value halved
            side = +1
        else:
            lo, c_lo = trial, c
            if side == -1:
                c_hi *= 0.5
            side = -1
    return hi
