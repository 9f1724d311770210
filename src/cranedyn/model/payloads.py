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

from .drive import D_DL, D_GROUNDED, D_LD, D_LDD, D_RELEASED, D_SLACK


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
        """For a batch, arrays of shape (n,): ``swing_angle`` (rad), ``swing_rate`` (rad/s),
        ``wheel_load`` (N, before the on-span mask), ``rope_tension`` (N), ``drive_force``
        (N: the horizontal force the trolley drive delivers, ``m_c a + m_p ẍ_p``) and
        ``payload_depth`` (m: how far below the trolley the load hangs)."""
        raise NotImplementedError

    # -- events (a block whose equations switch: lift-off, a slack rope) -------------------
    #: names of the block's event functions, in the order :meth:`events` returns them
    EVENTS: tuple[str, ...] = ()

    def events(self, w_dd, y, yd, ydd, p) -> np.ndarray:
        """The event functions at one state, shape (len(EVENTS),): an event happens when one
        becomes positive (inactive ones are ``-inf``). See :mod:`cranedyn.solve.events`."""
        return np.zeros(0)

    def initial_contact(self, y0: np.ndarray) -> tuple[float, float]:
        """The contact state ``(grounded, slack)`` (1.0 or 0.0) at t = 0."""
        return 0.0, 0.0

    @staticmethod
    def switch(contact: tuple[float, float], event: int) -> tuple[float, float]:
        """The contact state ``(grounded, slack)`` after event number ``event``."""
        return contact

    # -- the prescribed inputs every block may read ------------------------------------------
    def rope(self, p):
        """``(l, l̇, l̈, m_p)`` of a load point: the rope length (m) and rates from the hoist's
        drive columns, and the payload mass (kg) left after any release."""
        d = p.drive
        return self.l + d[..., D_DL], d[..., D_LD], d[..., D_LDD], self.m_p - d[..., D_RELEASED]

    def _rigid_outputs(self, w_dd, p, felt) -> dict[str, np.ndarray]:
        """Outputs of a load moving rigidly with the trolley, feeling the girder's
        acceleration ``felt`` (Ẅ for ``mass``, 0 for ``force``): no swing, the drive force
        ``(m_c + m_p) a`` and the rope's full length below the trolley."""
        n = np.shape(w_dd)[0]
        l, _, _, mp = self.rope(p)

        def column(value):
            return np.broadcast_to(np.asarray(value, float), (n,)).astype(float)

        return {
            "swing_angle": np.zeros(n),
            "swing_rate": np.zeros(n),
            "wheel_load": column((self.m_c + mp) * (self.g - felt)),
            "rope_tension": column(mp * (self.g - felt)),
            "drive_force": column((self.m_c + mp) * p.a),
            "payload_depth": column(l),
        }

    def _no_unknowns(self, load_w: float) -> BlockPartials:
        zero, none = np.zeros(0), np.zeros((0, 0))
        return BlockPartials(load_w, (zero, zero, zero), zero, (none, none, none))


class ForceBlock(PayloadBlock):
    """A constant force m g: no inertia of the load, no unknowns."""

    name = "force"

    def load(self, w_dd, y, yd, ydd, p):
        _, _, _, mp = self.rope(p)
        return (self.m_c + mp) * self.g

    def partials(self, w_dd, y, yd, ydd, p):
        return self._no_unknowns(0.0)

    def outputs(self, w_dd, y, yd, ydd, p):
        return self._rigid_outputs(w_dd, p, 0.0)


class MassBlock(PayloadBlock):
    """Trolley and payload as one mass m riding on the girder: ``P = m (g − Ẅ)``."""

    name = "mass"

    def load(self, w_dd, y, yd, ydd, p):
        _, _, _, mp = self.rope(p)
        return (self.m_c + mp) * (self.g - w_dd)

    def partials(self, w_dd, y, yd, ydd, p):
        _, _, _, mp = self.rope(p)
        return self._no_unknowns(-(self.m_c + mp))

    def outputs(self, w_dd, y, yd, ydd, p):
        return self._rigid_outputs(w_dd, p, w_dd)


