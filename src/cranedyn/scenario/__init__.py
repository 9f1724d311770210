"""The scenario: its schema (pydantic), loading from TOML or a dict, and the checks that every
field and the move it describes are usable, before anything is simulated."""

from .schema import Scenario, load_scenario, load_stored_scenario

__all__ = ["Scenario", "load_scenario", "load_stored_scenario"]
