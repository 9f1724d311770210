"""Bodies of the ``demo``, ``reproduce``, ``plot`` and ``animate`` commands.

:mod:`cranedyn.cli` declares the options and imports this module only when one of these
commands runs. Every user error raises :class:`~cranedyn.errors.CranedynError` (one line, exit
code 2).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import typer

from ..errors import CranedynError
from ..result import atomic_write

#: summary keys the demo prints, with a unit conversion and a label
DEMO_NUMBERS = (
    ("max_midspan_deflection_m", 1e3, "mm", "max midspan deflection"),
    ("time_of_max_midspan_deflection_s", 1.0, "s", "  at time"),
    ("max_abs_swing_angle_rad", 1.0, "rad", "max |swing angle|"),
    ("residual_swing_amplitude_rad", 1.0, "rad", "residual swing amplitude"),
    ("max_abs_trolley_acceleration_m_s2", 1.0, "m/s^2", "max |trolley acceleration|"),
    ("max_wheel_load_N", 1e-3, "kN", "max wheel load"),
    ("max_rope_tension_N", 1e-3, "kN", "max rope tension"),
    # the modal moment alone misses ~4/(pi^2 N) of a point load's moment: print the corrected one
    ("max_midspan_moment_corrected_Nm", 1e-6, "MN m", "max midspan moment (corrected)"),
)


def print_warnings(result) -> None:
    """Each warning of a run (``Result.warnings``) as one line on stderr."""
    for warning in result.warnings:
        typer.echo(f"warning: {warning}", err=True)


def output_folder(path: Path, option: str = "--out") -> Path:
    """Check that ``path`` can be used as an output folder (created if missing)."""
    if path.exists() and not path.is_dir():
        raise CranedynError(f"{option}: '{path}' is a file, expected a folder for the output")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CranedynError(
            f"{option}: cannot create the folder '{path}': {exc.strerror}"
        ) from None
    return path


def output_file(path: Path, option: str, suffixes: tuple[str, ...]) -> Path:
    """Check that ``path`` names a writable file with one of ``suffixes``."""
    if path.is_dir():
        raise CranedynError(f"{option}: '{path}' is a folder, expected a file name")
    if suffixes and path.suffix.lower() not in suffixes:
        raise CranedynError(
            f"{option}: '{path}' must end in {' or '.join(suffixes)} "
            f"(got '{path.suffix or 'no extension'}')"
        )
    if path.parent.exists() and not path.parent.is_dir():
        raise CranedynError(f"{option}: '{path.parent}' is a file, not a folder")
    return path


def _writing(what: str):
    """Turn an OSError while writing into a one-line CranedynError."""

    class _Guard:
        def __enter__(self):
            return self

        def __exit__(self, kind, exc, tb):
            if isinstance(exc, OSError) and not isinstance(exc, CranedynError):
                raise CranedynError(f"cannot write {what}: {exc.strerror or exc}") from None
            return False

    return _Guard()


def demo_command(out: Path, scenario: Path | None, quiet: bool) -> None:
    """Run the representative crane (or ``scenario``) and write its figures and summary."""
    from ..paper.studies import example_path
    from ..scenario import load_scenario
    from ..solve.simulate import simulate
    from ..viz.plots import run_figures
    from .progress import ProgressBar

    source = scenario if scenario is not None else example_path("qd300t31m.toml")
    loaded = load_scenario(source)
    out = output_folder(out)
    started = time.perf_counter()
    with ProgressBar("simulating", enabled=False if quiet else None) as bar:
        result = simulate(loaded, progress=bar.steps)
    elapsed = time.perf_counter() - started
    summary = result.summary()
    print_warnings(result)
    with _writing(f"into '{out}'"):
        result.to_netcdf(out / "results.nc")
        result.to_csv(out / "time_histories.csv")
        text = json.dumps(summary, indent=1)
        atomic_write(out / "summary.json", lambda tmp: tmp.write_text(text))
        scenario_text = loaded.to_toml()
        atomic_write(out / "scenario.toml", lambda tmp: tmp.write_text(scenario_text))
        figures = run_figures(result, out)
    typer.echo(f"{loaded.title or source}: {summary['steps']} steps in {elapsed:.1f} s")
    for key, factor, unit, label in DEMO_NUMBERS:
        value = summary.get(key)
        shown = "n/a" if value is None else f"{value * factor:.5g} {unit}"
        typer.echo(f"  {label:<32} {shown}")
    typer.echo(f"written to {out}/:")
    for path in [
        out / "results.nc",
        out / "time_histories.csv",
        out / "summary.json",
        out / "scenario.toml",
        *figures,
    ]:
        typer.echo(f"  {path.name}")
    typer.echo(
        f"next: cranedyn animate {out / 'results.nc'} -o {out / 'crane.gif'}  |  "
        "cranedyn reproduce (the paper's whole study)"
    )


def reproduce_command(out: Path, quick: bool, crane: Path | None, quiet: bool) -> None:
    """Rerun the paper's studies and write the figures, the table and the report."""
    from ..paper.report import reproduce
    from ..scenario import load_scenario
    from .progress import ProgressBar

    crane_scenario = load_scenario(crane) if crane is not None else None
    out = output_folder(out)
    started = time.perf_counter()
    with (
        ProgressBar("reproducing", enabled=False if quiet else None) as bar,
        _writing(f"into '{out}'"),
    ):
        index = reproduce(
            out, quick=quick, crane=crane_scenario, progress=lambda d, f: bar.update(f, d)
        )
    elapsed = time.perf_counter() - started
    figures = sorted(p.name for p in out.glob("fig*.png"))
    typer.echo(
        f"the paper's study{' (quick preview)' if quick else ''}: {len(figures)} figures, "
        f"table.csv, table.md in {elapsed:.1f} s"
    )
    typer.echo(f"report: {index}")


