"""The explorer without a browser: controls -> scenario, the superseding runner, readouts, the
server-side page logic, the sweep page's data, and the commands' input errors."""

from __future__ import annotations

import math
import threading
import time
import tomllib

import pytest
from test_cli_errors import assert_one_line_error, cli

import cranedyn
from cranedyn.errors import ScenarioError
from cranedyn.explore.controls import MAX_ROWS, build_scenario, controls_for
from cranedyn.explore.readouts import readouts, readouts_html
from cranedyn.explore.runner import LatestRunner, Superseded


@pytest.fixture
def base(qd300):
    return qd300.to_dict()


def test_untouched_controls_give_the_starting_scenario(qd300, base):
    built = build_scenario(base, {})
    expected = qd300.to_dict()
    # only the kept rows of the time histories differ: 69 795 steps -> every 35th
    every = built.simulation.output_every
    assert every == math.ceil(69795 / MAX_ROWS)
    expected["simulation"]["output_every"] = every
    assert built.to_dict() == expected


def test_controls_write_si_values(base):
    built = build_scenario(
        base,
        {
            "payload_mass": 123.4,  # t
            "trolley_mass": 55.5,  # t
            "cable_length": 12.37,
            "damping": 2.5,  # %
            "modes": 7,
            "profile": "sine",
            "max_speed": 0.5,
            "accel_time": 4.0,
            "distance": 20.0,
            "shaper": "zv",
            "shaper_length": 7.5,
            "deflection_limit": 700.0,
        },
    )
    assert built.payload.mass == 123400.0  # exactly: no 123400.00000000001
    assert built.trolley.mass == 55500.0
    assert built.payload.cable_length == 12.37
    assert built.girder.damping_ratio == 0.025
    assert built.simulation.modes == 7
    assert (built.motion.profile, built.motion.shaper) == ("sine", "zv")
    assert (built.motion.max_speed, built.motion.accel_time, built.motion.distance) == (
        0.5,
        4.0,
        20.0,
    )
    # the shaper is designed for the pendulum of 7.5 m: omega = sqrt(g / l), g = 9.8 here
    assert built.motion.shaper_frequency == pytest.approx(math.sqrt(9.8 / 7.5), rel=1e-15)
    assert built.girder.deflection_limit_ratio == 700.0
    # an emptied box removes the key again
    assert build_scenario(base, {"deflection_limit": None}).girder.deflection_limit_ratio is None


def test_time_after_the_stop_sets_the_duration(base):
    # constant acceleration: accelerate t_a, cruise (d - v t_a) / v, decelerate t_a
    v, t_a, d = 0.4167, 5.0, 27.0
    end = 2 * t_a + (d - v * t_a) / v
    built = build_scenario(base, {"after_stop": 12.5})
    assert built.simulation.duration == pytest.approx(end + 12.5, rel=1e-12)
    assert build_scenario(base, {"after_stop": 0.0}).simulation.duration is None


def test_slider_ranges_hold_the_values_and_step_finely(qd300):
    for control in controls_for(qd300):
        if getattr(control, "optional", True) or not hasattr(control, "step"):
            continue
        assert control.start <= control.value <= control.end, control
        # 1,000 steps from zero to the end (a positive slider starts one step above zero): a
        # drag moves the 4th significant digit
        assert (control.end - control.start) / control.step >= 999 or control.integer


@pytest.mark.parametrize(
    ("values", "parts"),
    [
        ({"distance": 0.5}, ["motion.distance = 0.5", "too short", "unit: m"]),
        ({"shaper_length": -2.0}, ["shaper design cable length = -2.0", "> 0", "unit: m"]),
        ({"after_stop": -1.0}, ["after the stop = -1.0", ">= 0", "unit: s"]),
        ({"model": "elastic_pendulum"}, ["payload.rope_EA", "elastic_pendulum"]),
        ({"payload_mass": math.nan}, ["payload.mass", "finite"]),
    ],
)
def test_impossible_controls_are_one_line_scenario_errors(base, values, parts):
    with pytest.raises(ScenarioError) as info:
        build_scenario(base, values)
    message = str(info.value)
    assert "\n" not in message
    for part in parts:
        assert part in message


