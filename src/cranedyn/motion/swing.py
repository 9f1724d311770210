"""The payload's swing as a move must respect it: the pendulum length at rest and its
small-angle frequency. Shapers are designed for this frequency; the analysis reports it."""

from __future__ import annotations

import math


def rope_stiffness(scenario, length: float | None = None) -> float | None:
    """Axial rope stiffness k (N/m) of an ``elastic_pendulum`` scenario at the rope length
    ``length`` (m; default ``payload.cable_length``, the length at t = 0): a fixed
    ``payload.rope_stiffness``, or n EA / l with ``payload.rope_falls`` = n. None for the other
    models."""
    p = scenario.payload
    if scenario.simulation.model != "elastic_pendulum":
        return None
    if p.rope_stiffness is not None:
        return p.rope_stiffness
    return p.rope_falls * p.rope_EA / (p.cable_length if length is None else length)


def pendulum_frequency(gravity: float, cable_length: float) -> float:
    """Small-angle swing frequency ``√(g/l)`` (rad/s) for g (m/s²) and l (m)."""
    return math.sqrt(gravity / cable_length)


def swing_length(scenario, time: float | None = None) -> float:
    """Pendulum length (m) at rest: the cable length at ``time`` (s; None: t = 0, before any
    hoisting; :func:`cable_length_at`) plus the static stretch of an elastic rope there."""
    length = cable_length_at(scenario, time)
    k = rope_stiffness(scenario, length)
    stretch = 0.0 if k is None else scenario.payload.mass * scenario.simulation.gravity / k
    return length + stretch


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
    """The unstretched cable length (m) at ``time`` (s; None: at rest before the move, t = 0):
    the hoist's rope length l(t) (:func:`cranedyn.motion.hoist.rope_length`; the constant
    ``payload.cable_length`` without a hoist). The residual swing and every shaper designed
    "at the current length" read the length here."""
    p = scenario.payload
    hoist = getattr(scenario, "hoist", None)
    if time is None or hoist is None or hoist.profile == "none":
        return p.cable_length
    from .hoist import rope_length

    return float(rope_length(scenario).evaluate(float(time), side=+1).x)
