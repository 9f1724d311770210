"""The scenario: a typed, validated description of one crane and one trolley move.

A scenario is read from a TOML file or a nested dictionary with the sections ``girder``,
``trolley``, ``payload``, ``motion`` and ``simulation``. All quantities are SI. Validation
happens once, here, and every failure becomes a one-line :class:`~cranedyn.errors.ScenarioError`
naming the field, the bad value, what is allowed and the unit.
"""

from __future__ import annotations

import difflib
import math
import re
import reprlib
import tomllib
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    ValidationError,
    ValidationInfo,
    field_validator,
)
from pydantic_core import PydanticCustomError

from ..errors import ScenarioError, did_you_mean
from ..motion.grid import MAX_STEPS

PROFILES = ("constant", "ramp", "sine", "scurve", "uniform", "table", "none")
MODELS = ("force", "mass", "pendulum", "elastic_pendulum")
#: the anti-sway input shapers of a drive ([motion] and [bridge])
ShaperName = Literal["none", "zv", "zvd", "zvdd", "ei"]
SHAPERS = typing.get_args(ShaperName)
#: the end conditions of a time table's cubic spline
SplineEnds = Literal["clamped", "natural", "not-a-knot"]
#: the profiles a single move of ``[[motion.moves]]`` may use
MOVE_PROFILES = ("constant", "ramp", "sine", "scurve")
#: EN 1993-1-9 detail categories: the stress range (MPa) a detail survives 2e6 times
DETAIL_CATEGORIES = (160, 140, 125, 112, 100, 90, 80, 71, 63, 56, 50, 45, 40, 36)
FATIGUE_CURVES = ("en1993", "single_slope")


def _field(default: Any, unit: str, description: str, **constraints: Any) -> Any:
    """A pydantic field that records its unit, so error messages can name it."""
    return Field(default, description=description, json_schema_extra={"unit": unit}, **constraints)


class _Section(BaseModel):
    # Unknown keys are errors (with a did-you-mean), never silently dropped; NaN and inf are
    # rejected because no physical input here is meaningfully infinite.
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)

    @field_validator("*", mode="before")
    @classmethod
    def _numbers_are_numbers(cls, value: Any, info: ValidationInfo) -> Any:
        annotation = cls.model_fields[info.field_name].annotation
        if _expects_number(annotation):
            return _no_text(value)
        if annotation is bool and not isinstance(value, bool):
            # pydantic's lax mode reads "yes", 1 and 1.0 as true; a switch is true or false.
            raise PydanticCustomError("bool_type", "Input should be true or false")
        return value


def _no_text(value: Any) -> Any:
    """Refuse text and booleans where a number is expected."""
    # TOML tells 5 from "5" and 1 from true; pydantic's lax mode would quietly turn the text
    # "80000" into a number and true into 1, hiding a slip in the file.
    if isinstance(value, (str, bool)):
        raise PydanticCustomError("number_type", "Input should be a number")
    return value


def _expects_number(annotation: Any) -> bool:
    """Whether a field holds a number (possibly optional); booleans are not numbers."""
    args = typing.get_args(annotation) or (annotation,)
    return any(a in (int, float) for a in args) and not any(a in (str, bool) for a in args)


#: a number inside a list (table times and positions)
_Number = Annotated[float, BeforeValidator(_no_text)]


class Girder(_Section):
    """Simply supported Euler–Bernoulli girder (both girders of a double-girder crane)."""

    length: float = _field(..., "m", "span L", gt=0)
    youngs_modulus: float = _field(..., "Pa", "Young's modulus E", gt=0)
    density: float = _field(..., "kg/m^3", "density rho", gt=0)
    area: float = _field(..., "m^2", "cross-section area A", gt=0)
    second_moment: float = _field(..., "m^4", "second moment of area I", gt=0)
    lateral_second_moment: float | None = _field(
        None,
        "m^4",
        "second moment of area I_z for horizontal bending (with simulation.lateral_modes)",
        gt=0,
    )
    lateral_section_modulus: float | None = _field(
        None,
        "m^3",
        "elastic section modulus W_z = I_z / y_max for the horizontal bending stress at midspan "
        "(with simulation.lateral_modes)",
        gt=0,
    )
    damping_ratio: float = _field(0.0, "1", "modal damping ratio, same for every mode", ge=0, lt=1)
    modal_damping: tuple[_Number, ...] | None = _field(
        None,
        "1",
        "damping ratio of each mode, from mode 1 (higher modes take the last value), each >= 0 "
        "and < 1",
    )
    rayleigh_alpha: float | None = _field(
        None, "1/s", "Rayleigh damping C = alpha M + beta K: the mass coefficient alpha", ge=0
    )
    rayleigh_beta: float | None = _field(
        None, "s", "Rayleigh damping C = alpha M + beta K: the stiffness coefficient beta", ge=0
    )
    rayleigh_frequencies: tuple[_Number, ...] | None = _field(
        None, "Hz", "Rayleigh damping: the two frequencies f_1, f_2 where rayleigh_ratios hold"
    )
    rayleigh_ratios: tuple[_Number, ...] | None = _field(
        None, "1", "Rayleigh damping: the damping ratios at rayleigh_frequencies"
    )
    section_modulus: float | tuple[float, ...] | None = _field(
        None,
        "m^3",
        "elastic section modulus W = I / z_max for the bending stress: one value, or a list "
        "with one per section of outputs.sections",
    )
    deflection_limit_ratio: float | None = _field(
        None, "1", "allowed span-to-deflection ratio L / delta_max (e.g. 700)", gt=0
    )
    include_self_weight: bool = _field(
        False, "-", "add the girder's self-weight as a static offset to the design quantities"
    )

    @field_validator("section_modulus", mode="before")
    @classmethod
    def _positive_moduli(cls, value: Any) -> Any:
        # One rule for both forms, so a bad list entry names the rule rather than the two
        # branches of the union (pydantic would report one error per branch).
        rule = "must be a finite number > 0, or a non-empty list of them (one per section)"
        entries = value if isinstance(value, (list, tuple)) else [value]
        if value is None:
            return value
        if isinstance(value, (list, tuple)) and not value:
            raise PydanticCustomError("section_modulus", rule)
        for entry in entries:
            if (
                isinstance(entry, bool)
                or not isinstance(entry, (int, float))
                or not (0 < entry < float("inf"))
            ):
                raise PydanticCustomError("section_modulus", rule)
        return tuple(float(v) for v in value) if isinstance(value, (list, tuple)) else value


class Trolley(_Section):
    """The trolley: a point mass riding on the girder."""

    mass: float = _field(..., "kg", "trolley mass m_c", gt=0)


