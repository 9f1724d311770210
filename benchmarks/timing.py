"""Wall and CPU time of calls, for the benchmarks beside this file (run as scripts, which puts
this directory on ``sys.path``)."""

from __future__ import annotations

import time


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
