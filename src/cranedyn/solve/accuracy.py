"""An accuracy instead of a time step: step doubling on the second-order Newmark scheme.

``simulation.tolerance`` asks for a relative accuracy of the two quantities a crane study
reads first, the max midspan deflection and the residual swing amplitude, and the simulated
φ2 (first peak) and φ3 of a lift-off or a release (:data:`CONTROLLED`). The run is repeated
on a sequence of steps ``h_0, h_0/2, h_0/4, ...`` (each grid keeps every motion breakpoint
on a step boundary, :class:`~cranedyn.motion.TimeGrid`) until the estimated error of the
last run is within the tolerance; that run is the result. ``simulation.error_estimate``
estimates the error of a run at the given dt from runs at 2 dt, 4 dt and 8 dt.

The estimate. For a second-order scheme the error of a quantity at step h is ``C h²`` once h
is small enough, so the difference ``d`` between the runs at h and 2h is three times the error
at h (Richardson). The quantities here are maxima over a run of several girder modes, and
before every mode that matters is resolved the differences fall erratically and change sign
(docs/performance.md shows sequences): two runs can agree by chance while both are off. The
estimate therefore takes the largest of the last three differences, each scaled to the finest
step by the second-order rate (``d_h``, ``d_2h / 4``, ``d_4h / 16``), and multiplies it by
:data:`SAFETY`; in the asymptotic range that is 9 times the Richardson estimate. On 62 Frýba
and moving-mass cases (speed ratios 0.1-0.9, 1-9 modes, tolerances 1e-3 to 1e-5) it was never
below the true error; with a factor of 1 or 2 it was in 2-9 cases
(tests/validation/test_tolerance.py checks the published cases).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from ..errors import SimulationError
from ..motion import MAX_STEPS
from ..motion.swing import pendulum_frequency, rope_stiffness, swing_length

#: summary keys whose relative error the tolerance bounds
#: (and, in a lift-off or a release run, the simulated dynamic factors φ2 and φ3, which are
#: None and skipped elsewhere)
CONTROLLED = (
    "max_midspan_deflection_m",
    "residual_swing_amplitude_rad",
    "phi2_first_peak",
    "phi3_simulated",
)

#: factor on the largest scaled difference (see the module docstring)
SAFETY = 3.0

#: differences used by the estimate (finest first), hence runs: one more
DEPTH = 3

#: the residual swing's error is relative to the larger of itself and this share of the
#: largest swing angle: a move that cancels the swing (an input shaper) leaves a residual near
#: zero whose relative error would otherwise ask for an arbitrarily small step
RESIDUAL_FLOOR = 0.01

#: steps of the coarsest run per shortest natural period (girder fundamental, pendulum, rope)
STEPS_PER_PERIOD = 16

#: ``run(dt)`` -> the scenario's Result at step dt (s)
Runner = Callable[[float], Any]


def estimated_error(summaries: Sequence[Mapping[str, Any]]) -> float:
    """Estimated relative error of the last of runs whose steps halve from one to the next.

    Parameters
    ----------
    summaries
        The summaries of two or more runs, coarsest first, each at half the step of the one
        before.

    Returns
    -------
    float
        The largest estimated relative error of the :data:`CONTROLLED` quantities (0 when the
        model has none of them, e.g. no swing and no stop).
    """
    worst = 0.0
    last = summaries[-1]
    for key in CONTROLLED:
        values = [s.get(key) for s in summaries]
        if any(v is None for v in values):
            continue  # no residual swing: the trolley never stops within the run
        scale = abs(values[-1])
        if key == "residual_swing_amplitude_rad":
            scale = max(scale, RESIDUAL_FLOOR * abs(last.get("max_abs_swing_angle_rad") or 0.0))
        if scale == 0.0:
            continue  # a model without swing: the quantity is zero at every step
        finest_first = [abs(b - a) for a, b in zip(values[:-1], values[1:], strict=True)][::-1]
        bound = max(d / 4**i for i, d in enumerate(finest_first[:DEPTH]))
        worst = max(worst, SAFETY * bound / scale)
    return worst


def initial_step(scenario, duration: float) -> float:
    """The coarsest step (s) of the sequence: :data:`STEPS_PER_PERIOD` steps in the shortest
    of the girder's unloaded fundamental period, the swing period and the rope's bounce period
    (whichever the model has), and at most 1/16 of the run."""
    from ..model.girder import ModalGirder

    periods = [2 * math.pi / float(ModalGirder.from_scenario(scenario).omega[0]), duration]
    if scenario.simulation.model in ("pendulum", "elastic_pendulum"):
        g = scenario.simulation.gravity
        periods.append(2 * math.pi / pendulum_frequency(g, swing_length(scenario)))
    k = rope_stiffness(scenario)
    if k is not None:
        periods.append(2 * math.pi * math.sqrt(scenario.payload.mass / k))
    return min(periods) / STEPS_PER_PERIOD


def run_to_tolerance(scenario, duration: float, run: Runner, steps_at: Callable[[float], int]):
    """The run whose estimated error is within ``simulation.tolerance``.

    Parameters
    ----------
    scenario
        With ``simulation.tolerance`` set.
    duration
        The run's duration (s).
    run
        ``run(dt)`` -> Result at step dt (s).
    steps_at
        ``steps_at(dt)`` -> the number of steps a run at dt (s) takes.

    Returns
    -------
    Result
        The accepted run, with ``stats["estimated_error"]`` and ``stats["dt"]``.

    Raises
    ------
    SimulationError
        The tolerance needs more than :data:`~cranedyn.motion.MAX_STEPS` steps.
    """
    tol = scenario.simulation.tolerance
    dt = initial_step(scenario, duration)
    summaries: list[dict[str, Any]] = []
    error = math.inf
    while True:
        if steps_at(dt) > MAX_STEPS:
            raise SimulationError(
                f"simulation.tolerance = {tol!r} is not reached within {MAX_STEPS} steps "
                f"(estimated error {error:.3g} at dt = {2 * dt:.3g} s); ask for a larger "
                "tolerance or a shorter simulation.duration",
                float("nan"),
            )
        try:
            result = run(dt)
        except SimulationError:
            # A step too coarse for Newton or for stability: no level yet, refine.
            summaries = []
            dt /= 2
            continue
        summaries.append(result.summary())
        if len(summaries) >= 3:
            error = estimated_error(summaries[-(DEPTH + 1) :])
            if error <= tol:
                # A new stats dict (not an update in place): it resets the cached summary.
                result.stats = {**result.stats, "estimated_error": error}
                return result
        dt /= 2


def run_with_estimate(scenario, run: Runner) -> Any:
    """The run at ``simulation.dt`` with ``stats["estimated_error"]`` from runs at 8, 4 and 2
    times the step (the coarse runs cost less than the run itself)."""
    dt = scenario.simulation.dt
    summaries: list[dict[str, Any]] = []
    for factor in (8, 4, 2):
        try:
            summaries.append(run(dt * factor).summary())
        except SimulationError:
            summaries = []  # too coarse to run: estimate from the finer runs only
    result = run(dt)
    summaries.append(result.summary())
    # None when even 2 dt cannot be run: there is nothing to compare with.
    error = estimated_error(summaries) if len(summaries) >= 2 else None
    result.stats = {**result.stats, "estimated_error": error}
    return result
