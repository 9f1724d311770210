"""Bad input for the spatial keys on the command line: ``[bridge]``, ``simulation.swing``,
the lateral girder's properties and the hoist of a spatial move.

Each mistake in examples/spatial_hoist.toml (a spherical swing hoisting while both axes move,
here on a girder that also bends sideways) is one line on stderr from ``cranedyn run``, exit
code 2, no traceback, naming the field, the bad value, what is allowed and the unit; a misspelt
key or choice gets a did-you-mean.
"""

from __future__ import annotations

import copy
import math
import tomllib

import numpy as np
import pytest
import tomli_w
from scenario_keys import EXAMPLES

from cranedyn.cli import main
from cranedyn.scenario import load_scenario, load_stored_scenario

SPATIAL = tomllib.loads((EXAMPLES / "spatial_hoist.toml").read_text())
SPATIAL["girder"]["lateral_second_moment"] = 0.08
SPATIAL["simulation"]["lateral_modes"] = 2


def _spoilt(section: str, key: str, value) -> dict:
    data = copy.deepcopy(SPATIAL)
    data[section][key] = value
    return data


def _table_bridge(positions, times=(0.0, 5.0, 10.0), **keys) -> dict:
    data = copy.deepcopy(SPATIAL)
    data["bridge"] = {"profile": "table", "times": list(times), "positions": positions, **keys}
    return data


def _rayleigh(frequencies, ratios) -> dict:
    data = copy.deepcopy(SPATIAL)
    del data["girder"]["damping_ratio"]
    data["girder"].update(rayleigh_frequencies=frequencies, rayleigh_ratios=ratios)
    return data


CASES = [
    # field, value, range, unit
    (_spoilt("bridge", "max_speed", -0.4), ["bridge.max_speed = -0.4", "> 0", "unit: m/s"]),
    (_spoilt("bridge", "accel_time", 0.0), ["bridge.accel_time = 0.0", "> 0", "unit: s"]),
    (_spoilt("bridge", "start_time", -1.0), ["bridge.start_time = -1.0", ">= 0", "unit: s"]),
    # the bridge's negative direction is -y, not the trolley's x = 0
    (_spoilt("bridge", "distance", 0.0), ["bridge.distance = 0.0", "not 0 (negative: toward -y)",
                                          "unit: m"]),
    (_spoilt("bridge", "shaper_damping", 1.5), ["bridge.shaper_damping = 1.5", "< 1",
                                                "dimensionless"]),
    (_spoilt("bridge", "shaper_cable_range", [10.0, 8.0]), ["bridge.shaper_cable_range",
                                                            "shortest <= longest", "unit: m"]),
    (_spoilt("bridge", "accel_time", 40.0), ["bridge.distance = 12.0", "too short", "unit: m"]),
    (_table_bridge([0.0, 2.0, math.nan]), ["bridge.positions", "nan", "finite", "unit: m"]),
    # a natural spline that arrives at rest with speed would stop the bridge dead (the trolley
    # moves on past the table's last row), or start it with a jump at 1 s
    (_table_bridge([0.0, 2.0, 3.0], spline="natural"), ["bridge.spline = 'natural'", "t = 10 s",
                                                        "0.15 m/s", "'clamped'"]),
    (_table_bridge([0.0, 2.0, 3.0], (1.0, 5.0, 10.0), spline="natural"),
     ["bridge.spline = 'natural'", "t = 1 s", "the bridge rests", "(unit: m/s)"]),
    # a spline that no table reads, in either section: the same rule and words
    (_spoilt("bridge", "spline", "natural"), ["bridge.spline = 'natural'", "profile 'constant'",
                                              'only to profile = "table"']),
    (_spoilt("motion", "spline", "not-a-knot"), ["motion.spline = 'not-a-knot'",
                                                 "profile 'constant'",
                                                 'only to profile = "table"']),
    (_spoilt("girder", "lateral_second_moment", -0.08), ["girder.lateral_second_moment = -0.08",
                                                         "> 0", "unit: m^4"]),
    (_spoilt("girder", "lateral_section_modulus", 0.0), ["girder.lateral_section_modulus = 0.0",
                                                         "> 0", "unit: m^3"]),
    (_spoilt("simulation", "lateral_modes", 501), ["simulation.lateral_modes = 501", "<= 500",
                                                   "dimensionless"]),
    (_spoilt("simulation", "lateral_modes", 1.5), ["simulation.lateral_modes = 1.5",
                                                   "whole number"]),
    (_spoilt("payload", "initial_angle_y", 3.0), ["payload.initial_angle_y = 3.0", "< 1.5708",
                                                  "unit: rad"]),
    (_spoilt("payload", "initial_rate_y", math.nan), ["payload.initial_rate_y = nan", "finite",
                                                      "unit: rad/s"]),
    (_spoilt("hoist", "distance", 20.0), ["hoist.distance = 20.0", "> 0", "unit: m"]),
    (_spoilt("hoist", "speed", 0.0), ["hoist.speed = 0.0", "unit: m/s"]),
    (_spoilt("simulation", "swing", "planar"), ["bridge", "simulation.swing = 'spherical'"]),
    (_spoilt("simulation", "model", "force"), ["simulation.swing = 'spherical'",
                                               "allowed models: pendulum, elastic_pendulum"]),
    # the lateral modes take the Rayleigh fit at their own (here lower) frequencies
    (_rayleigh([9.7, 20.0], [0.01, 0.05]), ["girder.rayleigh_ratios = [0.01, 0.05]",
                                            "lateral mode 1 (4.834 Hz)", "negative damping"]),
    # misspellings
    (_spoilt("simulation", "swing", "sphere"), ["simulation.swing = 'sphere'",
                                                "did you mean 'spherical'?"]),
    (_spoilt("bridge", "profile", "constnt"), ["bridge.profile", "did you mean 'constant'?"]),
    (_spoilt("bridge", "max_sped", 0.4), ["unknown key 'bridge.max_sped'",
                                          "did you mean 'bridge.max_speed'?"]),
    (_spoilt("girder", "lateral_secnd_moment", 0.08),
     ["'girder.lateral_secnd_moment'", "did you mean 'girder.lateral_second_moment'?"]),
    (_spoilt("simulation", "lateral_mode", 2), ["'simulation.lateral_mode'",
                                                "did you mean 'simulation.lateral_modes'?"]),
    (_spoilt("payload", "initial_angle_yy", 0.1), ["'payload.initial_angle_yy'",
                                                   "did you mean 'payload.initial_angle_y'?"]),
    (_spoilt("hoist", "sped", 0.1), ["'hoist.sped'", "did you mean 'hoist.speed'?"]),
    ({**{k: v for k, v in SPATIAL.items() if k != "bridge"}, "brige": SPATIAL["bridge"]},
     ["unknown key 'brige'", "did you mean 'bridge'?"]),
]  # fmt: skip


