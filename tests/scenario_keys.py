"""The representative crane's scenario file as a plain dict, and the keys bad-input tests spoil."""

from __future__ import annotations

import tomllib
import typing
from pathlib import Path

from pydantic import BaseModel

import cranedyn

EXAMPLES = Path(__file__).resolve().parents[1] / "src" / "cranedyn" / "examples"
#: examples/qd300t31m.toml as read from the file (copy it before changing it)
BASE = tomllib.loads((EXAMPLES / "qd300t31m.toml").read_text())

#: (section, key) of every value in that file
LEAVES = [(s, k) for s, keys in BASE.items() if isinstance(keys, dict) for k in keys]


#: every key the schema knows, so optional keys (shapers, tables, solver settings) get bad
#: values too, and keys added later are covered without editing the tests
def _section(annotation):
    """The section class of a field (also of an optional section ``Section | None``)."""
    for candidate in (annotation, *typing.get_args(annotation)):
        if isinstance(candidate, type) and issubclass(candidate, BaseModel):
            return candidate
    return None


SCHEMA_LEAVES = [
    (name, key)
    for name, info in cranedyn.Scenario.model_fields.items()
    if _section(info.annotation) is not None
    for key in _section(info.annotation).model_fields
]
