"""Error paths of ``cranedyn run``: one line on stderr, exit code 2, never a traceback.

Also: a failed run says when and why (SimulationError), and result files are never left
half-written.
"""

from __future__ import annotations

import copy
import json
import math
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scenario_keys import BASE, LEAVES, SCHEMA_LEAVES

import cranedyn
from cranedyn.cli import main

#: a short, coarse version of the representative move (about a hundred steps)
SHORT = {"simulation": {"dt": 0.02, "modes": 2, "duration": 2.0}}


def scenario_dict(**sections) -> dict:
    data = copy.deepcopy(BASE)
    for name, values in {**SHORT, **sections}.items():
        data.setdefault(name, {}).update(values)
    return data


def cli(capsys, *args) -> tuple[int, str, str]:
    """Run ``cranedyn ARGS`` in this process; return (exit code, stdout, stderr)."""
    capsys.readouterr()
    try:
        main([str(a) for a in args])
        code = 0
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 1
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line_error(code: int, err: str, *parts: str) -> None:
    assert code == 2, err
    assert "Traceback" not in err
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("error: ")
    for part in parts:
        assert part in lines[0], f"{part!r} missing from: {lines[0]}"


def write(tmp_path: Path, data: dict, name: str = "s.toml") -> Path:
    path = tmp_path / name
    path.write_text(tomli_w.dumps(data))
    return path


CASES = [
    ({"trolley": {"mass": -1.0}}, ["trolley.mass = -1.0", "> 0", "unit: kg"]),
    ({"girder": {"length": 0.0}}, ["girder.length = 0.0", "> 0", "unit: m"]),
    ({"simulation": {"dt": -0.01}}, ["simulation.dt = -0.01", "> 0", "unit: s"]),
    ({"simulation": {"modes": 0}}, ["simulation.modes = 0", ">= 1", "dimensionless"]),
    ({"simulation": {"model": "pendulm"}}, ["simulation.model", "did you mean 'pendulum'?"]),
    ({"motion": {"profile": "sin"}}, ["motion.profile = 'sin'", "did you mean 'sine'?"]),
    ({"girder": {"lenght": 31.0}}, ["unknown key 'girder.lenght'", "'girder.length'"]),
    ({"girdr": {"length": 31.0}}, ["unknown key 'girdr'", "did you mean 'girder'?"]),
    ({"payload": {"mass": "heavy"}}, ["payload.mass = 'heavy'", "number", "unit: kg"]),
    ({"payload": {"mass": {"value": 3.0}}}, ["payload.mass", "number", "unit: kg"]),
    ({"payload": {"mass": math.nan}}, ["payload.mass = nan", "finite", "unit: kg"]),
    ({"simulation": {"duration": math.inf}}, ["simulation.duration = inf", "unit: s"]),
    ({"motion": {"distance": 30.0}}, ["motion.distance = 30.0", "run off the span"]),
    ({"motion": {"distance": 1.0}}, ["motion.distance = 1.0", "too short", "2.0835"]),
    (
        {"motion": {"profile": "table", "times": [0.0, 2.0, 1.0], "positions": [2.0, 3.0, 4.0]}},
        ["motion.start", "not used"],
    ),
]


@pytest.mark.parametrize(("sections", "parts"), CASES, ids=lambda v: repr(v)[:30])
def test_bad_scenario_file(capsys, tmp_path, sections, parts):
    code, out, err = cli(capsys, "run", write(tmp_path, scenario_dict(**sections)))
    assert_one_line_error(code, err, *parts)
    assert out == ""


def table_scenario(tmp_path, csv_text: str | None, **motion) -> Path:
    data = scenario_dict()
    data["motion"] = {"profile": "table", **motion}
    if csv_text is not None:
        (tmp_path / "move.csv").write_text(csv_text)
        data["motion"]["file"] = "move.csv"
    return write(tmp_path, data)


