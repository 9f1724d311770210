"""``simulate``: scenario -> motion -> model -> integrator -> Result.

This module only wires the stages together; each stage lives in its own module.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .errors import numerical_failures_as_errors
from .girder import ModalGirder
from .models import build_model
from .motion import time_grid, trolley_motion
from .newmark import Drive, NewmarkSettings, Trajectory, integrate
from .result import Result
from .scenario import Scenario, load_scenario

#: integrator name -> function(model, drive, u0, v0, settings) -> Trajectory
INTEGRATORS: dict[str, Callable[..., Trajectory]] = {"reference": integrate}


def prepare(scenario: Scenario):
    """Everything an integrator needs: ``(model, drive, u0, v0, settings, motion)``."""
    sim = scenario.simulation
    motion = trolley_motion(scenario)
    duration = sim.duration if sim.duration is not None else motion.end_time
    drive = Drive.sample(
        motion, time_grid(motion.breakpoints, duration, sim.dt), scenario.girder.length
    )
    model = build_model(scenario)
    u0, v0 = model.initial_state(
        float(drive.x[0]),
        sim.initial_girder == "static",
        scenario.payload.initial_angle,
        scenario.payload.initial_rate,
    )
    settings = NewmarkSettings(
        sim.newmark_gamma, sim.newmark_beta, sim.newton_tol, sim.max_newton_iter
    )
    return model, drive, u0, v0, settings, motion


def histories(model, drive: Drive, traj: Trajectory) -> dict[str, np.ndarray]:
    """Physical time histories at the grid points from a raw trajectory."""
    # Row 0 uses the start-of-run limits; row k >= 1 the end of step k - 1.
    a = np.concatenate([drive.a_start[:1], drive.a_end])
    on = np.concatenate([drive.on_span[:1], drive.on_span])
    points = model.load_points(drive.x, drive.v, a, on)
    q = traj.u[:, : model.N]
    girder: ModalGirder = model.girder
    out = model.outputs(traj.acc, traj.u, traj.vel, points)
    return {
        "trolley_position": drive.x,
        "trolley_velocity": drive.v,
        "trolley_acceleration": a,
        "midspan_deflection": girder.deflection(q, girder.length / 2),
        "trolley_deflection": np.sum(points.phi * q, axis=-1),
        "swing_angle": out["swing_angle"],
        "swing_rate": out["swing_rate"],
        "wheel_load": out["wheel_load"],
        "rope_tension": out["rope_tension"],
        "midspan_moment": girder.moment(q, girder.length / 2),
    }


@numerical_failures_as_errors
def simulate(
    scenario: Scenario | Mapping[str, Any] | str | Path,
    progress: Callable[[int, int], None] | None = None,
) -> Result:
    """Run one scenario.

    Parameters
    ----------
    scenario
        A :class:`Scenario`, or anything :func:`load_scenario` accepts.
    progress
        Optional ``progress(done_steps, total_steps)``, called from time to time while the
        integrator runs (if it reports progress) and once at the end.

    Returns
    -------
    Result
        Time histories on the step grid, and the summary.

    Raises
    ------
    ScenarioError
        The scenario is invalid.
    SimulationError
        The integration diverged or Newton failed; the message says at what time.
    """
    scenario = load_scenario(scenario)
    model, drive, u0, v0, settings, motion = prepare(scenario)
    integrator = INTEGRATORS[getattr(scenario.simulation, "integrator", "reference")]
    # Integrators that report progress take a ``progress`` keyword; others run silently.
    reports = progress is not None and "progress" in inspect.signature(integrator).parameters
    extra = {"progress": progress} if reports else {}
    traj = integrator(model, drive, u0, v0, settings, **extra)
    if progress is not None:
        progress(drive.n_steps, drive.n_steps)
    return Result(
        scenario=scenario,
        time=drive.t,
        modal_coordinates=traj.u[:, : model.N],
        histories=histories(model, drive, traj),
        stop_time=motion.stop_time,
        stats={
            "steps": drive.n_steps,
            "newton_iterations": int(traj.iterations.sum()),
            "integrator": getattr(scenario.simulation, "integrator", "reference"),
        },
    )
