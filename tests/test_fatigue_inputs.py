"""Bad fatigue input in a scenario: one line naming the field, the value, what is allowed."""

from __future__ import annotations

import copy

import pytest
from scenario_keys import BASE

import cranedyn
from cranedyn import ScenarioError


def message(**sections) -> str:
    data = copy.deepcopy(BASE)
    for name, values in sections.items():
        data.setdefault(name, {}).update(values)
    with pytest.raises(ScenarioError) as info:
        cranedyn.load_scenario(data)
    text = str(info.value)
    assert "\n" not in text and text.strip() == text
    return text


@pytest.mark.parametrize(
    ("sections", "parts"),
    [
        (
            {"outputs": {"sections": [5.0, 35.0]}},
            ["outputs.sections[1]", "35.0", "off the span", "[0, 31.0]", "unit: m"],
        ),
        ({"outputs": {"sections": [-1.0]}}, ["outputs.sections[0]", "-1.0", "off the span"]),
        ({"outputs": {"sections": [5.0, 5.0]}}, ["outputs.sections[1]", "twice"]),
        ({"outputs": {"sections": []}}, ["outputs.sections", "at least one"]),
        ({"outputs": {"sections": ["mid"]}}, ["outputs.sections[0]", "'mid'", "number", "unit: m"]),
        ({"outputs": {"section": [5.0]}}, ["outputs.section", "did you mean 'outputs.sections'"]),
        (
            {"fatigue": {"detail_category": 70}},
            ["fatigue.detail_category", "70", "160, 140", "71", "36", "unit: MPa"],
        ),
        ({"fatigue": {"gamma_Mf": 0.8}}, ["fatigue.gamma_Mf", "0.8", ">= 1"]),
        (
            {"fatigue": {"curve": "single"}},
            ["fatigue.curve", "'single'", "en1993, single_slope", "did you mean 'single_slope'"],
        ),
        ({"fatigue": {"gama_Ff": 1.0}}, ["fatigue.gama_Ff", "did you mean 'fatigue.gamma_Ff'"]),
        (
            {"girder": {"section_modulus": -0.3}},
            ["girder.section_modulus", "-0.3", "> 0", "unit: m^3"],
        ),
        ({"girder": {"section_modulus": [0.3, 0.0]}}, ["girder.section_modulus", "> 0", "list"]),
        (
            {"girder": {"section_modulus": [0.3, 0.2]}, "outputs": {"sections": [4.0]}},
            ["girder.section_modulus", "2 values", "1 section", "one per section", "unit: m^3"],
        ),
    ],
    ids=lambda v: repr(v)[:40],
)
def test_bad_fatigue_input(sections, parts):
    text = message(**sections)
    for part in parts:
        assert part in text, f"{part!r} missing from: {text}"


def test_fatigue_and_outputs_are_optional_and_round_trip(qd300):
    assert "fatigue" not in qd300.to_dict() and "outputs" not in qd300.to_dict()
    changed = qd300.replace({"fatigue.detail_category": 90, "outputs.sections": [3.0, 15.5]})
    again = cranedyn.load_scenario(changed.to_dict())
    assert again == changed
    assert again.fatigue.detail_category == 90 and again.sections == (3.0, 15.5)
    assert qd300.fatigue_settings.detail_category == 71 and qd300.sections == (15.5,)