class Payload(_Section):
    """The payload: a point mass on an inextensible, massless cable."""

    mass: float = _field(..., "kg", "payload mass m_p", gt=0)
    cable_length: float = _field(..., "m", "cable length l", gt=0)
    initial_angle: float = _field(
        0.0,
        "rad",
        "swing angle at t = 0 (from the downward vertical, + toward +x)",
        gt=-3.14159,
        lt=3.14159,
    )
    initial_rate: float = _field(0.0, "rad/s", "swing rate at t = 0")
    rope_EA: float | None = _field(
        None, "N", "axial rigidity EA of the rope (elastic_pendulum: k = EA / cable_length)", gt=0
    )
    rope_stiffness: float | None = _field(
        None, "N/m", "axial stiffness k of the rope (elastic_pendulum), instead of rope_EA", gt=0
    )
    rope_damping: float = _field(0.0, "N s/m", "axial viscous damping of the rope", ge=0)
    initial_angle_y: float = _field(
        0.0,
        "rad",
        "swing angle across the girder at t = 0 (spherical swing: theta_y, + toward +y)",
        gt=-1.5707963,
        lt=1.5707963,
    )
    initial_rate_y: float = _field(0.0, "rad/s", "swing rate across the girder at t = 0")
    rope_falls: int = _field(
        1, "1", "rope falls n of the reeving (k = n EA / l with payload.rope_EA)", ge=1, le=64
    )
    initial: Literal["hanging", "grounded"] = _field(
        "hanging", "-", "the load at t = 0: hanging on the rope, or resting on the floor"
    )
    slack: float = _field(0.0, "m", "slack rope at t = 0 (grounded: reeled in before lift)", ge=0)
    release_mass: float | None = _field(
        None, "kg", "mass dropped at payload.release_time (a grab opens, a magnet drops)", gt=0
    )
    release_time: float | None = _field(None, "s", "when payload.release_mass is dropped", ge=0)


class Hoist(_Section):
    """The prescribed hoist motion: the unstretched rope length l(t).

    Speeds and distances are the hook's (the load's); ``payload.rope_falls`` changes only the
    rope stiffness.
    """

    profile: Literal["none", "constant", "ramp", "sine", "table"] = _field(
        "none", "-", "hoist profile: the trolley's acceleration shapes, or a table of lengths"
    )
    speed: float | None = _field(
        None, "m/s", "hook speed at cruise, positive when raising (the rope shortens)"
    )
    accel_time: float | None = _field(None, "s", "duration of the hoist's acceleration", gt=0)
    distance: float | None = _field(
        None, "m", "rope reeled in, positive when raising, negative when lowering"
    )
    start_time: float | None = _field(None, "s", "when the hoist starts (default 0)", ge=0)
    times: tuple[_Number, ...] | None = _field(None, "s", "table: times")
    lengths: tuple[_Number, ...] | None = _field(None, "m", "table: rope lengths l at the times")
    max_length: float | None = _field(
        None, "m", "the longest rope (hook to trolley) the drum holds", gt=0
    )


def _not_zero(value: float | None) -> float | None:
    if value == 0:
        raise PydanticCustomError("non_zero", "Input should not be 0")
    return value


class _Travel(_Section):
    """A section that describes a drive's travel (a move, the trolley's ``[motion]``, the
    ``[bridge]``): its ``distance`` may be negative but never 0."""

    # check_fields=False: the field is declared by each subclass, in that section's key order
    @field_validator("distance", check_fields=False)
    @classmethod
    def _distance_is_not_zero(cls, value: float | None) -> float | None:
        return _not_zero(value)


# -- keys of a drive's profile that [motion] (the trolley) and [bridge] share ------------------
# One definition each (default, unit, rule, description); a factory rather than a shared base
# class because a base's fields would come first, and the order of a section's keys is part of
# its error messages ("allowed here: ...") and of the JSON schema.


def _accel_time() -> Any:
    return _field(None, "s", "duration of the acceleration phase", gt=0)


def _times() -> Any:
    return _field(None, "s", "inline time table: times")


#: the ends of a table's spline when the scenario does not say
_DEFAULT_SPLINE = "clamped"


def _spline() -> Any:
    return _field(
        _DEFAULT_SPLINE,
        "-",
        "end conditions of the table's cubic spline (clamped: at rest at both ends)",
    )


def _unused_spline(section: Motion | Bridge, where: str) -> list[tuple[str, str]]:
    """A ``spline`` the user set where no table reads it (``where``: ``motion`` or ``bridge``).

    Only other ends than the default count: ``spline = "clamped"`` beside any profile is what
    cranedyn 0.1 wrote into every scenario file it saved (``run --out``, ``demo``, results),
    and those files keep running; the default does nothing there, as it never did."""
    moves = getattr(section, "moves", None) is not None  # the bridge has no moves
    if section.spline == _DEFAULT_SPLINE or (section.profile == "table" and not moves):
        return []
    used = "[[motion.moves]]" if moves else f"profile '{section.profile}'"
    return [
        (
            f"{where}.spline",
            f"{where}.spline = {section.spline!r} is not used with {used}: spline applies only "
            'to profile = "table" (the end conditions of the table\'s cubic spline); remove it',
        )
    ]


def _shaper(profile: str) -> Any:
    """``profile``: whose profile the shaper shapes, for the description."""
    return _field("none", "-", f"anti-sway input shaper convolved with {profile}")


def _shaper_damping() -> Any:
    return _field(0.0, "1", "damping ratio the shaper is designed for", ge=0, lt=1)


def _shaper_frequency() -> Any:
    return _field(
        None, "rad/s", "swing frequency the shaper cancels (default sqrt(g / cable_length))", gt=0
    )


def _shaper_tolerance() -> Any:
    return _field(
        0.05, "1", "EI shaper: residual fraction tolerated at the design frequency", gt=0, lt=1
    )


def _shaper_cable_range() -> Any:
    return _field(
        None, "m", "design the shaper for this range of cable lengths [shortest, longest]"
    )


class Move(_Travel):
    """One move of a ``[[motion.moves]]`` sequence: from rest to rest, then a rest."""

    profile: Literal["constant", "ramp", "sine", "scurve"] = _field(
        "constant", "-", "acceleration profile of this move"
    )
    distance: float = _field(..., "m", "travel of this move (negative: toward x = 0), not 0")
    max_speed: float = _field(..., "m/s", "cruise speed", gt=0)
    accel_time: float | None = _accel_time()
    max_accel: float | None = _field(None, "m/s^2", "acceleration limit (scurve)", gt=0)
    max_jerk: float | None = _field(None, "m/s^3", "jerk limit (scurve)", gt=0)
    dwell: float = _field(0.0, "s", "rest after this move, before the next one starts", ge=0)


class Motion(_Travel):
    """The prescribed trolley motion."""

    profile: Literal["constant", "ramp", "sine", "scurve", "uniform", "table", "none"] = _field(
        "constant", "-", "acceleration profile (none: the trolley stands still at start)"
    )
    start: float | None = _field(None, "m", "trolley position at t = 0 (default 0)", ge=0)
    max_speed: float | None = _field(None, "m/s", "cruise speed (the speed, for uniform)", gt=0)
    accel_time: float | None = _accel_time()
    max_accel: float | None = _field(
        None, "m/s^2", "acceleration limit of the scurve profile", gt=0
    )
    max_jerk: float | None = _field(None, "m/s^3", "jerk limit of the scurve profile", gt=0)
    distance: float | None = _field(
        None, "m", "distance travelled (negative: a move toward x = 0), not 0"
    )
    moves: tuple[Move, ...] | None = _field(
        None, "-", "a sequence of moves ([[motion.moves]]) instead of one profile"
    )
    file: str | None = _field(None, "-", "CSV time table with columns time (s), position (m)")
    times: tuple[_Number, ...] | None = _times()
    positions: tuple[_Number, ...] | None = _field(None, "m", "inline time table: positions")
    spline: SplineEnds = _spline()
    shaper: ShaperName = _shaper("the profile")
    shaper_damping: float = _shaper_damping()
    shaper_frequency: float | None = _shaper_frequency()
    shaper_tolerance: float = _shaper_tolerance()
    shaper_cable_range: tuple[_Number, _Number] | None = _shaper_cable_range()


