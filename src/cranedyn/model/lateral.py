"""Lateral (horizontal) bending of the girder, in the bridge's moving frame.

With ``simulation.lateral_modes = N_l > 0`` the girder also bends sideways:
``v(x, t) = Σ_{j=1..N_l} ψ_j(x) r_j(t)`` (positive toward +y), ``ψ_j = sin(jπx/L)``, the same
sine modes as the vertical ones, each with the modal mass ``m_b = ρAL/2`` and the frequency
``ω_zj = (jπ/L)² √(EI_z/ρA)`` (``girder.lateral_second_moment`` = I_z). Three loads bend it:

- the girder's own inertia in the accelerating bridge: ``−ρA Ÿ`` per metre, on mode j the
  generalised force ``−ρA Ÿ ∫ψ_j dx = −m_b Ÿ c_j`` with ``c_j = 4/(jπ)`` for odd j, 0 for even;
- the trolley's inertia and the rope's horizontal pull, both through the lateral wheel force
  ``H`` (the horizontal force of the trolley on the girder, +y) at the trolley.

The trolley rides on the bending girder, so it moves across by ``Y + V`` with ``V = ψᵀr``
under it, and the payload swings from there: the spherical block sees the trolley's lateral
acceleration ``b = Ÿ + V̈``, ``V̈ = ψᵀr̈ + 2v ψ'ᵀṙ + (aψ' + v²ψ'')ᵀr``, where the laterally rigid
girder gives it Ÿ. Lagrange's equation of lateral mode j is then::

    m_b (r̈_j + 2ζ_j ω_zj ṙ_j + ω_zj² r_j) + m_b c_j Ÿ − ψ_j H = 0,
    H = −m b − m_p (l (cos θy θ̈y − sin θy θ̇y²) + 2 l̇ cos θy θ̇y + l̈ sin θy)
                                                     (= T sin θy − m_c b on solutions)

with ``m = m_c + m_p``; the wheel load P and the swing rows are the spherical block's with
``b`` in place of Ÿ (P does not depend on b). The unknowns are ``u = [q; θx, θy; r]``: the
lateral coordinates come after the block's, so everything that reads q and the block's
unknowns reads them where it did. The coupling is again rank one per modal set: in the
Jacobians the terms ``ψ (∂H/∂b) ψ_bᵀ``, the columns ``ψ ∂H/∂y`` and the rows ``(∂r/∂b) ψ_bᵀ``.

The lateral modes take the girder's damping in the same way as the vertical ones, mode by mode
(one ratio, a ratio per mode number, or Rayleigh's α, β at the lateral frequencies).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .crane import CraneModel, _dot
from .drive import D_X, D_YDD, DRIVE_COLUMNS, LoadPoint
from .girder import ModalGirder
from .payloads import SphericalPendulumBlock


def lateral_girder(scenario) -> ModalGirder | None:
    """The girder's lateral modal basis (EI_z, N_l modes), or None: laterally rigid."""
    from ..scenario.damping import damping_ratios, modal_frequencies

    n = scenario.simulation.lateral_modes
    if not n:
        return None
    g = scenario.girder
    rigidity, mu = g.youngs_modulus * g.lateral_second_moment, g.density * g.area
    zeta = damping_ratios(g, modal_frequencies(g.length, rigidity, mu, n))
    return ModalGirder(g.length, rigidity, mu, n, tuple(float(z) for z in zeta))


def inertia_factors(modes: int) -> np.ndarray:
    """``c_j = ∫₀ᴸ ψ_j dx / (L/2) = 2(1 − (−1)ʲ)/(jπ)`` (1), shape (modes,): the girder's
    distributed inertia under Ÿ loads mode j with ``−m_b c_j Ÿ``."""
    j = np.arange(1, modes + 1)
    return 2.0 * (1.0 - (-1.0) ** j) / (j * np.pi)


def uniform_load_missing(lateral: ModalGirder) -> float:
    """``L²/8 − Σ_j c_j sin(jπ/2) / k_j²`` (m²): the midspan moment per N/m of a uniform load
    that the N_l modes leave out (the exact ``wL²/8`` less the modes' static series
    ``w Σ c_j sin(k_j L/2)/k_j²``; ``c_j`` of :func:`inertia_factors`, ``k_j = jπ/L``)."""
    k = lateral.wavenumbers
    series = inertia_factors(lateral.modes) * np.sin(k * lateral.length / 2) / k**2
    return lateral.length**2 / 8 - float(np.sum(series))


