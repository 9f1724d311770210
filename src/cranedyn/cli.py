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


@app.callback()
def _root() -> None:
    """Coupled dynamics of overhead cranes: flexible girder, trolley and swinging payload."""


def _print_summary(summary: dict) -> None:
    for key, value in summary.items():
        text = f"{value:.6g}" if isinstance(value, float) else str(value)
        typer.echo(f"  {key:<36} {text}")


@app.command()
def run(
    scenario: Annotated[Path, typer.Argument(help="Scenario file (TOML).")],
    json_: Annotated[
        bool, typer.Option("--json", help="Print the summary as one JSON object on stdout.")
    ] = False,
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Write the time histories to netCDF.")
    ] = None,
) -> None:
    """Simulate one scenario and print its summary."""
    from .runner import simulate
    from .scenario import load_scenario

    result = simulate(load_scenario(scenario))
    if out is not None:
        result.to_netcdf(out)
    summary = result.summary()
    if json_:
        typer.echo(json.dumps(summary))
        return
    typer.echo(f"{scenario}: {result.scenario.title or 'scenario'}")
    _print_summary(summary)
    if out is not None:
        typer.echo(f"time histories written to {out}")


@app.command()
def sweep(
    sweep_file: Annotated[Path, typer.Argument(help="Sweep file (TOML): base scenario + axes.")],
    out: Annotated[Path, typer.Option("--out", "-o", help="Zarr store to create or resume.")],
    scheduler: Annotated[
        str | None,
        typer.Option(help="Address of a running dask scheduler, e.g. tcp://host:8786."),
    ] = None,
    workers: Annotated[
        int | None, typer.Option(help="Worker processes of the local cluster [one per core].")
    ] = None,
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
    from .sweep import sweep_command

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
    from .sweepstore import export_summary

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
    from .sweepplot import plot_command

    typer.echo(f"figure written to {plot_command(store, metric, x, hue, y, select or [], out)}")


def main(argv: list[str] | None = None) -> None:
    """Entry point: run the app, turning every cranedyn error into one line and exit code 2."""
    from .errors import CranedynError

    args = sys.argv[1:] if argv is None else list(argv)
    try:
        app(args=args or ["--help"], standalone_mode=False)
    except (CranedynError, UserError) as exc:
        typer.echo(f"error: {exc}", err=True)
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
