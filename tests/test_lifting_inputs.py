"""Bad hoist, lift-off and release input: one line naming the key, the value, what is allowed."""

from __future__ import annotations

import pytest

import cranedyn
from cranedyn.errors import ScenarioError


@pytest.fixture(scope="module")
def lift_off():
    from scenario_keys import EXAMPLES as folder

    return cranedyn.load_scenario(folder / "lift_off.toml")


@pytest.mark.parametrize(
    ("changes", "words"),
    [
        # grounded + a swing angle
        ({"payload.initial_angle": 0.05}, ["payload.initial_angle = 0.05", "grounded", "rad"]),
        ({"payload.initial_rate": 0.1}, ["payload.initial_rate = 0.1", "must be 0", "rad/s"]),
        # a hoist that would make l <= 0
        ({"hoist.distance": 12.5}, ["hoist.distance = 12.5", "l = -0.5", "> 0", "unit: m"]),
        # ... or unwind more rope than the drum holds
        (
            {"hoist.speed": -0.2, "hoist.distance": -3.0, "hoist.max_length": 14.0},
            ["hoist.distance = -3.0", "drum", "hoist.max_length = 14.0", "unit: m"],
        ),
        ({"hoist.max_length": 11.0}, ["payload.cable_length = 12.0", "hoist.max_length = 11.0"]),
        # release mass >= payload mass
        (
            {"payload.release_mass": 20000.0, "payload.release_time": 1.0},
            ["payload.release_mass = 20000.0", "less than payload.mass", "kg"],
        ),
        ({"payload.release_mass": 5000.0}, ["payload.release_time", "missing", "unit: s"]),
        (
            {"payload.release_mass": 5000.0, "payload.release_time": 99.0},
            ["payload.release_time = 99.0", "run ends", "unit: s"],
        ),
        # lift-off with a rigid rope
        ({"simulation.model": "pendulum"}, ["payload.initial = 'grounded'", "elastic_pendulum"]),
        ({"simulation.model": "mass"}, ["hoist.profile = 'constant'", "pendulum, elastic"]),
        ({"hoist.speed": 0.3, "hoist.distance": -1.0}, ["hoist.distance = -1.0", "positive"]),
        ({"hoist.speed": 0.0}, ["hoist.speed = 0.0", "hoist.profile = 'none'"]),
        ({"hoist.distance": 0.01}, ["hoist.distance = 0.01", "too short", "accel_time"]),
        ({"hoist.accel_time": None}, ["hoist.accel_time: missing", "(unit: s)"]),
        ({"hoist.times": [0.0, 1.0]}, ["hoist.times = [0.0, 1.0]", "not used", "'constant'"]),
        ({"payload.slack": 12.0}, ["payload.slack = 12.0", "shorter than", "unit: m"]),
        ({"payload.initial": "hanging"}, ["payload.slack = 0.02", "grounded", "must be 0"]),
        (
            {"payload.rope_EA": None, "payload.rope_stiffness": 1e7},
            ["payload.rope_falls = 8", "payload.rope_EA"],
        ),
        ({"payload.rope_falls": 0}, ["payload.rope_falls = 0", ">= 1"]),
        ({"payload.initial": "lying"}, ["payload.initial = 'lying'", "hanging, grounded"]),
        ({"hoist.profile": "uniform"}, ["hoist.profile = 'uniform'", "none, constant, ramp"]),
        ({"hoist.sped": 0.1}, ["unknown key 'hoist.sped'", "did you mean 'hoist.speed'"]),
        (
            {
                "hoist.profile": "table",
                "hoist.speed": None,
                "hoist.accel_time": None,
                "hoist.distance": None,
                "hoist.times": [0.0, 2.0],
                "hoist.lengths": [11.0, 10.0],
            },
            ["hoist.lengths[0] = 11.0", "payload.cable_length = 12.0"],
        ),  # fmt: skip
        (
            {
                "motion.profile": "none",
                "hoist.profile": "none",
                "hoist.speed": None,
                "hoist.accel_time": None,
                "hoist.distance": None,
            },
            ["simulation.duration: missing", "nothing moves"],
        ),  # fmt: skip
    ],
)
def test_bad_lifting_input_is_one_line_naming_the_key(lift_off, changes, words):
    with pytest.raises(ScenarioError) as info:
        lift_off.replace(changes)
    text = str(info.value)
    assert "\n" not in text
    for word in words:
        assert word in text, (word, text)