class Bridge(_Travel):
    """The bridge's travel along the runway (y), carrying the girder: the profiles and shapers
    of ``[motion]``, or a time table."""

    profile: Literal["constant", "ramp", "sine", "scurve", "table"] = _field(
        "constant", "-", "acceleration profile of the bridge"
    )
    max_speed: float | None = _field(None, "m/s", "bridge cruise speed", gt=0)
    accel_time: float | None = _accel_time()
    max_accel: float | None = _field(None, "m/s^2", "acceleration limit (scurve)", gt=0)
    max_jerk: float | None = _field(None, "m/s^3", "jerk limit (scurve)", gt=0)
    distance: float | None = _field(
        None, "m", "bridge travel along the runway (negative: toward -y), not 0"
    )
    start_time: float = _field(0.0, "s", "time the bridge starts to move", ge=0)
    times: tuple[_Number, ...] | None = _times()
    positions: tuple[_Number, ...] | None = _field(
        None, "m", "inline time table: bridge positions along the runway (either sign)"
    )
    spline: SplineEnds = _spline()
    shaper: ShaperName = _shaper("the bridge's profile")
    shaper_damping: float = _shaper_damping()
    shaper_frequency: float | None = _shaper_frequency()
    shaper_tolerance: float = _shaper_tolerance()
    shaper_cable_range: tuple[_Number, _Number] | None = _shaper_cable_range()

    @property
    def travels(self) -> bool:
        """Whether the bridge moves at all."""
        if self.profile == "table":
            return self.positions is not None and len(set(self.positions)) > 1
        return True


class Outputs(_Section):
    """Extra outputs of a run: the girder sections with moment, stress and deflection histories."""

    sections: tuple[_Number, ...] | None = _field(
        None, "m", "girder sections x, from the left support, for the section histories [midspan]"
    )


class Fatigue(_Section):
    """The S-N curve of the girder's fatigue check (EN 1993-1-9)."""

    detail_category: float = _field(
        71, "MPa", "EN 1993-1-9 detail category: the stress range survived 2e6 times"
    )
    gamma_Ff: float = _field(1.0, "1", "partial factor on the stress ranges", ge=1)
    gamma_Mf: float = _field(1.0, "1", "partial factor on the fatigue strength", ge=1)
    curve: Literal["en1993", "single_slope"] = _field(
        "en1993",
        "-",
        "en1993: m = 3, m = 5 below the 5e6-cycle limit, cut-off at 1e8; single_slope: m = 3, "
        "no endurance limit",
    )

    @field_validator("detail_category")
    @classmethod
    def _known_category(cls, value: float) -> float:
        if value not in DETAIL_CATEGORIES:
            allowed = ", ".join(str(c) for c in DETAIL_CATEGORIES)
            raise PydanticCustomError("detail_category", "allowed: {allowed}", {"allowed": allowed})
        return value


class Simulation(_Section):
    """Model choice, discretisation and solver settings."""

    model: Literal["force", "mass", "pendulum", "elastic_pendulum"] = _field(
        "pendulum", "-", "physical model"
    )
    modes: int = _field(10, "1", "number of girder sine modes N", ge=1, le=500)
    lateral_modes: int = _field(
        0,
        "1",
        "number of lateral (horizontal) girder sine modes; 0: laterally rigid (needs "
        "girder.lateral_second_moment and the spherical swing)",
        ge=0,
        le=500,
    )
    dt: float = _field(0.001, "s", "time step (default 1 ms; not with simulation.tolerance)", gt=0)
    tolerance: float | None = _field(
        None,
        "1",
        "relative accuracy wanted of the max midspan deflection and the residual swing "
        "amplitude: cranedyn picks the step (instead of simulation.dt); below 1e-8 Newton's "
        "tolerance and round-off would dominate",
        ge=1e-8,
        lt=1,
    )
    error_estimate: bool = _field(
        False,
        "-",
        "also estimate the relative error of a run with the given dt (summary key "
        "estimated_error; two extra runs at 2 dt and 4 dt)",
    )
    duration: float | None = _field(
        None, "s", "simulated time (default: until the move ends)", gt=0
    )
    gravity: float = _field(9.81, "m/s^2", "gravitational acceleration g", gt=0)
    initial_girder: Literal["static", "rest"] = _field(
        "static", "-", "girder at t = 0: static equilibrium under the load, or at rest undeformed"
    )
    newmark_gamma: float = _field(0.5, "1", "Newmark gamma", ge=0.5, le=1.0)
    newmark_beta: float = _field(0.25, "1", "Newmark beta", ge=0.0, le=0.5)
    newton_tol: float = _field(
        1e-10, "1", "Newton tolerance on the acceleration update", gt=0, lt=1
    )
    max_newton_iter: int = _field(25, "1", "Newton iteration cap per step", ge=1, le=1000)
    integrator: Literal["kernel", "reference"] = _field(
        "kernel",
        "-",
        "time integrator: the compiled O(N) kernel, or the readable reference implementation",
    )
    output_every: int = _field(
        1,
        "1",
        "keep every k-th step in the time histories (the last step always; the summary still "
        "covers every step)",
        ge=1,
        # no run has more steps (motion.MAX_STEPS): a larger k keeps the first and last row
        le=MAX_STEPS,
    )
    accuracy: float = _field(
        0.01,
        "1",
        "largest relative period error the time step may give the swing and the highest "
        "retained girder mode (the run warns beyond it)",
        gt=0,
    )
    memory_budget: float = _field(
        2e9,
        "B",
        "largest memory the time histories of a run may need; a run needing more is refused "
        "before it starts (raise simulation.output_every)",
        gt=0,
    )
    swing: Literal["planar", "spherical"] = _field(
        "planar",
        "-",
        "payload swing: in the girder's plane (theta), or spherical (theta_x, theta_y; needs "
        "model 'pendulum' or 'elastic_pendulum')",
    )
    resonance_margin: float = _field(
        0.1,
        "1",
        "cranedyn run warns when the cable length is within this relative margin of a resonance",
        ge=0,
    )


class Scenario(_Section):
    """A complete, validated scenario. Build it with :func:`load_scenario`."""

    title: str = ""
    girder: Girder
    trolley: Trolley
    payload: Payload
    motion: Motion
    bridge: Bridge | None = None
    hoist: Hoist = Hoist()
    simulation: Simulation = Simulation()
    outputs: Outputs | None = None
    fatigue: Fatigue | None = None

    @property
    def sections(self) -> tuple[float, ...]:
        """The girder sections (m) of the section histories: ``outputs.sections`` or midspan."""
        given = self.outputs.sections if self.outputs is not None else None
        return tuple(given) if given else (self.girder.length / 2,)

    @property
    def fatigue_settings(self) -> Fatigue:
        """The ``[fatigue]`` settings, or their defaults when the section is absent."""
        return self.fatigue if self.fatigue is not None else Fatigue()

    def section_moduli(self) -> tuple[float, ...] | None:
        """W (m^3) at each of :attr:`sections`, or None without ``girder.section_modulus``."""
        w = self.girder.section_modulus
        if w is None:
            return None
        return tuple(w) if isinstance(w, tuple) else (float(w),) * len(self.sections)

    def to_dict(self) -> dict[str, Any]:
        """The scenario as a plain nested dictionary (TOML-compatible, no None values)."""
        data = _drop_none(self.model_dump(mode="json"))
        if self.simulation.tolerance is not None:
            # The step is chosen by the tolerance; the unused default dt would conflict with it
            # when the dictionary is loaded again.
            data["simulation"].pop("dt", None)
        if self.motion.moves is not None:
            del data["motion"]["profile"]  # each move has its own; the default is not one
        # the default spline where no table reads it: given back, it would be refused as unused
        return _without_unread_spline(data)

    def to_toml(self) -> str:
        """The scenario as TOML text that :func:`load_scenario` reads back unchanged."""
        import tomli_w

        return tomli_w.dumps(self.to_dict())

    def replace(self, changes: Mapping[str, Any]) -> Scenario:
        """A new, validated scenario with dotted keys changed, e.g. ``{"payload.mass": 2e5}``."""
        data = self.to_dict()
        for dotted, value in changes.items():
            section, _, key = dotted.rpartition(".")
            target = data
            for part in section.split(".") if section else []:
                target = target.setdefault(part, {})
            target[key] = value
        return load_scenario(data)