@pytest.mark.parametrize(("data", "parts"), CASES, ids=[parts[0][:40] for _, parts in CASES])
def test_bad_spatial_input_is_one_line_with_exit_code_2(capsys, tmp_path, data, parts):
    path = tmp_path / "spatial.toml"
    path.write_text(tomli_w.dumps(data))
    capsys.readouterr()
    with pytest.raises(SystemExit) as info:
        main(["run", str(path)])
    out, err = capsys.readouterr()
    assert info.value.code == 2, err
    assert out == "" and "Traceback" not in err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    for part in parts:
        assert part in lines[0], f"{part!r} missing from: {lines[0]}"
    if parts[0].startswith("bridge"):  # the runway runs along y and has no span
        assert "x = 0" not in lines[0] and "span" not in lines[0], lines[0]


def test_an_unset_spline_is_never_refused_and_a_stored_default_still_loads():
    # the default spline beside a profile (never set) loads and survives the round trip
    scenario = load_scenario(SPATIAL)
    assert scenario.to_dict()["motion"].keys().isdisjoint({"spline"})
    assert load_scenario(scenario.to_dict()) == scenario
    # result files and sweep stores written before the rule hold spline = "clamped" in both
    # sections, whatever the profile: they read back as the same scenario
    stored = copy.deepcopy(SPATIAL)
    stored["motion"]["spline"] = stored["bridge"]["spline"] = "clamped"
    assert load_stored_scenario(stored) == scenario
    # where a table reads it, it is kept
    table = load_scenario(_table_bridge([0.0, 2.0, 3.0], spline="clamped"))
    assert table.to_dict()["bridge"]["spline"] == "clamped"
    assert load_stored_scenario(table.to_dict()) == table
    # and a scenario file cranedyn 0.1 saved (spline = "clamped" beside the profile) still runs
    assert load_scenario(stored) == scenario


def test_the_bridge_goes_below_y_0_by_a_table_as_by_a_profile():
    # Y's origin is arbitrary (docs/model.md, "Spatial moves"): a table's positions take either
    # sign, as a profile's distance does; both end 3 m toward -y
    from cranedyn.motion import crane_motion

    table = load_scenario(_table_bridge([0.0, -2.0, -3.0]))
    profile = load_scenario(_spoilt("bridge", "distance", -3.0))
    profile = profile.replace({"bridge.accel_time": 2.0, "bridge.shaper": "none"})
    for scenario in (table, profile):
        y = crane_motion(scenario).evaluate_bridge(np.array([60.0])).x
        assert y[0] == pytest.approx(-3.0, abs=1e-12)
