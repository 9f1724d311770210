"""The payload blocks: what each payload model adds to the girder's modal equations.

A crane model is the girder (:mod:`.girder`, diagonal modal equations, the O(N) core) plus one
payload block (this module), put together by :mod:`.crane`. A block couples to the girder only
through two scalars at the trolley:

- it *reads* the girder's acceleration under the trolley ``Ẅ = φᵀq̈ + 2v φ'ᵀq̇ + (aφ' + v²φ'')ᵀq``,
- it *returns* the wheel load ``P`` (N) that enters the girder rows ``m_b(q̈ + 2ζωq̇ + ω²q) = φ P``,

and it owns ``k`` (0 to 4) unknowns ``y`` of its own (θ for the pendulum; the stretch s and θ for
the elastic rope) with ``k`` residual rows ``r(Ẅ, y, ẏ, ÿ; drive) = 0``. Everything a block must
provide is stated in docs/model.md ("Payload blocks"); the compiled kernel has the same blocks
as scalar functions (:mod:`cranedyn.solve.kernel`), tested against these to round-off.

Shapes: ``y, yd, ydd`` are the block's unknowns and their rates, shape (k,) for one state or
(n, k) for a batch; ``w_dd`` (m/s²) is a scalar or shape (n,); ``p`` is the
:class:`~.drive.LoadPoint` (its ``drive`` row gives ``p.a``, ``p.v`` and any other prescribed
input).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class BlockPartials:
    """The block's derivatives at one state, for the Newton tangent.

    Attributes
    ----------
    load_w : float
        ``∂P/∂Ẅ`` (kg).
    load_y : tuple of three ndarray, shape (k,)
        ``∂P/∂ÿ, ∂P/∂ẏ, ∂P/∂y``.
    res_w : ndarray, shape (k,)
        ``∂r/∂Ẅ``.
    res_y : tuple of three ndarray, shape (k, k)
        ``∂r/∂ÿ, ∂r/∂ẏ, ∂r/∂y``.
    """

    load_w: float
    load_y: tuple[np.ndarray, np.ndarray, np.ndarray]
    res_w: np.ndarray
    res_y: tuple[np.ndarray, np.ndarray, np.ndarray]


class PayloadBlock:
    """Base class: the masses every block knows, and the block contract.

    Parameters
    ----------
    trolley_mass, payload_mass : float
        m_c and m_p (kg).
    cable_length : float
        l (m).
    gravity : float
        g (m/s²).
    """

    name: str = ""
    #: k, the number of the block's own unknowns (0 to 4)
    size: int = 0
    #: True when P and r are affine in (Ẅ, y, ẏ, ÿ): one Newton iteration is then exact
    linear: bool = True

    def __init__(self, trolley_mass, payload_mass, cable_length, gravity):
        self.m_c, self.m_p, self.l, self.g = trolley_mass, payload_mass, cable_length, gravity
        self.m = trolley_mass + payload_mass

    @staticmethod
    def scenario_options(scenario) -> dict[str, float]:
        """Constructor keywords of the block's own parameters, read from a scenario."""
        return {}

    def initial_state(self, angle: float, rate: float) -> tuple[np.ndarray, np.ndarray]:
        """``(y0, ẏ0)``, shape (k,), for the initial swing angle (rad) and rate (rad/s)."""
        return np.zeros(self.size), np.zeros(self.size)

    def release_load(self, angle: float, rate: float) -> float:
        """Wheel load P (N) at the release of the payload at θ₀ = ``angle`` (rad) with
        θ̇₀ = ``rate`` (rad/s), trolley at rest and girder still (Ẅ = 0): the load the
        ``static`` initial girder is in equilibrium under. Here the weight m g."""
        return self.m * self.g

    def load(self, w_dd, y, yd, ydd, p):
        """The wheel load P (N), before the on-span mask."""
        raise NotImplementedError

    def residual(self, w_dd, y, yd, ydd, p) -> np.ndarray:
        """The block's rows r, shape (k,)."""
        return np.zeros(self.size)

    def partials(self, w_dd, y, yd, ydd, p) -> BlockPartials:
        raise NotImplementedError

    def outputs(self, w_dd, y, yd, ydd, p) -> dict[str, np.ndarray]:
        """``swing_angle`` (rad), ``swing_rate`` (rad/s), ``wheel_load`` (N, before the on-span
        mask) and ``rope_tension`` (N), for a batch: arrays of shape (n,)."""
        raise NotImplementedError

    def _no_unknowns(self, load_w: float) -> BlockPartials:
        zero, none = np.zeros(0), np.zeros((0, 0))
        return BlockPartials(load_w, (zero, zero, zero), zero, (none, none, none))


