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
