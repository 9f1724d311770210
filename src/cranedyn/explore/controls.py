"""The explorer's controls: what each one sets in the scenario, its range, its unit.

The controls are described here as plain data (no Bokeh) so that turning control values into a
scenario is tested on its own. A control shows a value in a convenient unit (tonnes, %) and
writes the SI value of the scenario key (``SI = shown * factor``). Three controls are derived
rather than copied into a key:

* ``shaper_length``, the cable length the shaper is designed for, sets
  ``motion.shaper_frequency = √(g / l_design)`` (empty: designed for the cable length itself);
* ``after_stop``, the time simulated after the move ends, sets
  ``simulation.duration = end of the move + after_stop`` (0: the run ends at the stop); the
  move ends when both the trolley and the hoist have stopped (at t = 0 when nothing moves:
  then the run lasts ``after_stop``);
* the plotted time histories keep every k-th step (``simulation.output_every``) so that a run
  sends at most :data:`MAX_ROWS` points to the browser; the summary's extremes are still
  taken over every step, and the exported scenario carries the same value.

A profile takes only the keys it uses, so every profile can be picked whatever the starting
scenario gave: a time table (``motion.file`` or ``motion.times``/``motion.positions``, with
its ``spline``) is left out of any other profile, which starts where the table started
(``motion.start``); the table takes no ``start``. A shaper design cable length typed in
replaces the scenario's ``motion.shaper_cable_range``; left empty, the range is kept.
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
#: the profile of a trolley standing still (offered when the scenario starts with it)
STANDING = {"none": "none (the trolley stands still)"}
#: the motion keys of a time table: no other profile takes them
TABLE_KEYS = ("file", "times", "positions", "spline")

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
    #: what an empty ``optional`` box means (shown in the box)
    empty: str = "none"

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
    """End time (s) of the scenario's move: when both the trolley and the hoist have stopped
    (the default duration of a run; 0 when nothing moves)."""
    from ..motion import rope_length, trolley_motion

    return max(trolley_motion(scenario).end_time, rope_length(scenario).end_time)


def table_ends(motion: Mapping[str, Any]) -> tuple[float, float]:
    """First and last position (m) of the time table of a scenario's ``motion`` section (as
    :meth:`Scenario.to_dict` gives it: inline, or a CSV file with an absolute path)."""
    if motion.get("positions") is not None:
        positions = motion["positions"]
    else:
        from ..motion import read_table

        positions = read_table(motion["file"])[1]
    return float(positions[0]), float(positions[-1])


def _table_speed(scenario) -> float:
    """Highest trolley speed (m/s) along the scenario's time table, 4 significant digits."""
    import numpy as np

    from ..motion import trolley_motion

    motion = trolley_motion(scenario)
    t = np.linspace(0.0, motion.end_time, 4001)
    peak = float(np.max(np.abs(motion.evaluate(t).v)))
    return float(f"{peak:.4g}") if peak > 0 else 0.5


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
    speed = m.max_speed if m.max_speed is not None else 0.5
    start = m.start or 0.0
    distance = m.distance
    if profile == "table":
        profiles["table"] = "table (from the scenario)"
        # the other profiles start where the table starts, and by default travel as far
        start, end = table_ends(scenario.to_dict()["motion"])
        distance = end - start if end != start else None
        speed = _table_speed(scenario)
    elif profile == MOVES:
        profiles[MOVES] = "the scenario's sequence of moves"
    elif profile in STANDING:
        profiles |= STANDING
    if distance is None:
        distance = max(g.length - start, 0.1) / 2
    # by default a time to reach the speed that the distance allows (as the schema wants)
    accel = m.accel_time if m.accel_time is not None else min(2.0, abs(distance) / speed / 2)
    # an S-curve's limits; by default the constant profile's acceleration, reached in a
    # quarter of the acceleration time
    max_accel = m.max_accel if m.max_accel is not None else speed / accel
    max_jerk = m.max_jerk if m.max_jerk is not None else 4 * max_accel / accel
    design_length = (
        None if m.shaper_frequency is None else sim.gravity / m.shaper_frequency**2
    )  # the shaper's √(g / l) inverted
    design_empty = "the cable length"
    if m.shaper_cable_range is not None:
        low, high = m.shaper_cable_range
        design_empty = f"the scenario's range {low:g}-{high:g} m"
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
            empty=design_empty,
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
    _fit_motion(data.setdefault("motion", {}), profile)
    unused = MOTION_KEYS - set(PROFILE_KEYS.get(profile, ()))
    for name, value in shown.items():
        control = by_name.get(name)
        if control is None or control.key is None or control.key in unused:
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
    # derived: the shaper's design frequency (typed in, it replaces a designed-for range)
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
        _set(data, "motion.shaper_cable_range", None)
    _set(data, "motion.shaper_frequency", frequency)
    after = float(shown.get("after_stop") or 0.0)
    if after < 0 or not math.isfinite(after):
        raise ScenarioError(
            f"time simulated after the stop = {after!r} is not allowed: must be >= 0 (unit: s)"
        )
    # derived: the duration, from the end of the move (which the motion keys fix), and the
    # kept rows; both are set before the scenario is checked against the memory budget
    provisional = _provisional(data, after)
    end = _move_end(provisional)
    if end == 0 and after == 0:
        raise ScenarioError(
            "time simulated after the stop = 0.0 is not allowed here: nothing moves (profile "
            "'none' and no hoist motion), so the run needs a time > 0 (unit: s)"
        )
    duration = end + after if after > 0 else None
    steps = (end + after) / provisional.simulation.dt
    _set(data, "simulation.duration", duration)
    _set(data, "simulation.output_every", max(1, math.ceil(steps / MAX_ROWS)))
    return load_scenario(data)


def _fit_motion(motion: dict[str, Any], profile: str | None) -> None:
    """Drop from the ``motion`` section what ``profile`` does not take (in place): the other
    profiles' keys, a sequence of moves, a time table; a move from where a table started."""
    if profile == MOVES:
        motion.pop("profile", None)  # each move has its own
    else:
        motion.pop("moves", None)  # a single move replaces the sequence
    for key in MOTION_KEYS - set(PROFILE_KEYS.get(profile, ())):
        motion.pop(key.partition(".")[2], None)
    if profile == "table":
        motion.pop("start", None)  # the table gives the positions
    elif any(motion.get(key) is not None for key in TABLE_KEYS[:3]):
        if motion.get("start") is None:
            motion["start"] = table_ends(motion)[0]
        for key in TABLE_KEYS:
            motion.pop(key, None)


def _provisional(data: dict[str, Any], after: float):
    """The scenario of ``data`` with its natural duration (or, when nothing moves, lasting
    ``after``), checked but not yet against the memory budget: enough to find when its move
    ends, before ``output_every`` is chosen."""
    from ..scenario import load_scenario

    trial = copy_sections(data, "simulation")
    sim = trial["simulation"]
    sim.pop("output_every", None)
    sim["memory_budget"] = 1e300  # the kept rows are chosen from the move's end
    sim.pop("duration", None)
    try:
        return load_scenario(trial)
    except ScenarioError:
        if trial["motion"].get("profile") != "none":
            raise
        # nothing moves, so there is no natural end: the run lasts `after` (the caller
        # refuses 0, naming the control rather than simulation.duration)
        sim["duration"] = after if after > 0 else 1.0
        return load_scenario(trial)


def copy_sections(data: Mapping[str, Any], *sections: str) -> dict[str, Any]:
    """A copy of ``data`` with fresh copies of the named sections (the rest shared)."""
    return dict(data) | {name: dict(data.get(name, {})) for name in sections}
