"""The explorer's readouts: the summary numbers of a run as the page shows them.

Every number is shown with :data:`DIGITS` significant digits: a change of cable length moves
the deflection by hundredths of a millimetre, which three digits would hide. Each readout
carries the summary key it shows and the exact value, so that a test (or a user) can match
the page against ``cranedyn run --json``.
"""

from __future__ import annotations

import html
import math
from dataclasses import dataclass
from typing import Any

#: significant digits of every number on the page (at least 4, as 34.644 mm)
DIGITS = 5


@dataclass(frozen=True)
class Readout:
    """One line of the readouts.

    Attributes
    ----------
    key : str
        The summary key shown (or ``resonance``, ``run_time``).
    label, text : str
        What the page shows.
    value : float or None
        The exact number behind ``text`` (SI, as in the summary).
    alert : bool
        Whether the line warns (limit exceeded, near resonance).
    """

    key: str
    label: str
    text: str
    value: float | None = None
    alert: bool = False


def number(value: float, factor: float = 1.0, unit: str = "") -> str:
    """``value * factor`` with :data:`DIGITS` significant digits and a unit."""
    text = f"{value * factor:.{DIGITS}g}"
    return f"{text} {unit}".strip()


def resonance_text(scenario) -> tuple[str, bool]:
    """The run's resonance warning (the text ``cranedyn run`` prints), or how far the cable
    is from the resonance band; and whether it warns."""
    import numpy as np

    from ..analysis.frequencies import resonance_band, resonance_warning
    from ..motion.swing import swing_length

    model = scenario.simulation.model
    if model not in ("pendulum", "elastic_pendulum"):
        return f"none: the '{model}' model has no swing", False
    try:
        with np.errstate(all="ignore"):
            band = resonance_band(scenario)
            warning = resonance_warning(scenario, band)
    except (ArithmeticError, ValueError):  # as cranedyn run: advisory only
        return "not available for this crane", False
    if warning:
        return f"warning: {warning}", True
    length = swing_length(scenario)
    gap = band.distance(length)
    if gap < 1:
        where = f"{number(100 * gap, unit='%')} away from"
    elif length > band.high:
        where = f"{number(length / band.high)} times the top of"
    else:
        where = f"1/{number(band.low / length)} of the bottom of"
    return (
        f"none: cable length {number(length, unit='m')} is {where} the resonance band "
        f"{band.low:.4g}..{band.high:.4g} m",
        False,
    )


def readouts(summary: dict[str, Any], scenario, elapsed: float) -> list[Readout]:
    """The readouts of one run.

    Parameters
    ----------
    summary : dict
        :meth:`Result.summary` of the run.
    scenario : Scenario
        The run's scenario (for the resonance check and the span).
    elapsed : float
        Wall time of the run (s).
    """
    s = summary
    deflection = s["max_midspan_deflection_m"]
    ratio, limit = s.get("deflection_ratio"), s.get("deflection_limit_ratio")
    if ratio is None:
        ratio_text = "n/a (no deflection)"
    elif limit is None:
        ratio_text = f"{number(ratio)} (no limit set)"
    else:
        verdict = "EXCEEDS the limit" if s.get("deflection_limit_exceeded") else "within the limit"
        ratio_text = f"{number(ratio)} against L/{number(limit)}: {verdict}"
    residual = s.get("residual_swing_amplitude_rad")
    residual_text = (
        "n/a: the trolley does not stop within the run"
        if residual is None
        else f"{number(residual, unit='rad')} ({number(math.degrees(residual), unit='°')})"
    )
    swing = s["max_abs_swing_angle_rad"]
    daf = s.get("dynamic_amplification_factor")
    quasi = s.get("quasi_static_midspan_deflection_m")
    resonance, near = resonance_text(scenario)
    return [
        Readout(
            "max_midspan_deflection_m",
            "max midspan deflection",
            f"{number(deflection, 1e3, 'mm')} at t = "
            f"{number(s['time_of_max_midspan_deflection_s'], unit='s')}",
            deflection,
        ),
        Readout(
            "max_trolley_deflection_m",
            "max deflection under the trolley",
            number(s["max_trolley_deflection_m"], 1e3, "mm"),
            s["max_trolley_deflection_m"],
        ),
        Readout(
            "dynamic_amplification_factor",
            "DAF (dynamic / quasi-static)",
            "n/a" if daf is None else f"{number(daf)} (quasi-static {number(quasi, 1e3, 'mm')})",
            daf,
        ),
        Readout(
            "deflection_ratio",
            "L/δ",
            ratio_text,
            ratio,
            bool(s.get("deflection_limit_exceeded")),
        ),
        Readout(
            "max_abs_swing_angle_rad",
            "max swing |θ|",
            f"{number(swing, unit='rad')} ({number(math.degrees(swing), unit='°')})",
            swing,
        ),
        Readout(
            "residual_swing_amplitude_rad",
            "residual swing",
            residual_text,
            residual,
        ),
        Readout(
            "max_wheel_load_N",
            "max wheel load",
            number(s["max_wheel_load_N"], 1e-3, "kN"),
            s["max_wheel_load_N"],
        ),
        Readout("resonance", "resonance", resonance, None, near),
        Readout(
            "run_time",
            "run time",
            f"{number(elapsed, 1e3, 'ms')} ({s['steps']} steps of "
            f"{number(scenario.simulation.dt, 1e3, 'ms')})",
            elapsed,
        ),
    ]


def readouts_html(rows: list[Readout]) -> str:
    """The readouts as an HTML table; each value cell has ``data-key`` and ``data-value``."""
    lines = ['<table class="cd-readouts">']
    for row in rows:
        value = "" if row.value is None else repr(float(row.value))
        style = ' style="color:#b00020;font-weight:bold"' if row.alert else ""
        lines.append(
            f'<tr><th style="text-align:left;padding-right:1em">{html.escape(row.label)}</th>'
            f'<td data-key="{row.key}" data-value="{value}"{style}>'
            f"{html.escape(row.text)}</td></tr>"
        )
    lines.append("</table>")
    return "\n".join(lines)
