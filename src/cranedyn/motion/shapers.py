"""Anti-sway input shaping: ZV, ZVD, ZVDD and EI shapers convolved with a trolley motion.

A shaper is a short train of impulses ``A_j`` at times ``t_j`` (``Σ A_j = 1``). Convolving a
motion with it gives ``x(t) = Σ A_j x_base(t − t_j)``: the same travel, the move lasting
``t_n`` longer, and the residual swing at the design frequency cancelled. For a swing of
frequency ``ω_n`` and damping ratio ``ζ``, with ``K = exp(−ζπ/√(1−ζ²))`` and the half period
``Δ = π / (ω_n √(1−ζ²))`` (Singer & Seering, 1990; Singhose, 2009):

- ZV:  ``A = [1, K] / (1 + K)``, ``t = [0, Δ]``;
- ZVD: ``A = [1, 2K, K²] / (1 + K)²``, ``t = [0, Δ, 2Δ]``;
- ZVDD: ``A = [1, 3K, 3K², K³] / (1 + K)³``, ``t = [0, Δ, 2Δ, 3Δ]``;
- EI (extra-insensitive, undamped): ``A = [(1 + V)/4, (1 − V)/2, (1 + V)/4]``,
  ``t = [0, Δ, 2Δ]``: it leaves the tolerable fraction V (``shaper_tolerance``) at ω_n itself
  and a zero on either side, which widens the band of frequencies with at most V left
  (Singhose, Seering & Singer, 1994).

For an undamped pendulum of actual frequency ω, a shaper designed for ω_n leaves the
fraction ``|H(ω)| = |Σ A_j e^{iωt_j}|`` of the unshaped residual swing; with ζ = 0 this is
``|cos(πω/(2ω_n))|`` for ZV and ``cos²(πω/(2ω_n))`` for ZVD, which is why ZVD tolerates
errors in the cable length much better.
"""

from __future__ import annotations

import math

import numpy as np

from .profiles import Kinematics, TrolleyMotion, local_time
from .swing import pendulum_frequency, swing_length

#: the shapers, in order of growing robustness and length
SHAPER_KINDS = ("none", "zv", "zvd", "zvdd", "ei")

#: the default tolerable residual fraction V of the EI shaper
EI_TOLERANCE = 0.05


def shaper_impulses(
    kind: str, frequency: float, damping: float = 0.0, tolerance: float = EI_TOLERANCE
):
    """Impulse amplitudes (1) and times (s) of a shaper.

    Parameters
    ----------
    kind : {"none", "zv", "zvd", "zvdd", "ei"}
    frequency : float
        Undamped natural frequency ω_n the shaper cancels (rad/s).
    damping : float
        Damping ratio ζ it is designed for, 0 <= ζ < 1 (EI: 0 only).
    tolerance : float
        EI only: the residual fraction V left at ω_n, 0 < V < 1.

    Returns
    -------
    amplitudes, times : ndarray, shape (n,)
    """
    if kind == "none":
        return np.array([1.0]), np.array([0.0])
    root = math.sqrt(1.0 - damping**2)
    k = math.exp(-damping * math.pi / root)
    half_period = math.pi / (frequency * root)
    if kind == "zv":
        return np.array([1.0, k]) / (1 + k), np.array([0.0, half_period])
    if kind in ("zvd", "zvdd"):
        # ZV convolved with itself once (ZVD) or twice (ZVDD): binomial weights in K.
        order = 2 if kind == "zvd" else 3
        weights = np.array([math.comb(order, j) * k**j for j in range(order + 1)])
        return weights / (1 + k) ** order, half_period * np.arange(order + 1.0)
    if kind == "ei":
        if damping != 0.0:
            raise ValueError("the EI shaper is designed for an undamped swing (damping 0)")
        v = tolerance
        return (
            np.array([(1 + v) / 4, (1 - v) / 2, (1 + v) / 4]),
            np.array([0.0, half_period, 2 * half_period]),
        )
    raise ValueError(f"unknown shaper {kind!r}; allowed: {', '.join(SHAPER_KINDS)}")


def shaper_gain(
    kind: str,
    omega,
    design_frequency: float,
    damping: float = 0.0,
    tolerance: float = EI_TOLERANCE,
) -> np.ndarray:
    """``|H(ω)| = |Σ A_j e^{iωt_j}|``: the fraction of residual swing left at frequency ω
    (rad/s, scalar or array) by a shaper designed for ``design_frequency`` (rad/s)."""
    amplitudes, times = shaper_impulses(kind, design_frequency, damping, tolerance)
    omega = np.asarray(omega, dtype=float)
    return np.abs(np.sum(amplitudes * np.exp(1j * np.multiply.outer(omega, times)), axis=-1))


