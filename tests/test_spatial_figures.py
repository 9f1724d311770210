"""The figures of a spatial run: the payload's path seen from above (plan view) and the
animation in plan and elevation; planar runs keep their figures.

Independent answers are geometric: the rope is inextensible, so the payload stays at the
cable length from the trolley (the plan's offset and the elevation's depth together make
up l); a diagonal move at 45° swings the payload along the diagonal (symmetry); the plan
shows the girder where the bridge has carried it.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from PIL import Image
from spatial_cranes import HOISTING_PENDULUM, merged

import cranedyn
from cranedyn.cli import main
from cranedyn.paper.studies import example_path
from cranedyn.viz import plots
from cranedyn.viz.animate import build_scene, frame_indices
from cranedyn.viz.spatial import payload_path, plan_view


@pytest.fixture(scope="module")
def diagonal():
    """The shipped diagonal move, unshaped (so it swings), on a coarse step."""
    scenario = cranedyn.load_scenario(example_path("spatial_move.toml"))
    return cranedyn.simulate(
        scenario.replace({"simulation.dt": 0.02, "motion.shaper": "none", "bridge.shaper": "none"})
    )


@pytest.fixture(scope="module")
def skew():
    """A bridge move shorter and later than the trolley's: the path is not a straight line."""
    scenario = cranedyn.load_scenario(example_path("spatial_move.toml"))
    changes = {"simulation.dt": 0.02, "motion.shaper": "none", "bridge.shaper": "none"}
    changes |= {"bridge.distance": 6.0, "bridge.accel_time": 3.0, "bridge.start_time": 2.0}
    return cranedyn.simulate(scenario.replace(changes))


@pytest.fixture(scope="module")
def planar():
    scenario = cranedyn.load_scenario(example_path("qd300t31m.toml"))
    return cranedyn.simulate(scenario.replace({"simulation.dt": 0.05, "simulation.modes": 2}))


def test_payload_stays_at_the_cable_length_from_the_trolley(skew):
    path = payload_path(skew)
    l = skew.scenario.payload.cable_length
    reach = np.sqrt((path.x - path.trolley_x) ** 2 + (path.y - path.trolley_y) ** 2 + path.z**2)
    np.testing.assert_allclose(reach, l, rtol=1e-13)
    assert np.max(np.abs(path.y - path.trolley_y)) > 0.1  # it swings across the girder
    np.testing.assert_array_equal(path.trolley_y, skew["bridge_position"])


def test_diagonal_move_swings_along_the_diagonal(diagonal):
    """Same profile and timing on both axes: the suspension point moves at 45°, so by symmetry
    the payload's offset from it stays on the diagonal, dx = dy to the small-angle coupling
    of the spherical angles (l sin θx cos θy against l sin θy: O(θ²) ~ 1e-4 relative)."""
    path = payload_path(diagonal)
    dx, dy = path.x - path.trolley_x, path.y - path.trolley_y
    assert np.max(np.abs(dx)) > 0.1
    assert np.max(np.abs(dx - dy)) < 1e-3 * np.max(np.abs(dx))


def test_planar_run_has_its_payload_in_the_girder_plane(planar):
    path = payload_path(planar)
    assert np.all(path.y == 0.0) and np.all(path.trolley_y == 0.0)
    l = planar.scenario.payload.cable_length
    np.testing.assert_allclose(path.x - path.trolley_x, l * np.sin(planar.swing_angle))


def test_plan_view_is_labelled_and_written_for_spatial_runs_only(skew, planar, tmp_path):
    fig = plan_view(skew)
    whole, offset = fig.axes[:2]
    assert whole.get_xlabel() == "x along the girder (m)"
    assert whole.get_ylabel() == "y along the runway (m)"
    assert "(mm)" in offset.get_xlabel() and "(mm)" in offset.get_ylabel()
    assert whole.get_legend() is not None and offset.get_legend() is not None
    # the girder is drawn where the bridge starts and where it ends
    girders = [ln for ln in whole.lines if ln.get_linewidth() == 5]
    assert [ln.get_ydata()[0] for ln in girders] == [0.0, pytest.approx(6.0, abs=1e-9)]
    names = [p.name for p in plots.run_figures(skew, tmp_path / "s", stem="r")]
    assert names == ["r_time_histories.png", "r_phase_plane.png", "r_plan_view.png"]
    with Image.open(tmp_path / "s" / "r_plan_view.png") as image:
        assert image.format == "PNG" and image.size[0] > 1000
    names = [p.name for p in plots.run_figures(planar, tmp_path / "p")]
    assert names == ["time_histories.png", "phase_plane.png"]
    labels = [ln.get_label() for ln in plots.time_histories(skew).axes[1].lines]
    assert labels == ["θx, along the girder", "θy, across the girder"]


