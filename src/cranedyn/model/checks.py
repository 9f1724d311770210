"""Warnings about a run: input that is unphysical or under-resolved, said in one line each.

A warning never stops a run; it is a :class:`RunWarning` with a stable ``code`` (listed in the
summary's ``warnings``) and a one-line ``message`` (printed on stderr by the command line).

Codes
-----
``wheel_lift_off``
    The wheel load went negative: the trolley would lift off the girder (the model assumes it
    stays on the rail).
``slack_rope``
    The rope tension went negative: a real rope would go slack (the rigid cable of
    ``pendulum`` pushes; the elastic rope of ``elastic_pendulum`` is compressed).
``dt_too_coarse_swing``, ``dt_too_coarse_modes``, ``dt_too_coarse_lateral_modes``
    The time step lets Newmark's period error of the swing, of the highest retained girder
    mode, or of the highest lateral girder mode (``simulation.lateral_modes``), exceed
    ``simulation.accuracy``.
``deflection_limit_exceeded``
    L / δ_max is below ``girder.deflection_limit_ratio``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .girder import ModalGirder


@dataclass(frozen=True)
class RunWarning:
    """One warning: a stable ``code`` and a one-line ``message``."""

    code: str
    message: str

    def __str__(self) -> str:
        return f"{self.code}: {self.message}"


def newmark_period_error(omega_dt, gamma: float = 0.5, beta: float = 0.25) -> np.ndarray:
    """Relative period error ``T̄/T − 1`` of the Newmark method on an undamped oscillator.

    ``omega_dt`` is Ω = ωΔt (array or scalar). The free response of Newmark(γ, β) on
    ``ü + ω² u = 0`` is ``λⁿ`` with λ the roots of ``λ² − 2A₁λ + A₂ = 0``,
    ``A₁ = 1 − (γ + ½)Ω² / (2D)``, ``A₂ = 1 − (γ − ½)Ω² / D``, ``D = 1 + βΩ²`` (Hilber and
    Hughes 1978; Hughes, The Finite Element Method, 9.3). With λ = r e^{±iΩ̄} the numerical
    period is 2πΔt/Ω̄, so the error is Ω/Ω̄ − 1, with ``cos Ω̄ = A₁/√A₂``. For γ = ½, β = ¼
    this is ``(Ω/2) / arctan(Ω/2) − 1 ≈ Ω²/12``. Real roots (no oscillation left) give inf.
    """
    w = np.asarray(omega_dt, dtype=float)
    d = 1 + beta * w**2
    a1 = 1 - (gamma + 0.5) * w**2 / (2 * d)
    a2 = 1 - (gamma - 0.5) * w**2 / d
    with np.errstate(invalid="ignore", divide="ignore"):
        c = a1 / np.sqrt(a2)
        error = np.where(np.abs(c) < 1, w / np.arccos(np.clip(c, -1, 1)) - 1, np.inf)
    return np.where(w == 0, 0.0, error)


@functools.lru_cache(maxsize=256)
def _period_errors(omega_dt: tuple[float, ...], gamma: float, beta: float) -> np.ndarray:
    """:func:`newmark_period_error` at each Ω of ``omega_dt``, made once: the cases of a sweep
    mostly share their girder modes, often their swing, and their step."""
    errors = newmark_period_error(np.array(omega_dt), gamma, beta)
    errors.flags.writeable = False  # shared by every caller
    return errors


@functools.lru_cache(maxsize=256)
def largest_step(omega: float, accuracy: float, gamma: float, beta: float) -> float:
    """The largest Δt (s) for which the period error at ``omega`` (rad/s) is <= ``accuracy``."""
    # The error grows monotonically with Ω up to the loss of oscillation (below Ω = 2π, where
    # Ω̄ reaches π for the trapezoidal rule at Ω → ∞, and sooner for γ > ½), so the points of
    # a grid below the accuracy are a prefix of it: six grids of 1024 intervals narrow the
    # bracket by 2⁶⁰, to the last bit. (This feeds a warning's message; scipy.optimize's
    # brentq would add a tenth of a second of import to a run's start-up.)
    lo, hi = 0.0, 1.0
    while newmark_period_error(hi, gamma, beta) < accuracy and hi < 1e6:
        lo, hi = hi, 2 * hi
    for _ in range(6):
        grid = np.linspace(lo, hi, 1025)
        below = int(np.count_nonzero(newmark_period_error(grid, gamma, beta) < accuracy))
        lo, hi = grid[max(below - 1, 0)], grid[min(below, 1024)]
    return float(lo) / omega


def time_step_warnings(scenario, dt: float | None = None) -> list[RunWarning]:
    """``dt_too_coarse_swing``, ``dt_too_coarse_modes`` and ``dt_too_coarse_lateral_modes``
    for a scenario at the step ``dt`` (s; default ``simulation.dt``)."""
    sim = scenario.simulation
    accuracy, dt = sim.accuracy, sim.dt if dt is None else dt
    gamma, beta = sim.newmark_gamma, sim.newmark_beta
    out = []
    if sim.model in ("pendulum", "elastic_pendulum"):
        # the swing's linear frequency on a rigid support; the girder barely changes it
        omega = math.sqrt(sim.gravity / scenario.payload.cable_length)
        error = float(_period_errors((omega * dt,), gamma, beta)[0])
        if error > accuracy:
            out.append(
                RunWarning(
                    "dt_too_coarse_swing",
                    f"simulation.dt = {dt:g} s is too coarse for the swing (period "
                    f"{2 * math.pi / omega:.3g} s): its period error is {error:.2g}, more than "
                    f"simulation.accuracy = {accuracy:g}; dt <= "
                    f"{largest_step(omega, accuracy, gamma, beta):.2g} s resolves it",
                )
            )
    omega = ModalGirder.from_scenario(scenario).omega
    out.extend(_modes_warning("dt_too_coarse_modes", "", "modes", omega, dt, sim))
    if getattr(sim, "lateral_modes", 0):
        from .lateral import lateral_girder

        omega_z = lateral_girder(scenario).omega
        out.extend(
            _modes_warning(
                "dt_too_coarse_lateral_modes", "lateral ", "lateral_modes", omega_z, dt, sim
            )
        )
    return out


def _modes_warning(code: str, kind: str, key: str, omega, dt: float, sim) -> list[RunWarning]:
    """``code`` if the highest of the girder modes ``omega`` (rad/s, ascending) is not resolved
    at ``dt`` (s): the message names the resolved ones, ``simulation.<key>`` that keeps them and
    the dt that resolves them all; ``kind`` ("" or "lateral ") names the set."""
    accuracy, gamma, beta = sim.accuracy, sim.newmark_gamma, sim.newmark_beta
    errors = _period_errors(tuple((omega * dt).tolist()), gamma, beta)
    if errors[-1] <= accuracy:
        return []
    good = int(np.sum(errors <= accuracy))  # the error grows with the mode number
    which = f"mode {len(omega)}" if good == len(omega) - 1 else f"modes {good + 1} to {len(omega)}"
    advice = f"simulation.{key} = {good} keeps only resolved modes, or " if good else ""
    return [
        RunWarning(
            code,
            f"simulation.dt = {dt:g} s is too coarse for {kind}girder {which} of "
            f"{len(omega)}: the period error of {kind}mode {len(omega)} (period "
            f"{2 * math.pi / omega[-1]:.3g} s) is {errors[-1]:.2g}, more than "
            f"simulation.accuracy = {accuracy:g}; {advice}dt <= "
            f"{largest_step(omega[-1], accuracy, gamma, beta):.2g} s resolves every {kind}mode",
        )
    ]


def run_warnings(scenario, summary: dict[str, Any]) -> list[RunWarning]:
    """Every warning of a finished run, from its scenario and its summary (extremes over
    every step: ``min_wheel_load_N``, ``min_rope_tension_N``, ``deflection_limit_exceeded``)."""
    out = []
    wheel = summary.get("min_wheel_load_N")
    if wheel is not None and wheel < 0:
        out.append(
            RunWarning(
                "wheel_lift_off",
                f"the wheel load goes negative (min {wheel:.4g} N): the trolley would lift off "
                "the girder, which the model does not allow for; the results past that "
                "moment are not physical",
            )
        )
    rope = summary.get("min_rope_tension_N")
    if rope is not None and rope < 0 and scenario.simulation.model != "force":
        out.append(
            RunWarning(
                "slack_rope",
                f"the rope tension goes negative (min {rope:.4g} N): a real rope would go "
                f"slack, which the {scenario.simulation.model} model does not allow for",
            )
        )
    # the step the run took (simulation.tolerance chooses it)
    out.extend(time_step_warnings(scenario, summary.get("dt_s")))
    if summary.get("deflection_limit_exceeded"):
        out.append(
            RunWarning(
                "deflection_limit_exceeded",
                f"L / delta_max = {summary['deflection_ratio']:.4g} is below "
                f"girder.deflection_limit_ratio = {summary['deflection_limit_ratio']:g}",
            )
        )
    return out
