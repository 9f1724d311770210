"""Figures, the animation and the progress bar: what they return, label and write."""

from __future__ import annotations

import io
import re
import subprocess
import sys

import numpy as np
import pytest
from PIL import Image

import cranedyn
from cranedyn.cli.progress import ProgressBar
from cranedyn.errors import CranedynError
from cranedyn.viz import plots
from cranedyn.viz.animate import build_scene, frame_indices, nice_factor, write_animation

UNIT = re.compile(r"\((mm|m|s|rad|rad/s|m/s|m/s²|kN|MN m|mm, downward \+)\)")


@pytest.fixture(scope="module")
def result():
    from cranedyn.paper.studies import example_path

    scenario = cranedyn.load_scenario(example_path("qd300t31m_swing_period.toml")).replace(
        {"simulation.dt": 0.05, "simulation.modes": 3, "motion.profile": "sine"}
    )
    return cranedyn.simulate(scenario)


def _check_axes(fig):
    from matplotlib.figure import Figure

    assert isinstance(fig, Figure)
    for ax in fig.axes:
        if not ax.lines:
            continue
        assert UNIT.search(ax.get_ylabel()), ax.get_ylabel()
        assert UNIT.search(ax.get_xlabel()) or ax.get_xlabel() == "", ax.get_xlabel()
    assert any(ax.get_title() for ax in fig.axes) or fig.get_suptitle()
    assert any(ax.get_legend() for ax in fig.axes) or fig.legends


def test_run_figures_are_labelled_and_saved(result, tmp_path):
    history = plots.time_histories(result)
    _check_axes(history)
    assert len(history.axes) == 8
    assert all(ax.get_xlabel() == "time t (s)" for ax in history.axes[-2:])
    plane = plots.phase_plane(result)
    _check_axes(plane)
    marks = [t.get_text() for t in plane.axes[0].texts]
    assert marks == ["A", "B", "C"]
    for path in plots.run_figures(result, tmp_path, stem="x"):
        with Image.open(path) as image:
            assert image.format == "PNG" and image.size[0] > 500


def test_phase_marks_sit_where_the_phases_begin(result):
    # A at t = 0, B at t_a (the swing period of 20 m at g = 9.8), C at t_a + t_c
    t_a = 2 * np.pi * np.sqrt(20.0 / 9.8)
    times = plots.phase_times(result.scenario)
    assert times["A"] == 0.0
    assert times["B"] == pytest.approx(t_a, rel=1e-6)
    assert times["C"] == pytest.approx(27.0 / 0.4167, rel=1e-6)  # t_a + t_c = D / v_max
    line = plots.phase_plane(result).axes[0].lines[2]  # the marker of B
    k = int(np.argmin(np.abs(result.time - times["B"])))
    assert line.get_xdata()[0] == result.swing_angle[k]


def test_deflections_are_drawn_in_mm(result):
    fig = plots.deflection_comparison({"a": result}, "t", paper_mm={"a": 34.69})
    _check_axes(fig)
    drawn = fig.axes[0].lines[0].get_ydata()
    np.testing.assert_allclose(drawn, result.midspan_deflection * 1e3)


def test_motion_profile_figure_peaks(result):
    scenarios = {
        p: result.scenario.replace({"motion.profile": p}) for p in ("constant", "sine", "ramp")
    }
    fig = plots.motion_profiles(scenarios)
    _check_axes(fig)
    a0 = 0.4167 / (2 * np.pi * np.sqrt(20.0 / 9.8))
    # the paper's peaks: a0, (pi/2) a0, 2 a0 (section 4.2.2)
    for line, factor in zip(fig.axes[0].lines, (1.0, np.pi / 2, 2.0), strict=True):
        assert np.max(np.abs(line.get_ydata())) == pytest.approx(factor * a0, rel=1e-3)


