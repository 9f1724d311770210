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

from dataclasses import dataclass, field

import numpy as np

from ..errors import SimulationError
from ..model.crane import CraneModel
from ..model.drive import D_A, D_GROUNDED, D_SLACK, D_V, D_X, drive_row
from .events import locate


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
class Inputs:
    """The prescribed inputs a drive row is sampled from, at any time.

    Attributes
    ----------
    motion : TrolleyMotion
        The trolley's motion.
    span : float
        Girder length L (m).
    rope : RopeLength or None
        The hoist's rope length (:mod:`cranedyn.motion.hoist`); None: it holds.
    release : (float, float) or None
        ``(time (s), mass (kg))`` of a sudden release of part of the payload.
    """

    motion: object
    span: float
    rope: object = None
    release: tuple[float, float] | None = None

    @property
    def breakpoints(self) -> np.ndarray:
        """Times (s) where any input jumps or kinks: the trolley's, the hoist's, the release."""
        times = [np.asarray(self.motion.breakpoints, float)]
        if self.rope is not None:
            times.append(np.asarray(self.rope.breakpoints, float))
        if self.release is not None:
            times.append(np.array([self.release[0]]))
        return np.unique(np.concatenate(times))

    def rows(self, t: np.ndarray, side: int) -> np.ndarray:
        """Drive rows at times ``t`` (s), shape (n, C), one-sided limits by ``side`` (-1 from
        the left, +1 from the right); the contact columns are zero (hanging, taut); the
        bridge's columns only if the motion has a bridge (a :class:`motion.CraneMotion`)."""
        t = np.asarray(t, float)
        k = self.motion.evaluate(t, side=side)
        columns = {}
        if self.rope is not None:
            r = self.rope.evaluate(t, side=side)
            columns.update(dl=r.x - self.rope.initial, ld=r.v, ldd=r.a)
        if self.release is not None:
            when, mass = self.release
            dropped = (t > when) | ((t == when) & (side > 0))
            columns["released"] = np.where(dropped, mass, 0.0)
        # A motion.CraneMotion: the bridge travels too. Without one the rows stop before the
        # bridge's columns (model.drive.PLANAR_WIDTH): a planar run samples no more for it.
        if hasattr(self.motion, "evaluate_bridge"):
            b = self.motion.evaluate_bridge(t, side=side)
            columns.update(y=b.x, yd=b.v, ydd=b.a)
        return drive_row(k.x, k.v, k.a, **columns)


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
    inputs : Inputs or None
        What the rows were sampled from: an integrator that stops inside a step (an event)
        samples the drive there.
    """

    t: np.ndarray
    start: np.ndarray
    end: np.ndarray
    on_span: np.ndarray
    restart: np.ndarray
    inputs: Inputs | None = None

    @classmethod
    def sample(
        cls,
        motion,
        t: np.ndarray,
        span: float,
        rope=None,
        release: tuple[float, float] | None = None,
    ) -> Drive:
        """Sample a :class:`~cranedyn.motion.TrolleyMotion` (and the hoist's rope length and a
        release, if given; see :class:`Inputs`) on the grid ``t`` for a span (m)."""
        inputs = Inputs(motion, span, rope, release)
        left = inputs.rows(t, side=-1)
        restart = np.isin(t[:-1], inputs.breakpoints)
        restart[0] = True
        # The one-sided limits differ only at breakpoints (the TrolleyMotion contract), so the
        # right limit is evaluated there alone: sampling is a third cheaper.
        start = left[:-1].copy()
        start[restart] = inputs.rows(t[:-1][restart], side=+1)
        return cls(
            t=t,
            start=start,
            end=left[1:],
            on_span=_on_span(motion, t, left[:, D_X], span),
            restart=restart,
            inputs=inputs,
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
    ``iterations`` (shape (n,)) counts Newton iterations per step. ``contact`` (shape
    (n + 1, 2)) is the block's contact state (grounded, slack) at each grid point (None: it
    never changes from the drive's), and ``events`` lists ``(time (s), name)`` of the events
    located inside steps.
    """

    u: np.ndarray
    vel: np.ndarray
    acc: np.ndarray
    iterations: np.ndarray
    contact: np.ndarray | None = None
    events: list = field(default_factory=list)


def initial_acceleration(model: CraneModel, u, vel, point) -> np.ndarray:
    """ü from the equations of motion at a given state (``R`` is affine in ü)."""
    m_acc, _, _ = model.jacobians(np.zeros_like(u), u, vel, point)
    return np.linalg.solve(m_acc, -model.residual(np.zeros_like(u), u, vel, point))


def with_contact(rows: np.ndarray, contact) -> np.ndarray:
    """Drive rows (shape (..., C)) with the contact columns set to ``(grounded, slack)``."""
    rows = np.array(rows, float)
    rows[..., D_GROUNDED], rows[..., D_SLACK] = contact
    return rows