@pytest.mark.parametrize(
    ("csv_text", "parts"),
    [
        ("time,position\n0,2\n5,4\n4,6\n", ["move.csv", "line 4", "strictly increasing"]),
        ("when,where\n0,2\n5,4\n", ["move.csv", "header 'when,where'", "'time' (s)"]),
        ("time,position\n0,2\n5,x\n", ["move.csv", "line 3 '5,x'", "two numbers"]),
        ("", ["move.csv", "is empty"]),
        ("time,position\n0,1\n10,29\n20,30\n", ["spline through the rows", "[0, 31]"]),
    ],
    ids=["non-increasing", "header", "cell", "empty", "spline-off-span"],
)
def test_bad_table_file(capsys, tmp_path, csv_text, parts):
    code, _, err = cli(capsys, "run", table_scenario(tmp_path, csv_text))
    assert_one_line_error(code, err, "motion.file", *parts)


def test_inline_table_with_non_increasing_time(capsys, tmp_path):
    path = table_scenario(tmp_path, None, times=[0.0, 2.0, 1.0], positions=[2.0, 3.0, 4.0])
    code, _, err = cli(capsys, "run", path)
    assert_one_line_error(code, err, "motion.times/positions", "time 1.0 on row 3", "increasing")


def test_missing_table_file(capsys, tmp_path):
    data = scenario_dict()
    data["motion"] = {"profile": "table", "file": "nowhere.csv"}
    code, _, err = cli(capsys, "run", write(tmp_path, data))
    assert_one_line_error(code, err, "motion.file", str(tmp_path / "nowhere.csv"), "not found")


def test_missing_scenario_file(capsys, tmp_path):
    code, _, err = cli(capsys, "run", tmp_path / "absent.toml")
    assert_one_line_error(code, err, "absent.toml", "not found")


def test_directory_instead_of_scenario_file(capsys, tmp_path):
    code, _, err = cli(capsys, "run", tmp_path)
    assert_one_line_error(code, err, str(tmp_path), "is a directory")


