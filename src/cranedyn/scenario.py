"""The scenario: a typed, validated description of one crane and one trolley move.

A scenario is read from a TOML file or a nested dictionary with the sections ``girder``,
``trolley``, ``payload``, ``motion`` and ``simulation``. All quantities are SI. Validation
happens once, here, and every failure becomes a one-line :class:`~cranedyn.errors.ScenarioError`
naming the field, the bad value, what is allowed and the unit.
"""

from __future__ import annotations

import difflib
import tomllib
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from .errors import ScenarioError

PROFILES = ("constant", "ramp", "sine", "uniform", "table")
MODELS = ("force", "mass", "pendulum")


def _field(default: Any, unit: str, description: str, **constraints: Any) -> Any:
    """A pydantic field that records its unit, so error messages can name it."""
    return Field(default, description=description, json_schema_extra={"unit": unit}, **constraints)


class _Section(BaseModel):
    # Unknown keys are errors (with a did-you-mean), never silently dropped; NaN and inf are
    # rejected because no physical input here is meaningfully infinite.
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, frozen=True)


class Girder(_Section):
    """Simply supported Euler–Bernoulli girder (both girders of a double-girder crane)."""

    length: float = _field(..., "m", "span L", gt=0)
    youngs_modulus: float = _field(..., "Pa", "Young's modulus E", gt=0)
    density: float = _field(..., "kg/m^3", "density rho", gt=0)
    area: float = _field(..., "m^2", "cross-section area A", gt=0)
    second_moment: float = _field(..., "m^4", "second moment of area I", gt=0)
    damping_ratio: float = _field(0.0, "1", "modal damping ratio, same for every mode", ge=0, lt=1)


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


class Motion(_Section):
    """The prescribed trolley motion."""

    profile: Literal["constant", "ramp", "sine", "uniform", "table"] = _field(
        "constant", "-", "acceleration profile"
    )
    start: float | None = _field(None, "m", "trolley position at t = 0 (default 0)", ge=0)
    max_speed: float | None = _field(None, "m/s", "cruise speed (the speed, for uniform)", gt=0)
    accel_time: float | None = _field(None, "s", "duration of the acceleration phase", gt=0)
    distance: float | None = _field(None, "m", "distance travelled", gt=0)
    file: str | None = _field(None, "-", "CSV time table with columns time (s), position (m)")
    times: tuple[float, ...] | None = _field(None, "s", "inline time table: times")
    positions: tuple[float, ...] | None = _field(None, "m", "inline time table: positions")
    spline: Literal["clamped", "natural", "not-a-knot"] = _field(
        "clamped", "-", "end conditions of the table's cubic spline (clamped: at rest at both ends)"
    )


class Simulation(_Section):
    """Model choice, discretisation and solver settings."""

    model: Literal["force", "mass", "pendulum"] = _field("pendulum", "-", "physical model")
    modes: int = _field(10, "1", "number of girder sine modes N", ge=1, le=500)
    dt: float = _field(0.001, "s", "time step", gt=0)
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


class Scenario(_Section):
    """A complete, validated scenario. Build it with :func:`load_scenario`."""

    title: str = ""
    girder: Girder
    trolley: Trolley
    payload: Payload
    motion: Motion
    simulation: Simulation = Simulation()

    def to_dict(self) -> dict[str, Any]:
        """The scenario as a plain nested dictionary (TOML-compatible, no None values)."""
        return _drop_none(self.model_dump(mode="json"))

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


def _drop_none(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _drop_none(v) for k, v in value.items() if v is not None}
    return value


def _unit_of(model: type[BaseModel], loc: tuple[Any, ...]) -> str | None:
    """Walk a pydantic error location down the nested models and return the field's unit."""
    current: Any = model
    info = None
    for part in loc:
        if not (isinstance(current, type) and issubclass(current, BaseModel)):
            break
        info = current.model_fields.get(str(part))
        if info is None:
            return None
        current = info.annotation
    extra = info.json_schema_extra if info is not None else None
    return extra.get("unit") if isinstance(extra, dict) else None


def _literal_choices(model: type[BaseModel], loc: tuple[Any, ...]) -> list[str]:
    """The allowed values of a ``Literal`` field."""
    current: Any = model
    info = None
    for part in loc:
        info = current.model_fields[str(part)]
        current = info.annotation
    return [str(c) for c in typing.get_args(info.annotation)] if info is not None else []


def _fields_at(model: type[BaseModel], loc: tuple[Any, ...]) -> list[str]:
    """The valid keys of the section that contains ``loc``."""
    current: Any = model
    for part in loc[:-1]:
        info = current.model_fields.get(str(part))
        if info is None or not (
            isinstance(info.annotation, type) and issubclass(info.annotation, BaseModel)
        ):
            return []
        current = info.annotation
    return list(current.model_fields)


