"""Exceptions raised by cranedyn.

Every error a user can cause carries a single-line message that names the offending field,
the bad value, what is allowed and the unit, so the CLI can print it verbatim.
"""

from __future__ import annotations


class CranedynError(Exception):
    """Base class of every error cranedyn raises on purpose."""


class ScenarioError(CranedynError, ValueError):
    """The scenario (file, dictionary or table) is invalid."""


class SimulationError(CranedynError, RuntimeError):
    """The time integration failed (divergence or Newton non-convergence).

    Attributes
    ----------
    time : float
        Simulated time (s) at which the failure happened.
    """

    def __init__(self, message: str, time: float):
        super().__init__(message)
        self.time = time
