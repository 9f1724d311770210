"""The coupled equations of motion: residual and Jacobians of each crane model.

Every model writes its equations as a residual ``R(ü, u, u̇; t) = 0`` in the unknowns ``u``
(the girder's modal coordinates q, shape (N,), followed by the swing angle θ for the pendulum)
and provides the three Jacobians ``∂R/∂ü``, ``∂R/∂u̇`` and ``∂R/∂u`` that Newton's method needs.
The integrator knows nothing else about cranes.

With ``v = ẋ_c``, ``a = ẍ_c`` and φ, φ', φ'' evaluated at the trolley (see :mod:`girder`)::

    Ẅ = φᵀq̈ + h,   h = 2v φ'ᵀq̇ + (a φ' + v² φ'')ᵀq          (girder acceleration under the trolley)
    girder:  m_b (q̈ + 2ζω q̇ + ω² q) = φ P
    P = m (g − Ẅ) + m_p l (θ̈ sinθ + θ̇² cosθ)                 (wheel load, m = m_c + m_p)
    payload: m_p l [l θ̈ + a cosθ + (g − Ẅ) sinθ] = 0        (row scaled by m_p l: symmetric mass)

``mass`` drops θ (payload fixed under the trolley, P = m (g − Ẅ)) and ``force`` also drops the
girder inertia under the load (P = m g).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .girder import ModalGirder


@dataclass(frozen=True)
class LoadPoint:
    """The girder's mode shapes at the trolley, and the trolley's speed and acceleration.

    ``phi, dphi, ddphi`` are φ (1), φ' (1/m), φ'' (1/m²), shape (N,) or (n, N) for a batch;
    ``v`` (m/s) and ``a`` (m/s²) are scalars or shape (n,).
    """

    phi: np.ndarray
    dphi: np.ndarray
    ddphi: np.ndarray
    v: np.ndarray | float
    a: np.ndarray | float

    @property
    def on_span(self) -> np.ndarray | bool:
        return np.any(self.phi != 0, axis=-1)


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Dot product over the last axis (works for single states and for batches)."""
    return np.sum(a * b, axis=-1)