def test_invalid_toml_syntax(capsys, tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("[girder]\nlength = 31.0\n[trolley\nmass = 8e4\n")
    code, _, err = cli(capsys, "run", path)
    assert_one_line_error(code, err, "broken.toml", "not valid TOML", "line 3")


# -- failed runs say when and why --------------------------------------------------------------

#: a nonlinear pendulum released at 3 rad with a single Newton iteration per 0.5 s step
NEWTON_FAILS = {
    "payload": {"initial_angle": 3.0},
    "simulation": {"dt": 0.5, "max_newton_iter": 1, "duration": 5.0, "modes": 2},
}


@pytest.mark.parametrize("integrator", ["kernel", "reference"])
def test_newton_failure_is_a_simulation_error_with_the_time(integrator):
    scenario = cranedyn.load_scenario(scenario_dict(**NEWTON_FAILS))
    with pytest.raises(cranedyn.SimulationError) as info:
        cranedyn.simulate(scenario.replace({"simulation.integrator": integrator}))
    text = str(info.value)
    assert "\n" not in text
    assert "Newton did not converge at t = 0.5 s" in text
    assert "simulation.dt" in text and "simulation.max_newton_iter" in text
    assert info.value.time == 0.5


def test_newton_failure_on_the_cli(capsys, tmp_path):
    code, out, err = cli(capsys, "run", write(tmp_path, scenario_dict(**NEWTON_FAILS)), "--json")
    assert_one_line_error(code, err, "Newton did not converge at t = ", " s")
    assert out == ""


def test_huge_time_step_fails_with_the_time():
    # dt = 1000 s on the pendulum: Newton cannot follow, and says at which time.
    huge = {"simulation": {"dt": 1000.0, "duration": 10000.0, "modes": 2}}
    with pytest.raises(cranedyn.SimulationError) as info:
        cranedyn.simulate(scenario_dict(**huge))
    assert math.isfinite(info.value.time) and 0 < info.value.time <= 10000.0
    assert f"t = {info.value.time:.6g} s" in str(info.value)


@pytest.mark.parametrize(
    "sections",
    [
        {"payload": {"mass": 1e300}},
        {"payload": {"cable_length": 1e-300}},
        {"payload": {"cable_length": 1e300}},
        {"payload": {"initial_rate": 1e200}},
        {"girder": {"density": 1e-300}},
        {"simulation": {"gravity": 1e300}},
    ],
    ids=lambda v: repr(v)[:30],
)
def test_absurd_magnitudes_fail_cleanly(capsys, tmp_path, sections):
    # Well-formed but far outside physics: the run breaks down numerically; the CLI must still
    # print one line. (Either a finite answer or a one-line error is acceptable.)
    code, out, err = cli(capsys, "run", write(tmp_path, scenario_dict(**sections)), "--json")
    if code == 0:
        summary = json.loads(out)
        assert all(math.isfinite(v) for v in summary.values() if isinstance(v, float))
    else:
        assert_one_line_error(code, err)


# -- output files ------------------------------------------------------------------------------


def test_out_path_is_a_directory(capsys, tmp_path):
    path = write(tmp_path, scenario_dict())
    code, _, err = cli(capsys, "run", path, "--out", tmp_path)
    assert_one_line_error(code, err, str(tmp_path))


def test_out_path_below_a_file(capsys, tmp_path):
    path = write(tmp_path, scenario_dict())
    code, _, err = cli(capsys, "run", path, "--out", path / "run.nc")
    assert_one_line_error(code, err, str(path))
    assert path.is_file()


@pytest.mark.parametrize("where", ["directory", "below-a-file"])
def test_atomic_write_to_an_impossible_path(tmp_path, where):
    from cranedyn.errors import OutputError
    from cranedyn.result import atomic_write

    blocker = tmp_path / "file"
    blocker.write_text("x")
    target = tmp_path if where == "directory" else blocker / "run.nc"
    with pytest.raises(OutputError) as info:
        atomic_write(target, lambda tmp: tmp.write_text("data"))
    assert "\n" not in str(info.value) and "cannot write" in str(info.value)
    assert str(target) in str(info.value)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


@pytest.fixture(scope="module")
def short_result() -> cranedyn.Result:
    return cranedyn.simulate(scenario_dict())


def failing_writer(target_suffix: str):
    """A writer that writes part of a file, then fails."""

    def write(*args, **kwargs):
        path = next(Path(a) for a in args if isinstance(a, (str, Path)))
        assert path.name.endswith(".tmp") and target_suffix in path.name
        path.write_bytes(b"half a file")
        raise OSError(28, "No space left on device")

    return write


@pytest.mark.parametrize("kind", ["netcdf", "csv"])
def test_failed_write_leaves_no_file(short_result, tmp_path, monkeypatch, kind):
    import xarray as xr

    target = tmp_path / f"run.{'nc' if kind == 'netcdf' else 'csv'}"
    if kind == "netcdf":
        monkeypatch.setattr(
            xr.Dataset, "to_netcdf", lambda self, *a, **k: failing_writer(".nc")(*a, **k)
        )
    else:
        monkeypatch.setattr(np, "savetxt", failing_writer(".csv"))
    writer = short_result.to_netcdf if kind == "netcdf" else short_result.to_csv
    with pytest.raises(OSError, match="No space left"):
        writer(target)
    assert list(tmp_path.iterdir()) == []

    # An existing file survives a failed rewrite untouched.
    target.write_bytes(b"previous results")
    with pytest.raises(OSError):
        writer(target)
    assert target.read_bytes() == b"previous results"
    assert [p.name for p in tmp_path.iterdir()] == [target.name]


def test_interrupted_write_leaves_no_file(short_result, tmp_path, monkeypatch):
    # Ctrl-C in the middle of writing: also no partial file.
    def interrupted(*args, **kwargs):
        Path(args[0]).write_bytes(b"half")
        raise KeyboardInterrupt

    monkeypatch.setattr(np, "savetxt", interrupted)
    with pytest.raises(KeyboardInterrupt):
        short_result.to_csv(tmp_path / "run.csv")
    assert list(tmp_path.iterdir()) == []


def test_failed_run_writes_no_output(capsys, tmp_path):
    path = write(tmp_path, scenario_dict(**NEWTON_FAILS))
    code, _, _ = cli(capsys, "run", path, "--out", tmp_path / "run.nc")
    assert code == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]