def lateral_midspan_moment(lateral: ModalGirder, r, force, trolley_position, bridge_acceleration):
    """The girder's horizontal bending moment at midspan (N m, + when it bends the girder
    toward +y: tension on its +y face), with the static correction of the truncated modes.

    The modal moment ``EI_z Σ k_j² sin(k_j L/2) r_j`` plus the static part the N_l modes miss
    of each load (the mode-acceleration method, as the vertical moment's
    :func:`cranedyn.model.design.corrected_moment`): of the lateral wheel force H at the
    trolley, ``H [M_exact − M_N]``, and of the girder's own inertia, the uniform load
    ``w = −ρA Ÿ``, ``w`` × :func:`uniform_load_missing`.

    Parameters
    ----------
    lateral : ModalGirder
        The lateral modal basis (EI_z).
    r : ndarray, shape (n, N_l)
        Lateral modal coordinates (m).
    force, trolley_position, bridge_acceleration : ndarray, shape (n,)
        H (N), x_c (m) and Ÿ (m/s²).
    """
    from .design import corrected_moment

    w = -lateral.mass_per_length * np.asarray(bridge_acceleration, dtype=float)
    point = corrected_moment(lateral, r, lateral.length / 2, force, trolley_position)
    return point + w * uniform_load_missing(lateral)


def lateral_design_summary(result, summary: dict) -> dict:
    """The horizontal and biaxial bending stress keys of a spatial run's summary (Pa; None on
    a laterally rigid girder or without the section moduli).

    ``max_lateral_midspan_stress_Pa``: ``summary["max_lateral_midspan_moment_Nm"]`` (over every
    step) over ``girder.lateral_section_modulus`` W_z. ``max_midspan_biaxial_stress_Pa``: the
    largest ``|M_v|/W + |M_l|/W_z`` at one instant over the kept rows, the stress at the
    midspan section's corner where both bending stresses add: M_v the design vertical moment
    (the corrected midspan moment, plus the self-weight's with ``girder.include_self_weight``;
    W at midspan, :func:`~cranedyn.model.design.midspan_modulus`), M_l the
    ``lateral_midspan_moment`` history."""
    from .design import design_histories, midspan_modulus, self_weight_midspan

    sc = result.scenario
    out = {"max_lateral_midspan_stress_Pa": None, "max_midspan_biaxial_stress_Pa": None}
    w_z, lateral = sc.girder.lateral_section_modulus, result.histories.get("lateral_midspan_moment")
    if not sc.simulation.lateral_modes or w_z is None:
        return out
    out["max_lateral_midspan_stress_Pa"] = summary["max_lateral_midspan_moment_Nm"] / w_z
    w = midspan_modulus(sc)
    if w is None or lateral is None:
        return out
    vertical = design_histories(result)["midspan_moment_corrected"]
    if sc.girder.include_self_weight:
        vertical = vertical + self_weight_midspan(sc)[1]
    out["max_midspan_biaxial_stress_Pa"] = float(
        np.max(np.abs(vertical) / w + np.abs(lateral) / w_z)
    )
    return out


def lateral_wheel_force(block: SphericalPendulumBlock, y, yd, ydd, p: LoadPoint):
    """``H = −m b − m_p (l (cos θy θ̈y − sin θy θ̇y²) + 2 l̇ cos θy θ̇y + l̈ sin θy)`` (N): the
    horizontal force of the trolley on the girder (+y), m_p ÿ of the payload relative to the
    trolley added to m b, for the trolley's lateral acceleration ``b = p.bridge_acceleration``
    (m/s²) and the rope's l(t) of ``p``; batched like the block's ``load``."""
    l, ld, ldd, mp = block.rope(p)
    sy, cy = np.sin(y[..., 1]), np.cos(y[..., 1])
    dy, ay = yd[..., 1], ydd[..., 1]
    relative = l * (cy * ay - sy * dy**2) + 2 * ld * cy * dy + ldd * sy
    return -(block.m_c + mp) * p.bridge_acceleration - mp * relative


def bridge_drive_force(girder_mass: float, bridge_acceleration, lateral_force, vibration=0.0):
    """The force (N) the bridge drive delivers along the runway: the rate of change of the
    y-momentum of everything it carries,

        F = m_girder Ÿ + ∫ρA v̈ dx − H = m_girder Ÿ + m_b Σ_j c_j r̈_j + m_c b − T sin θy

    the girder at Ÿ, its lateral vibration in the bridge's frame (``vibration`` =
    ``m_b Σ c_j r̈_j`` in N; 0 on a laterally rigid girder), and the trolley's horizontal force on
    the girder ``H`` (``lateral_force``, N, :func:`lateral_wheel_force`: the trolley at
    b = Ÿ + V̈ and the rope's pull). Arrays broadcast."""
    return girder_mass * np.asarray(bridge_acceleration) + vibration - np.asarray(lateral_force)