class ShapedMotion(TrolleyMotion):
    """A motion convolved with a shaper: ``x(t) = Σ A_j x_base(t − t_j)``.

    Before its own start each copy rests at the base motion's start, so the shaped motion
    starts at rest and ends at rest at the same place. Its breakpoints are the union of the
    base breakpoints shifted by every impulse time, so Newmark keeps its second order.

    Parameters
    ----------
    base : TrolleyMotion
        A motion that starts at t = 0 from rest and stops (``stop_time`` not None).
    amplitudes, times : ndarray, shape (n,)
        The shaper's impulses (see :func:`shaper_impulses`).
    """

    def __init__(self, base: TrolleyMotion, amplitudes, times):
        if base.stop_time is None:
            raise ValueError("a shaped motion needs a base motion that stops")
        self.base = base
        self.amplitudes = np.asarray(amplitudes, float)
        self.delays = np.asarray(times, float)
        shift = float(self.delays[-1])
        self.end_time = base.end_time + shift
        self.stop_time = base.stop_time + shift
        self.breakpoints = np.unique(np.add.outer(self.delays, base.breakpoints).ravel())
        # A sum of delayed copies with positive weights of a motion that never turns back
        # never turns back either (its speed is a positive sum of speeds of one sign).
        self.monotone = bool(base.monotone and np.all(self.amplitudes >= 0))
        self._rest = base.evaluate(np.array([0.0]), side=-1).x[0]
        fine = np.linspace(0.0, self.stop_time, 4001)
        probe = np.union1d(fine, self.breakpoints)
        self.peak_acceleration = float(
            max(np.abs(self.evaluate(probe, side=s).a).max() for s in (-1, 1))
        )

    def evaluate(self, t, side=-1):
        t = np.asarray(t, dtype=float)
        x, v, a = np.zeros_like(t), np.zeros_like(t), np.zeros_like(t)
        scale = 1e-9 * max(1.0, self.stop_time)
        for amp, delay in zip(self.amplitudes, self.delays, strict=True):
            tau = local_time(t, delay, self.base.breakpoints, scale)
            before = (tau < 0) | ((tau == 0) & (side < 0))
            k = self.base.evaluate(np.where(before, 0.0, tau), side=side)
            x += amp * np.where(before, self._rest, k.x)
            v += amp * np.where(before, 0.0, k.v)
            a += amp * np.where(before, 0.0, k.a)
        return Kinematics(x, v, a)


def shaped_motion(
    base: TrolleyMotion,
    kind: str,
    frequency: float,
    damping: float = 0.0,
    tolerance: float = EI_TOLERANCE,
):
    """``base`` convolved with the shaper ``kind`` for ω_n = ``frequency`` (rad/s); ``base``
    itself when ``kind`` is ``"none"``."""
    if kind == "none":
        return base
    amplitudes, times = shaper_impulses(kind, frequency, damping, tolerance)
    return ShapedMotion(base, amplitudes, times)


def band_centre_frequency(gravity: float, shortest: float, longest: float) -> float:
    """The centre (rad/s) of the swing-frequency band of cable lengths ``shortest`` ..
    ``longest`` (m): ``(√(g/l_min) + √(g/l_max)) / 2``. A shaper designed there spreads its
    insensitivity evenly over the band's frequencies."""
    return (pendulum_frequency(gravity, shortest) + pendulum_frequency(gravity, longest)) / 2


def design_frequency(scenario, base: TrolleyMotion | None = None, section=None) -> float:
    """The swing frequency (rad/s) a scenario's shaper is designed for.

    ``motion.shaper_frequency`` if given; else the centre of the frequency band of
    ``motion.shaper_cable_range``; else ``√(g/l)`` at the current cable length, which is the
    length when the trolley stops (``base.stop_time``, the start of the residual swing; the
    hoist's rope length there, :func:`cranedyn.motion.swing.cable_length_at`). ``section`` is
    the section whose shaper it is (default ``motion``; the bridge's for ``[bridge]``).
    """
    m, g = section if section is not None else scenario.motion, scenario.simulation.gravity
    if m.shaper_frequency is not None:
        return m.shaper_frequency
    if getattr(m, "shaper_cable_range", None) is not None:
        return band_centre_frequency(g, *m.shaper_cable_range)
    stop = base.stop_time if base is not None else None
    return pendulum_frequency(g, swing_length(scenario, stop))
