"""Sweep files: parsing, ranges, grid/zip, up-front validation of every case (no cluster)."""

from __future__ import annotations

import math
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cranedyn import CranedynError, ScenarioError
from cranedyn.sweep.run import run_sweep
from cranedyn.sweep.spec import load_sweep
from cranedyn.sweep.store import metric_unit

EXAMPLES = Path(__file__).resolve().parents[1] / "src" / "cranedyn" / "examples"
BASE = str(EXAMPLES / "qd300t31m.toml")


def _sweep(axes, **extra):
    return load_sweep({"base": BASE, "axes": axes, **extra})


def test_grid_orders_cases_with_the_last_axis_fastest():
    sweep = _sweep({"payload.mass": [1e5, 2e5], "payload.cable_length": [6.0, 8.0, 10.0]})
    assert len(sweep) == 6
    assert [c.changes for c in sweep.cases[:4]] == [
        {"payload.mass": 1e5, "payload.cable_length": 6.0},
        {"payload.mass": 1e5, "payload.cable_length": 8.0},
        {"payload.mass": 1e5, "payload.cable_length": 10.0},
        {"payload.mass": 2e5, "payload.cable_length": 6.0},
    ]
    case = sweep.cases[5]
    assert case.scenario.payload.mass == 2e5 and case.scenario.payload.cable_length == 10.0
    # Everything not swept comes from the base scenario.
    assert case.scenario.girder == sweep.base.girder


def test_zip_pairs_element_wise():
    sweep = _sweep(
        {"payload.mass": [1e5, 2e5, 3e5], "payload.cable_length": [6.0, 8.0, 10.0]},
        combine="zip",
    )
    assert [(c.scenario.payload.mass, c.scenario.payload.cable_length) for c in sweep.cases] == [
        (1e5, 6.0),
        (2e5, 8.0),
        (3e5, 10.0),
    ]


def test_zip_length_mismatch_is_one_clear_line():
    with pytest.raises(ScenarioError) as err:
        _sweep({"payload.mass": [1e5, 2e5, 3e5], "payload.cable_length": [6.0, 8.0]}, combine="zip")
    message = str(err.value)
    assert "\n" not in message
    assert "equal lengths" in message
    assert "payload.mass: 3 values" in message and "payload.cable_length: 2 values" in message


def test_ranges_linear_log_and_whole_numbers():
    sweep = _sweep(
        {
            "payload.cable_length": {"start": 6, "stop": 22, "num": 5},
            "girder.damping_ratio": {"start": 1e-3, "stop": 1e-1, "num": 3, "scale": "log"},
            "simulation.modes": {"start": 2, "stop": 6, "num": 3},
        }
    )
    length, damping, modes = sweep.axes
    np.testing.assert_allclose(length.values, [6.0, 10.0, 14.0, 18.0, 22.0], rtol=1e-15)
    assert all(isinstance(v, float) for v in length.values)
    np.testing.assert_allclose(damping.values, [1e-3, 1e-2, 1e-1], rtol=1e-12)
    assert damping.scale == "log"
    assert modes.values == (2, 4, 6) and all(isinstance(v, int) for v in modes.values)
    with pytest.raises(ScenarioError, match="whole numbers"):
        _sweep({"simulation.modes": {"start": 2, "stop": 5, "num": 3}})
    with pytest.raises(ScenarioError, match="log range needs start > 0"):
        _sweep({"payload.mass": {"start": 0, "stop": 1e5, "num": 3, "scale": "log"}})
    with pytest.raises(ScenarioError, match="did you mean 'stop'"):
        _sweep({"payload.mass": {"start": 1, "stpo": 1e5, "num": 3}})


@pytest.mark.parametrize(
    ("key", "guess"),
    [
        ("payload.mas", "payload.mass"),
        ("payload.cable_lenght", "payload.cable_length"),
        ("motoin.max_speed", "motion.max_speed"),
        ("simulation.modse", "simulation.modes"),
    ],
)
def test_bad_axis_name_gets_did_you_mean(key, guess):
    with pytest.raises(ScenarioError) as err:
        _sweep({key: [1.0, 2.0]})
    assert f"did you mean '{guess}'" in str(err.value)
    assert f"'{key}'" in str(err.value)


def test_axis_on_a_section_is_refused():
    with pytest.raises(ScenarioError, match="is a section, not a value"):
        _sweep({"payload": [1.0]})


def test_unquoted_dotted_keys_nest_in_toml_and_still_work(tmp_path):
    (tmp_path / "s.toml").write_text(
        f'base = "{Path(BASE).as_posix()}"\n[axes]\npayload.mass = [1e5, 2e5]\n'
        'motion.profile = ["constant", "sine"]\n'
    )
    sweep = load_sweep(tmp_path / "s.toml")
    assert sweep.axis_keys == ["payload.mass", "motion.profile"]
    assert sweep.cases[1].scenario.motion.profile == "sine"


