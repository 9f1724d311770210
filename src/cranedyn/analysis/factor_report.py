"""The dynamic-factor report of a run: each simulated factor beside the standards' values.

:func:`factor_report` reads a :class:`~cranedyn.result.Result` (its summary keys
``phi2_simulated``, ``phi2_first_peak``, ``lift_off_time_s``, ``phi3_simulated``,
``phi5_simulated``, ``dynamic_amplification_factor``) and the scenario, and sets beside them
EN 13001-2's φ2 for the hoisting classes (v_h picked by the hoist drive class), φ3 for a slow
and a rapid release, the φ5 ranges and CMAA 70's hoist load factor (:mod:`.factors`).
:func:`phi2_speed_curve` reruns the scenario at a few hoisting speeds for the φ2 curve.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from . import factors as std

#: hoisting speeds of the built-in φ2 sweep, as multiples of the scenario's hoist speed
CURVE_SPEED_FACTORS = (0.25, 0.5, 0.75, 1.0, 1.25, 1.5)


def _speeds(scenario, summary) -> tuple[float, float | None]:
    """v_h,max (m/s) of the scenario's hoist and the hook speed at the simulated lift-off."""
    from ..motion.hoist import rope_length

    rope = rope_length(scenario)
    lift = summary.get("lift_off_time_s")
    creep = None if lift is None else abs(float(rope.evaluate(lift).v))
    return rope.max_speed, creep


def girder_stiffness(scenario, x: float | None = None) -> float:
    """Static stiffness (N/m) of the N-mode girder under a point load at ``x`` (m; default the
    trolley's start): ``1 / Σ φ_i(x)² / (m_b ω_i²)``."""
    from ..model.girder import ModalGirder
    from ..motion import trolley_motion

    girder = ModalGirder.from_scenario(scenario)
    x = float(trolley_motion(scenario).evaluate(0.0).x) if x is None else x
    phi, _, _ = girder.shapes(x)
    flexibility = float(np.sum(phi**2 / (girder.modal_mass * girder.omega**2)))
    return math.inf if flexibility == 0 else 1.0 / flexibility


def rope_stiffness_at(scenario, length: float) -> float | None:
    """Rope stiffness (N/m) at a rope length (m): ``n EA / l``, or the fixed rope_stiffness."""
    p = scenario.payload
    if p.rope_stiffness is not None:
        return p.rope_stiffness
    if p.rope_EA is None:
        return None
    return p.rope_falls * p.rope_EA / length


def classical_phi2(scenario, speed: float, length: float) -> float | None:
    """φ2 = 1 + v_h ω / g of the lift-off closed form, ω = √(k / m_p) with the rope and the
    girder under the trolley in series; None without an elastic rope."""
    k_rope = rope_stiffness_at(scenario, length)
    if k_rope is None:
        return None
    k = std.series_stiffness(k_rope, girder_stiffness(scenario))
    p, g = scenario.payload, scenario.simulation.gravity
    return std.lift_off_peak_force(p.mass, g, k, speed) / (p.mass * g)


