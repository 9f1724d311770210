"""The `demo`, `plot`, `animate` commands and `run --csv/--quiet`: files and error paths.

(`reproduce` is exercised in test_reproduce.py.) Commands run in-process through
``cranedyn.cli.main`` on a short, coarse scenario; one error path also runs as a real process
to check the exit code and stderr as a user sees them.
"""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from PIL import Image

from cranedyn.cli import main


@pytest.fixture(scope="module")
def short_file(tmp_path_factory) -> Path:
    """A short, coarse QD-300t/31m move as a TOML file."""
    import cranedyn
    from cranedyn.paper.studies import example_path

    scenario = cranedyn.load_scenario(example_path("qd300t31m.toml")).replace(
        {
            "simulation.dt": 0.02,
            "simulation.modes": 4,
            "motion.distance": 4.0,
            "motion.accel_time": 2.0,
            "simulation.duration": 12.0,
        }
    )
    path = tmp_path_factory.mktemp("scenario") / "short.toml"
    path.write_text(scenario.to_toml())
    return path


@pytest.fixture(scope="module")
def results_file(short_file, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("run") / "short.nc"
    main(["run", str(short_file), "--quiet", "--out", str(out)])
    return out


def _cli(args: list[str]) -> int:
    """Run the CLI in-process; return its exit code (0 when it returns normally)."""
    try:
        main(args)
    except SystemExit as exc:
        return int(exc.code or 0)
    return 0


def _one_line_error(capsys, code: int, *words: str) -> str:
    captured = capsys.readouterr()
    assert code == 2
    err = captured.err
    assert err.startswith("error: ") and err.count("\n") == 1, err
    assert "Traceback" not in err
    for word in words:
        assert word in err, (word, err)
    return err


def test_run_csv_and_quiet(short_file, tmp_path, capsys):
    target = tmp_path / "histories.csv"
    assert _cli(["run", str(short_file), "--csv", str(target), "--quiet"]) == 0
    captured = capsys.readouterr()
    assert str(target) in captured.out
    # no progress bar when output is not a terminal: only the run's one-line warnings
    assert all(line.startswith("warning: ") for line in captured.err.splitlines())
    with target.open(newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0][0] == "time_s" and "midspan_deflection_m" in rows[0]
    # header + every step boundary: steps of at most dt, plus the motion's breakpoints
    assert 12.0 / 0.02 + 2 <= len(rows) <= 12.0 / 0.02 + 2 + 4
    assert float(rows[-1][0]) == pytest.approx(12.0)


def test_run_json_with_csv(short_file, tmp_path, capsys):
    assert _cli(["run", str(short_file), "--json", "--csv", str(tmp_path / "h.csv")]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["max_midspan_deflection_m"] > 0
    assert (tmp_path / "h.csv").stat().st_size > 0


def test_demo_writes_figures_and_summary(short_file, tmp_path, capsys):
    out = tmp_path / "demo"
    assert _cli(["demo", "--scenario", str(short_file), "--out", str(out), "--quiet"]) == 0
    text = capsys.readouterr().out
    for name in (
        "results.nc",
        "time_histories.csv",
        "summary.json",
        "scenario.toml",
        "time_histories.png",
        "phase_plane.png",
    ):
        assert (out / name).stat().st_size > 0, name
        assert name in text
    # written through private temporary files, but shared with the usual mode of a new file
    umask = os.umask(0o022)
    os.umask(umask)
    assert (out / "summary.json").stat().st_mode & 0o777 == 0o666 & ~umask
    summary = json.loads((out / "summary.json").read_text())
    assert f"{summary['max_midspan_deflection_m'] * 1e3:.5g} mm" in text
    # the design moment, with the static correction of the truncated modes, not the modal sum
    moment = f"{summary['max_midspan_moment_corrected_Nm'] * 1e-6:.5g} MN m"
    assert f"{'max midspan moment (corrected)':<32} {moment}" in text
    assert summary["max_midspan_moment_corrected_Nm"] > summary["max_midspan_moment_Nm"]
    assert str(out) in text


def test_plot_writes_both_figures(results_file, tmp_path, capsys):
    assert _cli(["plot", str(results_file), "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    for name in ("short_time_histories.png", "short_phase_plane.png"):
        path = tmp_path / name
        assert path.stat().st_size > 10_000 and str(path) in text
        with Image.open(path) as image:
            assert image.format == "PNG" and min(image.size) > 300


def test_plot_defaults_beside_the_results(results_file, capsys):
    assert _cli(["plot", str(results_file)]) == 0
    assert (results_file.parent / "short_phase_plane.png").stat().st_size > 0


def test_animate_writes_a_gif(results_file, tmp_path, capsys):
    target = tmp_path / "crane.gif"
    args = ["animate", str(results_file), "-o", str(target), "--frames", "6", "--fps", "5"]
    assert _cli([*args, "--scale", "200", "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "×200" in text and str(target) in text
    with Image.open(target) as gif:
        assert gif.format == "GIF" and gif.n_frames == 6
    assert not list(tmp_path.glob(".*"))  # the temporary file was renamed away


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["plot", "{tmp}/missing.nc"], ["missing.nc", "not found"]),
        (["animate", "{tmp}/missing.nc", "-o", "{tmp}/a.gif"], ["missing.nc", "not found"]),
        (["plot", "{scenario}"], ["not a cranedyn netCDF file"]),
        (["animate", "{results}", "-o", "{tmp}/a.mp4"], ["--output", ".gif"]),
        (["animate", "{results}", "-o", "{tmp}"], ["--output", "folder"]),
        (["animate", "{results}", "-o", "{tmp}/a.gif", "--frames", "1"], ["--frames", ">= 2"]),
        (["animate", "{results}", "-o", "{tmp}/a.gif", "--scale", "-3"], ["--scale", "> 0"]),
        (["plot", "{results}", "--out", "{scenario}"], ["--out", "is a file"]),
        (["demo", "--out", "{scenario}", "--scenario", "{scenario}"], ["--out", "is a file"]),
        (["demo", "--scenario", "{tmp}/nope.toml", "--out", "{tmp}/d"], ["nope.toml"]),
        (["reproduce", "--out", "{scenario}"], ["--out", "is a file"]),
        (["reproduce", "--crane", "{tmp}/nope.toml", "--out", "{tmp}/r"], ["nope.toml"]),
        (["run", "{scenario}", "--csv", "{tmp}"], ["--csv", "folder"]),
    ],
)
def test_error_paths(args, words, results_file, short_file, tmp_path, capsys):
    args = [a.format(tmp=tmp_path, results=results_file, scenario=short_file) for a in args]
    _one_line_error(capsys, _cli(args), *words)


def test_error_in_a_real_process(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "cranedyn.cli", "plot", str(tmp_path / "missing.nc")],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    assert proc.stderr.startswith("error: ") and proc.stderr.count("\n") == 1
    assert "Traceback" not in proc.stderr and proc.stdout == ""


def test_plot_of_a_model_without_swing(short_file, tmp_path, capsys):
    import cranedyn

    scenario = cranedyn.load_scenario(short_file).replace({"simulation.model": "mass"})
    results = cranedyn.simulate(scenario).to_netcdf(tmp_path / "mass.nc")
    assert _cli(["plot", str(results)]) == 0
    assert "no phase plane" in capsys.readouterr().out
    assert (tmp_path / "mass_time_histories.png").stat().st_size > 0
    assert not (tmp_path / "mass_phase_plane.png").exists()


def _on_a_terminal(args: list[str], env: dict | None = None) -> tuple[int, str]:
    """Run the CLI as a process whose stdin, stdout and stderr are a pseudo-terminal."""
    import pty

    leader, follower = pty.openpty()
    proc = subprocess.Popen(
        [sys.executable, "-m", "cranedyn.cli", *args],
        stdin=follower,
        stdout=follower,
        stderr=follower,
        close_fds=True,
        env={**os.environ, **(env or {})},
    )
    os.close(follower)
    chunks = []
    while True:
        try:
            data = os.read(leader, 4096)
        except OSError:  # the terminal closes when the process ends
            break
        if not data:
            break
        chunks.append(data)
    os.close(leader)
    return proc.wait(timeout=120), b"".join(chunks).decode(errors="replace")


def test_run_progress_bar_on_a_terminal_and_quiet(short_file, tmp_path):
    import cranedyn

    # No timing: with no delay before it appears, the bar is drawn at the first progress
    # report, however fast or loaded the machine (the reference integrator reports every 1 %).
    scenario = cranedyn.load_scenario(short_file).replace({"simulation.integrator": "reference"})
    path = tmp_path / "run.toml"
    path.write_text(scenario.to_toml())
    at_once = {"CRANEDYN_PROGRESS_DELAY": "0"}
    code, text = _on_a_terminal(["run", str(path)], env=at_once)
    assert code == 0 and "max_midspan_deflection_m" in text
    assert "simulating" in text and "━" in text  # the rich bar was drawn
    code, text = _on_a_terminal(["run", str(path), "--quiet"], env=at_once)
    assert code == 0 and "max_midspan_deflection_m" in text
    assert "simulating" not in text and "━" not in text
