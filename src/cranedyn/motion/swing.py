"""The payload's swing as a move must respect it: the pendulum length at rest and its
small-angle frequency. Shapers are designed for this frequency; the analysis reports it."""

from __future__ import annotations

import math


def rope_stiffness(scenario) -> float | None:
    """Axial rope stiffness k (N/m) at t = 0 of an ``elastic_pendulum`` scenario (n EA / l with
    ``payload.rope_falls`` = n), else None."""
    p = scenario.payload
    if scenario.simulation.model != "elastic_pendulum":
        return None
    if p.rope_stiffness is not None:
        return p.rope_stiffness
    return p.rope_falls * p.rope_EA / p.cable_length


def pendulum_frequency(gravity: float, cable_length: float) -> float:
    """Small-angle swing frequency ``√(g/l)`` (rad/s) for g (m/s²) and l (m)."""
    return math.sqrt(gravity / cable_length)


def swing_length(scenario) -> float:
    """Pendulum length (m) at rest: the cable length plus the static stretch of an elastic rope."""
    k = rope_stiffness(scenario)
    stretch = 0.0 if k is None else scenario.payload.mass * scenario.simulation.gravity / k
    return scenario.payload.cable_length + stretch


def free_swing_amplitude(
    angle: float, rate: float, length: float, gravity: float, support_rate: float = 0.0
) -> float:
    """Amplitude A (rad) of the free swing that follows the state ``(angle, rate)``.

    From the energy of the nonlinear pendulum on a support at rest (exact there)::

        1 − cos A = 1 − cos θ + l θ̇² / (2 g) − Ẇ θ̇ sin θ / g

    with θ (rad), θ̇ (rad/s), l = ``length`` (m), g = ``gravity`` (m/s²) and Ẇ =
    ``support_rate`` (m/s, downward positive) the vertical speed of the support: the girder
    under the trolley. With the girder at rest Ẇ = 0. When it still vibrates, its vertical
    motion exchanges energy with the swing at the girder's frequency; the Ẇ term is the
    payload's kinetic-energy cross term ``−m_p l Ẇ θ̇ sin θ``, the part of that exchange which
    oscillates with Ẇ, so what is left of it averages out over the girder's fast vibration.
    A swing with the energy to go over the top (``1 − cos A > 2``) gets A = π.
    """
    energy = (
        2.0 * math.sin(angle / 2) ** 2  # 1 − cos θ without cancellation at small angles
        + length * rate**2 / (2.0 * gravity)
        - support_rate * rate * math.sin(angle) / gravity
    )
    return 2.0 * math.asin(min(1.0, math.sqrt(max(energy, 0.0) / 2.0)))


def cable_length_at(scenario, time: float | None = None) -> float:
    """The unstretched cable length (m) at ``time`` (s; None: at rest before the move).

    The cable length is constant today; a hoist's length schedule replaces this one function,
    and every shaper designed "at the current length" follows it.
    """
    return scenario.payload.cable_length
