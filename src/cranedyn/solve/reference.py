"""Newmark-β time integration with Newton iterations: the readable reference implementation.

Each step solves ``R(ü_{n+1}) = 0`` for the new acceleration, with
``u_{n+1} = ũ + βΔt² ü_{n+1}``, ``u̇_{n+1} = ṽ + γΔt ü_{n+1}`` and the predictors
``ũ = u_n + Δt u̇_n + (½ − β)Δt² ü_n``, ``ṽ = u̇_n + (1 − γ)Δt ü_n``. Newton uses the exact
tangent ``S = ∂R/∂ü + γΔt ∂R/∂u̇ + βΔt² ∂R/∂u``, so it converges to the exact solution of the
equations of motion, not to a lagged linearisation.

At a breakpoint of the trolley motion (a jump or kink in its acceleration, or the trolley
crossing a support) the acceleration is restarted from the equations of motion with the
one-sided limit of the new step. Without this, a jump in ``a(t)`` inside a step makes the
trapezoidal velocity update first order; with it, every step sees smooth data and the method
keeps its second order.

This module is the reference that faster kernels are tested against; it favours clarity.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import SimulationError
from ..model.crane import CraneModel
from ..model.drive import D_A, D_V, D_X, drive_row


@dataclass(frozen=True)
class NewmarkSettings:
    """Newmark parameters and Newton controls.

    ``gamma`` and ``beta`` (1): the Newmark parameters (½, ¼ is average acceleration, second
    order, unconditionally stable for linear problems). ``tol`` (1): Newton stops when the
    acceleration update satisfies ``‖Δü‖∞ <= tol (1 + ‖ü‖∞)``. ``max_iter``: the cap per step.
    """

    gamma: float = 0.5
    beta: float = 0.25
    tol: float = 1e-10
    max_iter: int = 25

    #: the order of accuracy the method promises (measured in the test suite)
    @property
    def order(self) -> int:
        return 2 if self.gamma == 0.5 else 1


@dataclass(frozen=True)
class Drive:
    """The prescribed inputs sampled on the time grid, as drive rows of named columns.

    Attributes
    ----------
    t : ndarray, shape (n + 1,)
        Step boundaries (s), with every motion breakpoint among them.
    start, end : ndarray, shape (n, C)
        The drive row (:data:`cranedyn.model.drive.DRIVE_COLUMNS`) of step k at its start
        (right limit at t_k) and at its end (left limit at t_{k+1}). Continuous columns (the
        trolley's x and v) agree across a step boundary; the others may jump at a breakpoint.
    on_span : ndarray of bool, shape (n,)
        Whether the trolley is on the girder during step k.
    restart : ndarray of bool, shape (n,)
        Whether step k starts at a breakpoint, so its initial acceleration must be recomputed.
    """

    t: np.ndarray
    start: np.ndarray
    end: np.ndarray
    on_span: np.ndarray
    restart: np.ndarray

    @classmethod
    def sample(cls, motion, t: np.ndarray, span: float) -> Drive:
        """Sample a :class:`~cranedyn.motion.TrolleyMotion` on the grid ``t`` for a span (m)."""
        left = motion.evaluate(t, side=-1)
        restart = np.isin(t[:-1], motion.breakpoints)
        restart[0] = True
        # The one-sided limits differ only at breakpoints (the TrolleyMotion contract), so the
        # right limit is evaluated there alone: sampling is a third cheaper.
        a_start = left.a[:-1].copy()
        a_start[restart] = motion.evaluate(t[:-1][restart], side=+1).a
        start_bridge, end_bridge = (), ()
        # A motion.CraneMotion: the bridge travels too. Without it the rows are the trolley's
        # alone (model.drive.TROLLEY_WIDTH), so a planar run samples and reads no more.
        if hasattr(motion, "evaluate_bridge"):
            bridge = motion.evaluate_bridge(t, side=-1)
            b_start = bridge.a[:-1].copy()
            b_start[restart] = motion.evaluate_bridge(t[:-1][restart], side=+1).a
            start_bridge = bridge.x[:-1], bridge.v[:-1], b_start
            end_bridge = bridge.x[1:], bridge.v[1:], bridge.a[1:]
        start = drive_row(left.x[:-1], left.v[:-1], a_start, *start_bridge)
        end = drive_row(left.x[1:], left.v[1:], left.a[1:], *end_bridge)
        return cls(
            t=t,
            start=start,
            end=end,
            on_span=_on_span(motion, t, left.x, span),
            restart=restart,
        )

    @property
    def n_steps(self) -> int:
        return len(self.t) - 1

    def at_points(self, column: int) -> np.ndarray:
        """One column at the grid points, shape (n + 1,): row 0 from the first step's start,
        point k >= 1 from the end of step k - 1."""
        return np.concatenate([self.start[:1, column], self.end[:, column]])

    @property
    def x(self) -> np.ndarray:
        """Trolley position (m) at the grid points, shape (n + 1,)."""
        return self.at_points(D_X)

    @property
    def v(self) -> np.ndarray:
        """Trolley speed (m/s) at the grid points, shape (n + 1,)."""
        return self.at_points(D_V)

    @property
    def a_start(self) -> np.ndarray:
        """Trolley acceleration (m/s²) at the start of each step, shape (n,)."""
        return self.start[:, D_A]

    @property
    def a_end(self) -> np.ndarray:
        """Trolley acceleration (m/s²) at the end of each step, shape (n,)."""
        return self.end[:, D_A]


def _on_span(motion, t: np.ndarray, x: np.ndarray, span: float) -> np.ndarray:
    """Whether the trolley is on the girder (0 < x < L) in the middle of each step.

    A motion that never turns back (``motion.monotone``) is between its step-end positions
    in the middle of the step, so only the steps with an end off the open span need their
    midpoint evaluated: for a move on the span, none.
    """
    inside = (x > 0) & (x < span)
    if getattr(motion, "monotone", False):
        on = inside[:-1] & inside[1:]
        unsure = ~on
    else:
        on = np.zeros(len(t) - 1, dtype=bool)
        unsure = np.ones(len(t) - 1, dtype=bool)
    if unsure.any():
        middle = motion.evaluate(((t[:-1] + t[1:]) / 2)[unsure]).x
        on[unsure] = (middle > 0) & (middle < span)
    return on


def output_rows(n_steps: int, every: int) -> np.ndarray:
    """Grid indices kept in decimated output: 0, every, 2 every, ..., and always n_steps."""
    rows = np.arange(0, n_steps + 1, every)
    return rows if rows[-1] == n_steps else np.append(rows, n_steps)


@dataclass
class Trajectory:
    """Raw integrator output at the step boundaries.

    ``u, vel, acc`` have shape (n + 1, n_dof); row k is the state at ``t[k]`` (for ``acc``, the
    left limit, i.e. the value that ends step k - 1; row 0 is the initial acceleration).
    ``iterations`` (shape (n,)) counts Newton iterations per step.
    """

    u: np.ndarray
    vel: np.ndarray
    acc: np.ndarray
    iterations: np.ndarray


def initial_acceleration(model: CraneModel, u, vel, point) -> np.ndarray:
    """ü from the equations of motion at a given state (``R`` is affine in ü)."""
    m_acc, _, _ = model.jacobians(np.zeros_like(u), u, vel, point)
    return np.linalg.solve(m_acc, -model.residual(np.zeros_like(u), u, vel, point))


def integrate(
    model: CraneModel,
    drive: Drive,
    u0: np.ndarray,
    v0: np.ndarray,
    settings: NewmarkSettings,
    progress=None,
) -> Trajectory:
    """Integrate the model over the drive's grid from the state ``(u0, v0)``.

    ``progress``, if given, is called as ``progress(done_steps, total_steps)`` about every
    one percent of the run.

    Raises
    ------
    SimulationError
        When Newton does not converge within ``settings.max_iter`` or the state stops being
        finite, naming the time at which it happened.
    """
    n, dof = drive.n_steps, model.n_dof
    gamma, beta = settings.gamma, settings.beta
    u_all = np.empty((n + 1, dof))
    v_all = np.empty((n + 1, dof))
    a_all = np.empty((n + 1, dof))
    iterations = np.zeros(n, dtype=np.int64)
    u, vel = np.array(u0, float), np.array(v0, float)
    acc = np.zeros(dof)
    u_all[0], v_all[0] = u, vel
    stride = max(1, n // 100)
    for k in range(n):
        if progress is not None and k % stride == 0:
            progress(k, n)
        if drive.restart[k]:
            start = model.point(drive.start[k], drive.on_span[k])
            acc = initial_acceleration(model, u, vel, start)
            if k == 0:
                a_all[0] = acc
        dt = drive.t[k + 1] - drive.t[k]
        u_pred = u + dt * vel + (0.5 - beta) * dt**2 * acc
        v_pred = vel + (1 - gamma) * dt * acc
        end = model.point(drive.end[k], drive.on_span[k])
        new = acc.copy()
        for it in range(1, settings.max_iter + 1):
            u_new = u_pred + beta * dt**2 * new
            v_new = v_pred + gamma * dt * new
            r = model.residual(new, u_new, v_new, end)
            s = model.tangent(new, u_new, v_new, end, gamma * dt, beta * dt**2)
            delta = np.linalg.solve(s, -r)
            new = new + delta
            iterations[k] = it
            if not np.all(np.isfinite(new)):
                raise SimulationError(
                    f"the solution diverged at t = {drive.t[k + 1]:.6g} s (non-finite "
                    "acceleration); reduce simulation.dt",
                    float(drive.t[k + 1]),
                )
            if model.linear or np.max(np.abs(delta)) <= settings.tol * (1 + np.max(np.abs(new))):
                break
        else:
            raise SimulationError(
                f"Newton did not converge at t = {drive.t[k + 1]:.6g} s: |Δü| = "
                f"{np.max(np.abs(delta)):.3g} after {settings.max_iter} iterations; reduce "
                "simulation.dt or raise simulation.max_newton_iter",
                float(drive.t[k + 1]),
            )
        acc = new
        u = u_pred + beta * dt**2 * acc
        vel = v_pred + gamma * dt * acc
        u_all[k + 1], v_all[k + 1], a_all[k + 1] = u, vel, acc
    return Trajectory(u_all, v_all, a_all, iterations)
