"""The crane's equations: the girder's modal rows and one payload block, assembled.

The unknowns are ``u = [q; y]``: the girder's modal coordinates q, shape (N,), followed by the
payload block's own k unknowns y (none for ``force`` and ``mass``, θ for ``pendulum``, the
stretch and θ for ``elastic_pendulum``; :mod:`.payloads`). The model writes the equations as a
residual ``R(ü, u, u̇; t) = 0`` and provides the three Jacobians ``∂R/∂ü``, ``∂R/∂u̇`` and
``∂R/∂u`` that Newton's method needs; the integrator knows nothing else about cranes.

With ``v = ẋ_c``, ``a = ẍ_c`` and φ, φ', φ'' evaluated at the trolley (see :mod:`.girder`)::

    Ẅ = φᵀq̈ + h,   h = 2v φ'ᵀq̇ + (a φ' + v² φ'')ᵀq          (girder acceleration under the trolley)
    girder:  m_b (q̈ + 2ζω q̇ + ω² q) − φ P(Ẅ, y, ẏ, ÿ) = 0     (P: the block's wheel load)
    block:   r(Ẅ, y, ẏ, ÿ; drive) = 0                        (k rows)

so every coupling of the girder to the payload passes through φ: in the Jacobians it is the
rank-one terms ``φ (∂P/∂Ẅ) bᵀ``, the columns ``φ ∂P/∂y`` and the rows ``(∂r/∂Ẅ) bᵀ``, which the
compiled kernel solves in O(N).
"""

from __future__ import annotations

import numpy as np

from .drive import D_X, LoadPoint, drive_row
from .girder import ModalGirder
from .payloads import (
    BLOCKS,
    ElasticRopeBlock,
    ForceBlock,
    MassBlock,
    PayloadBlock,
    PendulumBlock,
    SphericalElasticRopeBlock,
    SphericalPendulumBlock,
)