# -- the runner ---------------------------------------------------------------------------
def test_a_newer_request_stops_the_running_job_and_replaces_the_waiting_one():
    runner = LatestRunner()
    started, release = threading.Event(), threading.Event()
    ran: list[str] = []

    def slow(check):
        started.set()
        release.wait(10)
        check()  # superseded meanwhile: raises here
        ran.append("slow")

    def job(name):
        def run(check):
            check()
            ran.append(name)

        return run

    runner.submit(slow)
    assert started.wait(10)
    runner.submit(job("second"))  # waits, then is replaced: never runs
    runner.submit(job("third"))
    release.set()
    deadline = time.monotonic() + 10
    while not runner.idle and time.monotonic() < deadline:
        time.sleep(0.01)
    runner.close()
    assert ran == ["third"]
    assert runner.superseded == 2  # the running one, and the one that waited
    assert runner.completed == 1


def test_a_superseded_check_ends_a_real_run(qd300):
    """simulate() passes the exception of a progress callback through: the run ends there."""
    calls = []

    def progress(done, total):
        calls.append(done)
        raise Superseded

    with pytest.raises(Superseded):
        cranedyn.simulate(qd300, progress=progress)
    assert len(calls) == 1 and calls[0] < 69795  # stopped after its first chunk of steps


# -- readouts -----------------------------------------------------------------------------
def _summary(**changes):
    summary = {
        "max_midspan_deflection_m": 0.034643940971368345,
        "time_of_max_midspan_deflection_s": 34.757908635642615,
        "max_trolley_deflection_m": 0.03464372115282428,
        "dynamic_amplification_factor": 0.9998108335871251,
        "quasi_static_midspan_deflection_m": 0.03465049568134072,
        "deflection_ratio": 894.8173657731406,
        "deflection_limit_ratio": None,
        "deflection_limit_exceeded": None,
        "max_abs_swing_angle_rad": 0.022243824957717984,
        "residual_swing_amplitude_rad": 0.0219836393190421,
        "max_wheel_load_N": 3724678.4276674143,
        "steps": 69795,
    }
    return summary | changes


def _texts(rows):
    return {row.key: row.text for row in rows}


def test_readouts_show_five_significant_digits(qd300):
    texts = _texts(readouts(_summary(), qd300, 0.0567))
    assert texts["max_midspan_deflection_m"] == "34.644 mm at t = 34.758 s"
    assert texts["max_trolley_deflection_m"] == "34.644 mm"
    assert texts["dynamic_amplification_factor"] == "0.99981 (quasi-static 34.65 mm)"
    assert texts["deflection_ratio"] == "894.82 (no limit set)"
    assert texts["max_abs_swing_angle_rad"] == "0.022244 rad (1.2745 °)"
    assert texts["max_wheel_load_N"] == "3724.7 kN"
    assert texts["run_time"] == "56.7 ms (69795 steps of 1 ms)"
    # the QD crane's resonance band is at centimetre cable lengths (a stiff girder)
    assert texts["resonance"].startswith("none: cable length 10 m is ")


def test_readouts_flag_the_limit_and_a_move_that_never_stops(qd300):
    rows = readouts(
        _summary(
            deflection_limit_ratio=1000.0,
            deflection_limit_exceeded=True,
            residual_swing_amplitude_rad=None,
        ),
        qd300,
        0.1,
    )
    by_key = {row.key: row for row in rows}
    assert by_key["deflection_ratio"].text == "894.82 against L/1000: EXCEEDS the limit"
    assert by_key["deflection_ratio"].alert
    assert by_key["residual_swing_amplitude_rad"].text.startswith("n/a")
    html = readouts_html(rows)
    assert 'data-key="deflection_ratio" data-value="894.8173657731406"' in html


def test_resonance_readout_is_the_run_warning(qd300):
    from cranedyn.analysis.frequencies import resonance_cable_length, resonance_warning

    # a cable at the loaded-fundamental resonance of the move (inside the band)
    near = qd300.replace({"payload.cable_length": 0.1})
    warning = resonance_warning(near)
    assert warning is not None
    texts = _texts(readouts(_summary(), near, 0.1))
    assert texts["resonance"] == f"warning: {warning}"
    assert resonance_cable_length(2.0, 9.8) > 0
    mass = qd300.replace({"simulation.model": "mass"})
    assert _texts(readouts(_summary(), mass, 0.1))["resonance"] == (
        "none: the 'mass' model has no swing"
    )