def test_animation_of_a_spatial_run_shows_plan_and_elevation(skew):
    fig, draw, count, factors = build_scene(skew, frames=6)
    elevation, plan = fig.axes
    assert "elevation" in elevation.get_title() and "plan" in plan.get_title()
    assert plan.get_ylabel() == "position along the runway y (m)"
    k = count - 2
    draw(k)
    i = int(frame_indices(skew.time, 6)[k])
    (girder,) = [ln for ln in plan.lines if ln.get_linewidth() == 5]
    assert girder.get_ydata()[0] == pytest.approx(skew["bridge_position"][i], abs=1e-12)
    # the two views draw one payload: the same x in both, and with the plan's y offset and the
    # elevation's depth below the trolley it hangs at the cable length l
    (top,) = [p for p in plan.patches if hasattr(p, "center")]
    (side,) = [p for p in elevation.patches if hasattr(p, "center")]
    trolley_x = skew["trolley_position"][i]
    (cable,) = [ln for ln in elevation.lines if ln.get_color() == "0.3"]
    trolley_z = cable.get_ydata()[0]
    assert top.center[0] == pytest.approx(side.center[0], abs=1e-12)
    dx = top.center[0] - trolley_x
    dy = top.center[1] - skew["bridge_position"][i]
    dz = side.center[1] - trolley_z
    assert math.sqrt(dx * dx + dy * dy + dz * dz) == pytest.approx(
        skew.scenario.payload.cable_length, rel=1e-12
    )
    text = elevation.texts[-1].get_text()
    assert "θx" in text and "θy" in text


def test_animation_of_a_planar_run_is_elevation_only(planar):
    fig, draw, count, _ = build_scene(planar, frames=3)
    assert len(fig.axes) == 1
    draw(count - 1)
    assert "θy" not in fig.axes[0].texts[-1].get_text()


def test_plot_and_animate_commands_on_a_spatial_file(skew, tmp_path, capsys):
    results = skew.to_netcdf(tmp_path / "spatial.nc")
    main(["plot", str(results), "-o", str(tmp_path / "figs")])
    assert (tmp_path / "figs" / "spatial_plan_view.png").is_file()
    gif = tmp_path / "spatial.gif"
    main(["animate", str(results), "-o", str(gif), "--frames", "4", "--fps", "2", "-q"])
    with Image.open(gif) as image:
        assert image.format == "GIF" and image.n_frames == 4
        assert image.size[0] > 1.6 * image.size[1]  # two views side by side
    assert "plan_view.png" in capsys.readouterr().out


def test_animation_draws_the_hoisted_rope_at_its_length():
    """A hoist reels in 4 m of a 20 m rope: each frame's cable, trolley to payload, is the
    run's own ``rope_length`` at that row (the swing scale turns the rope, it does not
    stretch it)."""
    data = merged(HOISTING_PENDULUM, {
        "hoist": {"profile": "constant", "speed": 0.5, "accel_time": 1.0, "distance": 4.0},
        "simulation": {"modes": 1, "dt": 0.02, "duration": 12.0, "integrator": "reference"},
    })  # fmt: skip
    run = cranedyn.simulate(data)
    fig, draw, count, _ = build_scene(run, frames=4)
    (cable,) = [ln for ln in fig.axes[0].lines if ln.get_color() == "0.3"]
    for k, i in enumerate(frame_indices(run.time, 4)):
        draw(k)
        (x0, x1), (z0, z1) = cable.get_xdata(), cable.get_ydata()
        assert math.hypot(x1 - x0, z1 - z0) == pytest.approx(run["rope_length"][i], rel=1e-12)
    assert run["rope_length"][-1] == pytest.approx(16.0, rel=1e-9)


def test_run_plot_writes_the_plan_view_of_a_spatial_run(tmp_path, capsys):
    """``cranedyn run --plot DIR`` writes the figures that ``plot`` writes from the run's
    file: the plan view too for a spatial run, not for a planar one; with ``--json`` stdout
    holds the summary alone."""
    spatial = cranedyn.load_scenario(example_path("spatial_move.toml"))
    coarse = {"simulation.dt": 0.02, "motion.shaper": "none", "bridge.shaper": "none"}
    path = tmp_path / "diagonal.toml"
    path.write_text(spatial.replace(coarse).to_toml())
    main(["run", str(path), "--plot", str(tmp_path / "figs"), "--quiet"])
    out = capsys.readouterr().out
    names = ["diagonal_time_histories.png", "diagonal_phase_plane.png", "diagonal_plan_view.png"]
    for name in names:
        assert (tmp_path / "figs" / name).is_file()
        assert f"figure written to {tmp_path / 'figs' / name}" in out
    with Image.open(tmp_path / "figs" / "diagonal_plan_view.png") as image:
        assert image.format == "PNG" and image.size[0] > 1000
    main(["run", str(path), "--plot", str(tmp_path / "json"), "--json", "--quiet"])
    captured = capsys.readouterr()
    assert json.loads(captured.out)["max_abs_swing_angle_y_rad"] > 0.01
    assert "diagonal_plan_view.png" in captured.err
    planar = cranedyn.load_scenario(example_path("qd300t31m.toml"))
    flat = tmp_path / "flat.toml"
    flat.write_text(planar.replace({"simulation.dt": 0.05, "simulation.modes": 2}).to_toml())
    main(["run", str(flat), "--plot", str(tmp_path / "flat"), "--quiet"])
    assert sorted(p.name for p in (tmp_path / "flat").iterdir()) == [
        "flat_phase_plane.png", "flat_time_histories.png"
    ]  # fmt: skip
