"""The hoist's work on the crane over a run, for the energy balances of the hoisting tests.

The hoist pulls the rope in with the rope's force T, so it delivers the power −T l̇. T jumps
with l̈ at the hoist's breakpoints, so each step's trapezoid takes T at its start from the
right limit there (the acceleration restarted from the equations of motion), at its end from
the left limit.
"""

from __future__ import annotations

import numpy as np

from cranedyn.model.drive import D_LD
from cranedyn.solve.reference import initial_acceleration


def hoist_work(model, drive, traj) -> np.ndarray:
    """The hoist's work (J) from t = 0 to each grid point, shape (n + 1,), for a raw trajectory
    ``traj`` of ``model`` on the sampled ``drive`` (the trolley on the span throughout)."""

    def power(rows, acc, u, vel):
        points = model.points(rows, np.ones(len(rows), bool))
        return -model.outputs(acc, u, vel, points)["rope_tension"] * rows[:, D_LD]

    acc_start = traj.acc[:-1].copy()
    for k in np.flatnonzero(drive.restart):
        point = model.point(drive.start[k], True)
        acc_start[k] = initial_acceleration(model, traj.u[k], traj.vel[k], point)
    p_start = power(drive.start, acc_start, traj.u[:-1], traj.vel[:-1])
    p_end = power(drive.end, traj.acc[1:], traj.u[1:], traj.vel[1:])
    return np.concatenate([[0.0], np.cumsum(np.diff(drive.t) * (p_start + p_end) / 2)])