# -- the page's logic, on the server side -------------------------------------------------
class _Doc:
    """A Bokeh Document that runs next-tick callbacks at once (there is no event loop)."""

    def __init__(self):
        from bokeh.document import Document

        self.document = Document()
        self.lock = threading.Lock()

    def __getattr__(self, name):
        return getattr(self.document, name)

    def add_next_tick_callback(self, callback):
        with self.lock:
            callback()


def _wait(explorer, runs: int) -> None:
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if explorer.runs >= runs and explorer.runner.idle:
            return
        time.sleep(0.02)
    raise AssertionError(f"no run {runs} within 60 s")


def test_explorer_shows_the_run_and_keeps_it_on_bad_input(short_qd300):
    from cranedyn.explore.app import Explorer

    explorer = Explorer(_Doc(), short_qd300, "short.toml")
    _wait(explorer, 1)
    explorer.widgets["cable_length"].value = 12.5
    explorer.request()
    _wait(explorer, 2)
    built = build_scenario(short_qd300.to_dict(), {"cable_length": 12.5})
    summary = cranedyn.simulate(built).summary()
    shown = explorer.readouts.text
    assert f'data-value="{summary["max_midspan_deflection_m"]!r}"' in shown
    command = explorer.command.text
    first, _, rest = command.partition("\n")
    assert first == "cranedyn run /dev/stdin --json <<'TOML'" and rest.endswith("\nTOML\n")
    toml_text = rest.removesuffix("TOML\n")
    assert cranedyn.load_scenario(tomllib.loads(toml_text)).to_dict() == built.to_dict()
    # an impossible move: the error, one line; the readouts and the export stay
    explorer.widgets["distance"].value = 0.5
    explorer.request()
    deadline = time.monotonic() + 30
    while not explorer.error.text and time.monotonic() < deadline:
        time.sleep(0.02)
    assert explorer.error.text.startswith("error: motion.distance = 0.5 is too short")
    assert explorer.error.text.endswith("(showing the last good result)")
    assert explorer.readouts.text == shown
    assert explorer.runs == 2
    explorer.runner.close()


def test_time_slider_draws_the_shape_at_that_time(short_qd300):
    import numpy as np

    from cranedyn.explore.app import Explorer

    explorer = Explorer(_Doc(), short_qd300, "short.toml")
    _wait(explorer, 1)
    result = explorer.shown["result"]
    k = len(result.time) // 3
    explorer.time_slider.value = float(result.time[k])
    x = np.asarray(explorer.shape.data["x"])
    y = np.asarray(explorer.shape.data["y"])
    scale = explorer.shown["scale"]
    # the drawn midspan point is the run's midspan deflection at that time, times the factor
    mid = int(np.argmin(abs(x - short_qd300.girder.length / 2)))
    assert x[mid] == short_qd300.girder.length / 2
    assert -y[mid] / scale == pytest.approx(result.midspan_deflection[k], rel=1e-12)
    assert f"deflection drawn ×{scale:g}" in explorer.shape_label.text
    explorer.runner.close()


# -- the commands' input errors -----------------------------------------------------------
def test_explore_refuses_a_bad_port_and_a_bad_scenario(capsys, tmp_path):
    code, out, err = cli(capsys, "explore", "--port", "70000", "--no-browser")
    assert_one_line_error(code, err, "--port = 70000", "0..65535")
    code, out, err = cli(capsys, "explore", tmp_path / "missing.toml", "--no-browser")
    assert_one_line_error(code, err, "missing.toml", "not found")


def test_explore_refuses_a_port_in_use(capsys):
    import socket

    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        code, out, err = cli(capsys, "explore", "--port", port, "--no-browser")
    assert_one_line_error(code, err, f"--port {port}", "cannot listen on 127.0.0.1")


def test_sweep_explore_refuses_bad_paths(capsys, tmp_path):
    code, out, err = cli(capsys, "sweep-explore", tmp_path / "none.zarr", "-o", tmp_path / "x.html")
    assert_one_line_error(code, err, "not found or not a cranedyn sweep store")
    code, out, err = cli(capsys, "sweep-explore", tmp_path, "-o", tmp_path / "x.png")
    assert_one_line_error(code, err, "--out", ".html")
    assert not (tmp_path / "x.html").exists()


