"""Checks of the hoist, lift-off and release keys that involve several fields.

Each failure is one :class:`~cranedyn.errors.ScenarioError` line naming the key, the bad
value, what is allowed and the unit. Called by :func:`~cranedyn.scenario.load_scenario` after
every field is valid on its own.
"""

from __future__ import annotations

import numpy as np

from ..errors import ScenarioError

#: models whose payload hangs on a rope whose length the hoist changes
ROPE_MODELS = ("pendulum", "elastic_pendulum")
_PROFILE_KEYS = ("speed", "accel_time", "distance")
_TABLE_KEYS = ("times", "lengths")


def lifting_problems(s) -> list[tuple[str, str]]:
    """``(key, message)`` for every problem of the ``[hoist]`` section and the payload's rope,
    lift-off and release keys together; empty when they are usable."""
    problems: list[tuple[str, str]] = []
    try:
        _check_hoist_keys(s)
        _check_rope_length(s)
    except ScenarioError as exc:
        problems.append((exc.keys[0], str(exc)))
    try:
        _check_payload(s)
    except ScenarioError as exc:
        problems.append((exc.keys[0], str(exc)))
    return problems


def _error(key: str, message: str) -> ScenarioError:
    """A one-problem ScenarioError about ``key``."""
    return ScenarioError(message, keys=[key])


def _unused(section: str, key: str, value, why: str) -> ScenarioError:
    value = list(value) if isinstance(value, tuple) else value
    return _error(f"{section}.{key}", f"{section}.{key} = {value!r} is not used {why}; remove it")


def _check_hoist_keys(s) -> None:
    h = s.hoist
    given = {k: getattr(h, k) for k in (*_PROFILE_KEYS, *_TABLE_KEYS, "start_time")}
    if h.profile == "none":
        for key, value in given.items():
            if value is not None:
                raise _unused(
                    "hoist", key, value, "by hoist.profile 'none' (the rope length holds)"
                )
        return
    if s.simulation.model not in ROPE_MODELS:
        raise _error(
            "hoist.profile",
            f"hoist.profile = {h.profile!r} is not allowed with simulation.model = "
            f"{s.simulation.model!r}: hoisting needs a payload on a rope; allowed models: "
            f"{', '.join(ROPE_MODELS)}",
        )
    if h.profile == "table":
        for key in (*_PROFILE_KEYS, "start_time"):
            if given[key] is not None:
                raise _unused("hoist", key, given[key], "by hoist.profile 'table' (the table does)")
        _check_length_table(s)
        return
    for key in _TABLE_KEYS:
        if given[key] is not None:
            raise _unused("hoist", key, given[key], f"by hoist.profile {h.profile!r}")
    units = {"speed": "m/s", "accel_time": "s", "distance": "m"}
    for key in _PROFILE_KEYS:
        if given[key] is None:
            raise _error(
                f"hoist.{key}",
                f"hoist.{key}: missing required value for hoist.profile {h.profile!r}; must be "
                f"a finite number{' > 0' if key == 'accel_time' else ' other than 0'} "
                f"(unit: {units[key]})",
            )
    if h.speed == 0 or h.distance == 0:
        key = "speed" if h.speed == 0 else "distance"
        raise _error(
            f"hoist.{key}",
            f"hoist.{key} = 0.0 is not allowed: must be positive when raising or negative when "
            f"lowering (unit: {units[key]}); for no hoisting use hoist.profile = 'none'",
        )
    if (h.speed > 0) != (h.distance > 0):
        raise _error(
            "hoist.distance",
            f"hoist.distance = {h.distance!r} is not allowed with hoist.speed = {h.speed!r}: both "
            "are positive when raising and negative when lowering (unit: m)",
        )
    reach = abs(h.speed) * h.accel_time
    if abs(h.distance) < reach:
        raise _error(
            "hoist.distance",
            f"hoist.distance = {h.distance!r} is too short to reach hoist.speed = {h.speed!r} m/s "
            f"in hoist.accel_time = {h.accel_time!r} s: |distance| must be >= |speed| * "
            f"accel_time = {reach:.6g} (unit: m)",
        )