def factor_report(
    result, hoisting_class: str | None = None, drive_class: str = "HD1"
) -> dict[str, Any]:
    """Every factor the run gives, beside the standards' values (JSON-ready).

    Parameters
    ----------
    result : Result
    hoisting_class : {"HC1", ..., "HC4"} or None
        The class to compare φ2 with; None shows all four.
    drive_class : {"HD1", ..., "HD5"}
        The hoist drive class that picks v_h.
    """
    s, summary = result.scenario, result.summary()
    # the classes in the table's spelling (HC2, HD4), whatever the case given
    drive_class = std.checked_class(drive_class, std.DRIVE_CLASSES, "--drive-class")
    classes = (
        list(std.HOISTING_CLASSES)
        if hoisting_class is None
        else [std.checked_class(hoisting_class, std.HOISTING_CLASSES, "--hoisting-class")]
    )
    v_max, v_lift = _speeds(s, summary)
    v_h = std.hoisting_speed(drive_class, v_max, v_max if v_lift is None else v_lift)
    out: dict[str, Any] = {"summary": summary, "drive_class": drive_class}
    lift = summary.get("lift_off_time_s")
    if s.payload.initial == "grounded":
        from ..motion.hoist import rope_length

        length = float(rope_length(s).evaluate(lift).x) if lift is not None else None
        rows = [
            r.to_dict() for r in std.phi2_table(v_h, drive_class) if r.hoisting_class in classes
        ]
        first, overall = summary["phi2_first_peak"], summary["phi2_simulated"]
        out["phi2"] = {
            "lift_off_time_s": lift,
            "simulated": overall,
            "first_peak": first,
            "hoisting_speed_max_m_s": v_max,
            "hoisting_speed_at_lift_off_m_s": v_lift,
            "hoisting_speed_used_m_s": v_h,
            "standard": rows,
            "class_of_first_peak": None
            if first is None
            else std.hoisting_class_of(first, v_h, drive_class),
            "class_of_simulated": None
            if overall is None
            else std.hoisting_class_of(overall, v_h, drive_class),
            "classical_rigid_support": None
            if length is None
            else classical_phi2(s, v_lift, length),  # the hook's speed at the lift-off
            "cmaa_hoist_load_factor": 1.0 + std.cmaa_hoist_load_factor(v_max),
        }
    out["girder_daf"] = summary.get("dynamic_amplification_factor")
    if s.payload.release_mass is not None:
        ratio = s.payload.release_mass / s.payload.mass
        out["phi3"] = {
            "simulated": summary["phi3_simulated"],
            "release_time_s": s.payload.release_time,
            "released_fraction": ratio,
            "standard": {
                name: std.phi3_standard(s.payload.release_mass, s.payload.mass, beta3)
                for name, beta3 in std.RELEASE_BETA3.items()
            },
            "closed_form_instant_release": 1.0 - 2.0 * ratio,
        }
    phi5 = summary.get("phi5_simulated")
    if phi5 is not None:
        found = std.phi5_range_of(phi5)
        out["phi5"] = {
            "simulated": phi5,
            "max_drive_force_N": summary["max_drive_force_N"],
            "typical_range": None
            if found is None
            else {"low": found[0], "high": found[1], "when": found[2]},
            "typical_ranges": [
                {"low": lo, "high": hi, "when": when} for lo, hi, when in std.PHI5_RANGES
            ],
            "closed_form_step_acceleration": std.phi5_step_acceleration(
                s.trolley.mass, s.payload.mass
            ),
            "closed_form_step_move_worst": std.phi5_step_move_worst(s.trolley.mass, s.payload.mass),
        }
    return out


def phi2_speed_curve(scenario, factors=CURVE_SPEED_FACTORS, progress=None) -> dict[str, Any]:
    """φ2 (overall and first peak) against the hoisting speed from short reruns of a lift-off
    scenario at ``factors`` times its hoist speed (profiles constant, ramp, sine).

    The distance grows where a faster hoist would not reach its speed; a run that ends
    before lift-off gives None. Returns ``speed_m_s``, ``phi2_simulated``,
    ``phi2_first_peak`` (lists) and ``classical`` (1 + v ω/g at the scenario's lift-off
    length, rope and girder in series).
    """
    from ..solve.simulate import simulate

    h = scenario.hoist
    if h.profile not in ("constant", "ramp", "sine"):
        return {"speed_m_s": [], "phi2_simulated": [], "phi2_first_peak": [], "classical": []}
    speeds, overall, first, classical = [], [], [], []
    for f in factors:
        speed = f * h.speed
        distance = math.copysign(max(abs(h.distance), abs(speed) * h.accel_time), h.distance)
        run = simulate(scenario.replace({"hoist.speed": speed, "hoist.distance": distance}))
        summary = run.summary()
        speeds.append(abs(speed))
        overall.append(summary["phi2_simulated"])
        first.append(summary["phi2_first_peak"])
        lift = summary["lift_off_time_s"]
        from ..motion.hoist import rope_length

        length = (
            float(rope_length(run.scenario).evaluate(lift).x)
            if lift is not None
            else scenario.payload.cable_length
        )
        classical.append(classical_phi2(scenario, abs(speed), length))
        if progress is not None:
            progress(len(speeds), len(factors))
    return {
        "speed_m_s": speeds,
        "phi2_simulated": overall,
        "phi2_first_peak": first,
        "classical": classical,
    }
