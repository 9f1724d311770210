"""A duty spectrum: move classes summed by Miner's rule, the CLI, figures, a store as a duty."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest
import tomli_w
from sweep_helpers import BASE, TINY

import cranedyn
from cranedyn import ScenarioError
from cranedyn.cli import main
from cranedyn.model.fatigue import SNCurve, rainflow_cycles
from cranedyn.sweep.duty import load_duty, run_duty

#: the representative crane on a short move, with a section modulus and three sections
OVERRIDES = {**TINY, "girder.section_modulus": 0.05}
SECTIONS = [3.0, 4.5, 15.5]


def duty_dict(classes, **extra) -> dict:
    return {
        "base": BASE,
        "overrides": dict(OVERRIDES),
        "sections": SECTIONS,
        "design_life_years": 25,
        "fatigue": {"detail_category": 90, "gamma_Mf": 1.15},
        "classes": classes,
        **extra,
    }


def one_move(**changes):
    """The same move run directly, with the duty's sections and curve."""
    scenario = cranedyn.load_scenario(BASE).replace(
        {
            **OVERRIDES,
            "outputs.sections": SECTIONS,
            "fatigue.detail_category": 90,
            "fatigue.gamma_Mf": 1.15,
            **changes,
        }
    )
    return cranedyn.simulate(scenario)


CURVE = SNCurve(90, gamma_Mf=1.15)


def damage_by_section(result, curve=CURVE) -> np.ndarray:
    """Miner's damage of one run at each section, counted here from its stress histories."""
    stress = result.section_stress
    return np.array([curve.damage(*rainflow_cycles(stress[:, j])) for j in range(stress.shape[1])])


def test_a_duty_of_n_identical_moves_is_n_times_one_move():
    n = 1234.0
    report = run_duty(load_duty(duty_dict([{"name": "move", "count_per_year": n}])), progress=False)
    single = one_move()
    per_move = damage_by_section(single)
    worst = int(np.argmax(per_move))
    assert report.damage_per_year == pytest.approx(n * per_move[worst], rel=1e-12)
    assert report.damage_per_year == pytest.approx(n * single.summary()["fatigue_damage"])
    assert report.worst == worst
    assert report.life_years == pytest.approx(1 / (n * per_move[worst]), rel=1e-12)
    assert report.design_life_damage == pytest.approx(25 * n * per_move[worst], rel=1e-12)
    # the quasi-static twin is the same move through the force model
    quasi = damage_by_section(one_move(**{"simulation.model": "force"}))
    assert report.quasi_static_damage_per_year == pytest.approx(n * quasi.max(), rel=1e-12)
    assert report.dynamics_share == pytest.approx(1 - quasi.max() / per_move[worst], rel=1e-9)


def test_classes_add_up_and_share_the_damage():
    classes = [
        {"name": "light", "count_per_year": 3000, "overrides": {"payload.mass": 1e5}},
        {"name": "heavy", "count_per_year": 500, "overrides": {"payload.mass": 3e5}},
        {"name": "heavy again", "count_per_year": 1500, "overrides": {"payload.mass": 3e5}},
    ]
    report = run_duty(load_duty(duty_dict(classes)), quasi_static=False, progress=False)
    light = damage_by_section(one_move(**{"payload.mass": 1e5}))
    heavy = damage_by_section(one_move(**{"payload.mass": 3e5}))
    yearly = 3000 * light + 2000 * heavy
    j = int(np.argmax(yearly))
    assert report.damage_per_year == pytest.approx(yearly[j], rel=1e-12)
    data = report.to_dict()
    assert data["worst_section_m"] == SECTIONS[j]
    rows = {r["name"]: r for r in data["classes"]}
    assert rows["light"]["damage_per_move"] == pytest.approx(light[j], rel=1e-12)
    assert rows["heavy"]["damage_per_year"] == pytest.approx(500 * heavy[j], rel=1e-12)
    assert sum(r["share"] for r in data["classes"]) == pytest.approx(1.0, rel=1e-12)
    assert rows["heavy again"]["share"] == pytest.approx(3 * rows["heavy"]["share"], rel=1e-12)
    assert data["quasi_static_damage_per_year"] is None and data["dynamics_share"] is None
    # s_m of the design life at the worst section, from the cycles counted here
    ranges, counts = [], []
    for count, mass in ((3000, 1e5), (2000, 3e5)):
        r, c = rainflow_cycles(one_move(**{"payload.mass": mass}).section_stress[:, j])
        ranges.append(r)
        counts.append(25 * count * c)
    r, c = np.concatenate(ranges), np.concatenate(counts)
    assert data["s_m"] == pytest.approx(np.sum(c * (r / r.max()) ** 3) / 2e6, rel=1e-12)


