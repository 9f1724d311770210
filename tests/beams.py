"""A load crossing a simply supported beam at constant speed: the classical moving-load case.

The scenario dictionary of the validation tests that put the crane's moving load on a plain
beam (moving force, moving mass, design quantities), and the beam of Frýba's tables:
L. Frýba, *Vibration of Solids and Structures under Moving Loads* (1972/1999), §1.3.
"""

from __future__ import annotations

from typing import Any

import numpy as np

# Frýba's moving-force beam. His tabulated dynamic amplification (max dynamic / static
# midspan deflection) is about 1.258 at α = 0.25 and 1.705 at α = 0.5, with the speed ratio
# α = v / v_cr and v_cr = ω_1 L / π.
L, E, RHO, A, I = 20.0, 2.1e11, 7850.0, 0.05, 0.01
EI, MU = E * I, RHO * A
OMEGA_1 = (np.pi / L) ** 2 * np.sqrt(EI / MU)  # rad/s, the beam's fundamental frequency
G = 9.81  # m/s²
P = 1.0e5  # N, carried as (m_c + m_p) g


def crossing(
    *,
    length: float,
    youngs_modulus: float,
    density: float,
    area: float,
    second_moment: float,
    load_mass: float,
    speed: float,
    model: str,
    modes: int,
    dt: float,
    crossings: float = 1.0,
    gravity: float = G,
    integrator: str | None = None,
) -> dict[str, Any]:
    """Scenario dict: a beam at rest, the load entering at x = 0 at ``speed`` (m/s).

    ``load_mass`` (kg) is split evenly between trolley and payload (the force and mass models
    move m_c + m_p as one body); the run lasts ``crossings`` crossing times L / v (s).
    ``integrator`` None leaves the scenario's default.
    """
    simulation = {
        "model": model,
        "modes": modes,
        "dt": dt,
        "duration": crossings * length / speed,
        "gravity": gravity,
        "initial_girder": "rest",
    }
    if integrator is not None:
        simulation["integrator"] = integrator
    half = load_mass / 2
    return {
        "girder": {
            "length": length,
            "youngs_modulus": youngs_modulus,
            "density": density,
            "area": area,
            "second_moment": second_moment,
        },
        "trolley": {"mass": half},
        "payload": {"mass": half, "cable_length": 1.0},
        "motion": {"profile": "uniform", "start": 0.0, "max_speed": speed, "distance": length},
        "simulation": simulation,
    }


def fryba_crossing(
    alpha: float,
    *,
    model: str = "force",
    modes: int = 9,
    steps_per_period: int = 800,
    exits: float = 1.5,
    integrator: str | None = None,
) -> dict[str, Any]:
    """Frýba's beam crossed by P at the speed ratio ``alpha``, for ``exits`` crossing times,
    with ``steps_per_period`` steps per fundamental period."""
    return crossing(
        length=L,
        youngs_modulus=E,
        density=RHO,
        area=A,
        second_moment=I,
        load_mass=P / G,
        speed=alpha * OMEGA_1 * L / np.pi,
        model=model,
        modes=modes,
        dt=2 * np.pi / OMEGA_1 / steps_per_period,
        crossings=exits,
        integrator=integrator,
    )
