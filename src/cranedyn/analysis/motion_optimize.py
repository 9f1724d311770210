"""The fastest swing-free move: for each move family, the shortest rest-to-rest move over the
scenario's distance that meets every limit at every cable length of a range.

Families
    ``trapezoid`` (the ``constant`` profile: a trapezoidal speed), ``scurve`` (jerk-limited,
    seven segments), and ``zv``, ``zvd``, ``zvdd``, ``ei``: input-shaped moves whose base is the
    trapezoid, or the S-curve when a jerk limit is given (a shaped trapezoid keeps acceleration
    steps). Shapers are designed for the centre of the range's frequency band.

A move of any family is three times: the acceleration time ``τ`` (for the S-curve, from the
start of the jerk to the start of the ramp down, ``T_j + T_a``), the jerk time ``T_j`` (0 for a
trapezoid), and ``t_c = D / v`` from the start of the acceleration to the start of the
deceleration. With ``a = v / τ``, the residual swing at frequency ω on a rigid girder, for
small angles, is (docs/analysis.md)::

    θ_res(ω) = 4 (a/g) |sin(ωτ/2) sin(ωt_c/2)| · |sin(ωT_j/2) / (ωT_j/2)| · |H(ω)|

with the shaper's gain ``|H(ω)|``. The optimiser screens a dense grid of moves with this closed
form (vectorised), keeps the shortest one that meets every limit (the peak acceleration and
jerk of the *shaped* motion, exactly, from its breakpoints), refines it with SLSQP, and then
simulates it at the range's ends, at the worst interior length and at the scenario's own
length. If a simulated residual exceeds the limit, the closed-form target is tightened by the
ratio and the search repeated. Every reported number comes from those simulations.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..errors import CranedynError
from ..motion import shaper_impulses, trolley_motion
from ..motion.shapers import band_centre_frequency
from ..motion.swing import pendulum_frequency

#: the families of the command's default ``--families``
FAMILIES = ("trapezoid", "scurve", "zv", "zvd", "ei")
#: every family the optimiser knows
ALL_FAMILIES = ("trapezoid", "scurve", "zv", "zvd", "zvdd", "ei")
#: relative half-widths of the cable-length ranges of the Pareto front
FRONT_HALF_WIDTHS = (0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3)


@dataclass(frozen=True)
class Limits:
    """What every move must meet.

    Attributes
    ----------
    max_residual : float
        Free-swing amplitude after the stop (rad), at every cable length of the range.
    cable_range : (float, float)
        Shortest and longest cable length (m).
    max_speed, max_accel : float
        Trolley speed (m/s) and acceleration (m/s²) of the actual (shaped) motion.
    max_jerk : float or None
        Jerk (m/s³) of the actual motion; None: unlimited.
    max_deflection_ratio : float or None
        Largest girder deflection over the span, ``max_design_deflection_m / L`` (1).
    """

    max_residual: float
    cable_range: tuple[float, float]
    max_speed: float
    max_accel: float
    max_jerk: float | None = None
    max_deflection_ratio: float | None = None


@dataclass(frozen=True)
class Move:
    """One candidate move: three times and a shaper (see the module docstring).

    Attributes
    ----------
    family : str
    accel_time, jerk_time, lead_time : float
        τ, T_j and t_c = D / v (s).
    distance : float
        D (m).
    amplitudes, delays : tuple of float
        The shaper's impulses (1, s); ``(1.0,), (0.0,)`` unshaped.
    """

    family: str
    accel_time: float
    jerk_time: float
    lead_time: float
    distance: float
    amplitudes: tuple[float, ...] = (1.0,)
    delays: tuple[float, ...] = (0.0,)

    @property
    def speed(self) -> float:
        return self.distance / self.lead_time

    @property
    def accel(self) -> float:
        """Peak acceleration of the base move (m/s²)."""
        return self.speed / self.accel_time

    @property
    def move_time(self) -> float:
        """Until the trolley rests (s): t_c + τ + T_j plus the shaper's length."""
        return self.lead_time + self.accel_time + self.jerk_time + self.delays[-1]


