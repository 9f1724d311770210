"""Anti-sway motion design: compare profiles and input shapers for one crane and one move.

For each option (acceleration profile × shaper) the report gives the residual swing from
linear theory (closed form, see :mod:`cranedyn.analysis`), the residual swing of the full
nonlinear coupled simulation, the peak trolley acceleration and the move time, so a user can
pick. The map gives the residual swing against the acceleration time, and the sensitivity
curve the residual swing of a shaped move when the real cable length differs from the one the
shaper was designed for.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..motion import trolley_motion
from ..motion.shapers import design_frequency, shaper_gain
from .frequencies import (
    local_minima,
    pendulum_frequency,
    residual_swing_closed_form,
    residual_swing_of_motion,
    swing_length,
    swing_zero_times,
)

SYMMETRIC = ("constant", "ramp", "sine")
SHAPERS = ("none", "zv", "zvd")


@dataclass(frozen=True)
class MotionOption:
    """One candidate move and how much swing it leaves.

    Attributes
    ----------
    profile, shaper : str
    residual_swing_theory_rad : float
        Linear theory on a rigid girder (closed form for the symmetric profiles).
    residual_swing_simulated_rad : float or None
        Amplitude of the free swing after the stop in the scenario's own model
        (``residual_swing_amplitude_rad``; None if not simulated).
    peak_acceleration_m_s2 : float
        Largest |a| of the trolley.
    move_time_s : float
        Time until the trolley rests.
    """

    profile: str
    shaper: str
    residual_swing_theory_rad: float
    residual_swing_simulated_rad: float | None
    peak_acceleration_m_s2: float
    move_time_s: float

    def to_dict(self) -> dict:
        return dict(self.__dict__)


def is_symmetric(scenario) -> bool:
    """Whether the scenario is one constant, ramp or sine move (closed forms apply)."""
    return scenario.motion.moves is None and scenario.motion.profile in SYMMETRIC


def _theory(scenario, omega: float) -> float:
    """Linear residual swing of a scenario's move at swing frequency ``omega`` (rad/s)."""
    m, g = scenario.motion, scenario.simulation.gravity
    if is_symmetric(scenario):
        return float(
            residual_swing_closed_form(
                m.profile,
                m.max_speed,
                m.accel_time,
                abs(m.distance),
                omega,
                g,
                m.shaper,
                design_frequency(scenario),
                m.shaper_damping,
                m.shaper_tolerance,
            )
        )
    return residual_swing_of_motion(trolley_motion(scenario), omega, g)


def design_options(scenario, simulate: bool = True, settle: float = 0.0):
    """Every profile × shaper option for the scenario's crane and move.

    Parameters
    ----------
    scenario : Scenario
        Its ``motion.max_speed``, ``accel_time`` and ``distance`` are kept; the profile
        (constant, ramp, sine; or the scenario's table) and the shaper vary.
    simulate : bool
        Also run each option in the scenario's model (the nonlinear check); models without
        swing (``force``, ``mass``) are checked with ``pendulum`` instead.
    settle : float
        Extra simulated time after the stop (s); none is needed, since the residual swing
        amplitude comes from the state at the stop.

    Returns
    -------
    list of MotionOption
    """
    omega = pendulum_frequency(scenario.simulation.gravity, swing_length(scenario))
    profiles = SYMMETRIC if is_symmetric(scenario) else (scenario.motion.profile,)
    if scenario.motion.moves is not None:
        profiles = ("moves",)  # a sequence: each move keeps its own profile
    if scenario.simulation.model not in ("pendulum", "elastic_pendulum"):
        scenario = scenario.replace({"simulation.model": "pendulum"})
    options = []
    for profile in profiles:
        for shaper in SHAPERS:
            changes = {"motion.shaper": shaper}
            if scenario.motion.moves is None:  # a sequence keeps the profile of each move
                changes["motion.profile"] = profile
            option = scenario.replace(changes)
            motion = trolley_motion(option)
            simulated = None
            if simulate:
                from ..solve.simulate import simulate as run

                result = run(option.replace({"simulation.duration": motion.stop_time + settle}))
                simulated = result.summary()["residual_swing_amplitude_rad"]
            options.append(
                MotionOption(
                    profile,
                    shaper,
                    _theory(option, omega),
                    simulated,
                    float(motion.peak_acceleration),
                    float(motion.stop_time),
                )
            )
    return options