class ForceBlock(PayloadBlock):
    """A constant force m g: no inertia of the load, no unknowns."""

    name = "force"

    def load(self, w_dd, y, yd, ydd, p):
        return self.m * self.g

    def partials(self, w_dd, y, yd, ydd, p):
        return self._no_unknowns(0.0)

    def outputs(self, w_dd, y, yd, ydd, p):
        n = np.shape(w_dd)[0]
        return {
            "swing_angle": np.zeros(n),
            "swing_rate": np.zeros(n),
            "wheel_load": np.full(n, self.m * self.g),
            "rope_tension": np.full(n, self.m_p * self.g),
        }


class MassBlock(PayloadBlock):
    """Trolley and payload as one mass m riding on the girder: ``P = m (g − Ẅ)``."""

    name = "mass"

    def load(self, w_dd, y, yd, ydd, p):
        return self.m * (self.g - w_dd)

    def partials(self, w_dd, y, yd, ydd, p):
        return self._no_unknowns(-self.m)

    def outputs(self, w_dd, y, yd, ydd, p):
        n = np.shape(w_dd)[0]
        return {
            "swing_angle": np.zeros(n),
            "swing_rate": np.zeros(n),
            "wheel_load": self.m * (self.g - w_dd),
            "rope_tension": self.m_p * (self.g - w_dd),
        }


class PendulumBlock(PayloadBlock):
    """The payload on a rigid cable of length l: one unknown, the swing angle θ.

    ``P = m (g − Ẅ) + m_p l (θ̈ sinθ + θ̇² cosθ)`` and the swing row, scaled by m_p l so that
    the mass matrix is symmetric, ``r = m_p l [l θ̈ + a cosθ + (g − Ẅ) sinθ]``.
    """

    name = "pendulum"
    size = 1
    linear = False

    def initial_state(self, angle, rate):
        return np.array([angle], float), np.array([rate], float)

    def release_load(self, angle, rate):
        """``m_c g + T₀ cos θ₀`` with the rope tension ``T₀ = m_p (g cos θ₀ + l θ̇₀²)`` of a
        payload released at θ₀, θ̇₀ under a trolley and girder at rest."""
        tension = self.m_p * (self.g * np.cos(angle) + self.l * rate**2)
        return self.m_c * self.g + tension * np.cos(angle)

    def load(self, w_dd, y, yd, ydd, p):
        th, thd, thdd = y[..., 0], yd[..., 0], ydd[..., 0]
        s, c = np.sin(th), np.cos(th)
        return self.m * (self.g - w_dd) + self.m_p * self.l * (thdd * s + thd**2 * c)

    def residual(self, w_dd, y, yd, ydd, p):
        mp, l = self.m_p, self.l
        th, thdd = y[0], ydd[0]
        return np.array([mp * l * (l * thdd + p.a * np.cos(th) + (self.g - w_dd) * np.sin(th))])

    def partials(self, w_dd, y, yd, ydd, p):
        mp, l = self.m_p, self.l
        th, thd, thdd = y[0], yd[0], ydd[0]
        s, c = np.sin(th), np.cos(th)
        return BlockPartials(
            load_w=-self.m,
            load_y=(
                np.array([mp * l * s]),
                np.array([mp * l * 2 * thd * c]),
                np.array([mp * l * (thdd * c - thd**2 * s)]),
            ),
            res_w=np.array([-mp * l * s]),
            res_y=(
                np.array([[mp * l**2]]),
                np.zeros((1, 1)),
                np.array([[mp * l * (-p.a * s + (self.g - w_dd) * c)]]),
            ),
        )

    def outputs(self, w_dd, y, yd, ydd, p):
        th, thd = y[:, 0], yd[:, 0]
        c = np.cos(th)
        return {
            "swing_angle": th,
            "swing_rate": thd,
            "wheel_load": self.load(w_dd, y, yd, ydd, p),
            "rope_tension": self.m_p * (self.g * c - p.a * np.sin(th) - w_dd * c + self.l * thd**2),
        }


