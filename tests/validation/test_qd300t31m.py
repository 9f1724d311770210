"""The representative QD-300t/31m crane against the paper's §4.2.1 maximum central deflections.

Source: the paper's §4.2.1 (accelerate/decelerate in 5 s; v_max = 0.25, 0.3333, 0.4167 m/s gave
maximum central deflections of 34.65, 34.68, 34.69 mm). The paper's parameter table is lost:
examples/qd300t31m.toml is an ASSUMED set whose I was chosen so that the quasi-static midspan
deflection under trolley + payload, PL³/48EI, is the paper's ~34.65 mm.

Tolerance: the paper's three maxima exceed the static value by 0.00 to 0.04 mm, a dynamic
increment of at most 0.1 %. That increment depends on what the assumed set cannot reproduce
(girder mass, trolley/payload split, cable length, the paper's number of modes), so the check
is agreement to 0.1 mm (0.3 %): it would catch a wrong static load path, a lost coupling term
or a spurious dynamic amplification, but not the paper's 0.03 mm trend with speed.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import cranedyn

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "qd300t31m.toml"


def test_assumed_parameters_give_the_papers_static_deflection():
    scenario = cranedyn.load_scenario(EXAMPLE)
    g, p = scenario.girder, scenario
    load = (p.trolley.mass + p.payload.mass) * p.simulation.gravity
    static = load * g.length**3 / (48 * g.youngs_modulus * g.second_moment)
    assert static == pytest.approx(34.65e-3, abs=0.005e-3)


@pytest.mark.parametrize(("speed", "paper_mm"), [(0.25, 34.65), (0.3333, 34.68), (0.4167, 34.69)])
def test_max_midspan_deflection_matches_the_paper(speed, paper_mm):
    """The full 27 m move of the example file at each speed; dt = 0.02 s is 20 steps per
    period of the loaded girder (the peak changes by < 1e-3 mm from dt = 0.05 s to 0.02 s)."""
    scenario = cranedyn.load_scenario(EXAMPLE).replace(
        {"motion.max_speed": speed, "simulation.dt": 0.02}
    )
    assert scenario.motion.accel_time == 5.0 and scenario.simulation.modes == 10
    summary = cranedyn.simulate(scenario).summary()
    assert summary["max_midspan_deflection_m"] * 1e3 == pytest.approx(paper_mm, abs=0.1)