def _newmark_step(model, u, vel, acc, dt, end, settings, time):
    """One Newmark step of length ``dt`` (s) from ``(u, u̇, ü)`` to the load point ``end``:
    ``(u, u̇, ü, iterations)`` at its end. ``time`` (s) names the step's end in errors."""
    gamma, beta = settings.gamma, settings.beta
    u_pred = u + dt * vel + (0.5 - beta) * dt**2 * acc
    v_pred = vel + (1 - gamma) * dt * acc
    new = acc.copy()
    count = 0
    for _ in range(settings.max_iter):
        count += 1
        u_new = u_pred + beta * dt**2 * new
        v_new = v_pred + gamma * dt * new
        r = model.residual(new, u_new, v_new, end)
        s = model.tangent(new, u_new, v_new, end, gamma * dt, beta * dt**2)
        delta = np.linalg.solve(s, -r)
        new = new + delta
        if not np.all(np.isfinite(new)):
            raise SimulationError(
                f"the solution diverged at t = {time:.6g} s (non-finite acceleration); reduce "
                "simulation.dt",
                float(time),
            )
        if model.linear or np.max(np.abs(delta)) <= settings.tol * (1 + np.max(np.abs(new))):
            break
    else:
        raise SimulationError(
            f"Newton did not converge at t = {time:.6g} s: |Δü| = "
            f"{np.max(np.abs(delta)):.3g} after {settings.max_iter} iterations; reduce "
            "simulation.dt or raise simulation.max_newton_iter",
            float(time),
        )
    return u_pred + beta * dt**2 * new, v_pred + gamma * dt * new, new, count


def event_values(model, u, vel, acc, point) -> np.ndarray:
    """The block's event functions at a state (:meth:`PayloadBlock.events`)."""
    N = model.N
    q, qd, qdd = u[:N], vel[:N], acc[:N]
    w_dd = point.phi @ qdd + model._h(q, qd, point)
    return model.block.events(w_dd, u[N:], vel[N:], acc[N:], point)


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
    one percent of the run. Events of the payload block (lift-off, a rope going slack or
    taut) are located inside the step (:func:`cranedyn.solve.events.locate`); the step is
    taken to the event, the block switches, and the rest of the step restarts there.

    Raises
    ------
    SimulationError
        When Newton does not converge within ``settings.max_iter`` or the state stops being
        finite, naming the time at which it happened.
    """
    n, dof = drive.n_steps, model.n_dof
    u_all = np.empty((n + 1, dof))
    v_all = np.empty((n + 1, dof))
    a_all = np.empty((n + 1, dof))
    contact_all = np.empty((n + 1, 2))
    iterations = np.zeros(n, dtype=np.int64)
    u, vel = np.array(u0, float), np.array(v0, float)
    acc = np.zeros(dof)
    contact = model.block.initial_contact(u[model.N :])
    u_all[0], v_all[0], contact_all[0] = u, vel, contact
    events: list[tuple[float, str]] = []
    has_events = len(model.block.EVENTS) > 0
    stride = max(1, n // 100)
    for k in range(n):
        if progress is not None and k % stride == 0:
            progress(k, n)
        on = drive.on_span[k]
        if drive.restart[k]:
            start = model.point(with_contact(drive.start[k], contact), on)
            acc = initial_acceleration(model, u, vel, start)
            if k == 0:
                a_all[0] = acc
        t0, t1 = float(drive.t[k]), float(drive.t[k + 1])
        while True:
            end = model.point(with_contact(drive.end[k], contact), on)
            step = _newmark_step(model, u, vel, acc, t1 - t0, end, settings, t1)
            iterations[k] += step[3]
            if not has_events:
                break
            c_end = float(np.max(event_values(model, *step[:3], end)))
            if not c_end > 0:
                break
            t0, contact, u, vel, acc, name = _to_event(
                model, drive, settings, (u, vel, acc), t0, t1, c_end, contact, on
            )
            events.append((t0, name))
        u, vel, acc = step[:3]
        u_all[k + 1], v_all[k + 1], a_all[k + 1] = u, vel, acc
        contact_all[k + 1] = contact
    return Trajectory(u_all, v_all, a_all, iterations, contact_all, events)


def _to_event(model, drive, settings, state, t0, t1, c_end, contact, on):
    """Take the step from ``t0`` to the event inside it, switch the block and restart:
    ``(t_event, contact, u, u̇, ü, event name)`` with ü from the equations of motion."""
    u, vel, acc = state

    def point_at(time, side, which):
        row = drive.inputs.rows(np.array([time]), side=side)[0]
        return model.point(with_contact(row, which), on)

    def condition(tau):
        end = point_at(t0 + tau, -1, contact)
        trial = _newmark_step(model, u, vel, acc, tau, end, settings, t0 + tau)
        return float(np.max(event_values(model, *trial[:3], end)))

    tau = locate(condition, t1 - t0, c_end)
    end = point_at(t0 + tau, -1, contact)
    u, vel, acc, _ = _newmark_step(model, u, vel, acc, tau, end, settings, t0 + tau)
    which = int(np.argmax(event_values(model, u, vel, acc, end)))
    contact = model.block.switch(contact, which)
    start = point_at(t0 + tau, +1, contact)
    acc = initial_acceleration(model, u, vel, start)
    return t0 + tau, contact, u, vel, acc, model.block.EVENTS[which]