class CraneModel:
    """Base class: the girder, the masses, and what every model shares.

    Parameters
    ----------
    girder : ModalGirder
    trolley_mass, payload_mass : float
        m_c and m_p (kg).
    cable_length : float
        l (m).
    gravity : float
        g (m/s²).
    """

    name: str = ""
    #: True when R is affine in (ü, u̇, u): one Newton iteration is then exact.
    linear: bool = True

    def __init__(self, girder: ModalGirder, trolley_mass, payload_mass, cable_length, gravity):
        self.girder = girder
        self.m_c, self.m_p, self.l, self.g = trolley_mass, payload_mass, cable_length, gravity
        self.m = trolley_mass + payload_mass
        self.m_b = girder.modal_mass
        self.omega = girder.omega
        self.zeta = girder.damping_ratio
        self.N = girder.modes

    @property
    def n_dof(self) -> int:
        return self.N

    def load_point(self, x: float, v: float, a: float, on_span: bool) -> LoadPoint:
        """Mode shapes at the trolley position ``x`` (m) with speed ``v`` and acceleration ``a``."""
        phi, dphi, ddphi = self.girder.shapes(x, on_span)
        return LoadPoint(phi, dphi, ddphi, v, a)

    def load_points(self, x, v, a, on_span) -> LoadPoint:
        """Batched :meth:`load_point` for arrays of shape (n,)."""
        k = self.girder.wavenumbers
        kx = np.multiply.outer(np.asarray(x, float), k)
        on = np.asarray(on_span, bool)[:, None]
        return LoadPoint(
            np.where(on, np.sin(kx), 0.0),
            np.where(on, k * np.cos(kx), 0.0),
            np.where(on, -(k**2) * np.sin(kx), 0.0),
            np.asarray(v, float),
            np.asarray(a, float),
        )

    # -- pieces shared by the models -------------------------------------------------------
    def _girder_elastic(self, qdd, qd, q):
        """``m_b (q̈ + 2ζω q̇ + ω² q)`` (N), shape (..., N)."""
        return self.m_b * (qdd + 2 * self.zeta * self.omega * qd + self.omega**2 * q)

    def _h(self, q, qd, p: LoadPoint):
        """Velocity-dependent part of the girder acceleration under the trolley (m/s²)."""
        v, a = np.asarray(p.v)[..., None], np.asarray(p.a)[..., None]
        return _dot(2 * v * p.dphi, qd) + _dot(a * p.dphi + v**2 * p.ddphi, q)

    def release_load(self, angle: float, rate: float) -> float:
        """Wheel load P (N) at the release of the payload at ``angle`` θ₀ (rad) with ``rate``
        θ̇₀ (rad/s), with the trolley at rest (the move starts at t = 0) and the girder still
        (Ẅ = 0). The ``static`` initial girder is in equilibrium under it, so the equations of
        motion give the girder no acceleration at t = 0. Here: the weight m g; a swinging
        payload loads the girder through the vertical part of the rope tension instead."""
        return self.m * self.g

    def initial_coordinates(
        self, x0: float, static: bool, angle: float = 0.0, rate: float = 0.0
    ) -> np.ndarray:
        """Girder coordinates q at t = 0 (m): static under :meth:`release_load` at ``x0``
        (m), or zero."""
        if not static:
            return np.zeros(self.N)
        return self.girder.static_coordinates(self.release_load(angle, rate), x0)

    def initial_state(self, x0: float, static: bool, angle: float, rate: float):
        """``(u0, u̇0)`` at t = 0; the girder starts with zero velocity."""
        q0 = self.initial_coordinates(x0, static, angle, rate)
        return q0, np.zeros(self.N)

    # -- the contract ----------------------------------------------------------------------
    def residual(self, acc, u, vel, p: LoadPoint) -> np.ndarray:
        """R (N for girder rows, N m for the swing row), shape (n_dof,)."""
        raise NotImplementedError

    def jacobians(self, acc, u, vel, p: LoadPoint):
        """``(∂R/∂ü, ∂R/∂u̇, ∂R/∂u)``, each shape (n_dof, n_dof)."""
        raise NotImplementedError

    def tangent(self, acc, u, vel, p: LoadPoint, dt_gamma: float, dt2_beta: float):
        """Newmark tangent ``∂R/∂ü + γΔt ∂R/∂u̇ + βΔt² ∂R/∂u``, shape (n_dof, n_dof)."""
        m_acc, c, k = self.jacobians(acc, u, vel, p)
        return m_acc + dt_gamma * c + dt2_beta * k

    def outputs(self, acc, u, vel, p: LoadPoint) -> dict[str, np.ndarray]:
        """Physical outputs for a batch of states (arrays of shape (n, n_dof)).

        Returns arrays of shape (n,): ``swing_angle`` (rad), ``swing_rate`` (rad/s),
        ``wheel_load`` (N, zero while the trolley is off the span) and ``rope_tension`` (N).
        """
        raise NotImplementedError


class MovingForce(CraneModel):
    """A constant force m g moving along the girder: no inertia of the load."""

    name = "force"

    def residual(self, acc, u, vel, p):
        return self._girder_elastic(acc, vel, u) - p.phi * self.m * self.g

    def jacobians(self, acc, u, vel, p):
        return (
            self.m_b * np.eye(self.N),
            np.diag(self.m_b * 2 * self.zeta * self.omega),
            np.diag(self.m_b * self.omega**2),
        )

    def outputs(self, acc, u, vel, p):
        n = np.shape(u)[0]
        on = p.on_span
        return {
            "swing_angle": np.zeros(n),
            "swing_rate": np.zeros(n),
            "wheel_load": np.where(on, self.m * self.g, 0.0),
            "rope_tension": np.full(n, self.m_p * self.g),
        }


class MovingMass(CraneModel):
    """Trolley and payload as one moving mass m (the paper's "without swing")."""

    name = "mass"

    def residual(self, acc, u, vel, p):
        w_dd = _dot(p.phi, acc) + self._h(u, vel, p)
        return self._girder_elastic(acc, vel, u) - p.phi * self.m * (self.g - w_dd)

    def jacobians(self, acc, u, vel, p):
        m_acc = self.m_b * np.eye(self.N) + self.m * np.outer(p.phi, p.phi)
        c = np.diag(self.m_b * 2 * self.zeta * self.omega) + self.m * np.outer(
            p.phi, 2 * p.v * p.dphi
        )
        k = np.diag(self.m_b * self.omega**2) + self.m * np.outer(
            p.phi, p.a * p.dphi + p.v**2 * p.ddphi
        )
        return m_acc, c, k

    def outputs(self, acc, u, vel, p):
        w_dd = _dot(p.phi, acc) + self._h(u, vel, p)
        n = np.shape(u)[0]
        return {
            "swing_angle": np.zeros(n),
            "swing_rate": np.zeros(n),
            "wheel_load": np.where(p.on_span, self.m * (self.g - w_dd), 0.0),
            "rope_tension": self.m_p * (self.g - w_dd),
        }


