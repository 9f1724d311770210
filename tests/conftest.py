"""Shared fixtures: small, fast scenarios built from the representative crane."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from hypothesis import settings

import cranedyn

# Every property test draws the same examples on every run (seeded by the test's own hash),
# and keeps no example database between runs: a failure is reproducible, not a one-off.
settings.register_profile("cranedyn", derandomize=True, database=None)
settings.load_profile("cranedyn")

EXAMPLES = Path(__file__).resolve().parents[1] / "src" / "cranedyn" / "examples"


@pytest.fixture
def qd300() -> cranedyn.Scenario:
    """The representative QD-300t/31m scenario (assumed parameters)."""
    return cranedyn.load_scenario(EXAMPLES / "qd300t31m.toml")


@pytest.fixture
def short_qd300(qd300) -> cranedyn.Scenario:
    """The same crane on a short, coarse run: for plumbing tests, not for accuracy."""
    return qd300.replace(
        {
            "simulation.dt": 0.01,
            "simulation.modes": 4,
            "motion.distance": 3.0,
            "motion.accel_time": 2.0,
        }
    )


def pytest_terminal_summary(terminalreporter):
    """Report the explorer's update latencies the browser test measured (no pass/fail)."""
    module = sys.modules.get("test_explore_browser")
    latencies = getattr(module, "LATENCIES", [])
    if latencies:
        shown = ", ".join(f"{ms:.0f} ms" for ms in latencies)
        terminalreporter.write_line(
            f"explorer update latency, slider release to redrawn readouts (QD-300t/31m): {shown}"
        )