def _section_of(annotation: Any) -> type[BaseModel] | None:
    """The section class behind a field annotation (also inside ``Section | None`` and a list
    of sections, ``tuple[Section, ...] | None``)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    for candidate in typing.get_args(annotation):
        found = _section_of(candidate)
        if found is not None:
            return found
    return None


def _drop_none(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _drop_none(v) for k, v in value.items() if v is not None}
    return value


def _info_at(model: type[BaseModel], loc: tuple[Any, ...]) -> Any:
    """The pydantic FieldInfo of the field an error location points into (None if unknown).

    The walk stops at the first part that is not a section, so ``("motion", "times", 3)``
    gives the field ``motion.times``.
    """
    current: Any = model
    info = None
    for part in loc:
        if not (isinstance(current, type) and issubclass(current, BaseModel)):
            break
        if isinstance(part, int):
            continue  # an entry of a list of sections, e.g. motion.moves[0]
        info = current.model_fields.get(str(part))
        if info is None:
            return None
        current = _section_of(info.annotation) or info.annotation
    return info


def _unit_of(model: type[BaseModel], loc: tuple[Any, ...]) -> str | None:
    """The unit recorded on the field at ``loc``."""
    info = _info_at(model, loc)
    extra = info.json_schema_extra if info is not None else None
    return extra.get("unit") if isinstance(extra, dict) else None


def _literal_choices(model: type[BaseModel], loc: tuple[Any, ...]) -> list[str]:
    """The allowed values of a ``Literal`` field."""
    info = _info_at(model, loc)
    return [str(c) for c in typing.get_args(info.annotation)] if info is not None else []


def _fields_at(model: type[BaseModel], loc: tuple[Any, ...]) -> list[str]:
    """The valid keys of the section that contains ``loc``."""
    current: Any = model
    for part in loc[:-1]:
        if isinstance(part, int):
            continue  # an entry of a list of sections, e.g. motion.moves[0]
        info = current.model_fields.get(str(part))
        section = _section_of(info.annotation) if info is not None else None
        if section is None:
            return []
        current = section
    return list(current.model_fields)


def _dotted(loc: tuple[Any, ...]) -> str:
    """``("motion", "times", 3)`` -> ``motion.times[3]``."""
    text = ""
    for part in loc:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text


def _key_of(loc: tuple[Any, ...]) -> str:
    """The dotted scenario key an error location points into (``motion.times`` for
    ``("motion", "times", 3)``)."""
    return ".".join(str(part) for part in loc if not isinstance(part, int))


def _show(value: Any, limit: int = 40) -> str:
    """A short, single-line repr of a bad value."""
    # reprlib bounds the depth and length of containers (a value nested thousands deep
    # would exhaust the recursion limit of repr).
    text = reprlib.repr(value) if isinstance(value, (dict, list, tuple)) else repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _number_rule(info: Any) -> str:
    """What a numeric field accepts, e.g. ``a whole number >= 1 and <= 500``."""
    symbols = (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<="))
    bounds = [
        f"{symbol} {getattr(m, attr):g}"
        for m in (info.metadata if info is not None else [])
        for attr, symbol in symbols
        if getattr(m, attr, None) is not None
    ]
    args = typing.get_args(info.annotation) if info is not None else ()
    whole = info is not None and (info.annotation is int or int in args)
    kind = "a whole number" if whole else "a finite number"
    description = (info.description or "") if info is not None else ""
    if "not 0" in description:
        # the direction a negative value moves, as the field says it (x = 0 or -y)
        direction = re.search(r"\(negative:[^)]*\)", description)
        bounds.append("not 0" + (f" {direction.group(0)}" if direction else ""))
    return " ".join([kind, " and ".join(bounds)]).strip()


def _unit_text(unit: str | None) -> str:
    if unit == "1":
        return " (dimensionless)"
    return f" (unit: {unit})" if unit and unit != "-" else ""


#: pydantic error types that mean "this should have been a number in range"
_NUMBER_ERRORS = {
    "greater_than",
    "greater_than_equal",
    "less_than",
    "less_than_equal",
    "finite_number",
    "float_parsing",
    "float_type",
    "int_parsing",
    "int_type",
    "int_from_float",
    "number_type",
    "non_zero",
}

#: what other pydantic error types ask for
_EXPECTED = {
    "string_type": "must be text in quotes",
    "bool_type": "must be true or false",
    "bool_parsing": "must be true or false",
    "tuple_type": "must be a list of numbers",
    "list_type": "must be a list of numbers",
}


def _describe(error: Mapping[str, Any]) -> str:
    """One pydantic error as one human sentence: field, bad value, what is allowed, unit."""
    loc = tuple(error["loc"])
    name = _dotted(loc)
    kind = error["type"]
    value = error.get("input")
    if kind == "extra_forbidden":
        allowed = _fields_at(Scenario, loc)
        guess = difflib.get_close_matches(str(loc[-1]), allowed, n=1, cutoff=0.6)
        hint = f"; did you mean '{_dotted((*loc[:-1], guess[0]))}'?" if guess else ""
        return f"unknown key {name!r}{hint} (allowed here: {', '.join(allowed)})"
    info = _info_at(Scenario, loc)
    unit = _unit_text(_unit_of(Scenario, loc))
    if kind in ("model_type", "dict_type"):
        keys = ", ".join(_fields_at(Scenario, (*loc, "")))
        return f"{name} = {_show(value)} is not allowed: must be a table of keys ({keys})"
    if kind in _NUMBER_ERRORS:
        allowed = "must be " + _number_rule(info)
    elif kind == "literal_error":
        choices = _literal_choices(Scenario, loc)
        allowed = "allowed: " + ", ".join(choices)
        allowed += did_you_mean(str(value), choices, cutoff=0.5)
    elif kind in _EXPECTED:
        allowed = _EXPECTED[kind]
    else:
        allowed = str(error.get("msg", "invalid"))
    if kind == "missing":
        numeric = info is not None and _expects_number(info.annotation)
        rule = "; must be " + _number_rule(info) if numeric else ""
        section = _section_of(info.annotation) if info is not None else None
        if section is not None:
            keys = ", ".join(section.model_fields)
            rule = f"; must be a table [{name}] with keys {keys}"
        return f"{name}: missing required value{rule}{unit}"
    return f"{name} = {_show(value)} is not allowed: {allowed}{unit}"


def _consistency_problems(s: Scenario) -> list[tuple[str, str]]:
    """Checks that involve several fields, after each field is valid on its own: a list of
    ``(key, message)`` problems, empty when the scenario is consistent."""
    problems: list[tuple[str, str]] = []

    def problem(key: str, message: str) -> None:
        problems.append((key, message))

    _damping_problems(s, problem)
    m, L = s.motion, s.girder.length
    if m.moves is not None:
        problems.extend(_moves_problems(s))
    elif m.profile in PROFILE_KEYS:
        problems.extend(_move_problems(m, "motion"))
    elif m.max_accel is not None or m.max_jerk is not None:
        key = "max_accel" if m.max_accel is not None else "max_jerk"
        problem(
            f"motion.{key}",
            f"motion.{key} = {getattr(m, key)!r} is not used by profile '{m.profile}'; it is a "
            "key of profile 'scurve'; remove it",
        )
    start = m.start or 0.0
    if start > L:
        problem(
            "motion.start",
            f"motion.start = {start!r} is not allowed: must lie on the span [0, {L}] (unit: m)",
        )
    if m.moves is None and m.profile in ("constant", "ramp", "sine", "scurve") and not problems:
        end = start + m.distance
        if end > L or end < 0:
            allowed = f"<= {L - start:.6g}" if end > L else f">= {-start:.6g}"
            problem(
                "motion.distance",
                f"motion.distance = {m.distance!r} is not allowed: the trolley would run off the "
                f"span (start + distance = {end:.6g}, outside [0, {L}]); must be {allowed} "
                "(negative: a move toward x = 0) (unit: m)",
            )
    if m.profile == "table" and m.moves is None:
        has_inline = m.times is not None or m.positions is not None
        if (m.file is None) == (not has_inline):
            problem(
                "motion.file",
                "motion.file: profile 'table' needs either motion.file (a CSV path) or both "
                "motion.times and motion.positions, not both or neither",
            )
        elif has_inline and (m.times is None or m.positions is None):
            given, absent = ("positions", "times") if m.times is None else ("times", "positions")
            problem(
                f"motion.{absent}",
                f"motion.{absent}: missing required value; motion.{given} needs motion.{absent}, "
                "a list of the same length (times in s, positions in m)",
            )
        for key in ("start", "max_speed", "accel_time", "distance"):
            if getattr(m, key) is not None:
                problem(
                    f"motion.{key}",
                    f"motion.{key} = {getattr(m, key)!r} is not used by profile 'table' (the "
                    "table gives the positions); remove it",
                )
    elif m.moves is None and (m.file is not None or m.times is not None or m.positions is not None):
        key = next(k for k in ("file", "times", "positions") if getattr(m, k) is not None)
        problem(
            f"motion.{key}",
            f"motion.file/times/positions are only used by profile 'table', not '{m.profile}'",
        )
    if m.profile == "none" and m.moves is None:
        for key in ("max_speed", "distance"):  # accel_time: see _ONLY
            if getattr(m, key) is not None:
                problem(
                    f"motion.{key}",
                    f"motion.{key} = {getattr(m, key)!r} is not used by profile 'none' (the "
                    "trolley stands still at motion.start); remove it",
                )
    if m.shaper != "none" and m.profile in ("uniform", "none") and m.moves is None:
        why = "it never stops" if m.profile == "uniform" else "it does not move"
        problem(
            "motion.shaper",
            f"motion.shaper = {m.shaper!r} is not allowed with profile '{m.profile}' ({why}, "
            "so there is no swing to cancel); allowed: constant, ramp, sine, scurve, table",
        )
    problems.extend(_shaper_problems(m))
    problems.extend(_unused_spline(m, "motion"))
    problems.extend(_bridge_problems(s))
    problems.extend(_lateral_problems(s))
    problems.extend(_section_problems(s))
    p = s.payload
    if p.rope_EA is not None and p.rope_stiffness is not None:
        problem(
            "payload.rope_stiffness",
            f"payload.rope_stiffness = {p.rope_stiffness!r} conflicts with payload.rope_EA = "
            f"{p.rope_EA!r}: give one of them (k = EA / cable_length), not both",
        )
    if s.simulation.model == "elastic_pendulum" and p.rope_EA is None and p.rope_stiffness is None:
        problem(
            "payload.rope_EA",
            "payload.rope_EA: missing required value for model 'elastic_pendulum' (unit: N); "
            "or give payload.rope_stiffness (unit: N/m)",
        )
    if s.simulation.newmark_beta < s.simulation.newmark_gamma / 2 - 1e-15:
        # Conditionally stable Newmark variants are legal but worth knowing about; the
        # nonlinear pendulum makes them easy to blow up, so we refuse them outright.
        problem(
            "simulation.newmark_beta",
            f"simulation.newmark_beta = {s.simulation.newmark_beta!r} is not allowed: must be >= "
            f"newmark_gamma / 2 = {s.simulation.newmark_gamma / 2:.6g} for unconditional "
            "stability",
        )
    sim = s.simulation
    if sim.tolerance is not None and "dt" in sim.model_fields_set:
        problem(
            "simulation.dt",
            f"simulation.dt = {sim.dt!r} conflicts with simulation.tolerance = "
            f"{sim.tolerance!r}: give one of them (the tolerance chooses the step), not both",
        )
    from .lifting import lifting_problems

    problems.extend(lifting_problems(s))
    return problems


#: the keys each single-move profile needs, and the keys only some profiles use
PROFILE_KEYS = {
    "constant": ("max_speed", "distance", "accel_time"),
    "ramp": ("max_speed", "distance", "accel_time"),
    "sine": ("max_speed", "distance", "accel_time"),
    "scurve": ("max_speed", "distance", "max_accel", "max_jerk"),
    "uniform": ("max_speed", "distance"),
    "none": (),
}
_ONLY = {
    "max_accel": ("scurve",),
    "max_jerk": ("scurve",),
    # (an accel_time beside uniform has always been ignored, so only scurve refuses it)
    "accel_time": ("constant", "ramp", "sine", "uniform"),
}


def _move_problems(m: Any, where: str) -> list[tuple[str, str]]:
    """The keys of one move (``motion`` itself or one ``motion.moves`` entry) fit its profile,
    and a constant, ramp or sine move is long enough to reach its speed."""
    if m.max_jerk is not None and m.max_accel is None:
        return [
            (
                f"{where}.max_jerk",
                f"{where}.max_jerk = {m.max_jerk!r} needs {where}.max_accel: a jerk limit alone "
                "leaves the acceleration unbounded; give max_accel (unit: m/s^2)",
            )
        ]
    problems = []
    for key in PROFILE_KEYS[m.profile]:
        if getattr(m, key) is None:
            unit = _unit_of(Scenario, ("motion", key))
            sign = "non-zero" if key == "distance" else "> 0"
            problems.append(
                (
                    f"{where}.{key}",
                    f"{where}.{key}: missing required value for profile '{m.profile}'; must be "
                    f"a finite number {sign} (unit: {unit})",
                )
            )
    for key, profiles in _ONLY.items():
        if getattr(m, key) is not None and m.profile not in profiles:
            problems.append(
                (
                    f"{where}.{key}",
                    f"{where}.{key} = {getattr(m, key)!r} is not used by profile '{m.profile}'; "
                    f"it is a key of profile {' or '.join(repr(q) for q in profiles)}; remove it",
                )
            )
    if m.profile in ("constant", "ramp", "sine") and not problems:
        reach = m.max_speed * m.accel_time
        if abs(m.distance) < reach:
            problems.append(
                (
                    f"{where}.distance",
                    f"{where}.distance = {m.distance!r} is too short to reach {where}.max_speed "
                    f"= {m.max_speed!r} m/s in {where}.accel_time = {m.accel_time!r} s: "
                    f"|distance| must be >= max_speed * accel_time = {reach:.6g} (unit: m)",
                )
            )
    return problems


def _moves_problems(s: Scenario) -> list[tuple[str, str]]:
    """A ``[[motion.moves]]`` sequence: no single-move keys beside it, every move valid, and
    the whole path on the span."""
    m, L = s.motion, s.girder.length
    problems = []
    if "profile" in m.model_fields_set:
        problems.append(
            (
                "motion.profile",
                f"motion.profile = {m.profile!r} is not used with [[motion.moves]] (each move "
                "has its own profile); remove it",
            )
        )
    for key in ("max_speed", "accel_time", "max_accel", "max_jerk", "distance", "file",
                "times", "positions"):  # fmt: skip
        if getattr(m, key) is not None:
            problems.append(
                (
                    f"motion.{key}",
                    f"motion.{key} = {_show(getattr(m, key))} is not used with [[motion.moves]] "
                    "(give it in each move); remove it",
                )
            )
    if not m.moves:
        problems.append(
            ("motion.moves", "motion.moves = [] is not allowed: must list at least one move")
        )
    position = m.start or 0.0
    for k, move in enumerate(m.moves):
        where = f"motion.moves[{k}]"
        found = _move_problems(move, where)
        problems.extend(found)
        position += move.distance
        if not found and not 0 <= position <= L:
            problems.append(
                (
                    f"{where}.distance",
                    f"{where}.distance = {move.distance!r} is not allowed: the trolley would end "
                    f"at x = {position:.6g} m, off the span [0, {L}] (unit: m)",
                )
            )
    return problems


def _bridge_problems(s: Scenario) -> list[tuple[str, str]]:
    """The bridge's keys fit its profile, a moving bridge has a spherical swing, and the
    spherical swing has a payload on a rope."""
    problems: list[tuple[str, str]] = []
    sim, b, p = s.simulation, s.bridge, s.payload
    if sim.swing == "spherical" and sim.model not in SPHERICAL_MODELS:
        problems.append(
            (
                "simulation.swing",
                f"simulation.swing = 'spherical' is not allowed with simulation.model = "
                f"{sim.model!r}: the spherical swing needs a payload on a rope; allowed models: "
                f"{', '.join(SPHERICAL_MODELS)}",
            )
        )
    if sim.swing == "planar":
        for key in ("initial_angle_y", "initial_rate_y"):
            if getattr(p, key) != 0:
                unit = "rad" if key == "initial_angle_y" else "rad/s"
                problems.append(
                    (
                        f"payload.{key}",
                        f"payload.{key} = {getattr(p, key)!r} is not allowed with "
                        f"simulation.swing = 'planar' (the swing stays in the girder's plane); "
                        f"must be 0 (unit: {unit}), or set simulation.swing = 'spherical'",
                    )
                )
    if b is None:
        return problems
    if b.profile == "table":
        if b.times is None or b.positions is None:
            absent = "times" if b.times is None else "positions"
            problems.append(
                (
                    f"bridge.{absent}",
                    f"bridge.{absent}: missing required value for profile 'table'; give "
                    "bridge.times (s) and bridge.positions (m), lists of the same length",
                )
            )
        for key in ("max_speed", "accel_time", "max_accel", "max_jerk", "distance"):
            if getattr(b, key) is not None:
                problems.append(
                    (
                        f"bridge.{key}",
                        f"bridge.{key} = {getattr(b, key)!r} is not used by profile 'table' (the "
                        "table gives the positions); remove it",
                    )
                )
        for key, default in (("start_time", 0.0), ("shaper", "none")):
            if getattr(b, key) != default:
                problems.append(
                    (
                        f"bridge.{key}",
                        f"bridge.{key} = {getattr(b, key)!r} is not allowed with profile 'table' "
                        "(the table gives the times and the path); remove it",
                    )
                )
    else:
        if b.times is not None or b.positions is not None:
            problems.append(
                (
                    "bridge.times",
                    f"bridge.times/positions are only used by profile 'table', not '{b.profile}'",
                )
            )
        problems.extend(_move_problems(b, "bridge"))
    problems.extend(_unused_spline(b, "bridge"))
    problems.extend(
        (key.replace("motion.", "bridge.", 1), text.replace("motion.", "bridge."))
        for key, text in _shaper_problems(b)
    )
    if sim.swing == "planar" and b.travels and not problems:
        problems.append(
            (
                "bridge",
                "bridge: a moving bridge is not allowed with simulation.swing = 'planar' (the "
                "payload swings across the girder as the bridge travels); set "
                "simulation.swing = 'spherical'",
            )
        )
    return problems


def _lateral_problems(s: Scenario) -> list[tuple[str, str]]:
    """Lateral modes and the lateral second moment come together, with the spherical swing
    (the planar payload pulls the girder only in its plane)."""
    modes, inertia = s.simulation.lateral_modes, s.girder.lateral_second_moment
    modulus = s.girder.lateral_section_modulus
    if modulus is not None and modes == 0:
        return [
            (
                "girder.lateral_section_modulus",
                f"girder.lateral_section_modulus = {modulus!r} m^3 is not used with "
                "simulation.lateral_modes = 0 (a laterally rigid girder has no horizontal "
                "bending); set simulation.lateral_modes >= 1 or remove it",
            )
        ]
    if inertia is not None and modes == 0:
        return [
            (
                "girder.lateral_second_moment",
                f"girder.lateral_second_moment = {inertia!r} m^4 is not used with "
                "simulation.lateral_modes = 0 (a laterally rigid girder); set "
                "simulation.lateral_modes >= 1 or remove it",
            )
        ]
    if modes and inertia is None:
        return [
            (
                "girder.lateral_second_moment",
                f"girder.lateral_second_moment: missing, needed by simulation.lateral_modes = "
                f"{modes}; give the girder's second moment for horizontal bending (m^4, > 0), "
                "or set simulation.lateral_modes = 0",
            )
        ]
    if modes and s.simulation.swing != "spherical":
        return [
            (
                "simulation.lateral_modes",
                f"simulation.lateral_modes = {modes} is not allowed with simulation.swing = "
                f"{s.simulation.swing!r} (the planar payload does not pull the girder "
                "sideways); set simulation.swing = 'spherical' or lateral_modes = 0",
            )
        ]
    return []


def _shaper_problems(m: Motion) -> list[tuple[str, str]]:
    """The EI shaper is the undamped one; a cable range is a positive, ordered pair and
    replaces the design frequency."""
    problems = []
    if m.shaper == "ei" and m.shaper_damping != 0:
        problems.append(
            (
                "motion.shaper_damping",
                f"motion.shaper_damping = {m.shaper_damping!r} is not allowed with shaper 'ei': "
                "the EI shaper here is the undamped one; must be 0 (dimensionless), or use zv, "
                "zvd, zvdd",
            )
        )
    if m.shaper_cable_range is not None:
        lo, hi = m.shaper_cable_range
        if not 0 < lo <= hi:
            problems.append(
                (
                    "motion.shaper_cable_range",
                    f"motion.shaper_cable_range = [{lo!r}, {hi!r}] is not allowed: must be "
                    "[shortest, longest] with 0 < shortest <= longest (unit: m)",
                )
            )
        if m.shaper_frequency is not None:
            problems.append(
                (
                    "motion.shaper_cable_range",
                    "motion.shaper_cable_range conflicts with motion.shaper_frequency: give one "
                    "of them (the shaper is designed for the band's centre frequency), not both",
                )
            )
    return problems


def _damping_problems(s: Scenario, problem) -> None:
    """One damping description, each usable: a ratio, a ratio per mode, or Rayleigh's."""
    from .damping import damping_ratios, modal_frequencies

    g = s.girder
    given = [
        key
        for key, on in (
            ("girder.damping_ratio", g.damping_ratio > 0),
            ("girder.modal_damping", g.modal_damping is not None),
            (
                "girder.rayleigh_alpha/beta",
                g.rayleigh_alpha is not None or g.rayleigh_beta is not None,
            ),
            (
                "girder.rayleigh_frequencies/ratios",
                g.rayleigh_frequencies is not None or g.rayleigh_ratios is not None,
            ),
        )
        if on
    ]
    if len(given) > 1:
        problem(
            given[1].split("/")[0],
            f"{given[1]} conflicts with {given[0]}: give the girder's damping one way (a ratio, "
            "a ratio per mode, Rayleigh's alpha and beta, or Rayleigh's two frequencies and "
            "ratios)",
        )
        return
    if g.modal_damping is not None:
        bad = [(k, z) for k, z in enumerate(g.modal_damping) if not 0 <= z < 1]
        if not g.modal_damping or bad:
            k, z = bad[0] if bad else (0, None)
            what = f"entry {k + 1} (mode {k + 1}) is {z!r}" if bad else "it is empty"
            problem(
                "girder.modal_damping",
                f"girder.modal_damping = {_show(list(g.modal_damping))} is not allowed: {what}; "
                "must be a list of damping ratios >= 0 and < 1, from mode 1 (dimensionless)",
            )
            return
    pair = (g.rayleigh_frequencies, g.rayleigh_ratios)
    if any(v is not None for v in pair):
        f, z = pair
        if f is None or z is None:
            absent = "rayleigh_frequencies" if f is None else "rayleigh_ratios"
            problem(
                f"girder.{absent}",
                f"girder.{absent}: missing required value; Rayleigh damping from two "
                "frequencies needs girder.rayleigh_frequencies (Hz) and girder.rayleigh_ratios, "
                "two of each",
            )
            return
        if len(f) != 2 or not all(v > 0 for v in f) or f[0] == f[1]:
            problem(
                "girder.rayleigh_frequencies",
                f"girder.rayleigh_frequencies = {_show(list(f))} is not allowed: must be two "
                "different frequencies > 0 (unit: Hz)",
            )
            return
        if len(z) != 2 or not all(0 <= v < 1 for v in z):
            problem(
                "girder.rayleigh_ratios",
                f"girder.rayleigh_ratios = {_show(list(z))} is not allowed: must be two damping "
                "ratios >= 0 and < 1 (dimensionless)",
            )
            return
    if g.rayleigh_frequencies is None:
        return  # ratios >= 0 and alpha, beta >= 0: every mode's ratio is >= 0
    # the vertical modes, and the lateral ones, which take the same ratios at their own
    # frequencies (model.lateral.lateral_girder)
    sets = [("mode", g.second_moment, s.simulation.modes)]
    if s.simulation.lateral_modes and g.lateral_second_moment is not None:
        sets.append(("lateral mode", g.lateral_second_moment, s.simulation.lateral_modes))
    for name, second_moment, modes in sets:
        with np.errstate(all="ignore"):  # absurd magnitudes are the run's to report
            omega = modal_frequencies(
                g.length, g.youngs_modulus * second_moment, g.density * g.area, modes
            )
            zeta = damping_ratios(g, omega)
        if (zeta < 0).any():
            k = int(np.argmax(zeta < 0))
            problem(
                "girder.rayleigh_ratios",
                f"girder.rayleigh_ratios = {_show(list(g.rayleigh_ratios))} at "
                f"girder.rayleigh_frequencies = {_show(list(g.rayleigh_frequencies))} Hz is not "
                f"allowed: it gives {name} {k + 1} ({omega[k] / (2 * np.pi):.4g} Hz) the "
                f"negative damping ratio {zeta[k]:.3g}; choose ratios that give every mode "
                "zeta >= 0",
            )
            return


