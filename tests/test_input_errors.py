"""Bad input: every mistake in a scenario or a time table is one clear line.

Each message must name the field, the bad value, what is allowed and the unit, and come as a
:class:`cranedyn.ScenarioError` from :func:`cranedyn.load_scenario`. The property-based test at
the end throws random mutations of the representative scenario at the loader.
"""

from __future__ import annotations

import copy
import math

import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scenario_keys import BASE, LEAVES, SCHEMA_LEAVES

import cranedyn
from cranedyn import ScenarioError


def changed(*edits: tuple[str, object]) -> dict:
    """The representative scenario as a dict with dotted keys set (or deleted, for ...)."""
    data = copy.deepcopy(BASE)
    for dotted, value in edits:
        *sections, key = dotted.split(".")
        target = data
        for part in sections:
            target = target.setdefault(part, {})
        if value is ...:
            del target[key]
        else:
            target[key] = value
    return data


def table(**motion) -> dict:
    """The representative crane with a table motion."""
    data = copy.deepcopy(BASE)
    data["motion"] = {"profile": "table", **motion}
    return data


def message(source) -> str:
    """The ScenarioError message for ``source``, checked to be one line."""
    with pytest.raises(ScenarioError) as info:
        cranedyn.load_scenario(source)
    text = str(info.value)
    assert "\n" not in text and "\r" not in text, text
    assert text.strip() == text and text
    return text


def assert_mentions(text: str, *parts: str) -> None:
    for part in parts:
        assert part in text, f"{part!r} missing from: {text}"


# -- one field at a time ------------------------------------------------------------------

FIELD_CASES = [
    # non-positive masses, lengths and time steps
    ("trolley.mass", -1.0, ["trolley.mass", "-1.0", "> 0", "unit: kg"]),
    ("trolley.mass", 0, ["trolley.mass", "= 0 ", "> 0", "unit: kg"]),
    ("payload.mass", -3e5, ["payload.mass", "-300000.0", "> 0", "unit: kg"]),
    ("payload.cable_length", 0.0, ["payload.cable_length", "0.0", "> 0", "unit: m"]),
    ("girder.length", -31.0, ["girder.length", "-31.0", "> 0", "unit: m"]),
    ("girder.second_moment", 0.0, ["girder.second_moment", "> 0", "unit: m^4"]),
    ("girder.youngs_modulus", -2e11, ["girder.youngs_modulus", "> 0", "unit: Pa"]),
    ("simulation.dt", 0.0, ["simulation.dt", "0.0", "> 0", "unit: s"]),
    ("simulation.dt", -0.001, ["simulation.dt", "-0.001", "> 0", "unit: s"]),
    # modes: a whole number from 1 to 500, dimensionless
    ("simulation.modes", 0, ["simulation.modes", "= 0 ", ">= 1 and <= 500", "dimensionless"]),
    ("simulation.modes", -4, ["simulation.modes", "-4", ">= 1", "whole number"]),
    ("simulation.modes", 2.5, ["simulation.modes", "2.5", "whole number", ">= 1"]),
    ("simulation.modes", 501, ["simulation.modes", "501", "<= 500"]),
    # wrong types: text, booleans, tables and lists where a number is expected
    ("trolley.mass", "heavy", ["trolley.mass", "'heavy'", "finite number > 0", "unit: kg"]),
    ("trolley.mass", "80000", ["trolley.mass", "'80000'", "finite number > 0", "unit: kg"]),
    ("trolley.mass", True, ["trolley.mass", "True", "finite number > 0", "unit: kg"]),
    ("trolley.mass", {"value": 8e4}, ["trolley.mass", "{'value'", "number", "unit: kg"]),
    ("trolley.mass", [8e4], ["trolley.mass", "[80000.0]", "number", "unit: kg"]),
    ("simulation.modes", "ten", ["simulation.modes", "'ten'", "whole number", "dimensionless"]),
    ("simulation.modes", True, ["simulation.modes", "True", "whole number"]),
    ("title", 5, ["title", "5", "text"]),
    # a value where a table (section) is expected
    ("girder", 31.0, ["girder = 31.0", "table of keys", "length", "youngs_modulus"]),
    ("simulation", "fast", ["simulation = 'fast'", "table of keys", "dt"]),
    # NaN and inf (TOML has both)
    ("trolley.mass", math.nan, ["trolley.mass", "nan", "finite number > 0", "unit: kg"]),
    ("payload.mass", math.inf, ["payload.mass", "inf", "finite number > 0", "unit: kg"]),
    ("girder.length", -math.inf, ["girder.length", "-inf", "finite", "unit: m"]),
    ("payload.initial_rate", math.nan, ["payload.initial_rate", "nan", "finite", "rad/s"]),
    ("simulation.gravity", math.nan, ["simulation.gravity", "nan", "m/s^2"]),
    # optional fields (float | None): the union must not hide the field, range or unit
    ("motion.start", math.nan, ["motion.start", "nan", "finite number >= 0", "unit: m"]),
    ("motion.start", -1.0, ["motion.start", "-1.0", ">= 0", "unit: m"]),
    ("motion.max_speed", "fast", ["motion.max_speed", "'fast'", "> 0", "unit: m/s"]),
    ("motion.accel_time", 0.0, ["motion.accel_time", "0.0", "> 0", "unit: s"]),
    ("simulation.duration", math.inf, ["simulation.duration", "inf", "> 0", "unit: s"]),
    ("simulation.duration", {"s": 1}, ["simulation.duration", "number", "unit: s"]),
    # ranges of dimensionless settings
    ("girder.damping_ratio", 1.0, ["girder.damping_ratio", "1.0", "< 1", "dimensionless"]),
    ("payload.initial_angle", 4.0, ["payload.initial_angle", "4.0", "< 3.14159", "rad"]),
    ("simulation.newton_tol", 0.0, ["simulation.newton_tol", "> 0"]),
    ("simulation.max_newton_iter", 0, ["simulation.max_newton_iter", ">= 1", "whole number"]),
]