class Pendulum(CraneModel):
    """The full model: moving trolley mass with the payload swinging on a rigid cable."""

    name = "pendulum"
    linear = False

    @property
    def n_dof(self) -> int:
        return self.N + 1

    def release_load(self, angle, rate):
        """``m_c g + T₀ cos θ₀`` with the rope tension ``T₀ = m_p (g cos θ₀ + l θ̇₀²)`` of a
        payload released at θ₀, θ̇₀ under a trolley and girder at rest."""
        tension = self.m_p * (self.g * np.cos(angle) + self.l * rate**2)
        return self.m_c * self.g + tension * np.cos(angle)

    def initial_state(self, x0, static, angle, rate):
        q0 = self.initial_coordinates(x0, static, angle, rate)
        return np.append(q0, angle), np.append(np.zeros(self.N), rate)

    def residual(self, acc, u, vel, p):
        N, mp, l, g = self.N, self.m_p, self.l, self.g
        q, th, qd, thd, qdd, thdd = u[:N], u[N], vel[:N], vel[N], acc[:N], acc[N]
        s, c = np.sin(th), np.cos(th)
        w_dd = p.phi @ qdd + self._h(q, qd, p)
        load = self.m * (g - w_dd) + mp * l * (thdd * s + thd**2 * c)
        r = np.empty(N + 1)
        r[:N] = self._girder_elastic(qdd, qd, q) - p.phi * load
        r[N] = mp * l * (l * thdd + p.a * c + (g - w_dd) * s)
        return r

    def jacobians(self, acc, u, vel, p):
        N, mp, l, g, m = self.N, self.m_p, self.l, self.g, self.m
        q, th, qd, thd, qdd, thdd = u[:N], u[N], vel[:N], vel[N], acc[:N], acc[N]
        s, c = np.sin(th), np.cos(th)
        w_dd = p.phi @ qdd + self._h(q, qd, p)
        dh_dqd = 2 * p.v * p.dphi
        dh_dq = p.a * p.dphi + p.v**2 * p.ddphi
        n = N + 1
        m_acc, cm, k = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
        m_acc[:N, :N] = self.m_b * np.eye(N) + m * np.outer(p.phi, p.phi)
        m_acc[:N, N] = m_acc[N, :N] = -mp * l * s * p.phi
        m_acc[N, N] = mp * l**2
        cm[:N, :N] = np.diag(self.m_b * 2 * self.zeta * self.omega) + m * np.outer(p.phi, dh_dqd)
        cm[:N, N] = -p.phi * mp * l * 2 * thd * c
        cm[N, :N] = -mp * l * s * dh_dqd
        k[:N, :N] = np.diag(self.m_b * self.omega**2) + m * np.outer(p.phi, dh_dq)
        k[:N, N] = -p.phi * mp * l * (thdd * c - thd**2 * s)
        k[N, :N] = -mp * l * s * dh_dq
        k[N, N] = mp * l * (-p.a * s + (g - w_dd) * c)
        return m_acc, cm, k

    def outputs(self, acc, u, vel, p):
        N, mp, l, g = self.N, self.m_p, self.l, self.g
        th, thd, thdd = u[:, N], vel[:, N], acc[:, N]
        s, c = np.sin(th), np.cos(th)
        w_dd = _dot(p.phi, acc[:, :N]) + self._h(u[:, :N], vel[:, :N], p)
        load = self.m * (g - w_dd) + mp * l * (thdd * s + thd**2 * c)
        return {
            "swing_angle": th,
            "swing_rate": thd,
            "wheel_load": np.where(p.on_span, load, 0.0),
            "rope_tension": mp * (g * c - p.a * s - w_dd * c + l * thd**2),
        }