def _check_consistency(s: Scenario) -> None:
    """Raise one ScenarioError naming every consistency problem, then build the motion."""
    problems = _consistency_problems(s)
    if problems:
        raise ScenarioError.of(problems)
    # Building the motion reads and checks a table file and the number of steps, so every
    # input error surfaces here, when the scenario is loaded, not in the middle of a run.
    from ..motion import check_step_count, crane_motion, grid_breakpoints, run_duration

    motion = crane_motion(s)
    duration = run_duration(s, motion)
    if duration is None:
        raise ScenarioError(
            "simulation.duration: missing required value: nothing moves (motion.profile = "
            "'none' and no hoist motion), so the run has no natural end; must be a finite "
            "number > 0 (unit: s)"
        )
    release = s.payload.release_time
    if release is not None and release >= duration:
        raise ScenarioError(
            f"payload.release_time = {release!r} is not allowed: the run ends at {duration:.6g} "
            "s; must be earlier, or set simulation.duration longer (unit: s)"
        )
    breakpoints = grid_breakpoints(s, motion)
    check_step_count(breakpoints, duration, s.simulation.dt)
    check_memory(s, duration / s.simulation.dt + len(breakpoints))


#: unknowns beyond the girder's N modal coordinates, per model
_EXTRA_DOF = {"force": 0, "mass": 0, "pendulum": 1, "elastic_pendulum": 2}
#: models with a spherical swing (simulation.swing = "spherical") -> its unknowns
SPHERICAL_MODELS = {"pendulum": 2, "elastic_pendulum": 3}