@pytest.mark.parametrize(("key", "value", "parts"), FIELD_CASES, ids=lambda v: repr(v)[:20])
def test_bad_field(key, value, parts):
    assert_mentions(message(changed((key, value))), *parts)


@pytest.mark.parametrize(
    ("key", "value", "guess", "allowed"),
    [
        ("simulation.model", "pendulm", "pendulum", "force, mass, pendulum"),
        ("simulation.model", "Force", "force", "force, mass, pendulum"),
        ("motion.profile", "const", "constant", "constant, ramp, sine, scurve, uniform, table"),
        ("motion.profile", "uniorm", "uniform", "constant, ramp, sine, scurve, uniform, table"),
        ("motion.spline", "clampd", "clamped", "clamped, natural, not-a-knot"),
        ("simulation.initial_girder", "Static", "static", "static, rest"),
    ],
)
def test_unknown_choice_suggests(key, value, guess, allowed):
    text = message(changed((key, value)))
    assert_mentions(text, f"{key} = {value!r}", allowed, f"did you mean '{guess}'?")


def test_unknown_choice_of_wrong_type():
    assert_mentions(message(changed(("simulation.model", 3))), "simulation.model = 3", "pendulum")


@pytest.mark.parametrize(
    ("key", "guess"),
    [
        ("girder.lenght", "girder.length"),
        ("payload.cable_lenght", "payload.cable_length"),
        ("motion.acel_time", "motion.accel_time"),
        ("simulation.mode", "simulation.modes"),
        ("trolley.mas", "trolley.mass"),
        ("girdr", "girder"),  # a misspelled section: [girdr]
        ("simulaton", "simulation"),
        ("Payload", "payload"),
        ("titel", "title"),
    ],
)
def test_unknown_key_suggests(key, guess):
    value = {"length": 31.0} if "." not in key and key != "titel" else 1.0
    text = message(changed((key, value)))
    assert_mentions(text, f"unknown key '{key}'", f"did you mean '{guess}'?", "allowed here:")


def test_unknown_key_without_a_close_match_lists_the_keys():
    text = message(changed(("trolley.wheel_count", 4)))
    assert_mentions(text, "unknown key 'trolley.wheel_count'", "allowed here: mass")
    assert "did you mean" not in text