def test_a_long_run_shows_progress_and_a_change_supersedes_it(short_qd300, monkeypatch):
    from cranedyn.explore import app
    from cranedyn.explore.app import Explorer

    # Progress from the first chunk on, and about 4.6 million steps (a second or more on a quiet
    # machine, where a million steps take less than the half second before the first report):
    # the run is still going when the change arrives, however fast or loaded the machine is.
    monkeypatch.setattr(app, "PROGRESS_EVERY", 0.0)
    long = short_qd300.replace({"simulation.dt": 2e-6, "simulation.output_every": 5000})
    explorer = Explorer(_Doc(), long, "long.toml")
    reported: list[float] = []
    show = explorer._show_progress
    explorer._show_progress = lambda fraction: (reported.append(fraction), show(fraction))
    deadline = time.monotonic() + 60
    while not reported and time.monotonic() < deadline:
        time.sleep(0.01)
    assert reported and 0 < reported[0] < 1
    assert explorer.status.text.startswith("running… ")
    assert explorer.runs == 0  # still running the first request
    explorer.widgets["cable_length"].value = 7.5
    explorer.widgets["accel_time"].value = 0.5  # a short move: 170,000 steps, not 920,000
    explorer.widgets["distance"].value = 0.5
    explorer.request()
    _wait(explorer, 1)
    # the first run was stopped, not finished: the one shown is the newer request's
    assert explorer.runner.superseded == 1 and explorer.runs == 1
    assert explorer.shown["result"].scenario.payload.cable_length == 7.5
    explorer.runner.close()


# -- the sweep page's data ----------------------------------------------------------------
def _store_like():
    """A Dataset shaped like an opened sweep store: 2 x 2 cases, one failed."""
    import numpy as np
    import xarray as xr

    mass = np.array([1e5, 1e5, 3e5, 3e5])
    profile = np.array(["sine", "constant", "sine", "constant"], dtype=object)
    deflection = np.array([0.01, 0.02, np.nan, 0.04])
    ds = xr.Dataset(
        {
            "status": ("case", np.array(["done", "done", "failed", "done"], dtype=object)),
            "error": ("case", np.array(["", "", "diverged", ""], dtype=object)),
            "max_midspan_deflection_m": ("case", deflection, {"units": "m"}),
            "self_weight_midspan_deflection_m": ("case", np.full(4, np.nan)),
        },
        coords={
            "case": np.arange(4),
            "payload.mass": ("case", mass, {"units": "kg"}),
            "motion.profile": ("case", profile, {"units": "-"}),
        },
        attrs={
            "title": "a <small> sweep",
            "axes": ["payload.mass", "motion.profile"],
            "metrics": ["max_midspan_deflection_m", "self_weight_midspan_deflection_m"],
        },
    )
    return ds


def test_sweep_page_data_lists_axes_in_order_and_failed_cases_as_gaps():
    from cranedyn.explore.sweep_page import page_data

    data = page_data(_store_like())
    mass, profile = data["axes"]
    assert (mass["label"], mass["values"], mass["numeric"]) == (
        "payload.mass (kg)",
        ["100000", "300000"],
        True,
    )
    # text values keep the sweep's order; a "-" unit is not shown
    assert (profile["label"], profile["values"], profile["numeric"]) == (
        "motion.profile",
        ["sine", "constant"],
        False,
    )
    columns = data["columns"]
    assert columns["payload.mass#value"] == [1e5, 1e5, 3e5, 3e5]
    assert columns["max_midspan_deflection_m"] == [0.01, 0.02, None, 0.04]
    assert columns["status"][2] == "failed"
    # a metric no case has a number for is not offered
    assert [m["name"] for m in data["metrics"]] == ["max_midspan_deflection_m"]


def test_sweep_page_is_one_self_contained_file():
    import re

    from cranedyn.explore.sweep_page import sweep_page

    text = sweep_page(_store_like(), source="study.zarr")
    # BokehJS inline: no script or style sheet is fetched from anywhere
    assert not re.search(r"<script[^>]+src=", text)
    assert not re.search(r"<link[^>]+href=", text)
    assert "a &lt;small&gt; sweep" in text  # the title is escaped
    assert len(text) > 500_000  # BokehJS itself is in the file


