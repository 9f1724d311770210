"""Malformed input of every kind is a one-line ScenarioError naming the key, never a crash.

First the inputs that once crashed the loader with another exception (each named in the test),
then a derandomized hypothesis fuzz over the whole schema: wrong types, out-of-range values,
malformed TOML text, bad time tables and bad file names. The fuzz asserts nothing but that no
exception other than ScenarioError escapes, and that its message is one line.
"""

from __future__ import annotations

import copy
import math
import tempfile
from pathlib import Path

import numpy as np
import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scenario_keys import BASE, SCHEMA_LEAVES

import cranedyn
from cranedyn import ScenarioError


def error_of(source) -> ScenarioError:
    with pytest.raises(ScenarioError) as info:
        cranedyn.load_scenario(source)
    text = str(info.value)
    assert text and "\n" not in text and "\r" not in text, text
    return info.value


def table_scenario(**motion) -> dict:
    data = copy.deepcopy(BASE)
    data["motion"] = {"profile": "table", **motion}
    return data


# -- the crashes found by the review, one by one -------------------------------------------------


def test_deeply_nested_toml_is_a_scenario_error(tmp_path):
    path = tmp_path / "deep.toml"
    path.write_text("x = " + "[" * 100_000 + "]" * 100_000 + "\n")  # RecursionError in tomllib
    assert "nested too deeply" in str(error_of(path))


def test_deeply_nested_mapping_is_a_scenario_error():
    deep: dict = {}
    inner = deep
    for _ in range(5000):
        inner["a"] = {}
        inner = inner["a"]
    data = copy.deepcopy(BASE)
    data["girder"]["length"] = deep
    assert "girder.length" in str(error_of(data))


def test_table_times_a_denormal_step_apart():
    # scipy's spline raised "dydx must contain only finite values"
    text = str(error_of(table_scenario(times=[0.0, 5e-324, 10.0], positions=[2.0, 3.0, 5.0])))
    assert "motion.times/positions" in text and "too close" in text and "5e-324" in text


@pytest.mark.parametrize(
    ("name", "reason"),
    [("a" * 5000 + ".csv", "too long"), ("move\x00.csv", "null")],
)
def test_table_file_names_no_file_system_takes(tmp_path, name, reason):
    scenario = tmp_path / "s.toml"
    data = table_scenario(file=name)
    scenario.write_text(tomli_w.dumps(data))
    text = str(error_of(scenario))
    assert text.startswith("motion.file = ") and reason in text.lower()
    assert len(text) < 600  # the name is shortened, not printed 5000 characters long
    assert text.startswith("motion.file") and reason in str(error_of(data)).lower()


@pytest.mark.parametrize("value", ["yes", 1, 1.0, 0, "true"])
def test_include_self_weight_must_be_a_boolean(value):
    data = copy.deepcopy(BASE)
    data["girder"]["include_self_weight"] = value
    text = str(error_of(data))
    assert text.startswith(f"girder.include_self_weight = {value!r} is not allowed")
    assert "must be true or false" in text


def test_include_self_weight_true_and_false_are_accepted():
    for value in (True, False):
        data = copy.deepcopy(BASE)
        data["girder"]["include_self_weight"] = value
        assert cranedyn.load_scenario(data).girder.include_self_weight is value


def test_output_every_too_big_is_refused_at_load():
    # it loaded, then simulate failed with "int too big to convert", naming no field
    data = copy.deepcopy(BASE)
    data["simulation"]["output_every"] = 9223372036854775808
    text = str(error_of(data))
    assert text.startswith("simulation.output_every = 9223372036854775808 is not allowed")
    assert "<= 2e+07" in text


def test_a_utf8_byte_order_mark_is_skipped(tmp_path):
    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + tomli_w.dumps(BASE).encode())
    assert cranedyn.load_scenario(path).girder.length == BASE["girder"]["length"]


def test_scenario_file_names_no_file_system_takes(tmp_path):
    for name in ("a" * 5000 + ".toml", "s\x00.toml"):
        assert str(error_of(tmp_path / name)).startswith("scenario: cannot read")


def test_sweep_file_with_a_bom_and_with_deep_nesting(tmp_path):
    from cranedyn.sweep.spec import load_sweep

    base = tmp_path / "base.toml"
    base.write_text(tomli_w.dumps(BASE))
    sweep = tmp_path / "sweep.toml"
    sweep.write_bytes(b'\xef\xbb\xbfbase = "base.toml"\n[axes]\n"payload.mass" = [1e5, 2e5]\n')
    assert len(load_sweep(sweep).cases) == 2
    sweep.write_text("x = " + "[" * 100_000 + "]" * 100_000 + "\n")
    with pytest.raises(ScenarioError, match="^sweep: .* nested too deeply"):
        load_sweep(sweep)