def _check_length_table(s) -> None:
    h = s.hoist
    if h.times is None or h.lengths is None:
        given, absent = ("lengths", "times") if h.times is None else ("times", "lengths")
        raise _error(
            f"hoist.{absent}",
            f"hoist.{absent}: missing required value for hoist.profile 'table'"
            + (f"; hoist.{given} needs hoist.{absent}" if getattr(h, given) is not None else "")
            + ", a list of the same length (times in s, rope lengths in m)",
        )
    times, lengths = np.array(h.times, float), np.array(h.lengths, float)
    if len(times) != len(lengths) or len(times) < 2:
        raise _error(
            "hoist.times",
            f"hoist.times/lengths: {len(times)} times and {len(lengths)} lengths is not allowed: "
            "must be at least 2 rows, one rope length (m) for every time (s)",
        )
    if times[0] < 0 or np.any(np.diff(times) <= 0):
        raise _error(
            "hoist.times",
            f"hoist.times = {list(h.times)!r} is not allowed: must be >= 0 and strictly "
            "increasing (unit: s)",
        )
    l0 = s.payload.cable_length
    if abs(lengths[0] - l0) > 1e-9 * l0:
        raise _error(
            "hoist.lengths",
            f"hoist.lengths[0] = {float(lengths[0])!r} is not allowed: the rope length at t = 0 is "
            f"payload.cable_length = {l0!r}; must be equal (unit: m)",
        )


def _check_rope_length(s) -> None:
    """The rope may never shorten to zero nor run longer than the drum holds."""
    from ..motion.hoist import rope_length

    h = s.hoist
    shortest, longest = rope_length(s).extremes()
    key = "lengths" if h.profile == "table" else "distance"
    value = list(h.lengths) if h.profile == "table" else h.distance
    if shortest <= 0:
        raise _error(
            f"hoist.{key}",
            f"hoist.{key} = {value!r} is not allowed: the rope would shorten to l = "
            f"{shortest:.6g} m (payload.cable_length = {s.payload.cable_length!r}); the rope "
            "length must stay > 0 (unit: m)",
        )
    if h.max_length is not None and longest > h.max_length:
        where = "payload.cable_length" if longest == s.payload.cable_length else f"hoist.{key}"
        shown = s.payload.cable_length if where == "payload.cable_length" else value
        raise _error(
            where,
            f"{where} = {shown!r} is not allowed: the rope would run out to l = {longest:.6g} m, "
            f"more than the drum holds (hoist.max_length = {h.max_length!r}); must stay <= "
            "max_length (unit: m)",
        )


def _check_payload(s) -> None:
    p, model = s.payload, s.simulation.model
    if p.rope_falls != 1 and p.rope_stiffness is not None:
        raise _error(
            "payload.rope_falls",
            f"payload.rope_falls = {p.rope_falls!r} is not allowed with payload.rope_stiffness: "
            "a stiffness given directly is the hook's already; give payload.rope_EA (k = n EA "
            "/ l) or leave rope_falls = 1",
        )
    if p.initial == "grounded":
        if model != "elastic_pendulum":
            raise _error(
                "payload.initial",
                f"payload.initial = 'grounded' is not allowed with simulation.model = {model!r}: "
                "lifting a load off the floor needs an elastic rope (a rigid rope would lift it "
                "with an infinite force); allowed: elastic_pendulum",
            )
        angles = (("initial_angle", "rad"), ("initial_rate", "rad/s"))
        angles += (("initial_angle_y", "rad"), ("initial_rate_y", "rad/s"))
        for key, unit in angles:
            if getattr(p, key) != 0:
                raise _error(
                    f"payload.{key}",
                    f"payload.{key} = {getattr(p, key)!r} is not allowed with payload.initial = "
                    f"'grounded': a load resting on the floor does not swing; must be 0 "
                    f"(unit: {unit})",
                )
    if p.slack > 0:
        if p.initial != "grounded":
            raise _error(
                "payload.slack",
                f"payload.slack = {p.slack!r} is not allowed with payload.initial = "
                f"{p.initial!r}: only a grounded load can start on a slack rope; must be 0 "
                "(unit: m)",
            )
        if p.slack >= p.cable_length:
            raise _error(
                "payload.slack",
                f"payload.slack = {p.slack!r} is not allowed: must be shorter than "
                f"payload.cable_length = {p.cable_length!r} (unit: m)",
            )
    if (p.release_mass is None) != (p.release_time is None):
        given, absent = (
            ("release_mass", "release_time")
            if p.release_time is None
            else ("release_time", "release_mass")
        )
        unit = "s" if absent == "release_time" else "kg"
        raise _error(
            f"payload.{absent}",
            f"payload.{absent}: missing required value; payload.{given} needs payload.{absent} "
            f"(unit: {unit})",
        )
    if p.release_mass is not None and p.release_mass >= p.mass:
        raise _error(
            "payload.release_mass",
            f"payload.release_mass = {p.release_mass!r} is not allowed: must be less than "
            f"payload.mass = {p.mass!r}, some load must stay on the hook (unit: kg)",
        )
