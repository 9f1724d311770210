"""The garbage collector while the command line starts up.

``cranedyn run`` imports typer, pydantic, numpy, scipy and numba, and numba's first call of
the cached kernel loads all of its registries: about 1.3e5 objects that live as long as the
process, and next to no garbage. CPython's cyclic collector walks them over and over while
they are made (about 300 collections, 0.15 s of CPU in a 1.3 s run) and again as the
interpreter exits (0.2-0.3 s more; docs/performance.md, "Start-up").

So :func:`main <cranedyn.cli.app.main>` parses the command line with the collector off, and
every command but ``run`` turns it back on (:func:`resume`) before it starts its work: they
may run for hours (a sweep, the explorer's server) and make cyclic garbage. ``run`` turns it
back on after its first chunk of steps, when the kernel is loaded and the imports are done
(its first progress report). When the process ends with the command (the ``cranedyn``
command, not a call of ``main`` from Python), what is alive then is first frozen
(``gc.freeze``): neither the later collections nor the interpreter's exit walk it again.
What is frozen then (the modules, numba's registries, the run's own state) lives to the end of
the command anyway; cyclic garbage among it at exit is not finalized, as Python never promises
it is.
"""

from __future__ import annotations

import gc
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager

#: whether :func:`collector_off` turned the collector off (so :func:`resume` may turn it on),
#: and whether the process ends with the command (so :func:`resume` freezes what is alive)
_paused = False
_freeze = False


@contextmanager
def collector_off(freeze_at_exit: bool) -> Iterator[None]:
    """Run the block with the cyclic collector off, and give it back as it was.

    ``freeze_at_exit``: the process ends after the block. Then :func:`resume` freezes what is
    alive before it turns the collector on, and if the collector is still off at the end of
    the block, what is alive is frozen then, so that the interpreter's exit does not walk it.
    """
    global _paused, _freeze
    was_enabled, before = gc.isenabled(), (_paused, _freeze)
    gc.disable()
    _paused, _freeze = was_enabled, freeze_at_exit
    try:
        yield
    finally:
        if freeze_at_exit and not gc.isenabled():
            gc.freeze()
        _paused, _freeze = before
        if was_enabled:
            gc.enable()


def resume() -> None:
    """Turn the collector back on if :func:`collector_off` turned it off: the start-up is
    over, and the work to come may make cyclic garbage. Calls after the first do nothing."""
    global _paused
    if _paused:
        if _freeze:
            gc.freeze()
        gc.enable()
        _paused = False


def one_blas_thread() -> None:
    """One OpenBLAS thread for the ``cranedyn`` command, unless the user chose a number.

    The command's numerical work is the compiled kernel (no BLAS) and numpy products of a few
    modes by the steps, which a second OpenBLAS thread does not speed up: it only spins, about
    0.25 s of CPU and 0.1 s of wall time in a 0.9 s ``cranedyn run`` (docs/performance.md,
    "Start-up"). dask gives its workers one thread the same way. OpenBLAS reads the variable
    once, when numpy is first imported, so this is called before that, and does nothing after.
    """
    if "numpy" not in sys.modules:
        os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
