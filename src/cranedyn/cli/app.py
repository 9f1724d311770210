"""The ``cranedyn`` command line. It only wires the library together.

Heavy modules (numpy, scipy, xarray, matplotlib, dask) are imported inside the commands, so
``cranedyn --help`` stays fast. Every error a user can cause is printed as one line on stderr
with exit code 2, never as a traceback.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated

import typer

from . import startup

app = typer.Typer(
    name="cranedyn",
    help="Coupled dynamics of overhead cranes: flexible girder, trolley and swinging payload.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


class UserError(Exception):
    """An input error raised by the CLI itself (exit code 2)."""


def _show_version(value: bool) -> None:
    if value:
        from .. import __version__

        typer.echo(f"cranedyn {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    ctx: typer.Context,
    version: Annotated[
        bool,
        typer.Option(
            "--version",
            callback=_show_version,
            is_eager=True,
            help="Print the version and exit.",
        ),
    ] = False,
) -> None:
    """Coupled dynamics of overhead cranes: flexible girder, trolley and swinging payload."""
    if ctx.invoked_subcommand != "run":
        # main() parses with the garbage collector off; run keeps it off until its first
        # chunk of steps is done (cli.startup)
        startup.resume()


def _print_summary(summary: dict) -> None:
    for key, value in summary.items():
        if isinstance(value, float):
            text = f"{value:.6g}"
        elif isinstance(value, list):
            text = ", ".join(map(str, value)) or "none"
        else:
            text = str(value)
        typer.echo(f"  {key:<36} {text}")


def _resuming_collection(progress):
    """``progress`` that first turns the garbage collector back on: called after the first
    chunk of steps, when the start-up (imports, the cached kernel) is over."""

    def report(done: int, total: int) -> None:
        startup.resume()
        progress(done, total)

    return report


#: file name endings of netCDF files (``run --out``)
NETCDF_SUFFIXES = (".nc", ".nc4", ".cdf", ".netcdf")


@app.command()
def run(
    scenario: Annotated[Path, typer.Argument(help="Scenario file (TOML).")],
    json_: Annotated[
        bool, typer.Option("--json", help="Print the summary as one JSON object on stdout.")
    ] = False,
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Write the time histories to netCDF.")
    ] = None,
    csv: Annotated[
        Path | None, typer.Option("--csv", help="Write the time histories to CSV.")
    ] = None,
    plot: Annotated[
        Path | None,
        typer.Option(
            "--plot",
            help="Folder for the figures: time histories, phase plane, and the plan view of a "
            "spatial run.",
        ),
    ] = None,
    quiet: Annotated[
        bool, typer.Option("--quiet", "-q", help="No progress bar (it only shows on terminals).")
    ] = False,
) -> None:
    """Simulate one scenario and print its summary."""
    from ..scenario import load_scenario
    from ..solve.simulate import simulate
    from .progress import ProgressBar
    from .study import output_file, output_folder, print_warnings, write_run_figures

    loaded = load_scenario(scenario)
    # --out writes netCDF whatever the name, so a name that says otherwise is a mistake.
    for path, option, suffixes in ((out, "--out", NETCDF_SUFFIXES), (csv, "--csv", ())):
        if path is not None:
            output_file(path, option, suffixes)
    folder = output_folder(plot, "--plot") if plot is not None else None
    _warn_resonance(loaded)
    with ProgressBar("simulating", enabled=False if quiet else None) as bar:
        result = simulate(loaded, progress=_resuming_collection(bar.steps))
    print_warnings(result)
    if out is not None:
        result.to_netcdf(out)
    if csv is not None:
        result.to_csv(csv)
    # with --json, stdout holds the summary alone: the figures are reported on stderr
    figures = write_run_figures(result, folder, stem=scenario.stem) if folder else []
    summary = result.summary()
    if json_:
        for path in figures:
            typer.echo(f"figure written to {path}", err=True)
        typer.echo(json.dumps(summary))
        return
    typer.echo(f"{scenario}: {result.scenario.title or 'scenario'}")
    _print_summary(summary)
    for path in (out, csv):
        if path is not None:
            typer.echo(f"time histories written to {path}")
    for path in figures:
        typer.echo(f"figure written to {path}")


@app.command()
def demo(
    out: Annotated[
        Path, typer.Option("--out", "-o", help="Folder for the figures and the summary.")
    ] = Path("cranedyn-demo"),
    scenario: Annotated[
        Path | None,
        typer.Option("--scenario", help="Run this scenario instead of the QD-300t/31m crane."),
    ] = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar.")] = False,
) -> None:
    """Run the representative QD-300t/31m crane move; write its figures and summary."""
    from .study import demo_command

    demo_command(out, scenario, quiet)


@app.command()
def reproduce(
    out: Annotated[
        Path, typer.Option("--out", "-o", help="Folder for the figures, table and index.html.")
    ] = Path("cranedyn-reproduce"),
    quick: Annotated[
        bool,
        typer.Option("--quick", help="Coarse time step, few modes and cable lengths: a preview."),
    ] = False,
    crane: Annotated[
        Path | None,
        typer.Option(
            "--crane",
            help="Scenario whose girder, trolley and payload mass replace the QD-300t/31m crane.",
        ),
    ] = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar.")] = False,
) -> None:
    """Rerun every numerical study of the source paper; write figures, table and report."""
    from .study import reproduce_command

    reproduce_command(out, quick, crane, quiet)


@app.command()
def plot(
    results: Annotated[Path, typer.Argument(help="Results file (netCDF) from run --out.")],
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Folder for the PNG files [beside it].")
    ] = None,
) -> None:
    """Time histories and the swing phase plane of a saved run."""
    from .study import plot_command

    plot_command(results, out)


@app.command()
def animate(
    results: Annotated[Path, typer.Argument(help="Results file (netCDF) from run --out.")],
    output: Annotated[Path, typer.Option("--output", "-o", help="Animated GIF to write.")] = Path(
        "crane.gif"
    ),
    frames: Annotated[int, typer.Option(help="Number of frames, evenly spaced in time.")] = 120,
    fps: Annotated[int, typer.Option(help="Frames per second.")] = 15,
    scale: Annotated[
        float | None, typer.Option(help="Deflection exaggeration factor [automatic].")
    ] = None,
    swing_scale: Annotated[
        float | None, typer.Option(help="Swing-angle exaggeration factor [automatic].")
    ] = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar.")] = False,
) -> None:
    """Animate a saved run: deflected girder (exaggerated), trolley and swinging payload."""
    from .study import animate_command

    animate_command(results, output, frames, fps, scale, swing_scale, quiet)


#: the cluster options of the commands that run on dask.distributed (sweep, fatigue)
SchedulerOption = Annotated[
    str | None, typer.Option(help="Address of a running dask scheduler, e.g. tcp://host:8786.")
]
WorkersOption = Annotated[
    int | None, typer.Option(help="Worker processes of the local cluster [one per core].")
]


@app.command()
def sweep(
    sweep_file: Annotated[Path, typer.Argument(help="Sweep file (TOML): base scenario + axes.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Zarr store to create or resume.")],
    scheduler: SchedulerOption = None,
    workers: WorkersOption = None,
    save_histories: Annotated[
        bool, typer.Option("--save-histories", help="Also store the decimated time histories.")
    ] = False,
    overwrite: Annotated[
        bool, typer.Option("--overwrite", help="Discard a store that holds a different sweep.")
    ] = False,
    retry_failed: Annotated[
        bool, typer.Option("--retry-failed", help="Compute failed cases again.")
    ] = False,
) -> None:
    """Run a parameter study on dask.distributed into a resumable Zarr store."""
    from ..sweep.run import sweep_command

    sweep_command(sweep_file, out, scheduler, workers, save_histories, overwrite, retry_failed)


@app.command("sweep-export")
def sweep_export(
    store: Annotated[Path, typer.Argument(help="Sweep store (.zarr).")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Output file: .csv or .parquet.")],
    format_: Annotated[
        str | None, typer.Option("--format", help="csv or parquet [from the suffix].")
    ] = None,
) -> None:
    """Export the per-case summary metrics of a sweep to CSV or Parquet."""
    from ..sweep.store import export_summary

    typer.echo(f"summary written to {export_summary(store, out, format_)}")


@app.command("sweep-plot")
def sweep_plot(
    store: Annotated[Path, typer.Argument(help="Sweep store (.zarr).")],
    metric: Annotated[str, typer.Option(help="Summary metric, e.g. max_midspan_deflection_m.")],
    x: Annotated[str, typer.Option("--x", help="Axis on the horizontal axis.")],
    hue: Annotated[str | None, typer.Option(help="Axis drawn as one line per value.")] = None,
    y: Annotated[
        str | None, typer.Option("--y", help="Second axis: draw a heatmap over x and y.")
    ] = None,
    select: Annotated[
        list[str] | None,
        typer.Option(help="Fix another axis, KEY=VALUE (repeatable)."),
    ] = None,
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Figure file [METRIC.png].")
    ] = None,
) -> None:
    """Plot a metric of a sweep: lines over one axis, or a heatmap over two."""
    from ..sweep.plot import plot_command

    typer.echo(f"figure written to {plot_command(store, metric, x, hue, y, select or [], out)}")


@app.command()
def fatigue(
    duty: Annotated[Path, typer.Argument(help="Duty file (TOML): base scenario + move classes.")],
    json_: Annotated[bool, typer.Option("--json", help="Print the report as JSON.")] = False,
    plot: Annotated[
        Path | None,
        typer.Option("--plot", help="Folder for the stress-range histogram and damage figures."),
    ] = None,
    scheduler: SchedulerOption = None,
    workers: WorkersOption = None,
    quasi_static: Annotated[
        bool,
        typer.Option(
            "--quasi-static/--no-quasi-static",
            help="Also run the duty through the force model, for the share of the dynamics.",
        ),
    ] = True,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar.")] = False,
) -> None:
    """Fatigue of the girder over a duty of moves: damage per year, life, shares by class."""
    from .fatigue import fatigue_command

    fatigue_command(duty, json_, plot, scheduler, workers, quasi_static, quiet)


def _warn_resonance(scenario) -> None:
    """One line on stderr when the cable length is near the swing-girder resonance."""
    import numpy as np

    from ..analysis.frequencies import resonance_warning
    from ..errors import CranedynError

    try:
        with np.errstate(all="ignore"):
            message = resonance_warning(scenario)
    except CranedynError:
        raise
    except (ArithmeticError, ValueError):
        # Advisory only: a crane too far outside physics for the eigenvalue analysis (e.g.
        # 1e300 kg) is left to the run itself, which reports what breaks in one line.
        return
    if message:
        typer.echo(f"warning: {message}", err=True)


@app.command()
def modes(
    scenario: Annotated[Path, typer.Argument(help="Scenario file (TOML).")],
    position: Annotated[
        float | None, typer.Option(help="Trolley position x (m) for the table [midspan].")
    ] = None,
    plot: Annotated[
        Path | None,
        typer.Option("--plot", help="Write the frequencies against trolley position (.png)."),
    ] = None,
    json_: Annotated[bool, typer.Option("--json", help="Print the table as JSON.")] = False,
) -> None:
    """Girder frequencies (unloaded and loaded), pendulum frequency and resonance lengths."""
    from .analysis import modes_command

    modes_command(scenario, position, plot, json_)


@app.command("design-motion")
def design_motion(
    scenario: Annotated[Path, typer.Argument(help="Scenario file (TOML).")],
    simulate: Annotated[
        bool, typer.Option("--simulate/--no-simulate", help="Check every option by simulation.")
    ] = True,
    plot: Annotated[
        Path | None,
        typer.Option("--plot", help="Folder for the residual-swing map and sensitivity figures."),
    ] = None,
    json_: Annotated[bool, typer.Option("--json", help="Print the report as JSON.")] = False,
) -> None:
    """Compare acceleration profiles and ZV/ZVD input shapers for residual swing."""
    from .analysis import design_motion_command

    design_motion_command(scenario, simulate, plot, json_)


@app.command()
def explore(
    scenario: Annotated[
        Path | None, typer.Argument(help="Scenario to start from [the QD-300t/31m move].")
    ] = None,
    port: Annotated[int, typer.Option(help="TCP port; 0 picks a free one.")] = 5006,
    host: Annotated[str, typer.Option(help="Address to listen on.")] = "127.0.0.1",
    no_browser: Annotated[
        bool, typer.Option("--no-browser", help="Do not open the page in a web browser.")
    ] = False,
) -> None:
    """Serve the live explorer: change the move and the crane, watch the run answer."""
    from .explore import explore_command

    explore_command(scenario, port, host, not no_browser)


@app.command("sweep-explore")
def sweep_explore(
    store: Annotated[Path, typer.Argument(help="Sweep store (.zarr).")],
    out: Annotated[
        Path, typer.Option("--out", "-o", help="HTML file to write (self-contained).")
    ] = Path("explorer.html"),
) -> None:
    """Write one self-contained HTML page to explore a finished sweep, offline."""
    from .explore import sweep_explore_command

    sweep_explore_command(store, out)


@app.command("optimize-motion")
def optimize_motion(
    scenario: Annotated[Path, typer.Argument(help="Scenario file (TOML) with one move.")],
    max_residual: Annotated[
        float, typer.Option("--max-residual", help="Largest residual swing amplitude (rad).")
    ],
    cable_range: Annotated[
        tuple[float, float] | None,
        typer.Option("--cable-range", help="Shortest and longest cable length LO HI (m)."),
    ] = None,
    max_accel: Annotated[
        float | None, typer.Option("--max-accel", help="Acceleration limit (m/s^2) [the move's].")
    ] = None,
    max_jerk: Annotated[
        float | None, typer.Option("--max-jerk", help="Jerk limit (m/s^3) [none].")
    ] = None,
    max_speed: Annotated[
        float | None, typer.Option("--max-speed", help="Speed limit (m/s) [the move's].")
    ] = None,
    max_deflection_ratio: Annotated[
        float | None,
        typer.Option("--max-deflection-ratio", help="Largest girder deflection / span [none]."),
    ] = None,
    families: Annotated[
        str, typer.Option("--families", help="Comma-separated: trapezoid,scurve,zv,zvd,zvdd,ei.")
    ] = "trapezoid,scurve,zv,zvd,ei",
    json_: Annotated[bool, typer.Option("--json", help="Print the report as JSON.")] = False,
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Write the best move as a scenario (.toml).")
    ] = None,
    plot: Annotated[
        Path | None, typer.Option("--plot", help="Folder for the Pareto-front figure.")
    ] = None,
    scheduler: Annotated[
        str | None, typer.Option(help="Dask scheduler address: simulate candidates there.")
    ] = None,
) -> None:
    """The fastest move of each family that leaves less than --max-residual of swing."""
    from .optimize import optimize_motion_command

    optimize_motion_command(
        scenario, max_residual, cable_range, max_accel, max_jerk, max_speed,
        max_deflection_ratio, families, json_, out, plot, scheduler,
    )  # fmt: skip


@app.command()
def factors(
    scenario: Annotated[Path, typer.Argument(help="Scenario file (TOML).")],
    hoisting_class: Annotated[
        str | None,
        typer.Option("--hoisting-class", help="EN 13001-2 hoisting class HC1..HC4 [all four]."),
    ] = None,
    drive_class: Annotated[
        str | None,
        typer.Option("--drive-class", help="EN 13001-2 hoist drive class HD1..HD5 [HD1]."),
    ] = None,
    json_: Annotated[bool, typer.Option("--json", help="Print the report as JSON.")] = False,
    plot: Annotated[
        Path | None,
        typer.Option("--plot", help="Folder for the lift-off, phi2-speed and drive figures."),
    ] = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress bar.")] = False,
) -> None:
    """Dynamic factors phi2, phi3, phi5 by simulation, beside EN 13001-2 and CMAA 70."""
    from .factors import factors_command

    factors_command(scenario, hoisting_class, drive_class, json_, plot, quiet)


def main(argv: list[str] | None = None) -> None:
    """Entry point: run the app, turning every cranedyn error into one line and exit code 2."""
    args = sys.argv[1:] if argv is None else list(argv)
    # the process ends with this call when it is the cranedyn command (argv from sys.argv)
    if argv is None:
        startup.one_blas_thread()
    with startup.collector_off(freeze_at_exit=argv is None):
        _dispatch(args)


def _dispatch(args: list[str]) -> None:
    """Run the app on ``args``, turning every cranedyn error into one line and exit code 2."""
    from ..errors import CranedynError

    try:
        app(args=args or ["--help"], standalone_mode=False)
    except (CranedynError, UserError) as exc:
        # One line whatever the message holds, so scripts can rely on it.
        typer.echo("error: " + " ".join(str(exc).split()), err=True)
        sys.exit(2)
    except typer.Exit as exc:
        sys.exit(exc.exit_code)
    except typer.Abort:
        typer.echo("aborted", err=True)
        sys.exit(130)
    except Exception as exc:
        # Usage errors of the command-line parser (click's, vendored or not by typer).
        if hasattr(exc, "format_message") and hasattr(exc, "exit_code"):
            typer.echo(f"error: {exc.format_message()}", err=True)
            sys.exit(exc.exit_code)
        raise


if __name__ == "__main__":
    main()
