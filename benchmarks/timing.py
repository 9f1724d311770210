"""Wall and CPU time of calls, for the benchmarks beside this file (run as scripts, which puts
this directory on ``sys.path``)."""

from __future__ import annotations

import time
from contextlib import contextmanager


def once(fn) -> tuple[float, float]:
    """Wall and CPU time (s) of one call."""
    t0, c0 = time.perf_counter(), time.process_time()
    fn()
    return time.perf_counter() - t0, time.process_time() - c0


def best(fn, repeats: int) -> tuple[float, float]:
    """Best wall time and best CPU time (s) of ``repeats`` calls."""
    wall, cpu = float("inf"), float("inf")
    for _ in range(repeats):
        w, c = once(fn)
        wall, cpu = min(wall, w), min(cpu, c)
    return wall, cpu


@contextmanager
def thread_time_inside(owner, name: str):
    """Add up the thread time (s) spent inside the function ``owner.name`` (an attribute of a
    module or class, e.g. ``kernel._run_case``) while the block runs: yields a one-element
    list holding the sum, and puts the function back at the end."""
    inner, spent = getattr(owner, name), [0.0]

    def timed(*args, **kwargs):
        start = time.thread_time()
        try:
            return inner(*args, **kwargs)
        finally:
            spent[0] += time.thread_time() - start

    setattr(owner, name, timed)
    try:
        yield spent
    finally:
        setattr(owner, name, inner)