def test_unknown_key_with_a_newline_stays_on_one_line():
    assert_mentions(message(changed(("girder.len\ngth", 31.0))), "unknown key", "girder.len")


def test_several_problems_are_counted_on_one_line():
    text = message(changed(("trolley.mass", -1.0), ("payload.mass", -1.0)))
    assert_mentions(text, "trolley.mass = -1.0", "(and 1 more: payload.mass)")


def test_every_problem_is_on_the_line_and_in_problems():
    bad = [
        ("girder.length", -1.0),
        ("girder.youngs_modulus", "x"),
        ("girder.density", 0.0),
        ("girder.area", -2.0),
        ("girder.second_moment", math.nan),
        ("trolley.mass", True),
        ("payload.mass", -5.0),
    ]
    with pytest.raises(ScenarioError) as info:
        cranedyn.load_scenario(changed(*bad))
    error = info.value
    text = str(error)
    first, _, rest = text.partition(" (and ")
    assert first == "girder.length = -1.0 is not allowed: must be a finite number > 0 (unit: m)"
    # the first problem in full, then the keys of the others, three named
    assert rest == "6 more: girder.youngs_modulus, girder.density, girder.area, …)"
    assert len(error.problems) == 7
    assert error.keys == [k for k, _ in bad]
    assert error.problems[0] == first
    assert "trolley.mass = True is not allowed" in error.problems[5]
    # every problem survives pickling, also as dask pickles errors (with tblib, which
    # pickles the context too)
    import pickle

    import tblib.pickling_support

    tblib.pickling_support.install()

    again = pickle.loads(pickle.dumps(error))
    assert again.problems == error.problems and str(again) == text


def test_consistency_problems_are_all_reported():
    with pytest.raises(ScenarioError) as info:
        cranedyn.load_scenario(
            changed(
                ("motion.start", 40.0),
                ("motion.shaper", "zv"),
                ("motion.profile", "uniform"),
                ("payload.rope_EA", 1e9),
                ("payload.rope_stiffness", 1e8),
            )
        )
    assert info.value.keys == ["motion.start", "motion.shaper", "payload.rope_stiffness"]
    assert str(info.value).endswith("(and 2 more: motion.shaper, payload.rope_stiffness)")


@pytest.mark.parametrize(
    ("key", "parts"),
    [
        ("girder.length", ["girder.length: missing required value", "> 0", "unit: m"]),
        ("payload.cable_length", ["payload.cable_length: missing", "unit: m"]),
        ("trolley", ["trolley: missing required value", "table [trolley] with keys mass"]),
        ("motion.max_speed", ["motion.max_speed: missing", "'constant'", "unit: m/s"]),
        ("motion.accel_time", ["motion.accel_time: missing", "unit: s"]),
    ],
)
def test_missing_value(key, parts):
    assert_mentions(message(changed((key, ...))), *parts)


# -- motion: the span, the reach, the time table -------------------------------------------


def test_distance_too_short_to_reach_max_speed():
    # v_max t_a = 0.4167 m/s * 5 s = 2.0835 m is the distance covered by accelerating and
    # decelerating alone (model.md, "Trolley motion").
    text = message(changed(("motion.distance", 2.0)))
    assert_mentions(text, "motion.distance = 2.0", "too short", "max_speed", ">= ", "2.0835", "m")


@pytest.mark.parametrize("profile", ["constant", "ramp", "sine"])
def test_move_that_runs_off_the_span(profile):
    text = message(changed(("motion.profile", profile), ("motion.distance", 30.0)))
    # start 2 m + 30 m = 32 m > L = 31 m; the most allowed is 31 - 2 = 29 m
    assert_mentions(text, "motion.distance = 30.0", "run off the span", "<= 29", "unit: m")


def test_start_beyond_the_span():
    text = message(changed(("motion.start", 40.0)))
    assert_mentions(text, "motion.start = 40.0", "[0, 31.0]", "unit: m")