class ElasticRopeBlock(PayloadBlock):
    """The payload on an elastic rope: two unknowns, the stretch s (m) and the swing angle θ.

    With ``ρ = l + s`` the payload sits at ``(x_c + ρ sinθ, W + ρ cosθ)``; the rope stores
    ``½ k s²`` and dissipates ``½ c ṡ²``. Lagrange's equations (derived symbolically in the test
    suite) give::

        P = m (g − Ẅ) − m_p (s̈ cosθ − 2ṡθ̇ sinθ − ρθ̈ sinθ − ρθ̇² cosθ)   (= m_c (g − Ẅ) + T cosθ)
        stretch: m_p (s̈ − ρθ̇² + a sinθ + (Ẅ − g) cosθ) + k s + c ṡ = 0
        swing:   m_p ρ (ρθ̈ + 2ṡθ̇ + a cosθ + (g − Ẅ) sinθ) = 0      (row scaled by m_p ρ)

    with the rope tension ``T = k s + c ṡ``; the scaling makes ``∂R/∂ü`` symmetric. Without
    swing (θ ≡ 0) this is the classical moving oscillator: a sprung mass m_p on a spring k,
    riding with the unsprung mass m_c.

    Parameters
    ----------
    trolley_mass, payload_mass, cable_length, gravity
        As :class:`PayloadBlock`; ``cable_length`` is the unstretched length l (m).
    rope_stiffness : float
        Axial stiffness k (N/m).
    rope_damping : float
        Axial viscous damping c (N s/m).
    """

    name = "elastic_pendulum"
    size = 2
    linear = False

    def __init__(
        self,
        trolley_mass,
        payload_mass,
        cable_length,
        gravity,
        rope_stiffness: float = 1e12,
        rope_damping: float = 0.0,
    ):
        super().__init__(trolley_mass, payload_mass, cable_length, gravity)
        self.k, self.c = rope_stiffness, rope_damping

    @staticmethod
    def scenario_options(scenario) -> dict[str, float]:
        """The rope's ``rope_stiffness`` (k = EA / l unless given) and ``rope_damping``."""
        p = scenario.payload
        k = p.rope_stiffness if p.rope_stiffness is not None else p.rope_EA / p.cable_length
        return {"rope_stiffness": k, "rope_damping": p.rope_damping}

    def release_stretch(self, angle: float, rate: float) -> float:
        """Rope stretch s (m) in radial balance at the release, ``k s = m_p (g cosθ₀ +
        (l + s) θ̇₀²)`` (no stretching acceleration, trolley and girder at rest)."""
        mp = self.m_p
        return mp * (self.g * np.cos(angle) + self.l * rate**2) / (self.k - mp * rate**2)

    def initial_state(self, angle, rate):
        """The stretch of :meth:`release_stretch`, the angle and the rate."""
        return np.array([self.release_stretch(angle, rate), angle]), np.array([0.0, rate])

    def release_load(self, angle, rate):
        """``m_c g + T₀ cos θ₀`` with the rope tension ``T₀ = k s`` of :meth:`release_stretch`."""
        return self.m_c * self.g + self.k * self.release_stretch(angle, rate) * np.cos(angle)

    def load(self, w_dd, y, yd, ydd, p):
        st, th = y[..., 0], y[..., 1]
        std, thd = yd[..., 0], yd[..., 1]
        stdd, thdd = ydd[..., 0], ydd[..., 1]
        rho, s, c = self.l + st, np.sin(th), np.cos(th)
        return self.m * (self.g - w_dd) - self.m_p * (
            stdd * c - 2 * std * thd * s - rho * thdd * s - rho * thd**2 * c
        )

    def residual(self, w_dd, y, yd, ydd, p):
        mp, g = self.m_p, self.g
        (st, th), (std, thd), (stdd, thdd) = y, yd, ydd
        s, c = np.sin(th), np.cos(th)
        rho = self.l + st
        return np.array(
            [
                mp * (stdd - rho * thd**2 + p.a * s + (w_dd - g) * c) + self.k * st + self.c * std,
                mp * rho * (rho * thdd + 2 * std * thd + p.a * c + (g - w_dd) * s),
            ]
        )

    def partials(self, w_dd, y, yd, ydd, p):
        mp, g, a = self.m_p, self.g, p.a
        (st, th), (std, thd), (stdd, thdd) = y, yd, ydd
        s, c = np.sin(th), np.cos(th)
        rho = self.l + st
        force = rho * thdd + 2 * std * thd + a * c + (g - w_dd) * s
        return BlockPartials(
            load_w=-self.m,
            load_y=(
                np.array([-mp * c, mp * rho * s]),
                np.array([2 * mp * thd * s, mp * (2 * std * s + 2 * rho * thd * c)]),
                np.array(
                    [
                        mp * (thdd * s + thd**2 * c),
                        mp * (stdd * s + 2 * std * thd * c + rho * thdd * c - rho * thd**2 * s),
                    ]
                ),
            ),
            res_w=np.array([mp * c, -mp * rho * s]),
            res_y=(
                np.array([[mp, 0.0], [0.0, mp * rho**2]]),
                np.array([[self.c, -2 * mp * rho * thd], [2 * mp * rho * thd, 2 * mp * rho * std]]),
                np.array(
                    [
                        [self.k - mp * thd**2, mp * (a * c - (w_dd - g) * s)],
                        [mp * (force + rho * thdd), mp * rho * (-a * s + (g - w_dd) * c)],
                    ]
                ),
            ),
        )

    def outputs(self, w_dd, y, yd, ydd, p):
        return {
            "swing_angle": y[:, 1],
            "swing_rate": yd[:, 1],
            "wheel_load": self.load(w_dd, y, yd, ydd, p),
            "rope_tension": self.k * y[:, 0] + self.c * yd[:, 0],
        }


