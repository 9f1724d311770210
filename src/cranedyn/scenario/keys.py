"""The scenario schema's dotted keys (``payload.mass``, ``motion.profile``, ...): listing
them, their field information and units, and checking a key with a did-you-mean."""

from __future__ import annotations

import typing
from typing import Any

from pydantic import BaseModel

from ..errors import ScenarioError, did_you_mean
from .schema import Scenario


def _section_type(annotation: Any) -> type[BaseModel] | None:
    """The pydantic section class behind a field annotation (also inside ``X | None``)."""
    candidates = [annotation, *typing.get_args(annotation)]
    for c in candidates:
        if isinstance(c, type) and issubclass(c, BaseModel):
            return c
    return None


def scenario_keys(model: type[BaseModel] = Scenario, prefix: str = "") -> list[str]:
    """Every dotted key of a leaf value of the scenario schema, e.g. ``payload.mass``."""
    keys = []
    for name, info in model.model_fields.items():
        section = _section_type(info.annotation)
        if section is not None:
            keys.extend(scenario_keys(section, f"{prefix}{name}."))
        else:
            keys.append(f"{prefix}{name}")
    return keys


def field_info(key: str):
    """The pydantic ``FieldInfo`` of a dotted scenario key, or None if there is none."""
    current: Any = Scenario
    info = None
    for part in key.split("."):
        if current is None:
            return None
        info = current.model_fields.get(part)
        if info is None:
            return None
        current = _section_type(info.annotation)
    return info


def field_unit(key: str) -> str:
    """The unit a scenario field declares (``""`` if none)."""
    info = field_info(key)
    extra = info.json_schema_extra if info is not None else None
    return str(extra.get("unit", "")) if isinstance(extra, dict) else ""


def _is_int_field(key: str) -> bool:
    info = field_info(key)
    args = typing.get_args(info.annotation) or (info.annotation,) if info is not None else ()
    return int in args and float not in args


def check_key(key: str, what: str) -> None:
    """Raise a one-line ScenarioError (with a did-you-mean) unless ``key`` is a scenario value."""
    valid = scenario_keys()
    if key in valid:
        return
    sections = {k.split(".")[0] for k in valid if "." in k}
    if key in sections:
        inside = [k for k in valid if k.startswith(key + ".")]
        raise ScenarioError(
            f"{what} '{key}' is a section, not a value; give a dotted key such as "
            f"'{inside[0]}' (allowed: {', '.join(inside)})"
        )
    hint = did_you_mean(key, valid)
    raise ScenarioError(
        f"{what} '{key}' is not a scenario key{hint} (keys are dotted, e.g. payload.mass, "
        "motion.max_speed, simulation.dt)"
    )