__all__ = [
    "CraneModel",
    "ElasticPendulum",
    "LoadPoint",
    "MODELS",
    "MovingForce",
    "MovingMass",
    "Pendulum",
    "SphericalElasticPendulum",
    "SphericalPendulum",
    "build_model",
]


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Dot product over the last axis (works for single states and for batches)."""
    return np.sum(a * b, axis=-1)


class CraneModel:
    """The girder and one payload block.

    Parameters
    ----------
    girder : ModalGirder
    block : PayloadBlock
    """

    def __init__(self, girder: ModalGirder, block: PayloadBlock):
        self.girder, self.block = girder, block
        self.m_b = girder.modal_mass
        self.omega = girder.omega
        self.zeta = girder.damping_ratios  # ζ_i, shape (N,)
        self.N = girder.modes

    # The block's masses and name, as the model's (the kernel and the outputs read them here).
    name = property(lambda self: self.block.name)
    linear = property(lambda self: self.block.linear)
    m = property(lambda self: self.block.m)
    m_c = property(lambda self: self.block.m_c)
    m_p = property(lambda self: self.block.m_p)
    l = property(lambda self: self.block.l)
    g = property(lambda self: self.block.g)

    @property
    def n_dof(self) -> int:
        return self.N + self.block.size

    # -- the load point -----------------------------------------------------------------------
    def point(self, drive: np.ndarray, on_span: bool) -> LoadPoint:
        """The load point for one drive row (:data:`~.drive.DRIVE_COLUMNS`, shape (C,))."""
        phi, dphi, ddphi = self.girder.shapes(drive[D_X], on_span)
        return LoadPoint(phi, dphi, ddphi, drive)

    def points(self, drive: np.ndarray, on_span) -> LoadPoint:
        """Batched :meth:`point` for drive rows of shape (n, C)."""
        k = self.girder.wavenumbers
        kx = np.multiply.outer(drive[:, D_X], k)
        on = np.asarray(on_span, bool)[:, None]
        return LoadPoint(
            np.where(on, np.sin(kx), 0.0),
            np.where(on, k * np.cos(kx), 0.0),
            np.where(on, -(k**2) * np.sin(kx), 0.0),
            drive,
        )

    def load_point(self, x: float, v: float, a: float, on_span: bool) -> LoadPoint:
        """Mode shapes at the trolley position ``x`` (m) with speed ``v`` and acceleration ``a``."""
        return self.point(drive_row(x, v, a), on_span)

    def load_points(self, x, v, a, on_span) -> LoadPoint:
        """Batched :meth:`load_point` for arrays of shape (n,)."""
        return self.points(drive_row(x, v, a), on_span)

    # -- the girder's rows ------------------------------------------------------------------
    def _girder_elastic(self, qdd, qd, q):
        """``m_b (q̈ + 2ζω q̇ + ω² q)`` (N), shape (..., N)."""
        return self.m_b * (qdd + 2 * self.zeta * self.omega * qd + self.omega**2 * q)

    def _h(self, q, qd, p: LoadPoint):
        """Velocity-dependent part of the girder acceleration under the trolley (m/s²)."""
        v, a = np.asarray(p.v)[..., None], np.asarray(p.a)[..., None]
        return _dot(2 * v * p.dphi, qd) + _dot(a * p.dphi + v**2 * p.ddphi, q)

    def _split(self, acc, u, vel):
        """``(q, q̇, q̈, y, ẏ, ÿ)``: the girder's and the block's parts of a state."""
        N = self.N
        q, qd, qdd = u[..., :N], vel[..., :N], acc[..., :N]
        return q, qd, qdd, u[..., N:], vel[..., N:], acc[..., N:]

    # -- the contract --------------------------------------------------------------------------
    def release_load(self, angle: float, rate: float) -> float:
        """Wheel load P (N) at the release of the payload at ``angle`` θ₀ (rad) with ``rate``
        θ̇₀ (rad/s), with the trolley at rest (the move starts at t = 0) and the girder still
        (Ẅ = 0): the block's :meth:`~.payloads.PayloadBlock.release_load`. The ``static``
        initial girder is in equilibrium under it, so the equations of motion give the girder
        no acceleration at t = 0."""
        return self.block.release_load(angle, rate)

    def initial_coordinates(
        self, x0: float, static: bool, angle: float = 0.0, rate: float = 0.0
    ) -> np.ndarray:
        """Girder coordinates q at t = 0 (m): static under :meth:`release_load` at ``x0``
        (m), or zero."""
        if not static:
            return np.zeros(self.N)
        return self.girder.static_coordinates(self.release_load(angle, rate), x0)

    def initial_state(self, x0: float, static: bool, angle: float, rate: float):
        """``(u0, u̇0)`` at t = 0: the girder at rest (:meth:`initial_coordinates`), and the
        block's :meth:`~.payloads.PayloadBlock.initial_state`."""
        y0, yd0 = self.block.initial_state(angle, rate)
        q0 = self.initial_coordinates(x0, static, angle, rate)
        return np.concatenate([q0, y0]), np.concatenate([np.zeros(self.N), yd0])

    def residual(self, acc, u, vel, p: LoadPoint) -> np.ndarray:
        """R (N for the girder rows, the block's units for its rows), shape (n_dof,)."""
        q, qd, qdd, y, yd, ydd = self._split(acc, u, vel)
        w_dd = p.phi @ qdd + self._h(q, qd, p)
        load = self.block.load(w_dd, y, yd, ydd, p)
        return np.concatenate(
            [
                self._girder_elastic(qdd, qd, q) - p.phi * load,
                self.block.residual(w_dd, y, yd, ydd, p),
            ]
        )

    def jacobians(self, acc, u, vel, p: LoadPoint):
        """``(∂R/∂ü, ∂R/∂u̇, ∂R/∂u)``, each shape (n_dof, n_dof)."""
        N = self.N
        q, qd, qdd, y, yd, ydd = self._split(acc, u, vel)
        w_dd = p.phi @ qdd + self._h(q, qd, p)
        d = self.block.partials(w_dd, y, yd, ydd, p)
        # dẄ/dq̈, dẄ/dq̇, dẄ/dq
        w_q = (p.phi, 2 * p.v * p.dphi, p.a * p.dphi + p.v**2 * p.ddphi)
        girder = (
            self.m_b * np.eye(N),
            np.diag(self.m_b * 2 * self.zeta * self.omega),
            np.diag(self.m_b * self.omega**2),
        )
        out = []
        for own, wq, load_y, res_y in zip(girder, w_q, d.load_y, d.res_y, strict=True):
            j = np.zeros((self.n_dof, self.n_dof))
            j[:N, :N] = own - d.load_w * np.outer(p.phi, wq)
            j[:N, N:] = -np.outer(p.phi, load_y)
            j[N:, :N] = np.outer(d.res_w, wq)
            j[N:, N:] = res_y
            out.append(j)
        return tuple(out)

    def tangent(self, acc, u, vel, p: LoadPoint, dt_gamma: float, dt2_beta: float):
        """Newmark tangent ``∂R/∂ü + γΔt ∂R/∂u̇ + βΔt² ∂R/∂u``, shape (n_dof, n_dof)."""
        m_acc, c, k = self.jacobians(acc, u, vel, p)
        return m_acc + dt_gamma * c + dt2_beta * k

    def outputs(self, acc, u, vel, p: LoadPoint) -> dict[str, np.ndarray]:
        """Physical outputs for a batch of states (arrays of shape (n, n_dof)).

        Returns arrays of shape (n,): ``swing_angle`` (rad), ``swing_rate`` (rad/s),
        ``wheel_load`` (N, zero while the trolley is off the span) and ``rope_tension`` (N).
        """
        q, qd, qdd, y, yd, ydd = self._split(acc, u, vel)
        w_dd = _dot(p.phi, qdd) + self._h(q, qd, p)
        out = self.block.outputs(w_dd, y, yd, ydd, p)
        out["wheel_load"] = np.where(p.on_span, out["wheel_load"], 0.0)
        return out