class SphericalPendulumBlock(PayloadBlock):
    """The payload on a rigid cable of length l swinging in two planes: the unknowns θx (in
    the girder's plane) and θy (across it).

    The payload sits at ``r = (x_c + l sinθx cosθy, Y + l sinθy, −W − l cosθx cosθy)`` with x
    along the girder, y along the runway (the bridge at Y(t), drive column ``ydd`` = Ÿ) and z
    up. With ``G = g − Ẅ``, ``a = ẍ_c``, ``b = Ÿ`` and ``s_x = sinθx`` etc., Lagrange's
    equations (derived symbolically in the test suite), each row scaled by m_p l::

        P  = m G + m_p l (s_x c_y θ̈x + c_x s_y θ̈y + c_x c_y (θ̇x² + θ̇y²) − 2 s_x s_y θ̇x θ̇y)
        r_x = m_p l (l c_y² θ̈x − 2 l c_y s_y θ̇x θ̇y + a c_x c_y + G s_x c_y)
        r_y = m_p l (l θ̈y + l s_y c_y θ̇x² − a s_x s_y + b c_y + G c_x s_y)

    and the rope tension ``T = m_p (G c_x c_y − a s_x c_y − b s_y + l (c_y² θ̇x² + θ̇y²))``.
    With θy ≡ 0 and b = 0 the first row is the planar pendulum's and the second holds
    identically. The angles are singular at θy = ±π/2 (the mass matrix's c_y² vanishes).

    Parameters
    ----------
    trolley_mass, payload_mass, cable_length, gravity
        As :class:`PayloadBlock`.
    initial_angle_y, initial_rate_y : float
        θy (rad) and θ̇y (rad/s) at t = 0 (``payload.initial_angle_y`` / ``initial_rate_y``).
    """

    name = "spherical_pendulum"
    size = 2
    linear = False

    def __init__(
        self,
        trolley_mass,
        payload_mass,
        cable_length,
        gravity,
        initial_angle_y: float = 0.0,
        initial_rate_y: float = 0.0,
    ):
        super().__init__(trolley_mass, payload_mass, cable_length, gravity)
        self.angle_y, self.rate_y = float(initial_angle_y), float(initial_rate_y)

    @staticmethod
    def scenario_options(scenario) -> dict[str, float]:
        p = scenario.payload
        return {"initial_angle_y": p.initial_angle_y, "initial_rate_y": p.initial_rate_y}

    def initial_state(self, angle, rate):
        return np.array([angle, self.angle_y]), np.array([rate, self.rate_y])

    def release_load(self, angle, rate):
        """``m_c g + T₀ cosθx cosθy`` with the tension ``T₀ = m_p (g cosθx cosθy + l (cos²θy
        θ̇x² + θ̇y²))`` of the payload released under a trolley and girder at rest."""
        cc = np.cos(angle) * np.cos(self.angle_y)
        spin = np.cos(self.angle_y) ** 2 * rate**2 + self.rate_y**2
        tension = self.m_p * (self.g * cc + self.l * spin)
        return self.m_c * self.g + tension * cc

    @staticmethod
    def _angles(y, yd, ydd):
        tx, ty = y[..., 0], y[..., 1]
        return (
            np.sin(tx), np.cos(tx), np.sin(ty), np.cos(ty),
            yd[..., 0], yd[..., 1], ydd[..., 0], ydd[..., 1],
        )  # fmt: skip

    def load(self, w_dd, y, yd, ydd, p):
        sx, cx, sy, cy, dx, dy, ax, ay = self._angles(y, yd, ydd)
        rel = sx * cy * ax + cx * sy * ay + cx * cy * (dx**2 + dy**2) - 2 * sx * sy * dx * dy
        return self.m * (self.g - w_dd) + self.m_p * self.l * rel

    def residual(self, w_dd, y, yd, ydd, p):
        mp, l = self.m_p, self.l
        sx, cx, sy, cy, dx, dy, ax, ay = self._angles(y, yd, ydd)
        a, b, grav = p.a, p.bridge_acceleration, self.g - w_dd
        return (
            mp
            * l
            * np.array(
                [
                    l * cy**2 * ax - 2 * l * cy * sy * dx * dy + a * cx * cy + grav * sx * cy,
                    l * ay + l * sy * cy * dx**2 - a * sx * sy + b * cy + grav * cx * sy,
                ]
            )
        )

    def partials(self, w_dd, y, yd, ydd, p):
        mp, l = self.m_p, self.l
        k = mp * l
        sx, cx, sy, cy, dx, dy, ax, ay = self._angles(y, yd, ydd)
        a, b, grav = p.a, p.bridge_acceleration, self.g - w_dd
        spin = dx**2 + dy**2
        c2y = cy**2 - sy**2
        return BlockPartials(
            load_w=-self.m,
            load_y=(
                k * np.array([sx * cy, cx * sy]),
                k
                * np.array([2 * (cx * cy * dx - sx * sy * dy), 2 * (cx * cy * dy - sx * sy * dx)]),
                k
                * np.array(
                    [
                        cx * cy * ax - sx * sy * ay - sx * cy * spin - 2 * cx * sy * dx * dy,
                        -sx * sy * ax + cx * cy * ay - cx * sy * spin - 2 * sx * cy * dx * dy,
                    ]
                ),
            ),
            res_w=k * np.array([-sx * cy, -cx * sy]),
            res_y=(
                k * np.array([[l * cy**2, 0.0], [0.0, l]]),
                k
                * np.array(
                    [[-2 * l * cy * sy * dy, -2 * l * cy * sy * dx], [2 * l * sy * cy * dx, 0.0]]
                ),
                k
                * np.array(
                    [
                        [
                            -a * sx * cy + grav * cx * cy,
                            -2 * l * cy * sy * ax
                            - 2 * l * c2y * dx * dy
                            - a * cx * sy
                            - grav * sx * sy,
                        ],
                        [
                            -a * cx * sy - grav * sx * sy,
                            l * c2y * dx**2 - a * sx * cy - b * sy + grav * cx * cy,
                        ],
                    ]
                ),
            ),
        )

    def outputs(self, w_dd, y, yd, ydd, p):
        sx, cx, sy, cy, dx, dy, ax, ay = self._angles(y, yd, ydd)
        a, b, grav = p.a, p.bridge_acceleration, self.g - w_dd
        return {
            "swing_angle": y[:, 0],
            "swing_rate": yd[:, 0],
            "swing_angle_y": y[:, 1],
            "swing_rate_y": yd[:, 1],
            "wheel_load": self.load(w_dd, y, yd, ydd, p),
            "rope_tension": self.m_p
            * (grav * cx * cy - a * sx * cy - b * sy + self.l * (cy**2 * dx**2 + dy**2)),
        }


#: model name (``simulation.model``) -> payload block
BLOCKS: dict[str, type[PayloadBlock]] = {
    cls.name: cls
    for cls in (ForceBlock, MassBlock, PendulumBlock, ElasticRopeBlock, SphericalPendulumBlock)
}