def _bytes_per_row(s: Scenario) -> float:
    """Memory (bytes) per stored row of a run's histories; see :func:`history_bytes`."""
    sim = s.simulation
    spherical = sim.swing == "spherical"
    dof = sim.modes + (SPHERICAL_MODELS.get(sim.model, 2) if spherical else _EXTRA_DOF[sim.model])
    dof += sim.lateral_modes
    # moment, stress and deflection at each output section (midspan by default)
    sections = 3 * len(s.sections)
    if sim.integrator == "kernel":
        return 16 * (14 + dof + sections)
    return 10 * (3 * dof + 4 * sim.modes + 21 + sections)


def history_bytes(s: Scenario, steps: float) -> float:
    """Memory (bytes) a run of ``steps`` steps needs for its time histories.

    Counted from the arrays each integrator holds, 8 bytes per float, times the measured
    ratio of peak memory to that count (docs/performance.md, "Memory of the histories"):

    - kernel: per kept row the time, the 13 histories, the n_dof state (rows_h, rows_state)
      and the 3 section histories per output section, and as much again for the summary's
      temporaries (measured 289 B per row for n_dof = 11 and one section, against
      16 (11 + n_dof + 3) = 400 here);
    - reference: per step u, u̇, ü (3 n_dof), the mode shapes at the trolley and q (4 N), the
      sampled drive (7), the histories (11) and the section histories, times 1.25 (measured
      833 B per step for N = 10, n_dof = 11, against 940 here), whatever ``output_every``.
    """
    sim = s.simulation
    rows = steps / sim.output_every + 2 if sim.integrator == "kernel" else steps + 1
    return rows * _bytes_per_row(s)