def test_profiles_take_only_their_keys(base):
    scurve = build_scenario(base, {"profile": "scurve", "max_accel": 0.1, "max_jerk": 0.2})
    assert (scurve.motion.max_accel, scurve.motion.max_jerk) == (0.1, 0.2)
    assert scurve.motion.accel_time is None  # an S-curve takes limits, not a time
    # from an S-curve scenario back to constant: the limits go, the time slider's value comes
    controls = controls_for(scurve)
    accel_time = next(c.value for c in controls if c.name == "accel_time")
    constant = build_scenario(scurve.to_dict(), {"profile": "constant"}, controls)
    assert (constant.motion.max_accel, constant.motion.max_jerk) == (None, None)
    assert constant.motion.accel_time == accel_time
    assert build_scenario(base, {"shaper": "ei"}).motion.shaper == "ei"


def test_a_sequence_of_moves_is_kept_until_a_single_profile_is_picked(base):
    data = dict(base)
    motion = {
        k: v
        for k, v in base["motion"].items()
        if k not in ("profile", "max_speed", "accel_time", "distance")
    }
    moves = [
        {"distance": 10.0, "max_speed": 0.4, "accel_time": 3.0},
        {"distance": -5.0, "max_speed": 0.3, "accel_time": 2.0, "dwell": 2.0},
    ]
    data["motion"] = motion | {"moves": moves}
    sequence = cranedyn.load_scenario(data)
    controls = controls_for(sequence)
    assert controls[0].value == "moves"
    kept = build_scenario(sequence.to_dict(), {"cable_length": 8.0}, controls)
    assert kept.payload.cable_length == 8.0
    assert [m.distance for m in kept.motion.moves] == [10.0, -5.0]
    single = build_scenario(sequence.to_dict(), {"profile": "sine"}, controls)
    assert single.motion.moves is None and single.motion.profile == "sine"


# -- leftover state: every profile and setting from any starting scenario -----------------
def _table_scenario(qd300, spline: str = "natural") -> cranedyn.Scenario:
    """The QD crane on an inline time table from 2 m to 29 m (a smooth start and stop)."""
    data = qd300.to_dict()
    data["motion"] = {
        "profile": "table",
        "times": [0.0, 10.0, 35.0, 60.0, 70.0],
        "positions": [2.0, 4.0, 15.5, 27.0, 29.0],
        "spline": spline,
    }
    data["simulation"].pop("duration", None)
    return cranedyn.load_scenario(data)


@pytest.mark.parametrize("profile", ["constant", "ramp", "sine", "scurve", "uniform"])
def test_a_table_is_left_out_of_every_other_profile_and_comes_back(qd300, profile):
    table = _table_scenario(qd300)
    controls = controls_for(table)
    assert [v for v, _ in controls[0].options][-1] == "table"
    built = build_scenario(table.to_dict(), {"profile": profile}, controls)
    m = built.motion
    assert (m.profile, m.file, m.times, m.positions) == (profile, None, None, None)
    assert m.spline == "clamped"  # the default: a natural spline is only allowed for a table
    # the move starts where the table started and by default travels as far (2 m -> 29 m)
    assert m.start == 2.0
    if profile != "uniform":
        assert m.start + m.distance == 29.0
    back = build_scenario(table.to_dict(), {"profile": "table"}, controls)
    untouched = build_scenario(table.to_dict(), {}, controls)
    assert back.to_dict() == untouched.to_dict()
    assert (back.motion.times, back.motion.spline) == (table.motion.times, "natural")


def test_a_table_file_is_left_out_of_a_profile():
    from cranedyn.paper.studies import example_path

    table = cranedyn.load_scenario(example_path("table_move.toml"))
    built = build_scenario(table.to_dict(), {"profile": "sine"})
    assert (built.motion.profile, built.motion.file) == ("sine", None)
    # table_move.csv runs from 2 m to 29 m (the example's header says so)
    assert (built.motion.start, built.motion.start + built.motion.distance) == (2.0, 29.0)
    assert build_scenario(table.to_dict(), {}).motion.file == table.motion.file