class _Named(CraneModel):
    """A crane model built from the classic arguments (girder, masses, cable length, g)."""

    block_type: type[PayloadBlock] = PayloadBlock

    def __init__(self, girder, trolley_mass, payload_mass, cable_length, gravity, *args, **kw):
        block = self.block_type(trolley_mass, payload_mass, cable_length, gravity, *args, **kw)
        super().__init__(girder, block)


class MovingForce(_Named):
    """A constant force m g moving along the girder: no inertia of the load."""

    block_type = ForceBlock


class MovingMass(_Named):
    """Trolley and payload as one moving mass m (the paper's "without swing")."""

    block_type = MassBlock


class Pendulum(_Named):
    """The full model: moving trolley mass with the payload swinging on a rigid cable."""

    block_type = PendulumBlock


class ElasticPendulum(_Named):
    """The payload on an elastic rope (:class:`~.payloads.ElasticRopeBlock`): unknowns
    ``u = [q; s; θ]``; arguments as the block's, after the girder."""

    block_type = ElasticRopeBlock
    k = property(lambda self: self.block.k)
    c = property(lambda self: self.block.c)

    def release_stretch(self, angle: float, rate: float) -> float:
        """The block's :meth:`~.payloads.ElasticRopeBlock.release_stretch` (m)."""
        return self.block.release_stretch(angle, rate)


class SphericalPendulum(_Named):
    """The payload swinging in two planes on a rigid cable
    (:class:`~.payloads.SphericalPendulumBlock`): unknowns ``u = [q; θx; θy]``."""

    block_type = SphericalPendulumBlock


class SphericalElasticPendulum(ElasticPendulum):
    """The payload on an elastic rope swinging in two planes
    (:class:`~.payloads.SphericalElasticRopeBlock`): unknowns ``u = [q; s; θx; θy]``."""

    block_type = SphericalElasticRopeBlock


#: simulation.model -> the payload block of its spherical swing (``simulation.swing``)
SPHERICAL_BLOCKS = {
    "pendulum": SphericalPendulumBlock.name,
    "elastic_pendulum": SphericalElasticRopeBlock.name,
}


#: payload block name -> crane model; one per payload block
MODELS: dict[str, type[_Named]] = {
    cls.block_type.name: cls
    for cls in (
        MovingForce,
        MovingMass,
        Pendulum,
        ElasticPendulum,
        SphericalPendulum,
        SphericalElasticPendulum,
    )
}


def build_model(scenario) -> CraneModel:
    """The model a scenario asks for (``simulation.model``): the girder and its block."""
    name = scenario.simulation.model
    if scenario.simulation.swing == "spherical":  # the swing in two planes
        name = SPHERICAL_BLOCKS[name]
    block = BLOCKS[name]
    # Blocks with parameters of their own (the elastic rope's) read them from the scenario.
    options = block.scenario_options(scenario)
    masses = (
        scenario.trolley.mass,
        scenario.payload.mass,
        scenario.payload.cable_length,
        scenario.simulation.gravity,
    )
    girder = ModalGirder.from_scenario(scenario)
    if scenario.simulation.lateral_modes:  # the girder bends sideways too (model/lateral.py)
        from .lateral import LateralCraneModel, lateral_girder

        return LateralCraneModel(girder, block(*masses, **options), lateral_girder(scenario))
    if name in MODELS:  # the named classes, for the attributes they add (ElasticPendulum.k)
        return MODELS[name](girder, *masses, **options)
    return CraneModel(girder, block(*masses, **options))