def test_uniform_may_run_off_the_span():
    scenario = cranedyn.load_scenario(
        changed(
            ("motion.profile", "uniform"), ("motion.accel_time", ...), ("motion.distance", 60.0)
        )
    )
    assert scenario.motion.start + scenario.motion.distance > scenario.girder.length


def test_too_many_steps():
    text = message(changed(("simulation.dt", 1e-9)))
    assert_mentions(text, "simulation.dt = 1e-09", "steps", "must be >=", "unit: s")


def test_newmark_beta_below_half_gamma():
    text = message(changed(("simulation.newmark_beta", 0.1)))
    assert_mentions(text, "simulation.newmark_beta = 0.1", ">= newmark_gamma / 2 = 0.25")


TABLE_CASES = [
    # non-increasing time
    (
        {"times": [0.0, 5.0, 5.0, 9.0], "positions": [2, 4, 6, 8]},
        ["motion.times/positions", "time 5.0 on row 3 after 5.0 on row 2", "strictly increasing"],
    ),
    (
        {"times": [0.0, 5.0, 3.0], "positions": [2, 4, 6]},
        ["time 3.0 on row 3 after 5.0 on row 2", "strictly increasing", "unit: s"],
    ),
    ({"times": [-1.0, 5.0], "positions": [2, 4]}, ["time -1.0 on row 1", ">= 0", "unit: s"]),
    # element errors inside the lists name the index
    (
        {"times": [0.0, 1.0, 2.0, math.nan], "positions": [2, 3, 4, 5]},
        ["motion.times[3] = nan", "finite", "unit: s"],
    ),
    ({"times": [0.0, "1"], "positions": [2, 3]}, ["motion.times[1] = '1'", "number", "unit: s"]),
    ({"times": [0.0, 1.0], "positions": [2, math.inf]}, ["motion.positions[1] = inf", "unit: m"]),
    ({"times": 5.0, "positions": [2, 3]}, ["motion.times = 5.0", "list of numbers", "unit: s"]),
    # shapes
    ({"times": [0.0, 1.0, 2.0], "positions": [2, 3]}, ["3 times and 2 positions", "one position"]),
    ({"times": [0.0], "positions": [2]}, ["1 row(s)", "at least 2 rows"]),
    ({"times": [0.0, 1.0]}, ["motion.positions: missing", "motion.times needs"]),
    # positions off the span, and a spline that leaves it between the rows
    ({"times": [0.0, 10.0], "positions": [2, 35]}, ["position 35.0 on row 2", "[0, 31]", "m"]),
    (
        {"times": [0.0, 10.0, 20.0], "positions": [1.0, 29.0, 30.0]},
        ["spline through the rows reaches x = ", "[0, 31]", "unit: m"],
    ),
    # a table does not use the keys of the other profiles
    ({"times": [0.0, 1.0], "positions": [2, 3], "start": 2.0}, ["motion.start = 2.0", "not used"]),
    ({}, ["motion.file", "needs either motion.file"]),
]


@pytest.mark.parametrize(("motion", "parts"), TABLE_CASES, ids=lambda v: repr(v)[:30])
def test_bad_inline_table(motion, parts):
    assert_mentions(message(table(**motion)), *parts)


def test_spline_overshoot_is_located():
    # Between t = 10 s and 20 s the clamped spline through (0, 1), (10, 29), (20, 30) bulges
    # past the last row; the message must give a point of the spline that is really outside.
    from scipy.interpolate import CubicSpline

    text = message(table(times=[0.0, 10.0, 20.0], positions=[1.0, 29.0, 30.0]))
    x_said = float(text.split("x = ")[1].split(" m")[0])
    t_said = float(text.split("at t = ")[1].split(" s")[0])
    spline = CubicSpline([0.0, 10.0, 20.0], [1.0, 29.0, 30.0], bc_type="clamped")
    assert x_said > 31.0
    assert spline(t_said) == pytest.approx(x_said, rel=1e-5)


def test_natural_spline_that_would_jump_at_rest():
    # The trolley rests before 2 s; a natural spline reaches t = 2 s with non-zero speed.
    text = message(table(times=[2.0, 10.0, 20.0], positions=[1.0, 15.0, 30.0], spline="natural"))
    assert_mentions(text, "motion.spline = 'natural'", "t = 2 s", "m/s", "'clamped'")


