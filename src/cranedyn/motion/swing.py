"""The payload's swing as a move must respect it: the pendulum length at rest and its
small-angle frequency. Shapers are designed for this frequency; the analysis reports it."""

from __future__ import annotations

import math


def rope_stiffness(scenario) -> float | None:
    """Axial rope stiffness k (N/m) of an ``elastic_pendulum`` scenario, else None."""
    p = scenario.payload
    if scenario.simulation.model != "elastic_pendulum":
        return None
    if p.rope_stiffness is not None:
        return p.rope_stiffness
    return p.rope_EA / p.cable_length


def pendulum_frequency(gravity: float, cable_length: float) -> float:
    """Small-angle swing frequency ``√(g/l)`` (rad/s) for g (m/s²) and l (m)."""
    return math.sqrt(gravity / cable_length)


def swing_length(scenario) -> float:
    """Pendulum length (m) at rest: the cable length plus the static stretch of an elastic rope."""
    k = rope_stiffness(scenario)
    stretch = 0.0 if k is None else scenario.payload.mass * scenario.simulation.gravity / k
    return scenario.payload.cable_length + stretch
