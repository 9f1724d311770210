"""The time grid: step boundaries with every motion breakpoint on one."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ScenarioError

#: the most steps one run may take: beyond this the time histories alone need gigabytes
MAX_STEPS = 20_000_000


def check_step_count(breakpoints: np.ndarray, duration: float, dt: float) -> None:
    """Raise ScenarioError if a ``duration`` (s) at step ``dt`` (s) needs over MAX_STEPS steps."""
    count = duration / dt + len(breakpoints)
    if not count <= MAX_STEPS:
        raise ScenarioError(
            f"simulation.dt = {dt!r} is not allowed for a duration of {duration:.6g} s: it needs "
            f"{count:.3g} steps, more than {MAX_STEPS}; must be >= {duration / MAX_STEPS:.3g} "
            "(unit: s), or shorten simulation.duration"
        )


@dataclass(frozen=True)
class TimeGrid:
    """Step boundaries from 0 to the duration with every breakpoint on a boundary, each
    interval between breakpoints split into equal steps no longer than ``dt``. The points are
    not stored: any slice of them is made on demand, so a long run never holds all of its step
    boundaries at once.

    Attributes
    ----------
    edges : ndarray, shape (p + 1,)
        0, the breakpoints inside the run, and the duration (s).
    counts : ndarray of int, shape (p,)
        Equal steps between consecutive edges.
    """

    edges: np.ndarray
    counts: np.ndarray

    @classmethod
    def build(cls, breakpoints: np.ndarray, duration: float, dt: float) -> TimeGrid:
        """The grid from 0 to ``duration`` (s) with steps <= ``dt`` (s) and every breakpoint
        on a boundary; raises ScenarioError beyond :data:`MAX_STEPS` steps."""
        check_step_count(breakpoints, duration, dt)
        edges = np.unique(
            np.concatenate(
                [[0.0, duration], breakpoints[(breakpoints > 0) & (breakpoints < duration)]]
            )
        )
        # The tolerance keeps a breakpoint that is an exact multiple of dt from costing a step.
        counts = [
            max(1, math.ceil((hi - lo) / dt - 1e-9))
            for lo, hi in zip(edges[:-1], edges[1:], strict=True)
        ]
        return cls(edges, np.array(counts, dtype=np.int64))

    @property
    def n_steps(self) -> int:
        return int(self.counts.sum())

    @property
    def duration(self) -> float:
        return float(self.edges[-1])

    def points(self, first: int, stop: int) -> np.ndarray:
        """Grid points ``first .. stop - 1`` (s), shape (stop - first,).

        Point ``i`` of an interval ``[lo, hi]`` of ``c`` steps is ``lo + i (hi - lo)/c``
        (the formula of ``np.linspace``), and exactly ``hi`` at ``i = c``.
        """
        offsets = np.concatenate([[0], np.cumsum(self.counts)])
        out = np.empty(stop - first)
        j = first
        while j < stop:  # one interval at a time: point j >= 1 lies in (offsets[p], offsets[p+1]]
            p = max(int(np.searchsorted(offsets, j, side="left")) - 1, 0)
            end = min(stop, int(offsets[p + 1]) + 1)
            lo, hi, count = self.edges[p], self.edges[p + 1], self.counts[p]
            local = np.arange(j - offsets[p], end - offsets[p])
            values = local * ((hi - lo) / count) + lo
            if local[-1] == count:
                values[-1] = hi
            out[j - first : end - first] = values
            j = end
        return out
