"""Run the newest request only: a background worker whose jobs are superseded, never queued.

The explorer submits a run on every change of a control. A run of the representative move
takes about a tenth of a second, a long one many seconds; a user dragging a slider makes new
requests faster than that. The runner keeps at most one waiting request (a newer one replaces
it) and tells the running job, through the ``check`` function it is given, that it has been
superseded: the job calls ``check()`` from its progress callback, which raises
:class:`Superseded` and ends it at its next progress report.
"""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable

log = logging.getLogger(__name__)


class Superseded(Exception):
    """Raised by ``check()`` inside a job when a newer request has been submitted."""


Job = Callable[[Callable[[], None]], None]


class LatestRunner:
    """One worker thread running the latest submitted job.

    Attributes
    ----------
    superseded : int
        How many jobs were dropped or stopped because a newer one came in.
    completed : int
        How many jobs ran to their end (successfully or with an error of their own).
    """

    def __init__(self, name: str = "cranedyn-explore-runner"):
        self._cond = threading.Condition()
        self._pending: Job | None = None
        self._generation = 0
        self._closed = False
        self.superseded = 0
        self.completed = 0
        self._thread = threading.Thread(target=self._loop, name=name, daemon=True)
        self._thread.start()

    def submit(self, job: Job) -> int:
        """Queue ``job(check)`` in place of any waiting one; returns its generation number."""
        with self._cond:
            if self._pending is not None:
                self.superseded += 1  # never started
            self._generation += 1
            self._pending = job
            self._cond.notify()
            return self._generation

    def close(self, timeout: float | None = 5.0) -> None:
        """Stop the worker after (or by superseding) its current job."""
        with self._cond:
            self._closed = True
            self._generation += 1
            self._pending = None
            self._cond.notify()
        if threading.current_thread() is not self._thread:
            self._thread.join(timeout)

    @property
    def idle(self) -> bool:
        """Whether nothing is running or waiting."""
        with self._cond:
            return self._pending is None and not self._busy

    _busy = False

    def _loop(self) -> None:
        while True:
            with self._cond:
                while self._pending is None and not self._closed:
                    self._cond.wait()
                if self._closed:
                    return
                job, generation = self._pending, self._generation
                self._pending = None
                self._busy = True

            def check(generation: int = generation) -> None:
                if self._generation != generation:
                    raise Superseded

            try:
                job(check)
                self.completed += 1
            except Superseded:
                self.superseded += 1
            except Exception:  # a job reports its own errors; this keeps the worker alive
                log.exception("explorer job failed")
            finally:
                with self._cond:
                    self._busy = False