def test_a_typed_shaper_length_replaces_the_scenarios_cable_range(qd300):
    ranged = qd300.replace({"motion.shaper": "zv", "motion.shaper_cable_range": [8.0, 12.0]})
    controls = controls_for(ranged)
    box = next(c for c in controls if c.name == "shaper_length")
    assert box.value is None and "8-12 m" in box.empty
    kept = build_scenario(ranged.to_dict(), {}, controls)
    assert kept.motion.shaper_cable_range == (8.0, 12.0)
    typed = build_scenario(ranged.to_dict(), {"shaper_length": 9.0}, controls)
    assert typed.motion.shaper_cable_range is None
    # omega = sqrt(g / l), g = 9.8 in this example
    assert typed.motion.shaper_frequency == pytest.approx(math.sqrt(9.8 / 9.0), rel=1e-15)


def test_a_standing_trolley_runs_for_the_time_after_the_stop():
    from cranedyn.paper.studies import example_path

    grab = cranedyn.load_scenario(example_path("grab_release.toml"))  # profile none, 4 s
    controls = controls_for(grab)
    assert controls[0].value == "none" and "none" in dict(controls[0].options)
    assert build_scenario(grab.to_dict(), {}, controls).simulation.duration == 4.0
    assert build_scenario(grab.to_dict(), {"after_stop": 2.5}, controls).simulation.duration == 2.5
    with pytest.raises(ScenarioError, match=r"^time simulated after the stop = 0.0 .*> 0"):
        build_scenario(grab.to_dict(), {"after_stop": 0.0}, controls)
    # to a move and back
    moving = build_scenario(grab.to_dict(), {"profile": "constant"}, controls)
    assert (moving.motion.start, moving.motion.profile) == (11.0, "constant")
    still = build_scenario(moving.to_dict(), {"profile": "none"}, controls)
    assert (still.motion.max_speed, still.motion.distance) == (None, None)


def test_the_move_ends_when_the_hoist_stops():
    from cranedyn.paper.studies import example_path

    lift = cranedyn.load_scenario(example_path("lift_off.toml"))  # the trolley stands still
    # the hoist's constant-acceleration profile: 2 t_a + (d - v t_a) / v
    v, t_a, d = 0.1333, 0.5, 0.5
    end = 2 * t_a + (d - v * t_a) / v
    built = build_scenario(lift.to_dict(), {"after_stop": 5.0})
    assert built.simulation.duration == pytest.approx(end + 5.0, rel=1e-12)


def test_a_fine_step_keeps_fewer_rows_rather_than_being_refused(qd300):
    # 70 s in steps of 10 us: 7e6 rows would need about 3 GB, over the 2 GB budget
    fine = qd300.replace({"simulation.dt": 1e-5, "simulation.output_every": 4})
    built = build_scenario(fine.to_dict(), {})
    assert built.simulation.output_every == math.ceil(69.795 / 1e-5 / MAX_ROWS)


def _settings(controls):
    """Each option of every drop-down and both ends of every slider, one at a time."""
    for control in controls:
        if hasattr(control, "options"):
            yield from ({control.name: value} for value, _ in control.options)
        elif control.optional:
            yield from ({control.name: value} for value in (None, 1.0, 1000.0))
        else:
            yield from ({control.name: value} for value in (control.start, control.end))


@pytest.mark.parametrize(
    "example",
    ["qd300t31m", "table_move", "moving_mass_70kg", "grab_release", "lift_off", "spatial_hoist"],
)
def test_every_setting_builds_or_says_why_in_one_line(example):
    from cranedyn.paper.studies import example_path

    scenario = cranedyn.load_scenario(example_path(f"{example}.toml"))
    controls = controls_for(scenario)
    base = scenario.to_dict()
    build_scenario(base, {}, controls)  # the page opens on a run of the scenario itself
    profiles = [value for value, _ in controls[0].options]
    for profile in profiles:  # every profile from the scenario, with no shaper
        build_scenario(base, {"profile": profile, "shaper": "none"}, controls)
    for values in _settings(controls):
        try:
            build_scenario(base, values, controls)
        except ScenarioError as exc:
            assert "\n" not in str(exc), values