def _describe(error: Mapping[str, Any]) -> str:
    """One pydantic error as one human sentence."""
    loc = tuple(error["loc"])
    name = ".".join(str(p) for p in loc)
    kind = error["type"]
    value = error.get("input")
    if kind == "extra_forbidden":
        allowed = _fields_at(Scenario, loc)
        guess = difflib.get_close_matches(str(loc[-1]), allowed, n=1, cutoff=0.6)
        hint = f"; did you mean '{'.'.join([*map(str, loc[:-1]), guess[0]])}'?" if guess else ""
        return f"unknown key '{name}'{hint} (allowed here: {', '.join(allowed)})"
    if kind == "missing":
        unit = _unit_of(Scenario, loc)
        return f"{name}: missing required value" + (f" (unit: {unit})" if unit else "")
    unit = _unit_of(Scenario, loc)
    ctx = error.get("ctx") or {}
    bounds = {
        "greater_than": "> {gt}",
        "greater_than_equal": ">= {ge}",
        "less_than": "< {lt}",
        "less_than_equal": "<= {le}",
    }
    if kind in bounds:
        allowed = "must be " + bounds[kind].format(**ctx)
    elif kind == "literal_error":
        choices = _literal_choices(Scenario, loc)
        allowed = "allowed: " + ", ".join(choices)
        guess = difflib.get_close_matches(str(value), choices, n=1, cutoff=0.5)
        if guess:
            allowed += f"; did you mean '{guess[0]}'?"
    elif kind == "finite_number":
        allowed = "must be a finite number"
    elif kind in ("float_parsing", "float_type", "int_parsing", "int_type", "int_from_float"):
        allowed = "must be a number" if kind.startswith("float") else "must be a whole number"
    elif kind == "model_type" or kind == "dict_type":
        allowed = "must be a table of keys"
    else:
        allowed = str(error.get("msg", "invalid"))
    unit_text = f" (unit: {unit})" if unit and unit not in ("-", "1") else ""
    return f"{name} = {value!r} is not allowed: {allowed}{unit_text}"


def _check_consistency(s: Scenario) -> None:
    """Checks that involve several fields, after each field is valid on its own."""
    m, L = s.motion, s.girder.length
    if m.profile in ("constant", "ramp", "sine", "uniform"):
        for key in ("max_speed", "distance") + (() if m.profile == "uniform" else ("accel_time",)):
            if getattr(m, key) is None:
                unit = _unit_of(Scenario, ("motion", key))
                raise ScenarioError(
                    f"motion.{key}: missing required value for profile '{m.profile}' (unit: {unit})"
                )
    start = m.start or 0.0
    if start > L:
        raise ScenarioError(
            f"motion.start = {start!r} is not allowed: must lie on the span [0, {L}] (unit: m)"
        )
    if m.profile in ("constant", "ramp", "sine"):
        reach = m.max_speed * m.accel_time
        if m.distance < reach:
            raise ScenarioError(
                f"motion.distance = {m.distance!r} is too short to reach motion.max_speed = "
                f"{m.max_speed!r} m/s in motion.accel_time = {m.accel_time!r} s: must be >= "
                f"max_speed * accel_time = {reach:.6g} (unit: m)"
            )
        if start + m.distance > L:
            raise ScenarioError(
                f"motion.distance = {m.distance!r} is not allowed: the trolley would run off the "
                f"span (start + distance = {start + m.distance:.6g} > length = {L}); must be <= "
                f"{L - start:.6g} (unit: m)"
            )
    if m.profile == "table":
        has_inline = m.times is not None or m.positions is not None
        if (m.file is None) == (not has_inline):
            raise ScenarioError(
                "motion.file: profile 'table' needs either motion.file (a CSV path) or both "
                "motion.times and motion.positions, not both or neither"
            )
        for key in ("start", "max_speed", "accel_time", "distance"):
            if getattr(m, key) is not None:
                raise ScenarioError(
                    f"motion.{key} = {getattr(m, key)!r} is not used by profile 'table' (the table "
                    "gives the positions); remove it"
                )
    elif m.file is not None or m.times is not None or m.positions is not None:
        raise ScenarioError(
            f"motion.file/times/positions are only used by profile 'table', not '{m.profile}'"
        )
    if s.simulation.newmark_beta < s.simulation.newmark_gamma / 2 - 1e-15:
        # Conditionally stable Newmark variants are legal but worth knowing about; the
        # nonlinear pendulum makes them easy to blow up, so we refuse them outright.
        raise ScenarioError(
            f"simulation.newmark_beta = {s.simulation.newmark_beta!r} is not allowed: must be >= "
            f"newmark_gamma / 2 = {s.simulation.newmark_gamma / 2:.6g} for unconditional stability"
        )


def _read_toml(path: Path) -> dict[str, Any]:
    if not path.exists():
        raise ScenarioError(f"scenario: file '{path}' not found")
    if path.is_dir():
        raise ScenarioError(f"scenario: '{path}' is a directory, expected a .toml file")
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"scenario: '{path}' is not valid TOML: {exc}") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError(f"scenario: cannot read '{path}': {exc}") from None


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
                motion["file"] = str((path.parent / table).resolve())
    elif isinstance(source, Mapping):
        data = dict(source)
    else:
        raise ScenarioError(
            f"scenario: expected a path, a mapping or a Scenario, got {type(source).__name__}"
        )
    try:
        scenario = Scenario.model_validate(data)
    except ValidationError as exc:
        errors = exc.errors()
        more = f" (and {len(errors) - 1} more problem(s))" if len(errors) > 1 else ""
        raise ScenarioError(_describe(errors[0]) + more) from None
    _check_consistency(scenario)
    return scenario
