"""cranedyn: coupled dynamics of overhead cranes.

A flexible girder (simply supported Euler–Bernoulli beam in modal coordinates) carries a trolley
on a prescribed motion, and a payload swings on a cable beneath it.

>>> import cranedyn
>>> scenario = cranedyn.load_scenario("examples/qd300t31m.toml")   # doctest: +SKIP
>>> cranedyn.simulate(scenario).summary()["max_midspan_deflection_m"]  # doctest: +SKIP
"""

from typing import TYPE_CHECKING

from .errors import CranedynError, ScenarioError, SimulationError

if TYPE_CHECKING:
    from .result import Result, open_result
    from .scenario import Scenario, load_scenario
    from .solve.simulate import simulate, simulate_many

# The rest of the API is imported on first use (PEP 562), so that ``import cranedyn.cli`` and
# with it ``cranedyn --help`` do not pay for numpy, scipy and pydantic.
_LAZY = {
    "Result": "result",
    "open_result": "result",
    "simulate": "solve.simulate",
    "simulate_many": "solve.simulate",
    "Scenario": "scenario",
    "load_scenario": "scenario",
}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


__all__ = [
    "CranedynError",
    "Result",
    "Scenario",
    "ScenarioError",
    "SimulationError",
    "load_scenario",
    "open_result",
    "simulate",
    "simulate_many",
]

__version__ = "0.1.0"
