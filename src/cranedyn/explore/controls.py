"""The explorer's controls: what each one sets in the scenario, its range, its unit.

The controls are described here as plain data (no Bokeh) so that turning control values into a
scenario is tested on its own. A control shows a value in a convenient unit (tonnes, %) and
writes the SI value of the scenario key (``SI = shown * factor``). Three controls are derived
rather than copied into a key:

* ``shaper_length``, the cable length the shaper is designed for, sets
  ``motion.shaper_frequency = √(g / l_design)`` (empty: designed for the cable length itself);
* ``after_stop``, the time simulated after the move ends, sets
  ``simulation.duration = end of the move + after_stop`` (0: the run ends at the stop);
* the plotted time histories keep every k-th step (``simulation.output_every``) so that a run
  sends at most :data:`MAX_ROWS` points to the browser; the summary's extremes are still
  taken over every step, and the exported scenario carries the same value.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ..errors import ScenarioError
from ..scenario.schema import PROFILE_KEYS as NEEDED_KEYS

#: most rows of time histories a run keeps for the plots (sets ``simulation.output_every``)
MAX_ROWS = 2000

PROFILE_LABELS = {
    "constant": "constant",
    "ramp": "ramp",
    "sine": "sine",
    "scurve": "S-curve (jerk-limited)",
    "uniform": "uniform",
}
SHAPER_LABELS = {"none": "none", "zv": "ZV", "zvd": "ZVD", "zvdd": "ZVDD", "ei": "EI"}
#: the profile value of a scenario whose motion is a ``[[motion.moves]]`` sequence
MOVES = "moves"

#: the motion keys each profile takes from the controls (those the schema says it needs); the
#: controls' other motion keys are left out of the scenario (a table or a sequence of moves
#: gives the positions itself)
PROFILE_KEYS = {
    profile: tuple(f"motion.{key}" for key in keys) for profile, keys in NEEDED_KEYS.items()
} | {"table": (), MOVES: ()}
MOTION_KEYS = {key for keys in PROFILE_KEYS.values() for key in keys}
MODEL_LABELS = {
    "force": "force (moving load)",
    "mass": "mass (no swing)",
    "pendulum": "pendulum",
    "elastic_pendulum": "elastic pendulum",
}


@dataclass(frozen=True)
class NumberControl:
    """A slider (or, when ``optional``, a number box that may be left empty).

    Attributes
    ----------
    name : str
        Identifier of the control (also the widget's name in the page).
    key : str or None
        The dotted scenario key it sets; None for a derived control.
    label, unit : str
        What the page shows, and the unit of the shown value.
    factor : float
        SI value of the key = shown value × factor.
    start, end, step : float
        Slider range and resolution, in the shown unit.
    value : float or None
        Current shown value.
    """

    name: str
    key: str | None
    label: str
    unit: str
    factor: float
    start: float
    end: float
    step: float
    value: float | None
    optional: bool = False
    integer: bool = False

    @property
    def title(self) -> str:
        return f"{self.label} ({self.unit})" if self.unit else self.label


@dataclass(frozen=True)
class ChoiceControl:
    """A drop-down list: ``options`` are ``(scenario value, label)`` pairs."""

    name: str
    key: str
    label: str
    options: tuple[tuple[str, str], ...]
    value: str

    @property
    def title(self) -> str:
        return self.label


Control = NumberControl | ChoiceControl


def slider_step(low: float, high: float) -> float:
    """A power of ten that splits [low, high] into 1,000 to 10,000 steps: fine enough to
    move a value by 0.1 % of the range or less, so a drag shows 4 significant digits (a
    positive slider then starts one step above zero)."""
    return 10.0 ** math.floor(math.log10((high - low) / 1000.0))


def _slider(
    name: str,
    key: str | None,
    label: str,
    unit: str,
    value: float,
    low: float,
    high: float,
    factor: float = 1.0,
    positive: bool = True,
) -> NumberControl:
    """A slider over [low, high] widened to hold ``value`` (shown unit). A ``positive``
    slider starts one step above zero: a zero mass, length or speed is not a crane."""
    low, high = min(low, value), max(high, value)
    step = slider_step(low, high)
    # Round the ends onto the step grid so the slider can land exactly on them.
    low = math.floor(low / step) * step
    if positive:
        low = max(low, step)
    high = math.ceil(high / step) * step
    return NumberControl(name, key, label, unit, factor, low, high, step, value)


def _mass_slider(name: str, key: str, label: str, kg: float) -> NumberControl:
    """A mass in tonnes, from (almost) zero to twice the scenario's."""
    return _slider(name, key, label, "t", kg / 1e3, 0.0, max(2.0 * kg / 1e3, 0.001), factor=1e3)


def _move_end(scenario) -> float:
    """End time (s) of the scenario's move (the default duration of a run)."""
    from ..motion import trolley_motion

    return trolley_motion(scenario).end_time


def controls_for(scenario) -> list[Control]:
    """The controls of the explorer, set to ``scenario``'s values.

    Ranges scale with the scenario (about 0 to 2-3 times each value) so that the same page
    serves a 70 kg laboratory model and a 300 t crane.
    """
    g, p, t, m, sim = (
        scenario.girder,
        scenario.payload,
        scenario.trolley,
        scenario.motion,
        scenario.simulation,
    )
    profiles = dict(PROFILE_LABELS)
    profile = MOVES if m.moves else m.profile
    if profile == "table":
        profiles["table"] = "table (from the scenario)"
    elif profile == MOVES:
        profiles[MOVES] = "the scenario's sequence of moves"
    speed = m.max_speed if m.max_speed is not None else 0.5
    accel = m.accel_time if m.accel_time is not None else 2.0
    # an S-curve's limits; by default the constant profile's acceleration, reached in a
    # quarter of the acceleration time
    max_accel = m.max_accel if m.max_accel is not None else speed / accel
    max_jerk = m.max_jerk if m.max_jerk is not None else 4 * max_accel / accel
    start = m.start or 0.0
    distance = m.distance if m.distance is not None else max(g.length - start, 0.1) / 2
    design_length = (
        None if m.shaper_frequency is None else sim.gravity / m.shaper_frequency**2
    )  # the shaper's √(g / l) inverted
    duration = sim.duration
    after = max(0.0, duration - _move_end(scenario)) if duration is not None else 0.0
    controls: list[Control] = [
        ChoiceControl(
            "profile", "motion.profile", "acceleration profile", tuple(profiles.items()), profile
        ),
        _slider(
            "max_speed", "motion.max_speed", "max speed", "m/s", speed, 0.0, max(1.0, 2.5 * speed)
        ),
        _slider(
            "accel_time",
            "motion.accel_time",
            "acceleration time",
            "s",
            accel,
            0.0,
            max(20.0, 2.5 * accel),
        ),
        _slider(
            "max_accel",
            "motion.max_accel",
            "max acceleration (S-curve)",
            "m/s²",
            max_accel,
            0.0,
            max(1.0, 3.0 * max_accel),
        ),
        _slider(
            "max_jerk",
            "motion.max_jerk",
            "max jerk (S-curve)",
            "m/s³",
            max_jerk,
            0.0,
            max(1.0, 3.0 * max_jerk),
        ),
        # negative: a move back toward x = 0, as far as the start allows (0 itself is refused)
        _slider(
            "distance",
            "motion.distance",
            "distance travelled (negative: toward x = 0)",
            "m",
            distance,
            -start,
            max(g.length - start, distance),
            positive=start <= 0,
        ),
        ChoiceControl(
            "shaper", "motion.shaper", "input shaper", tuple(SHAPER_LABELS.items()), m.shaper
        ),
        NumberControl(
            "shaper_length",
            None,
            "shaper design cable length",
            "m",
            1.0,
            0.0,
            0.0,
            0.01,
            design_length,
            optional=True,
        ),
        _mass_slider("payload_mass", "payload.mass", "payload mass", p.mass),
        _mass_slider("trolley_mass", "trolley.mass", "trolley mass", t.mass),
        _slider(
            "cable_length",
            "payload.cable_length",
            "cable length",
            "m",
            p.cable_length,
            0.0,
            max(30.0, 2.0 * p.cable_length),
        ),
        ChoiceControl("model", "simulation.model", "model", tuple(MODEL_LABELS.items()), sim.model),
        NumberControl(
            "modes",
            "simulation.modes",
            "girder modes N",
            "",
            1.0,
            1,
            100,
            1,
            sim.modes,
            integer=True,
        ),
        _slider(
            "damping",
            "girder.damping_ratio",
            "girder damping ratio ζ",
            "%",
            100.0 * g.damping_ratio,
            0.0,
            10.0,
            factor=0.01,
            positive=False,
        ),
        _slider(
            "after_stop",
            None,
            "time simulated after the stop",
            "s",
            after,
            0.0,
            max(60.0, after),
            positive=False,
        ),
        NumberControl(
            "deflection_limit",
            "girder.deflection_limit_ratio",
            "deflection limit L/δ",
            "",
            1.0,
            0.0,
            0.0,
            1.0,
            g.deflection_limit_ratio,
            optional=True,
        ),
    ]
    return controls


def _si(value: float) -> float:
    return float(f"{value:.12g}")


def _set(data: dict[str, Any], dotted: str, value: Any) -> None:
    section, _, key = dotted.rpartition(".")
    target = data
    for part in section.split("."):
        target = target.setdefault(part, {})
    if value is None:
        target.pop(key, None)
    else:
        target[key] = value


def build_scenario(base: Mapping[str, Any], values: Mapping[str, Any], controls=None):
    """The scenario the controls describe.

    Parameters
    ----------
    base : mapping
        The starting scenario as :meth:`Scenario.to_dict` gives it; keys the controls do not
        touch (girder section, dt, gravity, ...) are kept.
    values : mapping
        Shown value of each control, by control name (a subset is fine).
    controls : list, optional
        The control descriptions (:func:`controls_for` of ``base`` by default).

    Returns
    -------
    Scenario
        Validated.

    Raises
    ------
    ScenarioError
        A one-line message naming the scenario key (or the control) and the bad value.
    """
    import copy

    from ..scenario import load_scenario

    data = copy.deepcopy(dict(base))
    if controls is None:
        controls = controls_for(load_scenario(data))
    by_name = {c.name: c for c in controls}
    shown = {c.name: c.value for c in controls} | dict(values)
    profile = shown.get("profile", data.get("motion", {}).get("profile"))
    motion = data.setdefault("motion", {})
    if profile == MOVES:
        motion.pop("profile", None)  # each move has its own
    else:
        motion.pop("moves", None)  # a single move replaces the sequence
    for key in MOTION_KEYS - set(PROFILE_KEYS.get(profile, ())):
        motion.pop(key.partition(".")[2], None)
    for name, value in shown.items():
        control = by_name.get(name)
        if control is None or control.key is None:
            continue
        if control.key in MOTION_KEYS - set(PROFILE_KEYS.get(profile, ())):
            continue
        if control.key == "motion.profile" and value == MOVES:
            continue
        if isinstance(control, NumberControl) and value is not None:
            value = float(value)
            if not math.isfinite(value):
                raise ScenarioError(f"{control.key} = {value!r} is not allowed: must be finite")
            # 12 digits: 123.4 t is 123400.0 kg in the file, not 123400.00000000001
            value = int(round(value)) if control.integer else _si(value * control.factor)
        _set(data, control.key, value)
    # derived: the shaper's design frequency
    design = shown.get("shaper_length")
    frequency = None
    if design is not None:
        design = float(design)
        if not design > 0 or not math.isfinite(design):
            raise ScenarioError(
                f"shaper design cable length = {design!r} is not allowed: must be a finite "
                "number > 0, or empty for the cable length itself (unit: m)"
            )
        gravity = data.get("simulation", {}).get("gravity", 9.81)
        frequency = math.sqrt(gravity / design)
    _set(data, "motion.shaper_frequency", frequency)
    # derived: the duration, from the end of the move (which the motion keys fix)
    _set(data, "simulation.duration", None)
    _set(data, "simulation.output_every", None)
    scenario = load_scenario(data)
    after = float(shown.get("after_stop") or 0.0)
    if after < 0 or not math.isfinite(after):
        raise ScenarioError(
            f"time simulated after the stop = {after!r} is not allowed: must be >= 0 (unit: s)"
        )
    duration = _move_end(scenario) + after if after > 0 else None
    steps = (duration if duration is not None else _move_end(scenario)) / scenario.simulation.dt
    every = max(1, math.ceil(steps / MAX_ROWS))
    changes = {"simulation.duration": duration} if duration is not None else {}
    if every > 1:
        changes["simulation.output_every"] = every
    return scenario.replace(changes) if changes else scenario