def test_cli_json_has_the_keys_of_the_issue_and_the_figures(tmp_path, capsys):
    path = tmp_path / "duty.toml"

    classes = [
        {"name": "a", "count_per_year": 100, "overrides": {"payload.cable_length": 6.0}},
        {"name": "b", "count_per_year": 200, "overrides": {"payload.cable_length": 14.0}},
    ]
    path.write_text(tomli_w.dumps(duty_dict(classes)))
    main(["fatigue", str(path), "--json", "--plot", str(tmp_path / "figs"), "--quiet"])
    data = json.loads(capsys.readouterr().out)
    for key in ("damage_per_year", "life_years", "design_life_damage", "worst_section_m"):
        assert isinstance(data[key], float), key
    assert {"name", "count_per_year", "damage_per_move", "damage_per_year", "share"} <= set(
        data["classes"][0]
    )
    assert data["life_years"] == pytest.approx(1 / data["damage_per_year"])
    names = sorted(p.name for p in (tmp_path / "figs").iterdir())
    assert names == ["damage_by_class.png", "damage_by_section.png", "stress_range_histogram.png"]
    main(["fatigue", str(path), "--quiet", "--no-quasi-static"])
    text = capsys.readouterr().out
    assert "life" in text and "damage per year" in text and "share" in text


# -- bad input -----------------------------------------------------------------------------
BAD = [
    (
        {"classes": [{"name": "a", "count_per_year": -5}]},
        ["duty class 'a'", "count_per_year", "-5", ">= 0"],
    ),
    (
        {"classes": [{"name": "a", "count_per_year": "many"}]},
        ["count_per_year", "'many'", "number"],
    ),
    ({"fatigue": {"detail_category": 75}}, ["fatigue.detail_category", "75", "160, 140", "36"]),
    ({"fatigue": {"categry": 71}}, ["duty.fatigue", "categry"]),
    ({"sections": [3.0, 40.0]}, ["outputs.sections[1]", "40.0", "off the span", "[0, 31.0]"]),
    ({"overrides": dict(TINY)}, ["girder.section_modulus", "missing", "m^3"]),
    ({"design_life_years": 0}, ["duty.design_life_years", "> 0", "years"]),
    ({"design_lfe_years": 25}, ["duty", "design_lfe_years", "did you mean 'design_life_years'"]),
    (
        {"classes": [{"name": "a", "count_per_year": 1}, {"name": "a", "count_per_year": 2}]},
        ["duty class 'a'", "twice"],
    ),
    (
        {"classes": [{"name": "a", "count_per_year": 1, "overrides": {"payload.mas": 1.0}}]},
        ["duty class 'a'", "payload.mas", "did you mean 'payload.mass'"],
    ),
    (
        {"classes": [{"name": "a", "count_per_year": 1, "overrides": {"fatigue.gamma_Ff": 1.2}}]},
        ["duty class 'a'", "fatigue.gamma_Ff", "the same for every class"],
    ),
    (
        {"classes": [{"name": "a", "count_per_year": 1, "overrides": {"payload.mass": -1.0}}]},
        ["duty class 'a'", "payload.mass", "> 0", "unit: kg"],
    ),
    ({"classes": []}, ["duty.classes", "missing"]),
    # a [classes] table where [[classes]] tables were meant, and a name that is not text
    ({"classes": {"name": "a"}}, ["duty.classes", "not allowed", "[[classes]]"]),
    ({"classes": [{"name": 5, "count_per_year": 1}]}, ["duty.classes[0].name", "5", "text"]),
]


