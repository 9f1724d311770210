"""The cranes the spatial tests set up, each defined once, and how the tests change them.

The 12 m crane (``CRANE``, ``BASE``): a flexible 12 m girder under a heavy 8 t payload on a
6 m rope, bending in both planes (f₁ = 4 Hz sideways), on a move that accelerates both axes:
strongly coupled. ``CRANE`` holds its numbers for the solve_ivp reference of
tests/spatial_reference.py and ``BASE`` the same crane as a scenario, the trolley's move in the
girder's plane. ``SPATIAL`` adds the bridge's travel and the spherical swing (released across
the girder too), ``LATERAL`` the girder's lateral modes to that. :func:`merged` applies such
changes, section by section, to a copy.

The 31 m girder (``GIRDER_31M``): docs/model.md's example section. The hoisting pendulum
(``HOISTING_PENDULUM``): a 10 t payload on a 20 m rope under a 5 t trolley at midspan, on a
girder so stiff (k_girder / (m g / l) > 1e8) that one mode is a rigid support.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from typing import Any

import spatial_reference as ref

CRANE = ref.Crane(
    L=12.0, E=2.1e11, rho=7850.0, A=0.02, I=2e-4, I_z=1e-4, m_c=2000.0, m_p=8000.0, g=9.81
)
CABLE = 6.0  # m


def girder(crane: ref.Crane = CRANE) -> dict[str, float]:
    """The ``[girder]`` keys of a reference crane, its vertical bending only."""
    return {
        "length": crane.L,
        "youngs_modulus": crane.E,
        "density": crane.rho,
        "area": crane.A,
        "second_moment": crane.I,
    }


#: the trolley's move, ``ref.trapezoid(2.0, 0.8, 2.0, 8.0)``: 8 m from x = 2 m at 0.8 m/s,
#: 2 s ramps
MOTION = {"profile": "constant", "start": 2.0, "max_speed": 0.8, "accel_time": 2.0, "distance": 8.0}
#: the bridge's, ``ref.trapezoid(0.0, 0.6, 1.5, 2.4)`` 0.5 s later: 2.4 m at 0.6 m/s, 1.5 s
#: ramps, from t = 0.5 s
BRIDGE = {"profile": "constant", "max_speed": 0.6, "accel_time": 1.5, "distance": 2.4,
          "start_time": 0.5}  # fmt: skip
#: the same two moves as drives of the solve_ivp reference: its own trapezoid
#: (spatial_reference.trapezoid), written apart from cranedyn's motion code, on these numbers
TROLLEY_DRIVE = ref.trapezoid(
    MOTION["start"], MOTION["max_speed"], MOTION["accel_time"], MOTION["distance"]
)
BRIDGE_DRIVE = ref.delayed(
    ref.trapezoid(0.0, BRIDGE["max_speed"], BRIDGE["accel_time"], BRIDGE["distance"]),
    BRIDGE["start_time"],
)

BASE = {
    "girder": girder(),
    "trolley": {"mass": CRANE.m_c},
    "payload": {"mass": CRANE.m_p, "cable_length": CABLE, "initial_angle": 0.05},
    "motion": MOTION,
    "simulation": {"modes": 2, "dt": 1e-3, "duration": 6.0, "initial_girder": "rest"},
}
SPATIAL = {
    "simulation": {"swing": "spherical"},
    "payload": {"initial_angle_y": -0.04, "initial_rate_y": 0.02},
    "bridge": BRIDGE,
}
LATERAL = {
    **SPATIAL,
    "girder": {"lateral_second_moment": CRANE.I_z},
    "simulation": {"swing": "spherical", "lateral_modes": 2},
}

GIRDER_31M = {
    "length": 31.0,
    "youngs_modulus": 2.06e11,
    "density": 7850.0,
    "area": 0.24,
    "second_moment": 0.3238,
}

HOISTING_PENDULUM = {
    "girder": {"length": 20.0, "youngs_modulus": 2.1e11, "density": 7850.0, "area": 0.02,
               "second_moment": 8.0e3},
    "trolley": {"mass": 5000.0},
    "payload": {"mass": 10000.0, "cable_length": 20.0, "initial_angle": 0.05},
    "motion": {"profile": "none", "start": 10.0},
}  # fmt: skip


def merged(base: Mapping[str, Any], *changes: Mapping[str, Any]) -> dict[str, Any]:
    """A deep copy of the scenario dict ``base`` with each of ``changes`` applied in turn:
    a section's keys update that section (created if absent); a section given as None is
    removed."""
    out = copy.deepcopy(dict(base))
    for change in changes:
        for section, keys in change.items():
            if keys is None:
                out.pop(section, None)
            else:
                out.setdefault(section, {}).update(copy.deepcopy(keys))
    return out
