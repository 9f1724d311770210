"""cranedyn: coupled dynamics of overhead cranes.

A flexible girder (simply supported Euler–Bernoulli beam in modal coordinates) carries a trolley
on a prescribed motion, and a payload swings on a cable beneath it.

>>> import cranedyn
>>> scenario = cranedyn.load_scenario("examples/qd300t31m.toml")   # doctest: +SKIP
>>> cranedyn.simulate(scenario).summary()["max_midspan_deflection_m"]  # doctest: +SKIP
"""

from .errors import CranedynError, ScenarioError, SimulationError
from .result import Result, open_result
from .runner import simulate
from .scenario import Scenario, load_scenario

__all__ = [
    "CranedynError",
    "Result",
    "Scenario",
    "ScenarioError",
    "SimulationError",
    "load_scenario",
    "open_result",
    "simulate",
]

__version__ = "0.1.0"