@pytest.mark.parametrize(("change", "parts"), BAD, ids=lambda v: repr(v)[:40])
def test_bad_duty_is_one_line_naming_the_problem(change, parts, tmp_path, capsys):
    data = duty_dict([{"name": "a", "count_per_year": 10}])
    if "design_lfe_years" in change:
        del data["design_life_years"]
    data.update(copy.deepcopy(change))
    with pytest.raises(ScenarioError) as info:
        load_duty(data)
    text = str(info.value)
    assert "\n" not in text
    for part in parts:
        assert part in text, f"{part!r} missing from: {text}"
    path = tmp_path / "duty.toml"
    path.write_text(tomli_w.dumps(data))
    with pytest.raises(SystemExit) as code:
        main(["fatigue", str(path)])
    assert code.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1 and "Traceback" not in err


def test_missing_duty_file(tmp_path, capsys):
    with pytest.raises(SystemExit) as code:
        main(["fatigue", str(tmp_path / "nope.toml")])
    assert code.value.code == 2
    assert "not found" in capsys.readouterr().err


def test_the_example_duty_loads():
    duty = load_duty(BASE.replace("qd300t31m.toml", "duty_qd300t31m.toml"))
    assert len(duty.classes) == 6
    assert duty.base.sections == (7.75, 11.625, 15.5)
    assert {c.scenario.payload.mass for c in duty.classes} == {1e5, 2e5, 3e5}


@pytest.mark.parametrize(
    ("options", "parts"),
    [
        (["--plot", "{file}"], ["--plot", "afile", "is a file, expected a folder"]),
        (["--plot", "{file}/figs"], ["--plot", "cannot create the folder", "afile/figs"]),
        (["--workers", "0"], ["--workers = 0", ">= 1", "worker processes"]),
        (["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], ["--workers", "--scheduler"]),
    ],
)
def test_bad_options_are_refused_before_any_run(options, parts, tmp_path, capsys, monkeypatch):
    import cranedyn.sweep.duty as duty_module

    def no_run(*args, **kwargs):
        raise AssertionError("the duty ran before its options were checked")

    monkeypatch.setattr(duty_module, "run_duty", no_run)
    path = tmp_path / "duty.toml"
    path.write_text(tomli_w.dumps(duty_dict([{"name": "a", "count_per_year": 10}])))
    (tmp_path / "afile").write_text("x")
    args = [o.format(file=tmp_path / "afile") for o in options]
    with pytest.raises(SystemExit) as code:
        main(["fatigue", str(path), "--quiet", *args])
    assert code.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1 and "Traceback" not in err
    for part in parts:
        assert part in err, f"{part!r} missing from: {err}"


def test_a_class_the_force_model_cannot_run_says_to_leave_out_the_quasi_static_twin():
    hoisting = {
        "hoist.profile": "constant",
        "hoist.speed": 0.1,
        "hoist.accel_time": 1.0,
        "hoist.distance": 0.5,
    }
    duty = load_duty(duty_dict([{"name": "lift", "count_per_year": 10, "overrides": hoisting}]))
    with pytest.raises(ScenarioError) as info:
        run_duty(duty, progress=False)
    text = str(info.value)
    assert "\n" not in text
    for part in ("duty class 'lift'", "force", "hoist.profile", "--no-quasi-static"):
        assert part in text, f"{part!r} missing from: {text}"