def test_the_cli_prints_it_with_exit_code_2(tmp_path, capsys, lift_off):
    from cranedyn.cli import main

    data = lift_off.to_dict()
    data["payload"]["initial_angle"] = 0.1
    import tomli_w

    path = tmp_path / "bad.toml"
    path.write_text(tomli_w.dumps(data))
    for command in ("run", "factors"):
        with pytest.raises(SystemExit) as info:
            main([command, str(path)])
        err = capsys.readouterr().err
        assert info.value.code == 2 and "Traceback" not in err
        assert err.startswith("error: payload.initial_angle = 0.1") and err.count("\n") == 1


def test_bad_class_options_of_factors(tmp_path, capsys):
    from scenario_keys import EXAMPLES as folder

    from cranedyn.cli import main

    for option, value, allowed in (
        ("--hoisting-class", "HC5", "HC1, HC2, HC3, HC4"),
        ("--drive-class", "HD9", "HD1, HD2, HD3, HD4, HD5"),
    ):
        with pytest.raises(SystemExit) as info:
            main(["factors", str(folder / "lift_off.toml"), option, value])
        err = capsys.readouterr().err
        assert info.value.code == 2 and f"{option} = '{value}'" in err and allowed in err


#: the keys of hoisting, lift-off and release, and the values the fuzz gives them
LIFTING_KEYS = [
    *(f"hoist.{k}" for k in ("profile", "speed", "accel_time", "distance", "start_time",
                             "times", "lengths", "max_length")),
    *(f"payload.{k}" for k in ("initial", "slack", "release_mass", "release_time", "rope_EA",
                               "rope_falls", "rope_stiffness", "initial_angle",
                               "cable_length")),
]  # fmt: skip


def _values():
    from hypothesis import strategies as st

    number = st.one_of(
        st.floats(allow_nan=True, allow_infinity=True),
        st.sampled_from([0.0, -1.0, 1e-300, 1e300, 0.5, 3.0, 12.0, 20000.0]),
        # plausible values, so that many draws are accepted and built
        st.sampled_from([0.01, 0.05, 0.1, 0.2, 0.3, 0.5, 1.0, 2.0, 5000.0, 1.9e7]),
        st.sampled_from([0.01, 0.05, 0.1, 0.2, 0.3, 0.5, 1.0, 2.0, 5000.0, 1.9e7]),
        st.integers(-5, 10),
    )
    return st.one_of(
        number,
        st.none(),
        st.sampled_from(["none", "constant", "ramp", "sine", "table", "grounded", "hanging", "x"]),
        st.lists(number, max_size=4),
        st.booleans(),
    )


def test_fuzz_lifting_keys_give_a_scenario_or_a_one_line_error(lift_off):
    """Random values for several lifting keys at once, from the lift-off example: the loader
    gives a scenario or a one-line ScenarioError naming a key, nothing else."""
    import numpy as np
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st

    from cranedyn.motion.hoist import rope_length
    from cranedyn.solve.simulate import _setup as setup

    keys = st.sampled_from(LIFTING_KEYS)

    # one key at a time (a sixth of those draws is accepted, so the build runs), or several
    @settings(derandomize=True, max_examples=300, deadline=None,
              suppress_health_check=[HealthCheck.too_slow])  # fmt: skip
    @given(st.one_of(st.dictionaries(keys, _values(), min_size=1, max_size=1),
                     st.dictionaries(keys, _values(), min_size=2, max_size=4)))  # fmt: skip
    def check(changes):
        try:
            scenario = lift_off.replace(changes)
        except ScenarioError as exc:
            text = str(exc)
            assert text and "\n" not in text, text
            assert any(key.split(".")[0] in text for key in (*LIFTING_KEYS, "simulation")), text
            return
        # an accepted scenario builds: model, motion, grid, initial state, rope length
        setup(scenario)
        rope = rope_length(scenario)
        assert np.isfinite(rope.evaluate(np.linspace(0.0, 10.0, 5)).x).all()

    check()