class PendulumBlock(PayloadBlock):
    """The payload on a rigid cable of length l(t): one unknown, the swing angle θ.

    The length and its rates come from the hoist (:meth:`PayloadBlock.rope`), and so does the
    payload mass left after a release; with m = m_c + m_p::

        P = m (g − Ẅ) + m_p (l θ̈ sinθ + l θ̇² cosθ + 2 l̇ θ̇ sinθ − l̈ cosθ)
        r = m_p l [l θ̈ + 2 l̇ θ̇ + a cosθ + (g − Ẅ) sinθ]          (scaled by m_p l)
        T = m_p (g cosθ − a sinθ − Ẅ cosθ + l θ̇² − l̈)            (the rope tension)

    so that ``P = m_c (g − Ẅ) + T cosθ``. The hoist adds the Coriolis term ``2 l̇ θ̇`` to the
    swing and ``−m_p l̈`` to the tension.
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
        l, ld, ldd, mp = self.rope(p)
        s, c = np.sin(th), np.cos(th)
        return (self.m_c + mp) * (self.g - w_dd) + mp * (
            l * (thdd * s + thd**2 * c) + 2 * ld * thd * s - ldd * c
        )

    def residual(self, w_dd, y, yd, ydd, p):
        l, ld, _, mp = self.rope(p)
        th, thd, thdd = y[0], yd[0], ydd[0]
        swing = l * thdd + 2 * ld * thd + p.a * np.cos(th) + (self.g - w_dd) * np.sin(th)
        return np.array([mp * l * swing])

    def partials(self, w_dd, y, yd, ydd, p):
        l, ld, ldd, mp = self.rope(p)
        th, thd, thdd = y[0], yd[0], ydd[0]
        s, c = np.sin(th), np.cos(th)
        return BlockPartials(
            load_w=-(self.m_c + mp),
            load_y=(
                np.array([mp * l * s]),
                np.array([mp * (2 * l * thd * c + 2 * ld * s)]),
                np.array([mp * (l * (thdd * c - thd**2 * s) + 2 * ld * thd * c + ldd * s)]),
            ),
            res_w=np.array([-mp * l * s]),
            res_y=(
                np.array([[mp * l**2]]),
                np.array([[2 * mp * l * ld]]),
                np.array([[mp * l * (-p.a * s + (self.g - w_dd) * c)]]),
            ),
        )

    def outputs(self, w_dd, y, yd, ydd, p):
        l, _, ldd, mp = self.rope(p)
        th, thd = y[:, 0], yd[:, 0]
        s, c = np.sin(th), np.cos(th)
        tension = mp * (self.g * c - p.a * s - w_dd * c + l * thd**2 - ldd)
        return {
            "swing_angle": th,
            "swing_rate": thd,
            "wheel_load": self.load(w_dd, y, yd, ydd, p),
            "rope_tension": tension,
            "drive_force": self.m_c * p.a - tension * s,
            "payload_depth": l * c,
        }


class ElasticRopeBlock(PayloadBlock):
    """The payload on an elastic rope: two unknowns, the stretch s (m) and the swing angle θ.

    With the unstretched length l(t) (the hoist) and ``ρ = l + s``, the payload sits at
    ``(x_c + ρ sinθ, W + ρ cosθ)``; the rope stores ``½ k s²`` with ``k = n EA / l(t)`` (or a
    fixed k) and dissipates ``½ c ṡ²``. Lagrange's equations (derived symbolically in the test
    suite) give, with ``ρ̇ = l̇ + ṡ``, ``ρ̈ = l̈ + s̈`` and m = m_c + m_p::

        P = m (g − Ẅ) − m_p (ρ̈ cosθ − 2ρ̇θ̇ sinθ − ρθ̈ sinθ − ρθ̇² cosθ)   (= m_c (g − Ẅ) + T cosθ)
        stretch: m_p (ρ̈ − ρθ̇² + a sinθ + (Ẅ − g) cosθ) + T = 0
        swing:   m_p ρ (ρθ̈ + 2ρ̇θ̇ + a cosθ + (g − Ẅ) sinθ) = 0      (row scaled by m_p ρ)

    with the rope force ``T = k s + c ṡ`` while the rope is taut and 0 while it is slack (it
    carries no compression); the scaling makes ``∂R/∂ü`` symmetric. Without swing (θ ≡ 0) this
    is the classical moving oscillator.

    **A grounded load** rests on the floor under the trolley and does not swing: its height is
    fixed, ``Ẅ + ρ̈ = 0`` and ``θ̈ = 0``, and the girder carries ``P = m_c (g − Ẅ) + T``. It
    lifts off when ``T`` reaches ``m_p g``. The contact state (grounded, slack) comes with the
    drive row; the events that change it are:

    - ``lift_off``: ``T − m_p g`` (grounded and taut);
    - ``slack``: ``−s`` (taut): the rope goes slack when its stretch vanishes;
    - ``taut``: ``s`` (slack).

    Parameters
    ----------
    trolley_mass, payload_mass, cable_length, gravity
        As :class:`PayloadBlock`; ``cable_length`` is the unstretched length l(0) (m).
    rope_stiffness : float, optional
        A fixed axial stiffness k (N/m) ...
    rope_damping : float
        Axial viscous damping c (N s/m).
    rope_EA : float, optional
        ... or the reeving's n EA (N): then k = n EA / l(t) follows the length.
    grounded : bool
        The load starts on the floor.
    slack : float
        Slack rope at t = 0 (m): the initial stretch is −slack.
    """

    name = "elastic_pendulum"
    size = 2
    linear = False
    EVENTS = ("lift_off", "slack", "taut")

    def __init__(
        self,
        trolley_mass,
        payload_mass,
        cable_length,
        gravity,
        rope_stiffness: float | None = None,
        rope_damping: float = 0.0,
        rope_EA: float | None = None,
        grounded: bool = False,
        slack: float = 0.0,
    ):
        super().__init__(trolley_mass, payload_mass, cable_length, gravity)
        if rope_stiffness is None and rope_EA is None:
            rope_stiffness = 1e12
        #: n EA (N) when the stiffness follows the length, else 0; k: the stiffness at l(0)
        self.ea = 0.0 if rope_stiffness is not None else float(rope_EA)
        self.k = float(rope_stiffness) if rope_stiffness is not None else self.ea / cable_length
        self.c = rope_damping
        self.grounded, self.slack = bool(grounded), float(slack)

    @staticmethod
    def scenario_options(scenario) -> dict[str, float]:
        """The rope (a fixed ``rope_stiffness``, or ``rope_EA`` = n EA), its damping and the
        initial contact."""
        p = scenario.payload
        options = {
            "rope_damping": p.rope_damping,
            "grounded": p.initial == "grounded",
            "slack": p.slack,
        }
        if p.rope_stiffness is not None:
            options["rope_stiffness"] = p.rope_stiffness
        else:
            options["rope_EA"] = p.rope_falls * p.rope_EA
        return options

    def stiffness(self, length):
        """k (N/m) at a rope length l (m): the fixed k, or n EA / l."""
        return self.k if self.ea == 0 else self.ea / length

    def release_stretch(self, angle: float, rate: float) -> float:
        """Rope stretch s (m) at the release: −slack for a grounded load; hanging, in radial
        balance ``k s = m_p (g cosθ₀ + (l + s) θ̇₀²)`` (no stretching acceleration, trolley
        and girder at rest)."""
        if self.grounded:
            return -self.slack
        mp, k = self.m_p, self.stiffness(self.l)
        return mp * (self.g * np.cos(angle) + self.l * rate**2) / (k - mp * rate**2)

    def initial_state(self, angle, rate):
        """The stretch of :meth:`release_stretch`, the angle and the rate."""
        return np.array([self.release_stretch(angle, rate), angle]), np.array([0.0, rate])

    def release_load(self, angle, rate):
        """``m_c g + T₀ cos θ₀`` with the rope force ``T₀ = k s`` of :meth:`release_stretch`
        (0 on a slack rope: a grounded load leaves the girder the trolley's weight alone)."""
        stretch = max(self.release_stretch(angle, rate), 0.0)
        return self.m_c * self.g + self.stiffness(self.l) * stretch * np.cos(angle)

    def initial_contact(self, y0):
        return (1.0 if self.grounded else 0.0), (1.0 if y0[0] < 0 else 0.0)

    @staticmethod
    def switch(contact, event):
        grounded, slack = contact
        if event == 0:  # lift-off
            return 0.0, slack
        return grounded, 1.0 if event == 1 else 0.0

    def _state(self, y, yd, ydd, p):
        l, ld, ldd, mp = self.rope(p)
        taut = 1.0 - p.drive[..., D_SLACK]
        grounded = p.drive[..., D_GROUNDED]
        return l, ld, ldd, mp, taut * self.stiffness(l), taut * self.c, grounded

    def tension(self, y, yd, p):
        """The rope force T (N): ``k s + c ṡ`` while taut, 0 while slack."""
        l, _, _, _, k, c, _ = self._state(y, yd, yd, p)
        return k * y[..., 0] + c * yd[..., 0]

    def load(self, w_dd, y, yd, ydd, p):
        l, ld, ldd, mp, k, c, grounded = self._state(y, yd, ydd, p)
        st, th, std, thd = y[..., 0], y[..., 1], yd[..., 0], yd[..., 1]
        stdd, thdd = ydd[..., 0], ydd[..., 1]
        rho, rhod, rhodd = l + st, ld + std, ldd + stdd
        s, c_ = np.sin(th), np.cos(th)
        air = (self.m_c + mp) * (self.g - w_dd) - mp * (
            rhodd * c_ - 2 * rhod * thd * s - rho * thdd * s - rho * thd**2 * c_
        )
        ground = self.m_c * (self.g - w_dd) + k * st + c * std
        return np.where(grounded > 0, ground, air)

    def residual(self, w_dd, y, yd, ydd, p):
        l, ld, ldd, mp, k, c, grounded = self._state(y, yd, ydd, p)
        g, a = self.g, p.a
        (st, th), (std, thd), (stdd, thdd) = y, yd, ydd
        rho, rhod, rhodd = l + st, ld + std, ldd + stdd
        if grounded > 0:
            return np.array([mp * (rhodd + w_dd), mp * rho**2 * thdd])
        s, c_ = np.sin(th), np.cos(th)
        return np.array(
            [
                mp * (rhodd - rho * thd**2 + a * s + (w_dd - g) * c_) + k * st + c * std,
                mp * rho * (rho * thdd + 2 * rhod * thd + a * c_ + (g - w_dd) * s),
            ]
        )

    def partials(self, w_dd, y, yd, ydd, p):
        l, ld, ldd, mp, k, c, grounded = self._state(y, yd, ydd, p)
        g, a = self.g, p.a
        (st, th), (std, thd), (stdd, thdd) = y, yd, ydd
        rho, rhod, rhodd = l + st, ld + std, ldd + stdd
        if grounded > 0:
            return BlockPartials(
                load_w=-self.m_c,
                load_y=(np.zeros(2), np.array([c, 0.0]), np.array([k, 0.0])),
                res_w=np.array([mp, 0.0]),
                res_y=(
                    np.array([[mp, 0.0], [0.0, mp * rho**2]]),
                    np.zeros((2, 2)),
                    np.array([[0.0, 0.0], [2 * mp * rho * thdd, 0.0]]),
                ),
            )
        s, c_ = np.sin(th), np.cos(th)
        force = rho * thdd + 2 * rhod * thd + a * c_ + (g - w_dd) * s
        return BlockPartials(
            load_w=-(self.m_c + mp),
            load_y=(
                np.array([-mp * c_, mp * rho * s]),
                np.array([2 * mp * thd * s, mp * (2 * rhod * s + 2 * rho * thd * c_)]),
                np.array(
                    [
                        mp * (thdd * s + thd**2 * c_),
                        mp * (rhodd * s + 2 * rhod * thd * c_ + rho * thdd * c_ - rho * thd**2 * s),
                    ]
                ),
            ),
            res_w=np.array([mp * c_, -mp * rho * s]),
            res_y=(
                np.array([[mp, 0.0], [0.0, mp * rho**2]]),
                np.array([[c, -2 * mp * rho * thd], [2 * mp * rho * thd, 2 * mp * rho * rhod]]),
                np.array(
                    [
                        [k - mp * thd**2, mp * (a * c_ - (w_dd - g) * s)],
                        [mp * (force + rho * thdd), mp * rho * (-a * s + (g - w_dd) * c_)],
                    ]
                ),
            ),
        )

    def outputs(self, w_dd, y, yd, ydd, p):
        l, _, _, _, k, c, _ = self._state(y, yd, ydd, p)
        th = y[:, 1]
        tension = k * y[:, 0] + c * yd[:, 0]
        return {
            "swing_angle": th,
            "swing_rate": yd[:, 1],
            "wheel_load": self.load(w_dd, y, yd, ydd, p),
            "rope_tension": tension,
            "drive_force": self.m_c * p.a - tension * np.sin(th),
            "payload_depth": (l + y[:, 0]) * np.cos(th),
        }

    def events(self, w_dd, y, yd, ydd, p):
        _, _, _, mp, _, _, grounded = self._state(y, yd, ydd, p)
        taut = p.drive[D_SLACK] == 0
        off = -np.inf
        return np.array(
            [
                self.tension(y, yd, p) - mp * self.g if grounded > 0 and taut else off,
                -y[0] if taut else off,
                y[0] if not taut else off,
            ]
        )


class SphericalPendulumBlock(PayloadBlock):
    """The payload on a rigid cable of length l(t) swinging in two planes: the unknowns θx (in
    the girder's plane) and θy (across it).

    The payload sits at ``r = (x_c + l sinθx cosθy, Y + l sinθy, −W − l cosθx cosθy)`` with x
    along the girder, y along the runway (the bridge at Y(t), drive column ``ydd`` = Ÿ) and z
    up. The length l, its rates l̇, l̈ and the payload mass m_p left after a release come
    from the hoist's drive columns (:meth:`PayloadBlock.rope`). With ``G = g − Ẅ``,
    ``a = ẍ_c``, ``b = Ÿ``, ``s_x = sinθx`` etc. and m = m_c + m_p, Lagrange's equations
    (derived symbolically in the test suite), each row scaled by m_p l::

        P  = m G + m_p l (s_x c_y θ̈x + c_x s_y θ̈y + c_x c_y (θ̇x² + θ̇y²) − 2 s_x s_y θ̇x θ̇y)
             + m_p (2 l̇ (s_x c_y θ̇x + c_x s_y θ̇y) − l̈ c_x c_y)
        r_x = m_p l (l c_y² θ̈x − 2 l c_y s_y θ̇x θ̇y + 2 l̇ c_y² θ̇x + a c_x c_y + G s_x c_y)
        r_y = m_p l (l θ̈y + l s_y c_y θ̇x² + 2 l̇ θ̇y − a s_x s_y + b c_y + G c_x s_y)

    and the rope tension ``T = m_p (G c_x c_y − a s_x c_y − b s_y + l (c_y² θ̇x² + θ̇y²) − l̈)``.
    The hoist adds the Coriolis terms ``2 l̇ θ̇`` (weighted by c_y² in the θx row, the squared
    radius of θx's circle) and ``−m_p l̈`` to the tension, as for the planar pendulum. With
    θy ≡ 0 and b = 0 the first row is the planar pendulum's and the second holds identically.
    The angles are singular at θy = ±π/2 (the mass matrix's c_y² vanishes).

    Parameters
    ----------
    trolley_mass, payload_mass, cable_length, gravity
        As :class:`PayloadBlock`; ``cable_length`` is l(0) (m).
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
        l, ld, ldd, mp = self.rope(p)
        sx, cx, sy, cy, dx, dy, ax, ay = self._angles(y, yd, ydd)
        rel = sx * cy * ax + cx * sy * ay + cx * cy * (dx**2 + dy**2) - 2 * sx * sy * dx * dy
        hoist = 2 * ld * (sx * cy * dx + cx * sy * dy) - ldd * cx * cy
        return (self.m_c + mp) * (self.g - w_dd) + mp * (l * rel + hoist)

    def residual(self, w_dd, y, yd, ydd, p):
        l, ld, _, mp = self.rope(p)
        sx, cx, sy, cy, dx, dy, ax, ay = self._angles(y, yd, ydd)
        a, b, grav = p.a, p.bridge_acceleration, self.g - w_dd
        row_x = l * cy**2 * ax - 2 * l * cy * sy * dx * dy + 2 * ld * cy**2 * dx
        row_y = l * ay + l * sy * cy * dx**2 + 2 * ld * dy
        return (
            mp
            * l
            * np.array(
                [
                    row_x + a * cx * cy + grav * sx * cy,
                    row_y - a * sx * sy + b * cy + grav * cx * sy,
                ]
            )
        )

    def partials(self, w_dd, y, yd, ydd, p):
        l, ld, ldd, mp = self.rope(p)
        k = mp * l
        sx, cx, sy, cy, dx, dy, ax, ay = self._angles(y, yd, ydd)
        a, b, grav = p.a, p.bridge_acceleration, self.g - w_dd
        spin = dx**2 + dy**2
        c2y = cy**2 - sy**2
        # d/dθ of the rope's direction terms s_x c_y and c_x s_y (the hoist's l̇, l̈ terms in P)
        along_x, along_y = cx * cy * dx - sx * sy * dy, cx * cy * dy - sx * sy * dx
        return BlockPartials(
            load_w=-(self.m_c + mp),
            load_y=(
                k * np.array([sx * cy, cx * sy]),
                2 * k * np.array([along_x, along_y]) + 2 * mp * ld * np.array([sx * cy, cx * sy]),
                k
                * np.array(
                    [
                        cx * cy * ax - sx * sy * ay - sx * cy * spin - 2 * cx * sy * dx * dy,
                        -sx * sy * ax + cx * cy * ay - cx * sy * spin - 2 * sx * cy * dx * dy,
                    ]
                )
                + mp
                * np.array([2 * ld * along_x + ldd * sx * cy, 2 * ld * along_y + ldd * cx * sy]),
            ),
            res_w=k * np.array([-sx * cy, -cx * sy]),
            res_y=(
                k * np.array([[l * cy**2, 0.0], [0.0, l]]),
                k
                * np.array(
                    [
                        [-2 * l * cy * sy * dy + 2 * ld * cy**2, -2 * l * cy * sy * dx],
                        [2 * l * sy * cy * dx, 2 * ld],
                    ]
                ),
                k
                * np.array(
                    [
                        [
                            -a * sx * cy + grav * cx * cy,
                            -2 * l * cy * sy * ax
                            - 2 * l * c2y * dx * dy
                            - 4 * ld * cy * sy * dx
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
        l, _, ldd, mp = self.rope(p)
        sx, cx, sy, cy, dx, dy, ax, ay = self._angles(y, yd, ydd)
        a, b, grav = p.a, p.bridge_acceleration, self.g - w_dd
        tension = mp * (grav * cx * cy - a * sx * cy - b * sy + l * (cy**2 * dx**2 + dy**2) - ldd)
        return {
            "swing_angle": y[:, 0],
            "swing_rate": yd[:, 0],
            "swing_angle_y": y[:, 1],
            "swing_rate_y": yd[:, 1],
            "wheel_load": self.load(w_dd, y, yd, ydd, p),
            "rope_tension": tension,
            # the trolley drive pulls against the rope's x-component T sinθx cosθy
            "drive_force": self.m_c * a - tension * sx * cy,
            "payload_depth": l * cx * cy,
        }


class SphericalElasticRopeBlock(ElasticRopeBlock):
    """The payload on an elastic rope swinging in two planes: three unknowns, the stretch s
    (m), θx (in the girder's plane) and θy (across it).

    With the unstretched length l(t) (the hoist) and ``ρ = l + s`` the payload sits at
    ``r = (x_c + ρ sinθx cosθy, Y + ρ sinθy, −W − ρ cosθx cosθy)`` (the public convention of
    :class:`SphericalPendulumBlock`, with the stretched length). The rope is the planar
    :class:`ElasticRopeBlock`'s: ``k = n EA / l(t)`` or a fixed k, damping c, the force
    ``T = k s + c ṡ`` while taut and 0 while slack, the grounded load and its events. With
    ``G = g − Ẅ``, ``a = ẍ_c``, ``b`` the trolley's lateral acceleration (Ÿ, plus V̈ on a
    laterally flexible girder), ``s_x = sinθx`` etc., ``ρ̇ = l̇ + ṡ``, ``ρ̈ = l̈ + s̈`` and
    m = m_c + m_p, Lagrange's equations (derived symbolically in the test suite) are::

        P   = m G − m_p (ρ c_x c_y)''                 (= m_c G + T c_x c_y on solutions)
        r_s = m_p (ρ̈ − ρ (c_y² θ̇x² + θ̇y²) + a s_x c_y + b s_y − G c_x c_y) + T
        r_x = m_p ρ (ρ c_y² θ̈x − 2ρ c_y s_y θ̇x θ̇y + 2ρ̇ c_y² θ̇x + a c_x c_y + G s_x c_y)
        r_y = m_p ρ (ρ θ̈y + ρ s_y c_y θ̇x² + 2ρ̇ θ̇y − a s_x s_y + b c_y + G c_x s_y)

    with ``(ρ c_x c_y)'' = ρ̈ c_x c_y − 2ρ̇ (s_x c_y θ̇x + c_x s_y θ̇y) − ρ (s_x c_y θ̈x +
    c_x s_y θ̈y + c_x c_y (θ̇x² + θ̇y²) − 2 s_x s_y θ̇x θ̇y)``; the angle rows are scaled by
    m_p ρ. With θy ≡ 0 and b = 0 the rows (s, θx) are the planar block's and r_y holds
    identically. The horizontal force of the trolley on the girder (+y) is
    ``H = −m b − m_p (ρ s_y)''`` (= T s_y − m_c b on solutions).

    **A grounded load** does not swing: as the planar block, ``Ẅ + ρ̈ = 0``, ``θ̈x = θ̈y = 0``,
    ``P = m_c G + T`` and ``H = −m_c b`` (the load starts at θx = θy = 0).

    Parameters
    ----------
    trolley_mass, payload_mass, cable_length, gravity, rope_stiffness, rope_damping, rope_EA,
    grounded, slack
        As :class:`ElasticRopeBlock`.
    initial_angle_y, initial_rate_y : float
        θy (rad) and θ̇y (rad/s) at t = 0.
    """

    name = "spherical_elastic_pendulum"
    size = 3

    def __init__(self, *args, initial_angle_y: float = 0.0, initial_rate_y: float = 0.0, **kw):
        super().__init__(*args, **kw)
        self.angle_y, self.rate_y = float(initial_angle_y), float(initial_rate_y)

    @staticmethod
    def scenario_options(scenario) -> dict[str, float]:
        p = scenario.payload
        return {
            **ElasticRopeBlock.scenario_options(scenario),
            "initial_angle_y": p.initial_angle_y,
            "initial_rate_y": p.initial_rate_y,
        }

    def release_stretch(self, angle, rate):
        """Rope stretch s (m) at the release: −slack for a grounded load; hanging, in radial
        balance ``k s = m_p (g c_x c_y + (l + s)(c_y² θ̇x² + θ̇y²))``."""
        if self.grounded:
            return -self.slack
        mp, k = self.m_p, self.stiffness(self.l)
        spin = np.cos(self.angle_y) ** 2 * rate**2 + self.rate_y**2
        cc = np.cos(angle) * np.cos(self.angle_y)
        return mp * (self.g * cc + self.l * spin) / (k - mp * spin)

    def initial_state(self, angle, rate):
        stretch = self.release_stretch(angle, rate)
        return np.array([stretch, angle, self.angle_y]), np.array([0.0, rate, self.rate_y])

    def _release_tension(self, angle, rate):
        return self.stiffness(self.l) * max(self.release_stretch(angle, rate), 0.0)

    def release_load(self, angle, rate):
        """``m_c g + T₀ c_x c_y`` with the rope force T₀ = k s of :meth:`release_stretch`."""
        cc = np.cos(angle) * np.cos(self.angle_y)
        return self.m_c * self.g + self._release_tension(angle, rate) * cc

    def release_lateral_force(self, angle, rate):
        """H (N) at the release, trolley and bridge at rest: the rope's pull ``T₀ sin θy₀``."""
        return self._release_tension(angle, rate) * np.sin(self.angle_y)

    @staticmethod
    def _angles(y, yd, ydd):
        return SphericalPendulumBlock._angles(y[..., 1:], yd[..., 1:], ydd[..., 1:])

    def _air(self, w_dd, y, yd, ydd, p):
        """The state's pieces in the air: ``(ρ, ρ̇, ρ̈, G, a, b, sines and cosines, rates)``."""
        l, ld, ldd, mp, k, c, grounded = self._state(y, yd, ydd, p)
        rho, rhod, rhodd = l + y[..., 0], ld + yd[..., 0], ldd + ydd[..., 0]
        return (rho, rhod, rhodd, self.g - w_dd, p.a, p.bridge_acceleration, mp, k, c,
                grounded, self._angles(y, yd, ydd))  # fmt: skip

    def load(self, w_dd, y, yd, ydd, p):
        rho, rhod, rhodd, grav, _, _, mp, k, c, grounded, ang = self._air(w_dd, y, yd, ydd, p)
        sx, cx, sy, cy, dx, dy, ax, ay = ang
        jerk = sx * cy * ax + cx * sy * ay + cx * cy * (dx**2 + dy**2) - 2 * sx * sy * dx * dy
        depth_acc = rhodd * cx * cy - 2 * rhod * (sx * cy * dx + cx * sy * dy) - rho * jerk
        air = (self.m_c + mp) * grav - mp * depth_acc
        ground = self.m_c * grav + k * y[..., 0] + c * yd[..., 0]
        return np.where(grounded > 0, ground, air)

    def residual(self, w_dd, y, yd, ydd, p):
        rho, rhod, rhodd, grav, a, b, mp, k, c, grounded, ang = self._air(w_dd, y, yd, ydd, p)
        sx, cx, sy, cy, dx, dy, ax, ay = ang
        if grounded > 0:
            return np.array([mp * (rhodd + w_dd), mp * rho**2 * ax, mp * rho**2 * ay])
        spin = cy**2 * dx**2 + dy**2
        return np.array(
            [
                mp * (rhodd - rho * spin + a * sx * cy + b * sy - grav * cx * cy)
                + k * y[0]
                + c * yd[0],
                mp * rho * (rho * cy**2 * ax - 2 * rho * cy * sy * dx * dy
                            + 2 * rhod * cy**2 * dx + a * cx * cy + grav * sx * cy),
                mp * rho * (rho * ay + rho * sy * cy * dx**2 + 2 * rhod * dy
                            - a * sx * sy + b * cy + grav * cx * sy),
            ]
        )  # fmt: skip

    def partials(self, w_dd, y, yd, ydd, p):
        rho, rhod, rhodd, grav, a, b, mp, k, c, grounded, ang = self._air(w_dd, y, yd, ydd, p)
        sx, cx, sy, cy, dx, dy, ax, ay = ang
        if grounded > 0:
            return BlockPartials(
                load_w=-self.m_c,
                load_y=(np.zeros(3), np.array([c, 0.0, 0.0]), np.array([k, 0.0, 0.0])),
                res_w=np.array([mp, 0.0, 0.0]),
                res_y=(
                    np.diag([mp, mp * rho**2, mp * rho**2]),
                    np.zeros((3, 3)),
                    np.array([[0.0] * 3, [2 * mp * rho * ax, 0, 0], [2 * mp * rho * ay, 0, 0]]),
                ),
            )
        spin = dx**2 + dy**2
        jerk = sx * cy * ax + cx * sy * ay + cx * cy * spin - 2 * sx * sy * dx * dy
        # ∂/∂θx and ∂/∂θy of (s_x c_y θ̇x + c_x s_y θ̇y) and of ``jerk``
        h_x, h_y = cx * cy * dx - sx * sy * dy, cx * cy * dy - sx * sy * dx
        j_x = cx * cy * ax - sx * sy * ay - sx * cy * spin - 2 * cx * sy * dx * dy
        j_y = -sx * sy * ax + cx * cy * ay - cx * sy * spin - 2 * sx * cy * dx * dy
        c2y, sc = cy**2 - sy**2, sy * cy
        f_x = rho * cy**2 * ax - 2 * rho * sc * dx * dy + 2 * rhod * cy**2 * dx
        f_x += a * cx * cy + grav * sx * cy
        f_y = rho * ay + rho * sc * dx**2 + 2 * rhod * dy - a * sx * sy + b * cy + grav * cx * sy
        mr = mp * rho
        return BlockPartials(
            load_w=-(self.m_c + mp),
            load_y=(
                mp * np.array([-cx * cy, rho * sx * cy, rho * cx * sy]),
                mp * np.array([2 * (sx * cy * dx + cx * sy * dy),
                               2 * rhod * sx * cy + 2 * rho * h_x,
                               2 * rhod * cx * sy + 2 * rho * h_y]),
                mp * np.array([jerk,
                               rhodd * sx * cy + 2 * rhod * h_x + rho * j_x,
                               rhodd * cx * sy + 2 * rhod * h_y + rho * j_y]),
            ),
            res_w=np.array([mp * cx * cy, -mr * sx * cy, -mr * cx * sy]),
            res_y=(
                np.diag([mp, mr * rho * cy**2, mr * rho]),
                np.array([
                    [c, -2 * mr * cy**2 * dx, -2 * mr * dy],
                    [2 * mr * cy**2 * dx, mr * (2 * rhod * cy**2 - 2 * rho * sc * dy),
                     -2 * mr * rho * sc * dx],
                    [2 * mr * dy, 2 * mr * rho * sc * dx, 2 * mr * rhod],
                ]),
                np.array([
                    [k - mp * (cy**2 * dx**2 + dy**2), mp * (a * cx * cy + grav * sx * cy),
                     mp * (2 * rho * sc * dx**2 - a * sx * sy + b * cy + grav * cx * sy)],
                    [mp * (f_x + rho * (cy**2 * ax - 2 * sc * dx * dy)),
                     mr * (-a * sx * cy + grav * cx * cy),
                     mr * (-2 * rho * sc * ax - 2 * rho * c2y * dx * dy - 4 * rhod * sc * dx
                           - a * cx * sy - grav * sx * sy)],
                    [mp * (f_y + rho * (ay + sc * dx**2)),
                     mr * (-a * cx * sy - grav * sx * sy),
                     mr * (rho * c2y * dx**2 - a * sx * cy - b * sy + grav * cx * cy)],
                ]),
            ),
        )  # fmt: skip

    def lateral_force(self, y, yd, ydd, p):
        """``H = −m b − m_p (ρ s_y)''`` (N), the horizontal force of the trolley on the girder
        (+y) for the trolley's lateral acceleration b (``p``'s drive column Ÿ); ``−m_c b`` for
        a grounded load. Batched like :meth:`load`."""
        rho, rhod, rhodd, _, _, b, mp, _, _, grounded, ang = self._air(0.0, y, yd, ydd, p)
        _, _, sy, cy, _, dy, _, ay = ang
        swing = rhodd * sy + 2 * rhod * cy * dy + rho * (cy * ay - sy * dy**2)
        return np.where(grounded > 0, -self.m_c * b, -(self.m_c + mp) * b - mp * swing)

    def lateral_partials(self, y, yd, ydd, p):
        """``(∂H/∂b, (∂H/∂ÿ, ∂H/∂ẏ, ∂H/∂y), ∂r/∂b)`` at one state (the stretch row holds b as
        ``m_p b s_y``, θy's as ``m_p ρ b c_y``)."""
        rho, rhod, rhodd, _, _, _, mp, _, _, grounded, ang = self._air(0.0, y, yd, ydd, p)
        _, _, sy, cy, _, dy, _, ay = ang
        if grounded > 0:
            return -self.m_c, (np.zeros(3),) * 3, np.zeros(3)
        h_y = (
            -mp * np.array([sy, 0.0, rho * cy]),
            -mp * np.array([2 * cy * dy, 0.0, 2 * rhod * cy - 2 * rho * sy * dy]),
            -mp * np.array([cy * ay - sy * dy**2, 0.0,
                            rhodd * cy - 2 * rhod * sy * dy - rho * (sy * ay + cy * dy**2)]),
        )  # fmt: skip
        return -(self.m_c + mp), h_y, np.array([mp * sy, 0.0, mp * rho * cy])

    def outputs(self, w_dd, y, yd, ydd, p):
        l, _, _, _, k, c, _ = self._state(y, yd, ydd, p)
        tx, ty = y[:, 1], y[:, 2]
        tension = k * y[:, 0] + c * yd[:, 0]
        return {
            "swing_angle": tx,
            "swing_rate": yd[:, 1],
            "swing_angle_y": ty,
            "swing_rate_y": yd[:, 2],
            "wheel_load": self.load(w_dd, y, yd, ydd, p),
            "rope_tension": tension,
            # the trolley drive pulls against the rope's x-component T sinθx cosθy
            "drive_force": self.m_c * p.a - tension * np.sin(tx) * np.cos(ty),
            "payload_depth": (l + y[:, 0]) * np.cos(tx) * np.cos(ty),
        }


#: model name (``simulation.model``) -> payload block
BLOCKS: dict[str, type[PayloadBlock]] = {
    cls.name: cls
    for cls in (
        ForceBlock,
        MassBlock,
        PendulumBlock,
        ElasticRopeBlock,
        SphericalPendulumBlock,
        SphericalElasticRopeBlock,
    )
}