def test_plotting_never_uses_pyplot_and_import_stays_light():
    code = (
        "import sys, cranedyn, cranedyn.paper.studies, cranedyn.paper.report, cranedyn.viz.plots, "
        "cranedyn.viz.animate, cranedyn.cli.study\n"
        "heavy = [m for m in ('matplotlib', 'xarray', 'rich') if m in sys.modules]\n"
        "assert not heavy, heavy\n"
        "from cranedyn.viz.plots import _figure\n"
        "_figure()\n"
        "assert 'matplotlib.pyplot' not in sys.modules\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr


@pytest.mark.parametrize(
    ("value", "factor"), [(0.5, 1.0), (1.0, 1.0), (7.3, 5.0), (19.9, 10.0), (250.0, 200.0)]
)
def test_nice_factor(value, factor):
    assert nice_factor(value) == factor


def test_frame_indices_cover_the_run():
    t = np.linspace(0, 10, 1001)
    k = frame_indices(t, 11)
    np.testing.assert_allclose(t[k], np.arange(11.0))


def test_animation_frame_shows_time_deflection_and_scale(result, tmp_path):
    fig, draw, count, factors = build_scene(result, frames=5)
    assert count == 5
    # 8 % of the span at most: 0.08 * 31 m / 34.6 mm = 71.7 -> drawn x50
    assert factors["scale"] == 50.0
    assert factors["swing_scale"] > 1  # a 0.013 rad swing is exaggerated, and says so
    assert f"×{factors['scale']:g}" in fig.axes[0].get_title()
    draw(4)
    text = fig.axes[0].texts[-1].get_text()
    assert f"t = {result.time[-1]:8.2f} s" in text
    assert f"{1e3 * result.midspan_deflection[-1]:8.3f} mm" in text
    (beam,) = [line for line in fig.axes[0].lines if line.get_label() == "deflected girder"]
    # the drawn midspan deflection is -scale * w at x = L/2 (101 of 201 points)
    assert beam.get_ydata()[100] == pytest.approx(-50.0 * result.midspan_deflection[-1])


def test_animation_errors(result, tmp_path):
    with pytest.raises(CranedynError, match=r"\.gif"):
        write_animation(result, tmp_path / "a.mp4")
    with pytest.raises(CranedynError, match="frames"):
        write_animation(result, tmp_path / "a.gif", frames=1)
    assert not list(tmp_path.iterdir())


def test_progress_bar_draws_only_when_enabled():
    from rich.console import Console

    sink = io.StringIO()
    console = Console(file=sink, force_terminal=True, width=80)
    with ProgressBar("simulating", enabled=True, delay=0.0, console=console) as bar:
        for k in range(0, 101, 10):
            bar.steps(k, 100)
    assert "simulating" in sink.getvalue()
    quiet = io.StringIO()
    with ProgressBar("x", enabled=False, delay=0.0, console=Console(file=quiet)) as bar:
        bar.steps(5, 10)
    assert quiet.getvalue() == ""


def test_progress_bar_waits_before_appearing():
    from rich.console import Console

    sink = io.StringIO()
    with ProgressBar(
        "quick", enabled=True, delay=60.0, console=Console(file=sink, force_terminal=True)
    ) as bar:
        bar.steps(1, 2)
    assert sink.getvalue() == ""  # a run shorter than the delay prints nothing


def test_simulate_reports_progress(short_qd300):
    seen = []
    cranedyn.simulate(short_qd300, progress=lambda done, total: seen.append((done, total)))
    assert seen and seen[-1][0] == seen[-1][1] > 0
    assert [d for d, _ in seen] == sorted(d for d, _ in seen)


def test_loads_are_drawn_as_the_change_from_static(result):
    fig = plots.time_histories(result)
    s = result.scenario
    g = s.simulation.gravity
    wheel, rope = fig.axes[5], fig.axes[6]
    static_wheel = (s.trolley.mass + s.payload.mass) * g  # N, the weight on the wheels
    assert f"{static_wheel * 1e-3:.5g} kN" in wheel.get_title()
    assert f"{s.payload.mass * g * 1e-3:.5g} kN" in rope.get_title()
    np.testing.assert_allclose(
        wheel.lines[0].get_ydata(), (result.wheel_load - static_wheel) * 1e-3, rtol=1e-12
    )
    np.testing.assert_allclose(
        rope.lines[0].get_ydata(), (result.rope_tension - s.payload.mass * g) * 1e-3, rtol=1e-12
    )


def test_the_moment_panel_and_the_files_carry_the_corrected_moment(result, tmp_path):
    """The demo prints max_midspan_moment_corrected_Nm; its figure and files show that same
    moment, and the modal sum beside it, labelled."""
    summary = result.summary()
    panel = plots.time_histories(result).axes[7]
    corrected, modal = panel.lines[:2]
    assert "static correction" in corrected.get_label() and "modal sum" in modal.get_label()
    assert max(corrected.get_ydata()) == pytest.approx(
        summary["max_midspan_moment_corrected_Nm"] * 1e-6, rel=1e-12
    )
    np.testing.assert_allclose(modal.get_ydata(), result.midspan_moment * 1e-6)
    import csv

    with open(result.to_csv(tmp_path / "h.csv"), newline="") as fh:
        rows = list(csv.DictReader(fh))
    stored = max(float(r["midspan_moment_corrected_Nm"]) for r in rows)
    assert stored == pytest.approx(summary["max_midspan_moment_corrected_Nm"], rel=1e-9)
    ds = result.to_xarray()
    assert ds["midspan_moment_corrected"].attrs["units"] == "N m"
    assert float(ds["midspan_moment_corrected"].max()) == pytest.approx(
        summary["max_midspan_moment_corrected_Nm"], rel=1e-12
    )
    # the correction is P [M_exact − M_N] at the load: a point load at midspan on the simply
    # supported span has M = P L / 4 (Roark, table 8.1, case 1e), which the corrected moment
    # reaches and the modal sum of 3 modes misses by 4/(π² N)-ish
    mid = int(np.argmin(np.abs(result.trolley_position - s_length(result) / 2)))
    exact = result.wheel_load[mid] * s_length(result) / 4
    assert corrected.get_ydata()[mid] * 1e6 == pytest.approx(exact, rel=0.02)
    assert modal.get_ydata()[mid] * 1e6 < 0.95 * exact


def s_length(result) -> float:
    return result.scenario.girder.length