def write_run_figures(result, folder: Path, stem: str = "") -> list[Path]:
    """The figures of one run in ``folder`` (:func:`cranedyn.viz.plots.run_figures`: time
    histories, phase plane, and the plan view of a spatial run); their paths."""
    from ..viz.plots import run_figures

    with _writing(f"into '{folder}'"):
        return run_figures(result, folder, stem=stem)


def plot_command(results: Path, out: Path | None) -> None:
    """Figures of a saved run: time histories, the phase plane, the plan view if spatial."""
    from ..result import open_result

    result = open_result(results)
    folder = output_folder(out if out is not None else results.parent)
    paths = write_run_figures(result, folder, stem=results.stem)
    for path in paths:
        typer.echo(f"figure written to {path}")
    if len(paths) == 1:
        typer.echo(f"no phase plane: the '{result.scenario.simulation.model}' model has no swing")


def animate_command(
    results: Path,
    output: Path,
    frames: int,
    fps: int,
    scale: float | None,
    swing_scale: float | None,
    quiet: bool,
) -> None:
    """An animated GIF of a saved run."""
    from ..result import open_result
    from ..viz.animate import FORMATS, write_animation
    from .progress import ProgressBar

    output_file(output, "--output", FORMATS)
    if frames < 2:
        raise CranedynError(f"--frames = {frames} is not allowed: must be >= 2")
    if fps < 1:
        raise CranedynError(f"--fps = {fps} is not allowed: must be >= 1 (frames per second)")
    for name, value in (("--scale", scale), ("--swing-scale", swing_scale)):
        if value is not None and not value > 0:
            raise CranedynError(f"{name} = {value} is not allowed: must be > 0 (a factor)")
    result = open_result(results)
    with ProgressBar("rendering", enabled=False if quiet else None) as bar, _writing(f"'{output}'"):
        info = write_animation(result, output, frames, fps, scale, swing_scale, bar.steps)
    swing = f", swing angle ×{info['swing_scale']:g}" if info["swing_scale"] != 1 else ""
    typer.echo(
        f"animation written to {info['path']} ({frames} frames at {fps} fps; deflection drawn "
        f"×{info['scale']:g}{swing})"
    )