# -- files ----------------------------------------------------------------------------------


def test_missing_scenario_file(tmp_path):
    assert_mentions(message(tmp_path / "nope.toml"), "scenario", "nope.toml", "not found")


def test_scenario_path_is_a_directory(tmp_path):
    assert_mentions(message(tmp_path), "is a directory", ".toml")


def test_invalid_toml(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[girder]\nlength = = 3\n")
    assert_mentions(message(path), "bad.toml", "not valid TOML", "line 2")


def test_toml_that_is_not_text(tmp_path):
    path = tmp_path / "binary.toml"
    path.write_bytes(b"\xff\xfe\x00[girder]")
    assert_mentions(message(path), "binary.toml")


def test_unknown_section_in_a_file(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(tomli_w.dumps(BASE).replace("[girder]", "[girdr]"))
    assert_mentions(message(path), "unknown key 'girdr'", "did you mean 'girder'?")


def write_table(tmp_path, text: str, name: str = "move.csv") -> dict:
    (tmp_path / name).write_text(text)
    return table(file=str(tmp_path / name))


CSV_CASES = [
    ("", ["is empty", "time (s)", "position (m)"]),
    ("# only a comment\n\n", ["is empty"]),
    ("t,x\n0,2\n10,5\n", ["header 't,x' on line 1", "'time' (s) and 'position' (m)"]),
    ("0,2\n10,5\n", ["header '0,2' on line 1", "'time' (s)"]),
    ("time,position\n0,2\n5,abc\n", ["line 3 '5,abc'", "two numbers", "time (s)"]),
    ("time,position\n0,2\n5\n", ["line 3 '5'", "two numbers"]),
    ("time,position\n0,2\n", ["1 row(s)", "at least 2 rows"]),
    ("time,position\n0,2\n5,4\n4,6\n", ["time 4.0 on line 4 after 5.0 on line 3", "increasing"]),
    ("time,position\n0,2\n5,4\n5,6\n", ["time 5.0 on line 4 after 5.0 on line 3", "unit: s"]),
    ("time,position\n0,2\n5,nan\n", ["line 3", "position nan m", "finite"]),
    ("time,position\n0,2\n5,40\n", ["position 40.0 on line 3", "[0, 31]", "unit: m"]),
]


@pytest.mark.parametrize(("text", "parts"), CSV_CASES, ids=lambda v: repr(v)[:24])
def test_bad_csv_table(tmp_path, text, parts):
    text_of_error = message(write_table(tmp_path, text))
    assert_mentions(text_of_error, "motion.file = '", "move.csv", *parts)


def test_csv_header_forms_are_accepted(tmp_path):
    # byte-order mark, any case, units in brackets, other columns, any column order
    text = "\ufeffSpeed,Position [m], Time (s)\n1,2,0\n1,5,10\n"
    scenario = cranedyn.load_scenario(write_table(tmp_path, text))
    from cranedyn.motion import read_table

    times, positions, _ = read_table(scenario.motion.file)
    assert list(times) == [0.0, 10.0] and list(positions) == [2.0, 5.0]


def test_missing_table_file(tmp_path):
    text = message(table(file=str(tmp_path / "gone.csv")))
    assert_mentions(text, "motion.file = '", "gone.csv", "not found", "time (s)")


def test_missing_table_file_relative_to_scenario(tmp_path):
    scenario = tmp_path / "case" / "s.toml"
    scenario.parent.mkdir()
    scenario.write_text(tomli_w.dumps(table(file="tables/gone.csv")))
    # the path is resolved against the scenario's folder, and the message shows where it looked
    assert_mentions(message(scenario), str(tmp_path / "case" / "tables" / "gone.csv"))


def test_table_file_is_a_directory(tmp_path):
    assert_mentions(message(table(file=str(tmp_path))), "motion.file = '", "is a directory")


def test_table_file_that_is_not_text(tmp_path):
    (tmp_path / "move.csv").write_bytes(b"time,position\n\xff\xfe\x00\x81\n")
    assert_mentions(message(table(file=str(tmp_path / "move.csv"))), "cannot be read")


# -- random bad scenarios ---------------------------------------------------------------------

SECTIONS = [s for s, v in BASE.items() if isinstance(v, dict)]

text_values = st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=8)
bad_values = st.one_of(
    st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -0.0, 1e300, -1e300, 1e-300, 5e-324]),
    st.floats(allow_nan=False, allow_infinity=False),
    st.integers(min_value=-(10**20), max_value=10**20),
    st.just(10**400),
    text_values,
    st.booleans(),
    st.lists(st.floats(), max_size=3),
    st.dictionaries(text_values, st.integers(), max_size=2),
)


