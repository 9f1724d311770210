"""Bodies of the ``explore`` and ``sweep-explore`` commands (imported only when they run)."""

from __future__ import annotations

from pathlib import Path

import typer

from ..errors import CranedynError


def explore_command(scenario: Path | None, port: int, host: str, open_browser: bool) -> None:
    """Serve the live explorer until Ctrl+C; the URL is the first line on stdout."""
    from ..explore.app import serve

    if not 0 <= port <= 65535:
        raise CranedynError(f"--port = {port} is not allowed: must be 0..65535 (0: any free port)")
    serve(scenario, host=host, port=port, open_browser=open_browser, echo=typer.echo)


def sweep_explore_command(store: Path, out: Path) -> None:
    """Write the sweep's explorer page."""
    from ..explore.sweep_page import write_sweep_page
    from .study import output_file

    output_file(out, "--out", (".html", ".htm"))
    typer.echo(f"explorer written to {write_sweep_page(store, out)}")