@dataclass
class FamilyResult:
    """The optimiser's answer for one family; the numbers are simulated.

    ``feasible`` is False when no move of the family meets the limits; ``reason`` says which
    limit binds and the least value the family reaches.
    """

    family: str
    feasible: bool
    move: Move | None = None
    move_time_s: float | None = None
    worst_residual_rad: float | None = None
    peak_accel_m_s2: float | None = None
    peak_jerk_m_s3: float | None = None
    max_deflection_ratio: float | None = None
    worst_cable_length_m: float | None = None
    robustness_m: float | None = None
    simulated: dict[float, dict[str, float]] = field(default_factory=dict)
    reason: str | None = None

    def to_dict(self) -> dict[str, Any]:
        keys = (
            "family",
            "move_time_s",
            "worst_residual_rad",
            "peak_accel_m_s2",
            "peak_jerk_m_s3",
            "max_deflection_ratio",
            "feasible",
            "worst_cable_length_m",
            "robustness_m",
            "reason",
        )
        return {k: getattr(self, k) for k in keys}


# -- closed forms, vectorised over candidates ------------------------------------------------


def band_frequencies(gravity: float, cable_range, samples: int = 48) -> np.ndarray:
    """Swing frequencies (rad/s) spread evenly over the band of the cable-length range."""
    lo, hi = cable_range
    w_hi, w_lo = pendulum_frequency(gravity, lo), pendulum_frequency(gravity, hi)
    return np.linspace(w_lo, w_hi, samples if hi > lo else 1)


def residual_closed_form(tau, jerk_time, lead, distance, omega, gravity, shaper=None):
    """Residual swing (rad) of candidate moves at frequencies ``omega`` (small angles, rigid
    girder; module docstring). ``tau``, ``jerk_time``, ``lead``: arrays of one shape (s);
    ``omega``: shape (m,); ``shaper``: (amplitudes, delays) or None. Returns shape (..., m)."""
    tau, tj, lead = (np.asarray(x, float)[..., None] for x in (tau, jerk_time, lead))
    accel = distance / (lead * tau)
    base = 4 * accel / gravity * np.abs(np.sin(omega * tau / 2) * np.sin(omega * lead / 2))
    base = base * np.abs(np.sinc(omega * tj / (2 * np.pi)))
    if shaper is None:
        return base
    amplitudes, delays = shaper
    gain = np.abs(np.exp(1j * np.multiply.outer(omega, delays)) @ np.asarray(amplitudes))
    return base * gain


def _base_acceleration(t, tau, tj, lead, accel):
    """Acceleration (m/s²) of the base move at times ``t`` (broadcast), right-continuous."""

    def phase(s):
        if np.all(tj == 0):
            return (s >= 0).astype(float) - (s >= tau).astype(float)
        safe = np.where(tj > 0, tj, 1.0)
        up = np.where(tj > 0, np.clip(s / safe, 0, 1), (s >= 0).astype(float))
        down = np.where(tj > 0, np.clip((s - tau) / safe, 0, 1), (s >= tau).astype(float))
        return up - down

    return accel * (phase(t) - phase(t - lead))


