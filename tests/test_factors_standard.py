"""The standards' values (EN 13001-2, CMAA 70) as docs/factors.md tabulates them."""

from __future__ import annotations

import pytest

from cranedyn.analysis import factors as std
from cranedyn.errors import CranedynError


@pytest.mark.parametrize(
    ("hc", "speed", "expected"),
    # φ2 = φ2,min + β2 v_h with (β2, φ2,min) = HC1 (0.17, 1.05) ... HC4 (0.68, 1.20)
    [("HC1", 1.0, 1.22), ("HC2", 0.5, 1.27), ("HC3", 0.2, 1.252), ("HC4", 0.0, 1.20)],
)
def test_phi2_of_each_hoisting_class(hc, speed, expected):
    assert std.phi2_standard(hc, speed) == pytest.approx(expected, abs=1e-12)


def test_drive_classes_pick_the_speed_and_the_minimum():
    assert std.hoisting_speed("HD1", 0.8, 0.1) == 0.8
    assert std.hoisting_speed("HD2", 0.8, 0.1) == 0.1
    assert std.hoisting_speed("HD3", 0.8, 0.1) == 0.1
    assert std.hoisting_speed("HD4", 0.8, 0.1) == pytest.approx(0.4)
    assert std.hoisting_speed("hd5", 0.8, 0.1) == 0.0
    # HD3 and HD5: φ2,min = 1.05 whatever the class
    assert std.phi2_standard("HC4", 0.1, "HD3") == pytest.approx(1.05 + 0.068)
    assert std.phi2_standard("HC3", 0.0, "HD5") == pytest.approx(1.05)
    assert std.phi2_standard("HC3", 0.0, "HD2") == pytest.approx(1.15)


def test_the_class_a_simulated_phi2_falls_into():
    # at 0.5 m/s: HC1 1.135, HC2 1.27, HC3 1.405, HC4 1.54
    assert std.hoisting_class_of(1.10, 0.5) == "HC1"
    assert std.hoisting_class_of(1.20, 0.5) == "HC2"
    assert std.hoisting_class_of(1.50, 0.5) == "HC4"
    assert std.hoisting_class_of(1.60, 0.5) == "above HC4"


def test_cmaa_hoist_load_factor_per_foot_per_minute_and_its_bounds():
    fpm = 0.3048 / 60
    assert std.cmaa_hoist_load_factor(60 * fpm) == pytest.approx(0.30)
    assert std.cmaa_hoist_load_factor(10 * fpm) == pytest.approx(0.15)
    assert std.cmaa_hoist_load_factor(200 * fpm) == pytest.approx(0.50)


def test_phi3_slow_and_rapid_release():
    assert std.phi3_standard(50.0, 100.0, 0.5) == pytest.approx(0.25)
    assert std.phi3_standard(50.0, 100.0, 1.0) == pytest.approx(0.0)
    # the spring closed form at an instant release is β3 = 1
    assert std.release_min_force(100.0, 30.0, 9.81) / (100 * 9.81) == pytest.approx(
        std.phi3_standard(30.0, 100.0, 1.0)
    )


def test_phi5_ranges():
    assert std.phi5_range_of(1.3)[2] == "drive forces that change smoothly"
    assert std.phi5_range_of(1.8)[2] == "sudden changes of the drive force"
    assert std.phi5_range_of(2.5) is None
    # a drive's φ5 of exactly 1 (no dynamic amplification) is a smoothly changing drive force:
    # the 1.0 of centrifugal forces is not a drive's range
    assert std.phi5_range_of(1.0)[2] == "drive forces that change smoothly"


def test_a_bad_class_is_one_line_naming_the_option():
    with pytest.raises(CranedynError, match=r"--hoisting-class = 'HC7' .*HC1, HC2, HC3, HC4"):
        std.phi2_standard("HC7", 0.5)
    with pytest.raises(CranedynError, match=r"--drive-class = 'HD0'"):
        std.hoisting_speed("HD0", 1.0, 0.1)


def test_the_tables_match_the_design_notes():
    # docs/factors.md (EN 13001-2): β2 and φ2,min of HC1..HC4, β3 slow 0.5 / rapid 1.0, and
    # the typical φ5 ranges 1.0 (centrifugal), 1.0-1.5 (smooth), 1.5-2.0 (sudden), 3.0
    # (backlash). HC4 at a non-zero speed: 1.20 + 0.68 x 0.5 = 1.54.
    assert std.phi2_standard("HC4", 0.5) == pytest.approx(1.54, abs=1e-12)
    assert std.RELEASE_BETA3 == {"slow (grab)": 0.5, "rapid (magnet)": 1.0}
    assert [(lo, hi) for lo, hi, _ in std.PHI5_RANGES] == [
        (1.0, 1.0),
        (1.0, 1.5),
        (1.5, 2.0),
        (3.0, 3.0),
    ]
    assert std.phi5_range_of(1.49)[:2] == (1.0, 1.5)
    assert std.phi5_range_of(1.51)[:2] == (1.5, 2.0)
    assert std.phi5_range_of(2.01) is None
    assert std.phi5_range_of(3.0)[:2] == (3.0, 3.0)


@pytest.mark.parametrize(
    ("drive", "v_h", "minimum"),
    # HD3 and HD5: φ2,min = 1.05 whatever the class (docs/factors.md); HD5 lifts at v_h = 0
    [("HD1", 0.5, (1.05, 1.10, 1.15, 1.20)), ("HD3", 0.2, (1.05,) * 4), ("HD5", 0.0, (1.05,) * 4)],
)
def test_the_phi2_table_shows_the_minimum_the_drive_class_uses(drive, v_h, minimum):
    rows = std.phi2_table(v_h, drive)
    assert [r.hoisting_class for r in rows] == ["HC1", "HC2", "HC3", "HC4"]
    assert [r.phi2_min for r in rows] == pytest.approx(minimum, abs=1e-12)
    beta2 = (0.17, 0.34, 0.51, 0.68)
    assert [r.beta2 for r in rows] == list(beta2)
    assert [r.phi2 for r in rows] == pytest.approx(
        [m + b * v_h for m, b in zip(minimum, beta2, strict=True)], abs=1e-12
    )
