"""A rich progress bar that appears only when it is useful.

The bar is drawn on stderr, only when both stdout and stderr are terminals (never in logs,
pipes or tests), and only once the work has lasted longer than ``delay`` seconds, so quick runs
print nothing extra. It disappears when the work ends. The environment variable
``CRANEDYN_PROGRESS_DELAY`` (seconds) sets that delay for every bar (0 draws at once).
"""

from __future__ import annotations

import os
import sys
import time

#: the delay (s) before a bar appears, unless ``CRANEDYN_PROGRESS_DELAY`` says otherwise
DEFAULT_DELAY = 0.5


def default_delay() -> float:
    """``CRANEDYN_PROGRESS_DELAY`` (s) if it holds a number >= 0, else :data:`DEFAULT_DELAY`."""
    try:
        delay = float(os.environ.get("CRANEDYN_PROGRESS_DELAY", DEFAULT_DELAY))
    except ValueError:
        return DEFAULT_DELAY
    return delay if delay >= 0 else DEFAULT_DELAY


def terminal_output() -> bool:
    """Whether stdout and stderr are both interactive terminals."""
    return sys.stdout.isatty() and sys.stderr.isatty()


class ProgressBar:
    """Context manager around a :class:`rich.progress.Progress` with one task.

    Parameters
    ----------
    description : str
        Shown left of the bar.
    enabled : bool, optional
        Default: :func:`terminal_output`. False never draws anything.
    delay : float, optional
        Seconds (s) of work before the bar appears; default :func:`default_delay`.
    console : rich.console.Console, optional
        Where to draw (default: stderr).

    Examples
    --------
    >>> with ProgressBar("simulating", enabled=False) as bar:   # doctest: +SKIP
    ...     result = cranedyn.simulate(scenario, progress=bar.steps)
    """

    def __init__(
        self,
        description: str,
        enabled: bool | None = None,
        delay: float | None = None,
        console=None,
    ):
        self.description = description
        self.enabled = terminal_output() if enabled is None else enabled
        self.delay = default_delay() if delay is None else delay
        self.console = console
        self._progress = None
        self._task = None
        self._started = time.monotonic()

    def __enter__(self) -> ProgressBar:
        self._started = time.monotonic()
        return self

    def __exit__(self, *exc) -> None:
        if self._progress is not None:
            self._progress.stop()
            self._progress = None

    def _show(self) -> None:
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            Progress,
            SpinnerColumn,
            TaskProgressColumn,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        console = self.console or Console(stderr=True)
        self._progress = Progress(
            SpinnerColumn(),
            TextColumn("{task.description}"),
            BarColumn(),
            TaskProgressColumn(),
            TimeElapsedColumn(),
            TextColumn("eta"),
            TimeRemainingColumn(),
            console=console,
            transient=True,
        )
        self._task = self._progress.add_task(self.description, total=1.0)
        self._progress.start()

    def update(self, fraction: float, description: str | None = None) -> None:
        """Set the completed fraction (0..1) and optionally a new description."""
        if not self.enabled:
            return
        if self._progress is None:
            if time.monotonic() - self._started < self.delay:
                return
            self._show()
        fields = {"description": description} if description else {}
        self._progress.update(self._task, completed=min(max(fraction, 0.0), 1.0), **fields)

    def steps(self, done: int, total: int) -> None:
        """Progress in steps: the callback :func:`cranedyn.simulate` accepts."""
        self.update(done / max(total, 1))
