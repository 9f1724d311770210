"""Lift-off, slack rope and release written out again, independently of cranedyn's models.

A vertical system with the trolley standing at x0: the girder's N sine modes q, the trolley
mass m_c riding on them, and the payload at the absolute depth z (m, downward) on a rope of
unstretched length l(t) and stiffness k(t) = n EA / l(t) (or a fixed k). The rope's stretch is
the trolley-to-load distance minus l, ``e = z − W − l``, and it pulls only when taut:
``T = k e + c ė`` for e > 0, else 0. While the load rests on the floor z is fixed; it lifts off
when T reaches m_p g. With Newton's second law for each body (not Lagrange, not the payload
blocks):

    girder:  m_b (q̈ + 2ζω q̇ + ω² q) = φ (m_c (g − Ẅ) + T),   Ẅ = φᵀq̈
    payload: m_p z̈ = m_p g − T                                   (in the air)

integrated by ``scipy.integrate.solve_ivp`` (DOP853) with terminal events at lift-off and at
every change between taut and slack, restarted from the event state.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp


@dataclass
class VerticalCrane:
    """Parameters (SI) of the vertical lift-off system."""

    span: float
    EI: float
    rho_A: float
    modes: int
    x0: float
    m_c: float
    m_p: float
    g: float
    l0: float
    speed: float  # hook speed, + raising
    accel_time: float  # constant acceleration from rest to ``speed``
    EA: float | None = None  # k = falls EA / l(t) ...
    k_fixed: float | None = None  # ... or a fixed k
    falls: int = 1
    c: float = 0.0
    zeta: float = 0.0
    slack: float = 0.0
    grounded: bool = True
    release_mass: float = 0.0
    release_time: float = np.inf

    def __post_init__(self):
        i = np.arange(1, self.modes + 1)
        self.phi = np.sin(i * np.pi * self.x0 / self.span)
        self.m_b = self.rho_A * self.span / 2
        self.omega = (i * np.pi / self.span) ** 2 * np.sqrt(self.EI / self.rho_A)
        n = self.modes
        mass = self.m_b * np.eye(n) + self.m_c * np.outer(self.phi, self.phi)
        self.mass_inv = np.linalg.inv(mass)

    def length(self, t):
        """l(t), l̇(t): rest, constant acceleration for accel_time, then constant speed."""
        a = self.speed / self.accel_time
        if t <= 0:
            return self.l0, 0.0
        if t <= self.accel_time:
            return self.l0 - a * t * t / 2, -a * t
        return self.l0 - self.speed * (t - self.accel_time / 2), -self.speed

    def stiffness(self, t):
        if self.k_fixed is not None:
            return self.k_fixed
        return self.falls * self.EA / self.length(t)[0]

    def mass(self, t):
        return self.m_p - (self.release_mass if t >= self.release_time else 0.0)

    def rope(self, t, y, taut):
        """Stretch e (m) and force T (N) for the state y = [q, q̇, z, ż]."""
        n = self.modes
        q, qd, z, zd = y[:n], y[n : 2 * n], y[2 * n], y[2 * n + 1]
        l, ld = self.length(t)
        e = z - self.phi @ q - l
        ed = zd - self.phi @ qd - ld
        return e, (self.stiffness(t) * e + self.c * ed) if taut else 0.0

    def rhs(self, t, y, grounded, taut):
        n = self.modes
        q, qd = y[:n], y[n : 2 * n]
        _, force = self.rope(t, y, taut)
        load = self.phi * (self.m_c * self.g + force)
        qdd = self.mass_inv @ (
            load - self.m_b * (2 * self.zeta * self.omega * qd + self.omega**2 * q)
        )
        zdd = 0.0 if grounded else self.g - force / self.mass(t)
        return np.concatenate([qd, qdd, [y[2 * n + 1], zdd]])

    def initial(self):
        """Girder static under m_c g (grounded) or under m_c g + m_p g (hanging)."""
        n = self.modes
        weight = self.m_c * self.g + (0.0 if self.grounded else self.m_p * self.g)
        q0 = self.phi * weight / (self.m_b * self.omega**2)
        stretch = -self.slack if self.grounded else self.m_p * self.g / self.stiffness(0.0)
        z0 = self.phi @ q0 + self.l0 + stretch
        return np.concatenate([q0, np.zeros(n), [z0, 0.0]])

    def solve(self, duration, max_step=np.inf, rtol=1e-11, atol=1e-13):
        """Integrate to ``duration``; returns times, states, rope forces and the lift-off time."""
        y = self.initial()
        t0, grounded = 0.0, self.grounded
        taut = self.rope(0.0, y, True)[0] > 0
        ts, ys, flags = [], [], []
        lift_off = None
        stops = sorted({self.accel_time, self.release_time, duration} - {np.inf})
        while t0 < duration * (1 - 1e-14):
            stop = next(s for s in stops if s > t0 * (1 + 1e-15) + 1e-15)

            # solve_ivp passes ``args`` to the events too
            def slack_event(t, y, grounded, taut):
                return self.rope(t, y, True)[0]

            slack_event.terminal = True
            slack_event.direction = -1 if taut else 1

            def lift_event(t, y, grounded, taut):
                return self.rope(t, y, taut)[1] - self.mass(t) * self.g

            lift_event.terminal = True
            lift_event.direction = 1
            events = [slack_event] + ([lift_event] if grounded and taut else [])
            sol = solve_ivp(
                self.rhs, (t0, stop), y, method="DOP853", args=(grounded, taut),
                events=events, rtol=rtol, atol=atol, max_step=max_step, dense_output=False,
            )  # fmt: skip
            ts.append(sol.t)
            ys.append(sol.y.T)
            flags.append(np.full(sol.t.size, taut))
            y, t0 = sol.y[:, -1].copy(), float(sol.t[-1])
            if sol.status == 1:
                if len(sol.t_events) > 1 and sol.t_events[1].size:
                    grounded, lift_off = False, float(sol.t_events[1][0])
                else:
                    taut = not taut
        t = np.concatenate(ts)
        states = np.concatenate(ys)
        taut_flags = np.concatenate(flags)
        force = np.array(
            [self.rope(ti, yi, fi)[1] for ti, yi, fi in zip(t, states, taut_flags, strict=True)]
        )
        return t, states, force, lift_off