def check_memory(s: Scenario, steps: float) -> None:
    """Refuse a run whose histories would need more than ``simulation.memory_budget``."""
    sim = s.simulation
    need = history_bytes(s, steps)
    if need <= sim.memory_budget:
        return
    budget = f"simulation.memory_budget = {sim.memory_budget:.3g} B"
    size = f"about {need / 1e9:.3g} GB, more than {budget}"
    if sim.integrator == "kernel":
        # rows = steps / k + 2 must fit in the budget
        room = sim.memory_budget / _bytes_per_row(s) - 2
        fix = (
            f"set simulation.output_every >= {math.ceil(steps / room)} (the summary still "
            "covers every step), or raise simulation.memory_budget"
            if room >= 1
            else "raise simulation.memory_budget"
        )
        raise ScenarioError(
            f"simulation.output_every = {sim.output_every} is not allowed for this run: its "
            f"{steps:.3g} steps keep time histories of {size}; {fix}"
        )
    raise ScenarioError(
        f"simulation.integrator = 'reference' is not allowed for this run: it keeps all "
        f"{steps:.3g} steps in memory ({size}), whatever simulation.output_every; use "
        "integrator 'kernel' with a larger simulation.output_every, a larger simulation.dt, "
        "or raise simulation.memory_budget"
    )