class ElasticPendulum(CraneModel):
    """The payload on an elastic rope: an axial spring with radial stretch and swing.

    Unknowns ``u = [q; s; θ]``: the girder's modal coordinates, the rope's stretch s (m) beyond
    its unstretched length l, and the swing angle θ. With ``ρ = l + s``, the payload sits at
    ``(x_c + ρ sinθ, W + ρ cosθ)``; the rope stores ``½ k s²`` and dissipates ``½ c ṡ²``.
    Lagrange's equations (derived symbolically in the test suite) give::

        girder:  m_b (q̈ + 2ζω q̇ + ω² q) = φ P
        P = m (g − Ẅ) − m_p (s̈ cosθ − 2ṡθ̇ sinθ − ρθ̈ sinθ − ρθ̇² cosθ)   (= m_c (g − Ẅ) + T cosθ)
        stretch: m_p (s̈ − ρθ̇² + a sinθ + (Ẅ − g) cosθ) + k s + c ṡ = 0
        swing:   m_p ρ (ρθ̈ + 2ṡθ̇ + a cosθ + (g − Ẅ) sinθ) = 0      (row scaled by m_p ρ)

    with the rope tension ``T = k s + c ṡ``. The rows are scaled so that ``∂R/∂ü`` is
    symmetric. Without swing (θ ≡ 0) this is the classical moving oscillator: a sprung mass m_p
    on a spring k, riding with the unsprung mass m_c.

    Parameters
    ----------
    girder, trolley_mass, payload_mass, cable_length, gravity
        As :class:`CraneModel`; ``cable_length`` is the unstretched length l (m).
    rope_stiffness : float
        Axial stiffness k (N/m).
    rope_damping : float
        Axial viscous damping c (N s/m).
    """

    name = "elastic_pendulum"
    linear = False

    def __init__(
        self,
        girder,
        trolley_mass,
        payload_mass,
        cable_length,
        gravity,
        rope_stiffness: float = 1e12,
        rope_damping: float = 0.0,
    ):
        super().__init__(girder, trolley_mass, payload_mass, cable_length, gravity)
        self.k, self.c = rope_stiffness, rope_damping

    @staticmethod
    def scenario_options(scenario) -> dict[str, float]:
        """The rope's ``rope_stiffness`` (k = EA / l unless given) and ``rope_damping``."""
        p = scenario.payload
        k = p.rope_stiffness if p.rope_stiffness is not None else p.rope_EA / p.cable_length
        return {"rope_stiffness": k, "rope_damping": p.rope_damping}

    @property
    def n_dof(self) -> int:
        return self.N + 2

    def release_stretch(self, angle: float, rate: float) -> float:
        """Rope stretch s (m) in radial balance at the release, ``k s = m_p (g cosθ₀ +
        (l + s) θ̇₀²)`` (no stretching acceleration, trolley and girder at rest)."""
        mp = self.m_p
        return mp * (self.g * np.cos(angle) + self.l * rate**2) / (self.k - mp * rate**2)

    def release_load(self, angle, rate):
        """``m_c g + T₀ cos θ₀`` with the rope tension ``T₀ = k s`` of :meth:`release_stretch`."""
        return self.m_c * self.g + self.k * self.release_stretch(angle, rate) * np.cos(angle)

    def initial_state(self, x0, static, angle, rate):
        """The stretch of :meth:`release_stretch`; girder static under :meth:`release_load`."""
        q0 = self.initial_coordinates(x0, static, angle, rate)
        stretch = self.release_stretch(angle, rate)
        return np.concatenate([q0, [stretch, angle]]), np.concatenate([np.zeros(self.N), [0, rate]])

    def _split(self, acc, u, vel):
        N = self.N
        return (
            u[..., :N], u[..., N], u[..., N + 1],
            vel[..., :N], vel[..., N], vel[..., N + 1],
            acc[..., :N], acc[..., N], acc[..., N + 1],
        )  # fmt: skip

    def _load(self, w_dd, rho, s, c, sd, sdd, thd, thdd):
        """Wheel load P (N)."""
        mp = self.m_p
        return self.m * (self.g - w_dd) - mp * (
            sdd * c - 2 * sd * thd * s - rho * thdd * s - rho * thd**2 * c
        )

    def residual(self, acc, u, vel, p):
        N, mp, g = self.N, self.m_p, self.g
        q, st, th, qd, std, thd, qdd, stdd, thdd = self._split(acc, u, vel)
        s, c = np.sin(th), np.cos(th)
        rho = self.l + st
        w_dd = p.phi @ qdd + self._h(q, qd, p)
        r = np.empty(N + 2)
        r[:N] = self._girder_elastic(qdd, qd, q) - p.phi * self._load(
            w_dd, rho, s, c, std, stdd, thd, thdd
        )
        r[N] = mp * (stdd - rho * thd**2 + p.a * s + (w_dd - g) * c) + self.k * st + self.c * std
        r[N + 1] = mp * rho * (rho * thdd + 2 * std * thd + p.a * c + (g - w_dd) * s)
        return r

    def jacobians(self, acc, u, vel, p):
        N, mp, g, m = self.N, self.m_p, self.g, self.m
        q, st, th, qd, std, thd, qdd, stdd, thdd = self._split(acc, u, vel)
        s, c = np.sin(th), np.cos(th)
        rho = self.l + st
        w_dd = p.phi @ qdd + self._h(q, qd, p)
        dh_dqd = 2 * p.v * p.dphi
        dh_dq = p.a * p.dphi + p.v**2 * p.ddphi
        S, T = N, N + 1  # rows/columns of the stretch and the swing
        n = N + 2
        ma, cm, k = np.zeros((n, n)), np.zeros((n, n)), np.zeros((n, n))
        # girder rows: R_q = m_b(...) − φ P
        ma[:N, :N] = self.m_b * np.eye(N) + m * np.outer(p.phi, p.phi)
        ma[:N, S] = p.phi * mp * c
        ma[:N, T] = -p.phi * mp * rho * s
        cm[:N, :N] = np.diag(self.m_b * 2 * self.zeta * self.omega) + m * np.outer(p.phi, dh_dqd)
        cm[:N, S] = -p.phi * 2 * mp * thd * s
        cm[:N, T] = -p.phi * mp * (2 * std * s + 2 * rho * thd * c)
        k[:N, :N] = np.diag(self.m_b * self.omega**2) + m * np.outer(p.phi, dh_dq)
        k[:N, S] = -p.phi * mp * (thdd * s + thd**2 * c)
        k[:N, T] = -p.phi * mp * (stdd * s + 2 * std * thd * c + rho * thdd * c - rho * thd**2 * s)
        # stretch row
        ma[S, :N] = mp * c * p.phi
        ma[S, S] = mp
        cm[S, :N] = mp * c * dh_dqd
        cm[S, S] = self.c
        cm[S, T] = -2 * mp * rho * thd
        k[S, :N] = mp * c * dh_dq
        k[S, S] = self.k - mp * thd**2
        k[S, T] = mp * (p.a * c - (w_dd - g) * s)
        # swing row: m_p ρ F
        force = rho * thdd + 2 * std * thd + p.a * c + (g - w_dd) * s
        ma[T, :N] = -mp * rho * s * p.phi
        ma[T, T] = mp * rho**2
        cm[T, :N] = -mp * rho * s * dh_dqd
        cm[T, S] = 2 * mp * rho * thd
        cm[T, T] = 2 * mp * rho * std
        k[T, :N] = -mp * rho * s * dh_dq
        k[T, S] = mp * (force + rho * thdd)
        k[T, T] = mp * rho * (-p.a * s + (g - w_dd) * c)
        return ma, cm, k

    def outputs(self, acc, u, vel, p):
        q, st, th, qd, std, thd, qdd, stdd, thdd = self._split(acc, u, vel)
        s, c = np.sin(th), np.cos(th)
        w_dd = _dot(p.phi, qdd) + self._h(q, qd, p)
        load = self._load(w_dd, self.l + st, s, c, std, stdd, thd, thdd)
        return {
            "swing_angle": th,
            "swing_rate": thd,
            "wheel_load": np.where(p.on_span, load, 0.0),
            "rope_tension": self.k * st + self.c * std,
        }


MODELS: dict[str, type[CraneModel]] = {
    cls.name: cls for cls in (MovingForce, MovingMass, Pendulum, ElasticPendulum)
}


def build_model(scenario) -> CraneModel:
    """The model a scenario asks for (``simulation.model``)."""
    cls = MODELS[scenario.simulation.model]
    # Models with parameters of their own (the elastic rope's) read them from the scenario.
    options = getattr(cls, "scenario_options", lambda _: {})(scenario)
    return cls(
        ModalGirder.from_scenario(scenario),
        scenario.trolley.mass,
        scenario.payload.mass,
        scenario.payload.cable_length,
        scenario.simulation.gravity,
        **options,
    )
