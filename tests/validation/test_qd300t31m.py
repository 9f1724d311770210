"""The representative QD-300t/31m crane against the paper's §4.2.1 maximum central deflections.

Source: the paper's §4.2.1 (accelerate/decelerate in 5 s; v_max = 0.25, 0.3333, 0.4167 m/s gave
maximum central deflections of 34.65, 34.68, 34.69 mm). The paper's parameter table is lost:
examples/qd300t31m.toml is an ASSUMED set whose I was chosen so that the quasi-static midspan
deflection under trolley + payload, PL³/48EI, is the paper's ~34.65 mm, so the level of the
maxima is an input, not a result. What can be checked is the paper's trend: the maxima rise
with speed by 0.04 mm (each value is given to 0.01 mm, so the rise is 0.04 ± 0.01 mm).

That trend appears when the girder starts at rest, undeformed, and is lightly damped (the
paper-consistent settings of ``cranedyn reproduce``, ζ = 1.3 %): the load's arrival sets the
girder vibrating, the heavy load carries the vibration to midspan, where it lowers the loaded
frequency and with it the modal damping's effect, and a faster trolley arrives with more of it
left. It needs the load's inertia: a moving force (no mass) with the same start and damping is
flat, and so is the static start of the example. The runs use the study's own settings
(10 modes, dt = 1 ms).
"""

from __future__ import annotations

from pathlib import Path

import pytest

import cranedyn
from cranedyn.paper.studies import PAPER_CONSISTENT_SPEEDS, PAPER_SPEEDS_MAX_DEFLECTION_MM

EXAMPLE = Path(__file__).resolve().parents[2] / "src" / "cranedyn" / "examples" / "qd300t31m.toml"
SPEEDS = tuple(PAPER_SPEEDS_MAX_DEFLECTION_MM)


def maxima_mm(**changes) -> list[float]:
    scenario = cranedyn.load_scenario(EXAMPLE).replace(changes)
    assert scenario.motion.accel_time == 5.0 and scenario.simulation.modes == 10
    assert scenario.simulation.dt == 0.001
    return [
        cranedyn.simulate(scenario.replace({"motion.max_speed": v})).summary()[
            "max_midspan_deflection_m"
        ]
        * 1e3
        for v in SPEEDS
    ]


def test_rest_start_with_light_damping_rises_with_speed_like_the_paper():
    rising = maxima_mm(**PAPER_CONSISTENT_SPEEDS)  # measured 34.648, 34.658, 34.680 mm
    assert rising[0] < rising[1] < rising[2]
    paper = list(PAPER_SPEEDS_MAX_DEFLECTION_MM.values())
    assert rising[2] - rising[0] == pytest.approx(paper[2] - paper[0], abs=0.01)


@pytest.mark.parametrize(
    "changes",
    [
        {"simulation.model": "force", **PAPER_CONSISTENT_SPEEDS},  # no inertia of the load
        {},  # the example's static start
    ],
    ids=["moving-force", "static-start"],
)
def test_without_the_mechanism_the_maxima_are_flat(changes):
    flat = maxima_mm(**changes)
    assert max(flat) - min(flat) < 0.01  # a quarter of the paper's rise