def _section_problems(s: Scenario) -> list[tuple[str, str]]:
    """The output sections lie on the span, once each; a list of section moduli matches them.
    ``(key, message)`` problems, as :func:`_consistency_problems`."""
    problems: list[tuple[str, str]] = []
    L = s.girder.length
    given = s.outputs.sections if s.outputs is not None else None
    if given is not None:
        if not given:
            problems.append(
                (
                    "outputs.sections",
                    "outputs.sections = [] is not allowed: give at least one section, e.g. "
                    f"[{L / 2:g}] (unit: m)",
                )
            )
        for k, x in enumerate(given):
            if not 0 <= x <= L:
                problems.append(
                    (
                        "outputs.sections",
                        f"outputs.sections[{k}] = {x!r} is not allowed: a section off the span; "
                        f"must lie on [0, {L}] (unit: m)",
                    )
                )
            elif x in given[:k]:
                problems.append(
                    (
                        "outputs.sections",
                        f"outputs.sections[{k}] = {x!r} is listed twice; give each section once "
                        "(unit: m)",
                    )
                )
    w = s.girder.section_modulus
    if isinstance(w, tuple) and given != () and len(w) != len(s.sections):
        problems.append(
            (
                "girder.section_modulus",
                f"girder.section_modulus has {len(w)} values but there are {len(s.sections)} "
                f"section(s) ({'outputs.sections' if given else 'midspan by default'}): give "
                "one number for all, or one per section (unit: m^3)",
            )
        )
    return problems


def read_toml_file(path: Path, what: str = "scenario") -> dict[str, Any]:
    """The TOML document in ``path`` as a dict; every failure is a one-line ScenarioError
    starting with ``what``. A UTF-8 byte-order mark (which editors on Windows write) is
    skipped, as it is in CSV tables."""
    try:
        if "\x00" in str(path):
            raise ValueError("a file name cannot hold a null (NUL) character")
        if not path.exists():
            raise ScenarioError(f"{what}: file '{path}' not found")
        if path.is_dir():
            raise ScenarioError(f"{what}: '{path}' is a directory, expected a .toml file")
        text = path.read_bytes().decode("utf-8-sig")
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{what}: '{path}' is not valid TOML: {exc}") from None
    except RecursionError:
        raise ScenarioError(
            f"{what}: '{path}' is not valid TOML for cranedyn: its brackets are nested too deeply"
        ) from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        # ValueError: a path holding a NUL byte; OSError: unreadable, or a name too long.
        reason = getattr(exc, "strerror", None) or str(exc)
        raise ScenarioError(f"{what}: cannot read {_show(str(path), 300)}: {reason}") from None


_read_toml = read_toml_file


def load_stored_scenario(data: Mapping[str, Any]) -> Scenario:
    """A scenario that :meth:`Scenario.to_dict` wrote into a file (a result, a sweep store),
    perhaps by an older cranedyn: those wrote the default ``spline`` beside every profile, which
    :func:`load_scenario` now refuses where no table reads it, so it is dropped there (the run
    never read it)."""
    return load_scenario(_without_unread_spline(data))


def _without_unread_spline(data: Mapping[str, Any]) -> dict[str, Any]:
    """A scenario dictionary without the ``spline`` of a ``[motion]`` or ``[bridge]`` that is
    not a table (its profile is not ``table``, or it has ``moves``)."""
    data = dict(data)
    for name in ("motion", "bridge"):
        section = data.get(name)
        if isinstance(section, Mapping) and (
            section.get("profile") != "table" or "moves" in section
        ):
            data[name] = {k: v for k, v in section.items() if k != "spline"}
    return data


def load_scenario(source: str | Path | Mapping[str, Any] | Scenario) -> Scenario:
    """Read and validate a scenario.

    Parameters
    ----------
    source
        A path to a TOML file, a nested mapping with the same structure, or a Scenario
        (returned unchanged).

    Returns
    -------
    Scenario
        The validated scenario. A ``motion.file`` given relative to a TOML file is resolved
        against that file's folder.

    Raises
    ------
    ScenarioError
        With a one-line message naming the field, the bad value, what is allowed and the unit.
    """
    if isinstance(source, Scenario):
        return source
    if isinstance(source, (str, Path)):
        path = Path(source)
        data = _read_toml(path)
        motion = data.get("motion")
        if isinstance(motion, dict) and isinstance(motion.get("file"), str):
            table = Path(motion["file"])
            if not table.is_absolute():
                try:
                    motion["file"] = str((path.parent / table).resolve())
                except (OSError, ValueError):
                    # A name no file system accepts (NUL byte, too long): reading the table
                    # reports it, naming motion.file.
                    motion["file"] = str(path.parent / table)
    elif isinstance(source, Mapping):
        data = dict(source)
    else:
        raise ScenarioError(
            f"scenario: expected a path, a mapping or a Scenario, got {type(source).__name__}"
        )
    errors = None
    try:
        scenario = Scenario.model_validate(data)
    except ValidationError as exc:
        # An unknown key first: a misspelt key or section also makes the real one "missing",
        # and the did-you-mean explains both.
        errors = sorted(exc.errors(), key=lambda e: e["type"] != "extra_forbidden")
    except RecursionError:
        raise ScenarioError(
            "scenario: the tables are nested too deeply; a scenario has sections "
            "girder, trolley, payload, motion and simulation holding values"
        ) from None
    if errors is not None:
        # Raised outside the except block, so that the error carries no pydantic error as its
        # context: one with a custom error type cannot be unpickled (dask sends errors between
        # processes). One line, whatever a key or value holds: the CLI prints it verbatim.
        raise ScenarioError.of([(_key_of(e["loc"]), _describe(e)) for e in errors])
    _check_consistency(scenario)
    return scenario