# -- the fuzz ---------------------------------------------------------------------------------

text_values = st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=12)
any_value = st.one_of(
    st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -0.0, 1e308, -1e308, 5e-324, 2**63]),
    st.floats(),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.just(10**400),
    text_values,
    st.booleans(),
    st.lists(st.one_of(st.floats(), text_values, st.booleans()), max_size=4),
    st.dictionaries(text_values, st.integers(), max_size=2),
)
#: every scenario key, as (section, key), plus the top-level title
KEYS = [*SCHEMA_LEAVES, (None, "title")]


def _set(data: dict, section, key, value) -> None:
    target = data if section is None else data.setdefault(section, {})
    if isinstance(target, dict):
        target[key] = value


@st.composite
def scenario_dicts(draw) -> dict:
    """The representative scenario with 1-4 keys set to arbitrary values or removed."""
    data = copy.deepcopy(BASE)
    for _ in range(draw(st.integers(1, 4))):
        section, key = draw(st.sampled_from(KEYS))
        if draw(st.integers(0, 5)) == 0:
            target = data.get(section) if section else data
            if isinstance(target, dict):
                target.pop(key, None)
        else:
            _set(data, section, key, draw(any_value))
    return data


@st.composite
def tables(draw) -> dict:
    """A table motion: inline times and positions, possibly ragged, unsorted, or a denormal
    step apart."""
    n = draw(st.integers(0, 6))
    floats = st.floats(allow_nan=True, allow_infinity=True, width=64)
    times = sorted(draw(st.lists(floats, min_size=n, max_size=n)), key=lambda t: (t != t, t))
    if times and draw(st.booleans()):
        times = list(np.cumsum(draw(st.lists(st.sampled_from([5e-324, 1e-310, 1e-9, 1.0]),
                                             min_size=n, max_size=n))))  # fmt: skip
    positions = draw(st.lists(st.floats(-1.0, 40.0), min_size=0, max_size=n + 1))
    motion = {"profile": "table", "times": times, "positions": positions}
    if draw(st.booleans()):
        motion["spline"] = draw(st.sampled_from(["clamped", "natural", "not-a-knot", "cubic"]))
    return motion


def _corrupt_toml(draw, text: str) -> str:
    how = draw(st.sampled_from(["truncate", "insert", "brackets", "bom", "nul", "duplicate"]))
    k = draw(st.integers(0, len(text)))
    if how == "truncate":
        return text[:k]
    if how == "insert":
        return text[:k] + draw(st.text(max_size=5)) + text[k:]
    if how == "brackets":
        depth = draw(st.sampled_from([10, 1000, 50_000]))
        return text + "\nnested = " + "[" * depth + "]" * depth + "\n"
    if how == "bom":
        return "\ufeff" + text
    if how == "nul":
        return text[:k] + "\x00" + text[k:]
    return text + text


@settings(
    max_examples=300,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
@given(st.data())
def test_fuzz_nothing_but_scenario_error_escapes(data):
    kind = data.draw(st.sampled_from(["dict", "table", "toml", "csv", "file name"]))
    scenario = data.draw(scenario_dicts()) if data.draw(st.booleans()) else copy.deepcopy(BASE)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        source: object = scenario
        if kind == "table":
            scenario["motion"] = data.draw(tables())
        elif kind == "toml":
            try:
                text = tomli_w.dumps(scenario)
            except (TypeError, ValueError):  # a value TOML cannot hold (e.g. 10**400)
                text = tomli_w.dumps(BASE)
            path = folder / "s.toml"
            path.write_text(_corrupt_toml(data.draw, text), encoding="utf-8", errors="replace")
            source = path
        elif kind == "csv":
            content = data.draw(st.binary(max_size=80)) if data.draw(st.booleans()) else (
                "time,position\n" + data.draw(st.text(alphabet="0123456789.,e-\n# x", max_size=60))
            ).encode()  # fmt: skip
            (folder / "move.csv").write_bytes(content)
            scenario["motion"] = {"profile": "table", "file": str(folder / "move.csv")}
        else:
            name = data.draw(
                st.one_of(
                    st.text(max_size=20),
                    st.just("a" * 300),
                    st.just("x\x00y.csv"),
                    st.just(str(folder)),
                )
            )
            scenario["motion"] = {"profile": "table", "file": name}
        try:
            cranedyn.load_scenario(source)
        except ScenarioError as exc:
            text = str(exc)
            assert text and "\n" not in text and "\r" not in text, text
            assert exc.problems and exc.problems[0] in text
