"""The old flat import paths users may have written keep working."""

import importlib
import sys

import pytest


@pytest.mark.parametrize(
    ("old", "new", "name"),
    [
        ("cranedyn.design", "cranedyn.model.design", "design_summary"),
        ("cranedyn.motion_design", "cranedyn.analysis.motion_design", "design_options"),
    ],
)
def test_moved_modules_warn_and_name_the_new_path(old, new, name):
    sys.modules.pop(old, None)
    with pytest.warns(DeprecationWarning, match=new.replace(".", r"\.")):
        module = importlib.import_module(old)
    assert getattr(module, name) is getattr(importlib.import_module(new), name)


def test_analysis_keeps_its_module_names():
    from cranedyn.analysis import frequency_table, resonance_cable_length
    from cranedyn.analysis.frequencies import frequency_table as same

    assert frequency_table is same
    assert resonance_cable_length(4.0, 9.81) == pytest.approx(4 * 9.81 / 16)