def typo(word: str, data) -> str:
    """A misspelling: drop, double or swap a letter, or change its case."""
    k = data.draw(st.integers(0, len(word) - 1))
    how = data.draw(st.sampled_from(["drop", "double", "swap", "case"]))
    if how == "drop":
        return word[:k] + word[k + 1 :]
    if how == "double":
        return word[:k] + word[k] + word[k:]
    if how == "swap" and k + 1 < len(word):
        return word[:k] + word[k + 1] + word[k] + word[k + 2 :]
    return word[:k] + word[k].swapcase() + word[k + 1 :]


def mutate(data) -> dict:
    """Apply 1-3 random mutations to the representative scenario."""
    scenario = copy.deepcopy(BASE)
    for _ in range(data.draw(st.integers(1, 3))):
        kind = data.draw(st.sampled_from(["delete", "misspell", "replace", "choice", "section"]))
        section, key = data.draw(st.sampled_from(LEAVES))
        target = scenario.get(section)
        if not isinstance(target, dict):
            continue
        if kind == "delete":
            target.pop(key, None)
        elif kind == "misspell":
            target[typo(key, data)] = target.pop(key, 1.0)
        elif kind == "replace":
            section, key = data.draw(st.sampled_from(SCHEMA_LEAVES))
            if isinstance(scenario.setdefault(section, {}), dict):
                scenario[section][key] = data.draw(bad_values)
        elif kind == "choice":
            field, choices = data.draw(
                st.sampled_from(
                    [
                        (("motion", "profile"), ["constant", "ramp", "sine", "uniform", "table"]),
                        (("simulation", "model"), ["force", "mass", "pendulum"]),
                    ]
                )
            )
            word = data.draw(st.sampled_from(choices))
            value = data.draw(st.sampled_from([word, typo(word, data), word.upper()]))
            section_data = scenario.setdefault(field[0], {})
            if isinstance(section_data, dict):
                section_data[field[1]] = data.draw(st.one_of(st.just(value), text_values))
        else:
            name = data.draw(st.sampled_from(SECTIONS))
            if data.draw(st.booleans()):
                scenario[typo(name, data)] = scenario.pop(name, {})
            else:
                scenario[name] = data.draw(bad_values)
    return scenario


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.data())
def test_random_bad_scenarios_never_crash_the_loader(data):
    scenario = mutate(data)
    try:
        loaded = cranedyn.load_scenario(scenario)
    except ScenarioError as exc:
        text = str(exc)
        assert text and "\n" not in text and "\r" not in text, text
    else:
        assert isinstance(loaded, cranedyn.Scenario)


def test_tolerance_and_dt_are_exclusive():
    text = message(changed(("simulation.tolerance", 1e-4)))  # the example gives dt
    assert_mentions(text, "simulation.dt = 0.001", "simulation.tolerance = 0.0001", "not both")


def test_a_tolerance_scenario_round_trips():
    data = changed(("simulation.dt", ...), ("simulation.tolerance", 1e-4))
    scenario = cranedyn.load_scenario(data)
    assert "dt" not in scenario.to_dict()["simulation"]
    again = scenario.replace({"payload.mass": 2e5})
    assert again.simulation.tolerance == 1e-4
    assert "dt =" in message(again.to_dict() | {"simulation": {"tolerance": 1e-4, "dt": 1e-3}})