# -- the rows the plots are sent ------------------------------------------------------------
def test_the_kept_rows_have_every_bins_extremes():
    import numpy as np

    from cranedyn.explore.decimate import BIN_PIXELS, envelope_rows

    rng = np.random.default_rng(7)
    t = np.sort(rng.uniform(0.0, 70.0, 1996))
    t[0], t[-1] = 0.0, 70.0
    # a fast vibration (k-th-row sampling would alias it), a slow swing, and noise
    columns = [np.sin(2 * np.pi * 4.3 * t), 0.1 * np.sin(t), rng.normal(size=t.size)]
    pixels = 460
    rows = envelope_rows(t, columns, pixels)
    assert rows[0] == 0 and rows[-1] == t.size - 1 and np.all(np.diff(rows) > 0)
    bins = pixels // BIN_PIXELS
    assert len(rows) <= 2 * len(columns) * bins + 2 < t.size
    # each bin of BIN_PIXELS pixels along t, drawn from the kept rows, spans what all rows do
    edges = np.linspace(0.0, 70.0, bins + 1)
    kept = np.zeros(t.size, bool)
    kept[rows] = True
    for low, high in zip(edges[:-1], edges[1:], strict=True):
        inside = (t >= low) & ((t < high) | (high == 70.0))
        for values in columns:
            assert values[inside & kept].max() == values[inside].max()
            assert values[inside & kept].min() == values[inside].min()


def test_short_histories_are_sent_whole():
    import numpy as np

    from cranedyn.explore.decimate import envelope_rows

    t = np.linspace(0.0, 1.0, 300)
    assert np.array_equal(envelope_rows(t, [t**2], 460), np.arange(300))


# -- one message per update ---------------------------------------------------------------
class _Socket:
    def __init__(self):
        self.sent = []

    async def send_message(self, message):
        self.sent.append(message)


class _Connection:
    """A server connection as the session sees it: one PATCH-DOC per event, by default."""

    def __init__(self):
        from bokeh.protocol import Protocol

        self.protocol = Protocol()
        self._socket = _Socket()

    def send_patch_document(self, event):
        return self._socket.send_message(self.protocol.create("PATCH-DOC", [event]))


def _served_document(connection):
    """A Bokeh document wired to a stand-in of the server session (its pending writes)."""
    from types import SimpleNamespace

    from bokeh.document import Document

    doc = Document()
    session = SimpleNamespace(_pending_writes=[], _subscribed_connections={connection})
    context = SimpleNamespace(_session=session)
    doc._session_context = lambda: context
    doc.callbacks.on_change(
        lambda event: session._pending_writes.append(connection.send_patch_document(event))
    )
    return doc, session


def test_an_update_reaches_the_page_as_one_message():
    import asyncio

    from bokeh.models import ColumnDataSource, Div, Slider

    from cranedyn.explore.batch import one_message

    async def update(batched: bool):
        connection = _Connection()
        doc, session = _served_document(connection)
        source, text = ColumnDataSource({"x": [0.0]}), Div(text="")
        slider = Slider(start=0.0, end=1.0, value=0.0)
        for model in (source, text, slider):
            doc.add_root(model)
        # a model callback's own changes join the batch
        slider.on_change("value", lambda attr, old, new: setattr(text, "styles", {"x": "1"}))
        for write in session._pending_writes:  # the roots' own messages
            await write
        session._pending_writes.clear()
        connection._socket.sent.clear()
        if batched:
            with one_message(doc):
                source.data = {"x": [1.0, 2.0]}
                text.text = "run 1"
                slider.value = 0.5
        else:
            doc.hold("combine")
            source.data = {"x": [1.0, 2.0]}
            text.text = "run 1"
            slider.value = 0.5
            doc.unhold()
        for write in session._pending_writes:
            await write
        return connection._socket.sent

    (message,) = asyncio.run(update(True))
    kinds = [(e["kind"], e.get("attr")) for e in message.content["events"]]
    assert sorted(kinds) == sorted(
        [("ColumnDataChanged", "data"), ("ModelChanged", "text"), ("ModelChanged", "value"),
         ("ModelChanged", "styles")]
    )  # fmt: skip
    assert len(asyncio.run(update(False))) == 4  # what Bokeh alone sends


def test_outside_a_server_session_the_changes_are_applied_as_usual():
    from bokeh.document import Document
    from bokeh.models import Div

    from cranedyn.explore.batch import one_message

    doc, text = Document(), Div(text="")
    doc.add_root(text)
    seen = []
    doc.on_change(seen.append)
    with one_message(doc):
        text.text = "run 1"
        assert seen == []  # held
    assert len(seen) == 1 and text.text == "run 1"