def residual_swing_map(scenario, accel_times: np.ndarray | None = None) -> dict:
    """Residual swing (rad, linear theory) against the acceleration time for each profile.

    Parameters
    ----------
    scenario : Scenario
        Speed, distance and cable length are taken from it.
    accel_times : ndarray, optional
        Acceleration times (s); default 400 values up to ``min(D / v_max, 6 T)``.

    Returns
    -------
    dict
        ``accel_time`` (s), ``period`` (s), and per profile a dict with ``residual`` (rad, same
        shape as accel_time), ``minima`` (s, found on the map) and ``zeros`` (s, theory).
    """
    m, g = scenario.motion, scenario.simulation.gravity
    omega = pendulum_frequency(g, swing_length(scenario))
    period = 2 * np.pi / omega
    longest = abs(m.distance) / m.max_speed
    if accel_times is None:
        accel_times = np.linspace(period / 50, min(longest, 6 * period), 400)
    accel_times = np.asarray(accel_times, dtype=float)
    out: dict = {"accel_time": accel_times, "period": period}
    for profile in SYMMETRIC:
        residual = residual_swing_closed_form(
            profile, m.max_speed, accel_times, abs(m.distance), omega, g
        )
        zeros = swing_zero_times(profile, omega, count=6)
        out[profile] = {
            "residual": residual,
            "minima": _refine(profile, m, omega, g, accel_times, residual),
            "zeros": zeros[zeros < accel_times.max()],
        }
    return out


def _refine(profile, m, omega, g, accel_times, residual) -> np.ndarray:
    """The map's local minima, each refined by a bounded scalar minimisation of the closed
    form between the neighbouring samples."""
    from scipy.optimize import minimize_scalar

    step = accel_times[1] - accel_times[0] if len(accel_times) > 1 else 0.0
    out = []
    for guess in local_minima(accel_times, residual):
        lo, hi = max(accel_times[0], guess - 1.5 * step), min(accel_times[-1], guess + 1.5 * step)
        found = minimize_scalar(
            lambda t: float(
                residual_swing_closed_form(profile, m.max_speed, t, abs(m.distance), omega, g)
            ),
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": 1e-10 * max(1.0, hi)},
        )
        out.append(found.x)
    return np.array(out)


def sensitivity_curve(scenario, length_ratios: np.ndarray | None = None) -> dict:
    """Residual swing of each shaper when the real cable length is ``ratio`` × the design one.

    The shapers are designed for the scenario's cable length (or ``motion.shaper_frequency``);
    the swing frequency of the real rope is ``√(g / (ratio l))``.

    Returns
    -------
    dict
        ``length_ratio`` and, per shaper, ``residual`` (rad, linear theory) and ``fraction``
        (``|H(ω)|``: residual relative to the unshaped move at the same real length).
    """
    ratios = np.linspace(0.5, 1.5, 201) if length_ratios is None else np.asarray(length_ratios)
    m, g = scenario.motion, scenario.simulation.gravity
    base = scenario.replace({"motion.shaper": "none"})
    design = design_frequency(scenario.replace({"motion.shaper": "zv"}))
    out: dict = {"length_ratio": ratios}
    for shaper in SHAPERS:
        residual, fraction = [], []
        for ratio in ratios:
            omega = pendulum_frequency(g, swing_length(scenario) * ratio)
            unshaped = _theory(base, omega)
            gain = float(shaper_gain(shaper, omega, design, m.shaper_damping, m.shaper_tolerance))
            residual.append(unshaped * gain)
            fraction.append(gain)
        out[shaper] = {"residual": np.array(residual), "fraction": np.array(fraction)}
    return out