def test_one_bad_case_stops_the_sweep_naming_the_case_and_field():
    with pytest.raises(ScenarioError) as err:
        _sweep({"payload.mass": [1e5, -5.0, 2e5]})
    message = str(err.value)
    assert message.startswith("sweep case 1 (payload.mass = -5.0): ")
    assert "payload.mass = -5.0 is not allowed" in message and "(unit: kg)" in message


def test_inconsistent_case_is_caught_before_running():
    # accel_time 100 s at 0.4167 m/s needs 41.7 m of travel: more than the 27 m distance.
    with pytest.raises(ScenarioError, match=r"sweep case 1 \(motion.accel_time = 100.0\).*short"):
        _sweep({"motion.accel_time": [5.0, 100.0]})


def test_unknown_sweep_key_and_combine():
    with pytest.raises(ScenarioError, match="did you mean 'axes'"):
        load_sweep({"base": BASE, "axis": {"payload.mass": [1.0]}})
    with pytest.raises(ScenarioError, match="did you mean 'grid'"):
        _sweep({"payload.mass": [1.0]}, combine="gird")
    with pytest.raises(ScenarioError, match="both an axis and an override"):
        _sweep({"payload.mass": [1.0]}, overrides={"payload.mass": 2.0})


def test_base_path_is_relative_to_the_sweep_file(tmp_path):
    folder = tmp_path / "studies" / "deep"
    folder.mkdir(parents=True)
    (tmp_path / "studies" / "crane.toml").write_text(Path(BASE).read_text())
    (folder / "s.toml").write_text(
        'base = "../crane.toml"\n[overrides]\n"simulation.modes" = 4\n'
        '[axes]\n"payload.mass" = [1e5]\n'
    )
    sweep = load_sweep(folder / "s.toml")
    assert sweep.base.simulation.modes == 4
    assert sweep.cases[0].scenario.girder.length == 31.0


def test_fingerprint_follows_the_study_not_the_text(tmp_path):
    axes = {"payload.mass": [1e5, 2e5]}
    a = _sweep(axes)
    b = load_sweep({"base": BASE, "axes": axes, "title": "another title"})
    c = _sweep({"payload.mass": [1e5, 3e5]})
    assert a.fingerprint(False) == b.fingerprint(False)
    assert a.fingerprint(False) != c.fingerprint(False)
    assert a.fingerprint(False) != a.fingerprint(True)


def test_shipped_example_sweeps_validate():
    files = sorted((EXAMPLES / "sweeps").glob("*.toml"))
    assert len(files) >= 3
    keys = {tuple(load_sweep(f).axis_keys) for f in files}
    assert ("payload.mass", "payload.cable_length") in keys
    assert ("motion.max_speed", "motion.profile") in keys
    assert ("motion.accel_time", "payload.cable_length") in keys


def test_workers_only_for_the_local_cluster(tmp_path):
    sweep = _sweep({"payload.mass": [1e5]})
    with pytest.raises(Exception, match="--workers sizes the local cluster only"):
        run_sweep(sweep, tmp_path / "s.zarr", scheduler="tcp://127.0.0.1:1", workers=2)


def test_unreachable_scheduler_is_one_clear_error_and_leaves_no_store(tmp_path):
    import socket

    import dask
    import distributed  # noqa: F401 - its defaults must be in dask's config before the override

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    sweep = _sweep({"payload.mass": [1e5]})
    with (
        dask.config.set({"distributed.comm.timeouts.connect": "1s"}),
        pytest.raises(CranedynError, match="cannot reach a dask scheduler") as err,
    ):
        run_sweep(sweep, tmp_path / "s.zarr", scheduler=f"tcp://127.0.0.1:{port}")
    assert "\n" not in str(err.value)
    assert not (tmp_path / "s.zarr").exists()


def test_metric_units_from_suffixes():
    assert metric_unit("max_midspan_deflection_m") == "m"
    assert metric_unit("max_abs_trolley_acceleration_m_s2") == "m/s^2"
    assert metric_unit("max_midspan_moment_Nm") == "N m"
    assert metric_unit("max_wheel_load_N") == "N"
    assert metric_unit("dynamic_amplification_factor") is None