# -- a real process ----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "sections",
    [{"simulation": {"model": "pendulm"}}, NEWTON_FAILS],
    ids=["bad-input", "newton-fails"],
)
def test_real_process_prints_one_line_and_exits_2(tmp_path, sections):
    data = scenario_dict(**sections)
    data["simulation"]["integrator"] = "reference"  # no compiler start-up in the child
    path = write(tmp_path, data)
    proc = subprocess.run(
        [sys.executable, "-m", "cranedyn.cli", "run", str(path)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2, proc.stderr
    assert proc.stdout == ""
    assert len(proc.stderr.splitlines()) == 1 and proc.stderr.startswith("error: ")
    assert "Traceback" not in proc.stderr


# -- random bad scenarios ----------------------------------------------------------------------

text_values = st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=6)
bad_values = st.one_of(
    st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -1.0, 1e300, 1e-300, 10**30]),
    st.floats(min_value=-1e6, max_value=1e6),
    st.integers(min_value=-5, max_value=600),
    text_values,
    st.booleans(),
    st.lists(st.integers(), max_size=2),
    st.dictionaries(text_values, st.integers(), max_size=1),
)
choices = st.sampled_from(
    ["constant", "ramp", "sine", "uniform", "table", "pendulm", "force", "mass", "Sine", ""]
)


@st.composite
def bad_scenarios(draw) -> dict:
    data = scenario_dict()
    for _ in range(draw(st.integers(1, 3))):
        section, key = draw(st.sampled_from(LEAVES))
        kind = draw(st.sampled_from(["delete", "misspell", "replace", "choice"]))
        target = data.setdefault(section, {})
        if kind == "delete":
            target.pop(key, None)
        elif kind == "misspell":
            target[key[:-1] or "x"] = target.pop(key, 1.0)
        elif kind == "replace":
            section, key = draw(st.sampled_from(SCHEMA_LEAVES))
            data.setdefault(section, {})[key] = draw(bad_values)
        else:
            where = draw(st.sampled_from([("motion", "profile"), ("simulation", "model")]))
            data.setdefault(where[0], {})[where[1]] = draw(choices)
    return data


def cut_short(data: dict) -> dict:
    """A valid scenario, made to run a few dozen steps at most (its dt as mutated)."""
    try:
        scenario = cranedyn.load_scenario(data)
    except cranedyn.ScenarioError:
        return data
    dt = scenario.simulation.dt
    data = copy.deepcopy(data)
    data["simulation"]["duration"] = min(scenario.simulation.duration or 2.0, 30 * dt, 2.0)
    data["simulation"]["modes"] = min(scenario.simulation.modes, 4)
    return data


@settings(
    max_examples=25,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(bad_scenarios())
def test_random_bad_scenarios_never_crash_the_cli(capsys, data):
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "s.toml"
        path.write_text(tomli_w.dumps(cut_short(data)))
        code, out, err = cli(capsys, "run", path, "--json")
    assert code in (0, 2), err
    assert "Traceback" not in out + err
    if code == 2:
        assert_one_line_error(code, err)
    else:
        assert set(json.loads(out)) >= {"max_midspan_deflection_m", "max_rope_tension_N"}


def test_run_out_with_a_name_that_is_not_netcdf_is_refused_before_the_run(capsys, tmp_path):
    # --out always writes netCDF: a .csv name would give a netCDF file called .csv.
    target = tmp_path / "results.csv"
    code, out, err = cli(capsys, "run", write(tmp_path, scenario_dict()), "--out", target)
    assert_one_line_error(code, err, "--out", "results.csv", ".nc")
    assert out == "" and not target.exists()