def lateral_partials(block: SphericalPendulumBlock, y, yd, ydd, p: LoadPoint):
    """``(∂H/∂b, (∂H/∂ÿ, ∂H/∂ẏ, ∂H/∂y), ∂r/∂b)`` at one state: H of
    :func:`lateral_wheel_force`, r the block's rows (only θy's row holds b, as ``b cos θy``)."""
    l, ld, ldd, mp = block.rope(p)
    k = mp * l
    sy, cy = np.sin(y[1]), np.cos(y[1])
    dy, ay = yd[1], ydd[1]
    h_y = (
        np.array([0.0, -k * cy]),
        np.array([0.0, 2 * k * sy * dy - 2 * mp * ld * cy]),
        np.array([0.0, k * (sy * ay + cy * dy**2) + mp * (2 * ld * sy * dy - ldd * cy)]),
    )
    return -(block.m_c + mp), h_y, np.array([0.0, k * cy])


class LateralCraneModel(CraneModel):
    """The girder bending in both planes and the spherical block: unknowns
    ``u = [q (N); θx, θy; r (N_l)]``.

    Parameters
    ----------
    girder : ModalGirder
        The vertical modal basis.
    block : SphericalPendulumBlock or SphericalElasticRopeBlock
    lateral : ModalGirder
        The lateral modal basis (EI_z; the same span and ρA).
    """

    def __init__(self, girder: ModalGirder, block: SphericalPendulumBlock, lateral: ModalGirder):
        super().__init__(girder, block)
        self.lateral = lateral
        self.NL = lateral.modes
        self.omega_z = lateral.omega
        self.zeta_z = lateral.damping_ratios
        self.c_inertia = inertia_factors(self.NL)

    @property
    def n_dof(self) -> int:
        return self.N + self.block.size + self.NL

    def _lateral_split(self, acc, u, vel):
        """``(r, ṙ, r̈)``: the lateral coordinates of a state."""
        o = self.N + self.block.size
        return u[..., o:], vel[..., o:], acc[..., o:]

    def _split(self, acc, u, vel):
        q, qd, qdd, y, yd, ydd = super()._split(acc, u, vel)
        k = self.block.size
        return q, qd, qdd, y[..., :k], yd[..., :k], ydd[..., :k]

    def _lateral_shapes(self, p: LoadPoint):
        """``(ψ, 2vψ', aψ' + v²ψ'')`` at the trolley, zero off the span; each (..., N_l)."""
        k = self.lateral.wavenumbers
        kx = np.multiply.outer(np.asarray(p.drive[..., D_X]), k)
        on = np.asarray(p.on_span)[..., None]
        psi = np.where(on, np.sin(kx), 0.0)
        dpsi = np.where(on, k * np.cos(kx), 0.0)
        ddpsi = np.where(on, -(k**2) * np.sin(kx), 0.0)
        v, a = np.asarray(p.v)[..., None], np.asarray(p.a)[..., None]
        return psi, 2 * v * dpsi, a * dpsi + v**2 * ddpsi

    def _lateral_point(self, p: LoadPoint, v_dd) -> LoadPoint:
        """``p`` with the trolley's lateral acceleration ``Ÿ + V̈`` in the drive column Ÿ: what
        the block reads as b."""
        rows = np.asarray(p.drive, dtype=float)  # rows without the bridge's columns: Ÿ = 0
        drive = np.zeros((*rows.shape[:-1], len(DRIVE_COLUMNS)))
        drive[..., : rows.shape[-1]] = rows
        drive[..., D_YDD] += v_dd
        return dataclasses.replace(p, drive=drive)

    def _lateral_acceleration(self, acc, u, vel, p: LoadPoint):
        r, rd, rdd = self._lateral_split(acc, u, vel)
        psi, hq, hk = self._lateral_shapes(p)
        return _dot(psi, rdd) + _dot(hq, rd) + _dot(hk, r), psi

    def _wheel_force(self, y, yd, ydd, pl: LoadPoint):
        """H (N): the block's own (the elastic rope's ``lateral_force``) or
        :func:`lateral_wheel_force`; ``pl`` carries the trolley's lateral acceleration."""
        if hasattr(self.block, "lateral_force"):
            return self.block.lateral_force(y, yd, ydd, pl)
        return lateral_wheel_force(self.block, y, yd, ydd, pl)

    def _wheel_force_partials(self, y, yd, ydd, pl: LoadPoint):
        """:func:`lateral_partials` of :meth:`_wheel_force`."""
        if hasattr(self.block, "lateral_partials"):
            return self.block.lateral_partials(y, yd, ydd, pl)
        return lateral_partials(self.block, y, yd, ydd, pl)

    # -- the contract --------------------------------------------------------------------------
    def release_lateral_force(self, angle: float, rate: float) -> float:
        """H (N) at the release, trolley and bridge at rest: the rope's pull ``T₀ sin θy₀``."""
        block = self.block
        if hasattr(block, "release_lateral_force"):  # the elastic rope's (its own stretch)
            return block.release_lateral_force(angle, rate)
        cc = np.cos(angle) * np.cos(block.angle_y)
        spin = np.cos(block.angle_y) ** 2 * rate**2 + block.rate_y**2
        tension = block.m_p * (block.g * cc + block.l * spin)
        return tension * np.sin(block.angle_y)

    def initial_state(self, x0: float, static: bool, angle: float, rate: float):
        """The vertical girder and the block as :class:`CraneModel`; the lateral girder at rest,
        with ``static`` in equilibrium under :meth:`release_lateral_force` at ``x0``."""
        u0, v0 = super().initial_state(x0, static, angle, rate)
        r0 = np.zeros(self.NL)
        if static:
            r0 = self.lateral.static_coordinates(self.release_lateral_force(angle, rate), x0)
        return np.concatenate([u0, r0]), np.concatenate([v0, np.zeros(self.NL)])

    def residual(self, acc, u, vel, p: LoadPoint) -> np.ndarray:
        q, qd, qdd, y, yd, ydd = self._split(acc, u, vel)
        r, rd, rdd = self._lateral_split(acc, u, vel)
        v_dd, psi = self._lateral_acceleration(acc, u, vel, p)
        pl = self._lateral_point(p, v_dd)
        w_dd = p.phi @ qdd + self._h(q, qd, p)
        load = self.block.load(w_dd, y, yd, ydd, pl)
        force = self._wheel_force(y, yd, ydd, pl)
        lateral = (
            self.m_b * (rdd + 2 * self.zeta_z * self.omega_z * rd + self.omega_z**2 * r)
            + self.m_b * self.c_inertia * p.bridge_acceleration
            - psi * force
        )
        return np.concatenate(
            [
                self._girder_elastic(qdd, qd, q) - p.phi * load,
                self.block.residual(w_dd, y, yd, ydd, pl),
                lateral,
            ]
        )

    def jacobians(self, acc, u, vel, p: LoadPoint):
        """``(∂R/∂ü, ∂R/∂u̇, ∂R/∂u)``, each shape (n_dof, n_dof)."""
        N, k = self.N, self.block.size
        o = N + k
        q, qd, qdd, y, yd, ydd = self._split(acc, u, vel)
        v_dd, _ = self._lateral_acceleration(acc, u, vel, p)
        pl = self._lateral_point(p, v_dd)
        w_dd = p.phi @ qdd + self._h(q, qd, p)
        d = self.block.partials(w_dd, y, yd, ydd, pl)
        h_b, h_y, res_b = self._wheel_force_partials(y, yd, ydd, pl)
        # dẄ/d(q̈, q̇, q) and dV̈/d(r̈, ṙ, r)
        w_q = (p.phi, 2 * p.v * p.dphi, p.a * p.dphi + p.v**2 * p.ddphi)
        v_r = self._lateral_shapes(p)
        psi = v_r[0]
        vertical = _modal_diagonals(self.m_b, self.zeta, self.omega)
        lateral = _modal_diagonals(self.m_b, self.zeta_z, self.omega_z)
        out = []
        for n in range(3):
            j = np.zeros((self.n_dof, self.n_dof))
            j[:N, :N] = vertical[n] - d.load_w * np.outer(p.phi, w_q[n])
            j[:N, N:o] = -np.outer(p.phi, d.load_y[n])
            j[N:o, :N] = np.outer(d.res_w, w_q[n])
            j[N:o, N:o] = d.res_y[n]
            j[N:o, o:] = np.outer(res_b, v_r[n])
            j[o:, N:o] = -np.outer(psi, h_y[n])
            j[o:, o:] = lateral[n] - h_b * np.outer(psi, v_r[n])
            out.append(j)
        return tuple(out)

    def outputs(self, acc, u, vel, p: LoadPoint) -> dict[str, np.ndarray]:
        """:meth:`CraneModel.outputs` with the block's b = Ÿ + V̈, and
        ``lateral_acceleration`` (m/s², the trolley's ``b``) for the lateral wheel force."""
        o = self.N + self.block.size
        v_dd, _ = self._lateral_acceleration(acc, u, vel, p)
        pl = self._lateral_point(p, v_dd)
        out = super().outputs(acc[..., :o], u[..., :o], vel[..., :o], pl)
        out["lateral_acceleration"] = pl.bridge_acceleration
        return out


def _modal_diagonals(m_b: float, zeta: np.ndarray, omega: np.ndarray):
    """The modal rows' own ``∂/∂(r̈, ṙ, r)``: ``m_b I``, ``m_b 2ζω``, ``m_b ω²`` (diagonal)."""
    return (
        m_b * np.eye(len(omega)),
        np.diag(m_b * 2 * zeta * omega),
        np.diag(m_b * omega**2),
    )