def test_cli_bad_axis_is_one_line_exit_2(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(f'base = "{Path(BASE).as_posix()}"\n[axes]\n"payload.mas" = [1e5, 2e5]\n')
    proc = subprocess.run(
        [sys.executable, "-m", "cranedyn.cli", "sweep", str(path), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "did you mean 'payload.mass'" in lines[0]
    assert not (tmp_path / "o").exists()


def test_progress_bar_shows_done_failed_rate_and_eta_on_a_terminal_only():
    import io

    from rich.console import Console

    from cranedyn.sweep.run import SweepProgress

    screen = io.StringIO()
    terminal = Console(file=screen, force_terminal=True, width=120)
    with SweepProgress(10, done=2, failed=0, console=terminal) as bar:
        bar.advance(3, 1)
        bar.progress.refresh()
    text = screen.getvalue()
    assert "6/10" in text and "done 5, failed 1" in text and "ETA" in text
    piped = io.StringIO()
    with SweepProgress(10, 0, 0, console=Console(file=piped, force_terminal=False)) as bar:
        bar.advance(1, 0)
    assert piped.getvalue() == ""


def test_tasks_hold_the_validated_scenarios_longest_first():
    """A task is one store chunk of cases, sent as the sweep's own Scenario objects (not
    validated again on the worker), the chunks with the most steps first."""
    from cranedyn.sweep.run import task_batches

    sweep = _sweep(
        {"motion.max_speed": [0.3, 0.25, 0.4167, 0.35, 0.2], "simulation.dt": [0.01, 0.02]},
        overrides={"simulation.modes": 2},
    )
    todo = np.arange(len(sweep))
    batches = task_batches(sweep, todo, chunk=3)
    assert sorted(i for b in batches for i, _ in b) == list(range(len(sweep)))
    for batch in batches:
        assert len({i // 3 for i, _ in batch}) == 1  # within one store chunk
        for i, scenario in batch:
            assert scenario is sweep.cases[i].scenario
    steps = [sum(_move_time(s) / s.simulation.dt for _, s in b) for b in batches]
    assert steps == sorted(steps, reverse=True)
    # only pending cases travel
    assert [i for b in task_batches(sweep, np.array([1, 7]), chunk=3) for i, _ in b] in (
        [1, 7],
        [7, 1],
    )


def _move_time(scenario) -> float:
    """t_a + D / v_max (s): the duration of a symmetric move, written out here."""
    m = scenario.motion
    return m.accel_time + abs(m.distance) / m.max_speed


def test_a_batch_takes_scenarios_and_dictionaries_alike():
    from cranedyn.sweep.run import PackedCases, run_batch

    sweep = _sweep(
        {"payload.mass": [1e5, 2e5]},
        overrides={"simulation.dt": 0.02, "simulation.modes": 2, "motion.distance": 3.0},
    )
    as_objects = run_batch([(c.index, c.scenario) for c in sweep.cases])
    as_dicts = run_batch([(c.index, c.scenario.to_dict()) for c in sweep.cases])
    assert [o["metrics"] for o in as_objects] == [o["metrics"] for o in as_dicts]
    assert [o["status"] for o in as_objects] == ["done", "done"]
    # as a task ships them: pickled once into one object
    packed = run_batch(PackedCases([(c.index, c.scenario) for c in sweep.cases]))
    assert [o["metrics"] for o in packed] == [o["metrics"] for o in as_objects]
    assert [o["kinds"] for o in packed] == [o["kinds"] for o in as_objects]


def test_packed_cases_come_back_as_given():
    from cranedyn.sweep.run import PackedCases

    sweep = _sweep({"payload.mass": [1e5, 2e5, 3e5]})
    cases = [(c.index, c.scenario) for c in sweep.cases] + [(9, {"title": "a dictionary"})]
    packed = PackedCases(cases)
    assert len(packed) == 4
    back = pickle.loads(pickle.dumps(packed)).unpack()
    assert back == cases
    for (_, scenario), (_, given) in zip(back, cases, strict=True):
        fields = getattr(given, "model_fields_set", None)
        assert getattr(scenario, "model_fields_set", None) == fields


def test_metrics_and_kinds_in_one_pass_as_apart():
    from cranedyn.sweep.run import metrics_and_kinds

    summary = {
        "f": 1.5, "i": 3, "b": True, "nb": np.bool_(False), "ni": np.int64(4),
        "nf": np.float64(2.5), "none": None, "s": "text", "l": ["code"],
    }  # fmt: skip
    metrics, kinds = metrics_and_kinds(summary)
    # as numeric_metrics and metric_kinds have always had them (numpy's bool_ is a kind only)
    assert list(metrics) == ["f", "i", "b", "ni", "nf", "none"]
    assert all(type(v) is float for v in metrics.values()) and math.isnan(metrics["none"])
    assert kinds == {"i": "int", "b": "bool", "nb": "bool", "ni": "int"}