def shaped_peaks(tau, tj, lead, distance, amplitudes, delays):
    """Exact peak |acceleration| (m/s²) and |jerk| (m/s³; inf with acceleration steps) of
    shaped candidate moves, arrays of shape (n,): the acceleration is piecewise linear (or
    piecewise constant), so its extremes sit on the breakpoints and its slope is constant
    between them."""
    tau, tj, lead = (np.atleast_1d(np.asarray(x, float)) for x in (tau, tj, lead))
    accel = distance / (lead * tau)
    delays = np.asarray(delays, float)
    corners = np.stack([np.zeros_like(tau), tj, tau, tau + tj], axis=-1)
    corners = np.concatenate([corners, corners + lead[:, None]], axis=-1)
    points = np.sort((corners[:, None, :] + delays[None, :, None]).reshape(len(tau), -1), axis=-1)
    values = sum(
        amp
        * _base_acceleration(points - d, tau[:, None], tj[:, None], lead[:, None], accel[:, None])
        for amp, d in zip(amplitudes, delays, strict=True)
    )
    peak_accel = np.abs(values).max(axis=-1)
    width = np.diff(points, axis=-1)
    slope = np.where(width > 1e-9 * lead[:, None], np.diff(values, axis=-1), 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        jerk = np.where(width > 1e-9 * lead[:, None], np.abs(slope) / width, 0.0).max(axis=-1)
    jerk = np.where(tj > 0, jerk, np.inf)
    return peak_accel, jerk


# -- the search ------------------------------------------------------------------------------


@dataclass(frozen=True)
class Problem:
    """One family's search: the distance, the limits, the frequencies and the shaper."""

    family: str
    distance: float
    gravity: float
    limits: Limits
    omega: np.ndarray
    shaper: tuple[tuple[float, ...], tuple[float, ...]] | None

    @property
    def jerk_limited(self) -> bool:
        """Whether the move has a jerk phase: the S-curve, and shaped moves under a jerk limit."""
        return self.family == "scurve" or (
            self.family != "trapezoid" and self.limits.max_jerk is not None
        )

    def move(self, tau: float, tj: float, lead: float) -> Move:
        amps, delays = self.shaper if self.shaper is not None else ((1.0,), (0.0,))
        return Move(
            self.family,
            float(tau),
            float(tj),
            float(lead),
            self.distance,
            tuple(map(float, amps)),
            tuple(map(float, delays)),
        )

    def residual(self, tau, tj, lead, omega=None) -> np.ndarray:
        """Worst closed-form residual over the band (rad), shape of ``tau``."""
        w = self.omega if omega is None else omega
        return residual_closed_form(tau, tj, lead, self.distance, w, self.gravity, self.shaper).max(
            axis=-1
        )

    def peaks(self, tau, tj, lead):
        amps, delays = self.shaper if self.shaper is not None else ((1.0,), (0.0,))
        return shaped_peaks(tau, tj, lead, self.distance, amps, delays)

    def shortest_period(self) -> float:
        return 2 * math.pi / float(self.omega.max())

    def longest_period(self) -> float:
        return 2 * math.pi / float(self.omega.min())


def _grid(problem: Problem):
    """The screening grid: t_c (shape (L,)) from D/V over three longest swing periods, denser
    near the fastest; τ (T,) from half the base acceleration the limit allows at the slowest
    t_c (shaping lowers the peak) to three periods beyond what it needs at the fastest; the
    jerk time as shares (J,) of τ."""
    lim = problem.limits
    span = 3 * problem.longest_period()
    lead_min = problem.distance / lim.max_speed
    lead = lead_min + span * np.linspace(0.0, 1.0, 400) ** 1.5
    tau_min = 0.5 * problem.distance / (lead[-1] * lim.max_accel)
    tau = np.linspace(tau_min, problem.distance / (lead_min * lim.max_accel) + span, 321)
    share = np.linspace(0.0, 1.0, 7)[1:] if problem.jerk_limited else np.zeros(1)
    return lead, tau, share


def _grid_residual(problem: Problem, lead, tau, share) -> np.ndarray:
    """Worst closed-form residual over the band (rad) on the grid, shape (L, T, J).

    The closed form is a product of a t_c factor and a (τ, T_j) factor at each frequency, so
    the transcendental functions are evaluated on the axes only."""
    w = problem.omega
    by_lead = np.abs(np.sin(np.outer(lead, w) / 2)) / lead[:, None]  # (L, W)
    tj = tau[:, None] * share[None, :]  # (T, J)
    by_tau = np.abs(np.sin(np.outer(tau, w) / 2))[:, None, :] / tau[:, None, None]
    by_tau = by_tau * np.abs(np.sinc(tj[..., None] * w / (2 * np.pi)))  # (T, J, W)
    if problem.shaper is not None:
        amplitudes, delays = problem.shaper
        gain = np.abs(np.exp(1j * np.multiply.outer(w, delays)) @ np.asarray(amplitudes))
        by_tau = by_tau * gain
    by_tau = by_tau * (4 * problem.distance / problem.gravity)
    out = np.empty((len(lead), len(tau), len(share)))
    for lo in range(0, len(lead), 16):  # chunks keep the (l, T, J, W) product small
        chunk = by_lead[lo : lo + 16, None, None, :] * by_tau[None]
        out[lo : lo + 16] = chunk.max(axis=-1)
    return out


def _screen(problem: Problem, target: float):
    """The shortest grid move meeting every limit, or (None, reason)."""
    lead, tau, share = _grid(problem)
    residual = _grid_residual(problem, lead, tau, share)
    grid_lead, grid_tau, grid_share = np.meshgrid(lead, tau, share, indexing="ij")
    grid_tj = grid_tau * grid_share
    # The acceleration phase must end before the deceleration starts.
    usable = (grid_tau + grid_tj <= grid_lead).ravel()
    lead_f, tau_f, tj_f = (x.ravel()[usable] for x in (grid_lead, grid_tau, grid_tj))
    residual = residual.ravel()[usable]
    order = np.argsort(lead_f + tau_f + tj_f, kind="stable")
    tau_f, tj_f, lead_f, residual = tau_f[order], tj_f[order], lead_f[order], residual[order]
    lim = problem.limits

    def within_peaks(index):
        accel, jerk = problem.peaks(tau_f[index], tj_f[index], lead_f[index])
        ok = accel <= lim.max_accel * (1 + 1e-12)
        if lim.max_jerk is not None:
            ok &= jerk <= lim.max_jerk * (1 + 1e-12)
        return ok

    passed = np.flatnonzero(residual <= target)
    for chunk in np.array_split(passed, max(1, len(passed) // 4000)):
        if not len(chunk):
            continue
        ok = within_peaks(chunk)
        if ok.any():
            k = chunk[np.argmax(ok)]
            # Feasible islands narrower than the grid: faster grid moves that nearly meet the
            # residual limit, spread over t_c, start the polish too.
            near = np.flatnonzero(residual[:k] <= 1.5 * target)
            near = near[within_peaks(near)] if len(near) else near
            starts = _spread_starts(
                near[np.argsort(residual[near], kind="stable")],
                tau_f,
                tj_f,
                lead_f,
                problem.shortest_period() / 4,
            )
            return (tau_f[k], tj_f[k], lead_f[k]), starts, None
    return None, [], _why_infeasible(problem, tau_f, tj_f, lead_f, residual, target)


def _spread_starts(ranked, tau, tj, lead, apart: float, count: int = 6) -> list:
    """Up to ``count`` grid moves from ``ranked`` (best first), no two closer than ``apart``
    (s) in both τ and t_c: the starts of the polish, one per promising region."""
    chosen: list[int] = []
    for i in ranked:
        if all(abs(tau[i] - tau[j]) > apart or abs(lead[i] - lead[j]) > apart for j in chosen):
            chosen.append(int(i))
            if len(chosen) == count:
                break
    return [(tau[i], tj[i], lead[i]) for i in chosen]


def _why_infeasible(problem, tau, tj, lead, residual, target) -> str:
    """Which limit binds, with the least value the family reaches under the others."""
    lim = problem.limits
    if problem.family == "trapezoid" and lim.max_jerk is not None:
        return (
            "max_jerk binds: a trapezoid's acceleration steps have unbounded jerk; the minimum "
            "achievable is infinite (use scurve or a shaped family)"
        )
    if not len(tau):
        longest = problem.distance / lim.max_speed + 3 * problem.longest_period()
        return (
            f"max_accel = {lim.max_accel:g} m/s^2 binds: a move over {problem.distance:g} m "
            f"within {longest:.4g} s needs at least {problem.distance / longest**2:.3g} m/s^2"
        )
    accel, jerk = problem.peaks(tau, tj, lead)
    accel_ok = accel <= lim.max_accel * (1 + 1e-12)
    jerk_ok = np.ones_like(accel_ok) if lim.max_jerk is None else jerk <= lim.max_jerk
    if (accel_ok & jerk_ok).any():
        least = float(residual[accel_ok & jerk_ok].min())
        return (
            f"max_residual = {lim.max_residual:g} rad binds: the least worst residual of a "
            f"{problem.family} move within the speed, acceleration and jerk limits is "
            f"{least:.3g} rad (closed form, cable lengths {lim.cable_range[0]:g}.."
            f"{lim.cable_range[1]:g} m)"
        )
    meets = residual <= target
    if meets.any():
        least = float(accel[meets].min())
        return (
            f"max_accel = {lim.max_accel:g} m/s^2 binds: the least peak acceleration of a "
            f"{problem.family} move meeting the residual limit is {least:.3g} m/s^2"
        )
    return f"no {problem.family} move on the search grid meets max_residual and max_accel together"


def _refine(problem: Problem, start, target: float):
    """SLSQP from a grid move: minimise the move time under the closed-form limits. Returns
    the result if it meets them, else None."""
    from scipy.optimize import minimize

    lim = problem.limits
    fine_omega = np.linspace(problem.omega.min(), problem.omega.max(), 4 * len(problem.omega))
    jerky = start[1] > 0

    def unpack(x):
        return (x[0], x[1], x[2]) if jerky else (x[0], 0.0, x[1])

    def checks(x):
        tau, tj, lead = unpack(x)
        res = float(
            problem.residual(np.array([tau]), np.array([tj]), np.array([lead]), fine_omega)[0]
        )
        acc, jerk = problem.peaks(tau, tj, lead)
        out = [
            (target - res) / target,
            1 - acc[0] / lim.max_accel,
            (lead - tau - tj) / lead,
            lead * lim.max_speed / problem.distance - 1,
        ]
        if jerky:
            out.append(tj / tau)
            out.append(1 - tj / tau)
            if lim.max_jerk is not None:
                out.append(1 - jerk[0] / lim.max_jerk)
        return np.array(out)

    def total(x):
        tau, tj, lead = unpack(x)
        return lead + tau + tj

    x0 = np.array(start if jerky else (start[0], start[2]), float)
    try:
        # Bounds keep every time positive: the closed form is even in τ and t_c.
        lead_min = problem.distance / lim.max_speed
        bounds = [(1e-6 * lead_min, None)] * (3 if jerky else 2)
        bounds[-1] = (lead_min, None)
        found = minimize(
            total,
            x0,
            jac=lambda x: np.ones_like(x),  # the move time is the sum of the times
            method="SLSQP",
            bounds=bounds,
            constraints=[{"type": "ineq", "fun": checks}],
            options={"ftol": 1e-10, "maxiter": 200},
        )
    except (ValueError, ArithmeticError):
        return None
    tau, tj, lead = unpack(found.x)
    positive = tau > 0 and lead > 0 and tj >= 0
    return (tau, tj, lead) if positive and np.all(checks(found.x) >= -1e-12) else None


def shortest_move(problem: Problem, target: float | None = None, refine: bool = True):
    """The shortest move of a family meeting the closed-form limits: (Move, None) or
    (None, reason). ``target`` (rad) replaces ``limits.max_residual`` for the residual.
    ``refine``: polish with SLSQP from the grid's best move and from up to 6 faster grid moves
    that come closest to the residual limit, in distinct regions (else return the grid's best
    as it is)."""
    target = problem.limits.max_residual if target is None else target
    if problem.family == "trapezoid" and problem.limits.max_jerk is not None:
        return None, _why_infeasible(problem, *(np.ones(1),) * 3, np.zeros(1), target)
    best, starts, reason = _screen(problem, target)
    if best is None:
        return None, reason
    if refine:
        for start in [best, *starts]:
            found = _refine(problem, start, target)
            if found is not None and sum(found) < sum(best):
                best = found
    return problem.move(*best), None


# -- scenarios and simulations ---------------------------------------------------------------


def move_scenario(scenario, move: Move, shaper_range=None, cable_length=None):
    """The scenario of a move: the base profile (``constant`` or ``scurve``) with the
    move's speed, acceleration time or limits, the family's shaper designed for the band
    centre of ``shaper_range``, at ``cable_length`` (m; default the scenario's)."""
    m = scenario.motion
    changes: dict[str, Any] = {}
    data = scenario.to_dict()
    direction = -1.0 if (m.distance or 0.0) < 0 else 1.0
    motion = {
        "start": m.start or 0.0,
        "distance": direction * move.distance,
        "max_speed": move.speed,
    }
    if move.jerk_time > 0:
        motion |= {
            "profile": "scurve",
            "max_accel": move.accel,
            "max_jerk": move.accel / move.jerk_time,
        }
    else:
        motion |= {"profile": "constant", "accel_time": move.accel_time}
    if move.family not in ("trapezoid", "scurve"):
        motion["shaper"] = move.family
        if move.family == "ei":
            motion["shaper_tolerance"] = m.shaper_tolerance
        if shaper_range is not None:
            motion["shaper_cable_range"] = [float(shaper_range[0]), float(shaper_range[1])]
    data["motion"] = motion
    sim = data.setdefault("simulation", {})
    sim.pop("duration", None)  # the run ends when the trolley stops: the residual is there
    if scenario.simulation.model in ("force", "mass"):
        sim["model"] = "pendulum"  # the residual swing needs a swinging payload
    if cable_length is not None:
        changes["payload.cable_length"] = float(cable_length)
    from ..scenario import load_scenario

    return load_scenario(data).replace(changes) if changes else load_scenario(data)


def simulate_metrics(scenario) -> dict[str, float | None]:
    """Simulate a move scenario: the summary's ``residual_swing_amplitude_rad`` (the free-swing
    amplitude from the energy at the stop, rad), the peak acceleration (m/s²) and jerk (m/s³;
    None with acceleration steps) and the deflection ratio ``max_design_deflection_m / L``."""
    from ..solve.simulate import simulate

    result = simulate(scenario)
    summary = result.summary()
    accel = result.trolley_acceleration
    motion = trolley_motion(scenario)
    probe = motion.breakpoints
    steps = np.abs(motion.evaluate(probe, side=1).a - motion.evaluate(probe, side=-1).a)
    jerk = None
    if steps.max() <= 1e-9 * max(1e-300, float(np.abs(accel).max())):
        # The acceleration is continuous and linear between breakpoints, which lie on the grid.
        jerk = float(np.max(np.abs(np.diff(accel)) / np.diff(result.time)))
    return {
        "residual": float(summary["residual_swing_amplitude_rad"]),
        "peak_accel": float(summary["max_abs_trolley_acceleration_m_s2"]),
        "peak_jerk": jerk,
        "deflection_ratio": float(summary["max_design_deflection_m"]) / scenario.girder.length,
    }


def _run_all(scenarios: list, scheduler: str | None) -> list[dict]:
    """Simulate scenarios, on a dask cluster when ``scheduler`` is an address."""
    if scheduler is None:
        return [simulate_metrics(s) for s in scenarios]
    from dask.distributed import Client

    with Client(scheduler, timeout="10s") as client:
        return client.gather(client.map(simulate_metrics, scenarios, pure=False))


def worst_length(problem: Problem, move: Move) -> float:
    """The interior cable length (m) where the closed-form residual of ``move`` is largest."""
    from scipy.optimize import minimize_scalar

    w = np.linspace(problem.omega.min(), problem.omega.max(), 400)
    res = residual_closed_form(
        move.accel_time,
        move.jerk_time,
        move.lead_time,
        move.distance,
        w,
        problem.gravity,
        problem.shaper,
    )
    k = int(np.argmax(res))
    lo, hi = w[max(k - 1, 0)], w[min(k + 1, len(w) - 1)]
    if hi > lo:
        found = minimize_scalar(
            lambda x: (
                -float(
                    residual_closed_form(
                        move.accel_time,
                        move.jerk_time,
                        move.lead_time,
                        move.distance,
                        np.array([x]),
                        problem.gravity,
                        problem.shaper,
                    )[0]
                )
            ),
            bounds=(lo, hi),
            method="bounded",
        )
        omega = float(found.x)
    else:
        omega = float(w[k])
    return problem.gravity / omega**2


# -- the whole optimisation ------------------------------------------------------------------


def _problem(family, scenario, limits: Limits, samples: int = 32) -> Problem:
    g = scenario.simulation.gravity
    omega = band_frequencies(g, limits.cable_range, samples)
    shaper = None
    if family not in ("trapezoid", "scurve"):
        centre = band_centre_frequency(g, *limits.cable_range)
        amps, delays = shaper_impulses(family, centre, 0.0, scenario.motion.shaper_tolerance)
        shaper = (tuple(amps), tuple(delays))
    return Problem(family, _distance(scenario), g, limits, omega, shaper)


def _distance(scenario) -> float:
    """The size of the move (m); a move toward x = 0 is the mirror image of one away."""
    return abs(float(scenario.motion.distance))


def optimize_family(scenario, family: str, limits: Limits, scheduler=None, polish: int = 6):
    """The shortest move of one family meeting ``limits``, checked by simulation."""
    problem = _problem(family, scenario, limits)
    target = limits.max_residual
    lo, hi = limits.cable_range
    nominal = scenario.payload.cable_length
    reason = None
    for _ in range(polish):
        move, reason = shortest_move(problem, target)
        if move is None:
            return FamilyResult(family, False, reason=reason)
        worst = worst_length(problem, move)
        lengths = sorted({lo, hi, worst, nominal} if lo <= nominal <= hi else {lo, hi, worst})
        shaper_range = limits.cable_range
        runs = _run_all(
            [move_scenario(scenario, move, shaper_range, length) for length in lengths], scheduler
        )
        simulated = dict(zip(lengths, runs, strict=True))
        residual = max(r["residual"] for r in runs)
        if residual <= limits.max_residual:
            break
        # Tighten the closed-form target by the simulated excess and a 0.2 % margin: a larger
        # step can close a narrow feasible island the limit only just allows.
        target = target * 0.998 * limits.max_residual / residual
    else:
        return FamilyResult(
            family,
            False,
            reason=f"the simulated residual {residual:.3g} rad stays above max_residual = "
            f"{limits.max_residual:g} rad after {polish} tightened searches",
        )
    worst_at = max(simulated, key=lambda length: simulated[length]["residual"])
    jerks = [r["peak_jerk"] for r in runs]
    out = FamilyResult(
        family,
        True,
        move=move,
        move_time_s=move.move_time,
        worst_residual_rad=residual,
        peak_accel_m_s2=max(r["peak_accel"] for r in runs),
        peak_jerk_m_s3=None if any(j is None for j in jerks) else max(jerks),
        max_deflection_ratio=max(r["deflection_ratio"] for r in runs),
        worst_cable_length_m=float(worst_at),
        robustness_m=robustness(problem, move, (lo + hi) / 2, limits.max_residual),
        simulated=simulated,
    )
    if limits.max_deflection_ratio is not None and (
        out.max_deflection_ratio > limits.max_deflection_ratio
    ):
        out.feasible = False
        out.reason = (
            f"max_deflection_ratio = {limits.max_deflection_ratio:g} binds: the girder deflects "
            f"{out.max_deflection_ratio:.4g} of the span in this move"
        )
    return out


@dataclass
class FrontPoint:
    """One point of the Pareto front: a family's shortest move for a cable-length range.

    ``robustness_m``: the width of the contiguous cable-length range around the centre on which
    the closed-form residual stays within the limit; ``robust_range_m`` its ends (m). The
    points on the front are simulated at both ends: ``simulated_residual_rad`` is the larger
    residual there (None off the front)."""

    family: str
    half_width: float
    move_time_s: float
    robustness_m: float
    robust_range_m: tuple[float, float] = (0.0, 0.0)
    on_front: bool = False
    simulated_residual_rad: float | None = None
    move: Move | None = field(default=None, repr=False)

    def to_dict(self) -> dict[str, Any]:
        out = {k: v for k, v in self.__dict__.items() if k != "move"}
        out["robust_range_m"] = list(self.robust_range_m)
        return out


def robustness(problem: Problem, move: Move, centre: float, limit: float) -> float:
    """Width (m) of the contiguous cable-length range around ``centre`` (m) on which the
    closed-form residual of ``move`` stays within ``limit`` (rad), searched out to ±60 %."""
    low, high = robust_range(problem, move, centre, limit)
    return high - low


def robust_range(problem: Problem, move: Move, centre: float, limit: float):
    """The ends (m) of the range of :func:`robustness`."""
    share = np.linspace(0.0, 0.6, 601)
    widths = []
    for sign in (-1, 1):
        lengths = centre * (1 + sign * share)
        res = residual_closed_form(
            move.accel_time,
            move.jerk_time,
            move.lead_time,
            move.distance,
            np.sqrt(problem.gravity / lengths),
            problem.gravity,
            problem.shaper,
        )
        bad = np.flatnonzero(res > limit)
        widths.append(
            centre * share[bad[0] - 1]
            if len(bad) and bad[0] > 0
            else 0.0
            if len(bad)
            else centre * share[-1]
        )
    return float(centre - widths[0]), float(centre + widths[1])


def pareto_front(scenario, limits: Limits, families, scheduler=None) -> list[FrontPoint]:
    """Move time against robustness: for each family and each cable-length range of
    :data:`FRONT_HALF_WIDTHS` around the range's centre, the shortest move (closed form, the
    grid's best point, not refined); the points no other point beats in both are
    ``on_front``, and those are simulated at both ends of their robust range."""
    centre = sum(limits.cable_range) / 2
    points = []
    for family in families:
        for half in FRONT_HALF_WIDTHS:
            rng = (centre * (1 - half), centre * (1 + half))
            lim = replace(limits, cable_range=rng)
            problem = _problem(family, scenario, lim)
            move, _ = shortest_move(problem, refine=False)
            if move is None:
                continue
            low, high = robust_range(problem, move, centre, limits.max_residual)
            points.append(FrontPoint(family, half, move.move_time, high - low, (low, high),
                                     move=move))  # fmt: skip
    for p in points:
        p.on_front = not any(
            q.move_time_s <= p.move_time_s
            and q.robustness_m >= p.robustness_m
            and (q.move_time_s < p.move_time_s or q.robustness_m > p.robustness_m)
            for q in points
        )
    front = [p for p in points if p.on_front and p.robustness_m > 0]
    runs = _run_all(
        [move_scenario(scenario, p.move, limits_range(p, centre), length)
         for p in front for length in p.robust_range_m],
        scheduler,
    )  # fmt: skip
    for k, p in enumerate(front):
        p.simulated_residual_rad = max(r["residual"] for r in runs[2 * k : 2 * k + 2])
    return points


def limits_range(point: FrontPoint, centre: float) -> tuple[float, float]:
    """The cable-length range a front point's shaper was designed for."""
    return (centre * (1 - point.half_width), centre * (1 + point.half_width))


def check_inputs(scenario, limits: Limits, families) -> None:
    """One-line CranedynErrors for limits no move can meet and for unusable inputs."""
    _check_single_move(scenario)
    lo, hi = limits.cable_range
    if not (lo > 0 and hi > 0):
        raise CranedynError(
            f"--cable-range {lo:g} {hi:g} is not allowed: both cable lengths must be > 0 (unit: m)"
        )
    if hi < lo:
        raise CranedynError(
            f"--cable-range {lo:g} {hi:g} is not allowed: give the shortest length first (unit: m)"
        )
    for name, value, unit in (
        ("--max-residual", limits.max_residual, "rad"),
        ("--max-speed", limits.max_speed, "m/s"),
        ("--max-accel", limits.max_accel, "m/s^2"),
        ("--max-jerk", limits.max_jerk, "m/s^3"),
        ("--max-deflection-ratio", limits.max_deflection_ratio, "dimensionless"),
    ):
        if value is not None and not (math.isfinite(value) and value > 0):
            raise CranedynError(
                f"{name} = {value!r} is not allowed: must be a finite number > 0 ({unit})"
            )
    unknown = [f for f in families if f not in ALL_FAMILIES]
    if unknown or not families:
        from ..errors import did_you_mean

        hint = did_you_mean(unknown[0], list(ALL_FAMILIES)) if unknown else ""
        raise CranedynError(
            f"--families: {unknown[0] if unknown else 'empty'!r} is not a family{hint}; "
            f"allowed: {', '.join(ALL_FAMILIES)} (comma-separated)"
        )
    if limits.max_deflection_ratio is not None:
        least = quasi_static_deflection_ratio(scenario)
        if least > limits.max_deflection_ratio:
            raise CranedynError(
                f"--max-deflection-ratio = {limits.max_deflection_ratio:g} cannot be met by any "
                f"move: the load alone, crawling, deflects the girder {least:.4g} of the span "
                f"(the minimum achievable value)"
            )


def _check_single_move(scenario) -> None:
    m = scenario.motion
    if m.moves is not None or m.profile in ("uniform", "table"):
        what = "[[motion.moves]]" if m.moves is not None else f"profile '{m.profile}'"
        raise CranedynError(
            f"optimize-motion needs one rest-to-rest move over motion.distance, not {what}; "
            "allowed profiles: constant, ramp, sine, scurve"
        )


def quasi_static_deflection_ratio(scenario) -> float:
    """The deflection ratio of an infinitely slow move (the least any move can reach): the
    static midspan deflection under trolley and payload at the path point closest to
    midspan, over the span, with the self-weight if the scenario includes it."""
    from ..model.design import self_weight_midspan, static_midspan_deflection

    gd = scenario.girder
    start = scenario.motion.start or 0.0
    low, high = sorted((start, start + scenario.motion.distance))
    nearest = min(max(gd.length / 2, low), high)
    weight = (scenario.trolley.mass + scenario.payload.mass) * scenario.simulation.gravity
    rigidity = gd.youngs_modulus * gd.second_moment
    static = float(static_midspan_deflection(gd.length, rigidity, weight, nearest))
    if gd.include_self_weight:
        static += self_weight_midspan(scenario)[0]
    return static / gd.length


def default_limits(
    scenario,
    max_residual,
    cable_range=None,
    max_accel=None,
    max_jerk=None,
    max_speed=None,
    max_deflection_ratio=None,
) -> Limits:
    """The limits of the command, with the defaults: the scenario's cable length, and the
    scenario's own move's speed and peak acceleration. ``max_jerk`` needs ``max_accel``."""
    if max_jerk is not None and max_accel is None:
        raise CranedynError(
            f"--max-jerk = {max_jerk:g} needs --max-accel: a jerk limit alone leaves the "
            "acceleration unbounded; give --max-accel (m/s^2)"
        )
    _check_single_move(scenario)
    m = scenario.motion
    if max_speed is None:
        max_speed = m.max_speed
    if max_accel is None:
        unshaped = scenario.replace({"motion.shaper": "none"})
        max_accel = float(trolley_motion(unshaped).peak_acceleration)
    if cable_range is None:
        length = scenario.payload.cable_length
        cable_range = (length, length)
    return Limits(
        float(max_residual),
        (float(cable_range[0]), float(cable_range[1])),
        float(max_speed),
        float(max_accel),
        None if max_jerk is None else float(max_jerk),
        None if max_deflection_ratio is None else float(max_deflection_ratio),
    )


@dataclass
class Optimisation:
    """Everything ``optimize-motion`` reports."""

    limits: Limits
    families: list[FamilyResult]
    front: list[FrontPoint]
    best: FamilyResult | None


def optimize_motion(scenario, limits: Limits, families=FAMILIES, scheduler=None, front=True):
    """Optimise every family; raise CranedynError (which limit binds, with the least value
    reached) if none meets the limits."""
    check_inputs(scenario, limits, families)
    results = [optimize_family(scenario, f, limits, scheduler) for f in families]
    feasible = [r for r in results if r.feasible]
    if not feasible:
        reasons = "; ".join(f"{r.family}: {r.reason}" for r in results)
        raise CranedynError(f"no move meets the limits: {reasons}")
    best = min(feasible, key=lambda r: r.move_time_s)
    points = pareto_front(scenario, limits, families, scheduler) if front else []
    return Optimisation(limits, results, points, best)
