"""Engineering analyses: girder frequencies, swing–girder resonance, and residual swing.

Frequencies
    The loaded girder's natural frequencies with the trolley and payload at position x solve the
    generalised eigenproblem ``K ψ = ω² M ψ`` with ``K = diag(m_b ω_i²)`` and
    ``M = m_b I + m φ(x) φ(x)ᵀ`` (``m = m_c + m_p``: an inextensible cable makes the payload move
    vertically with the girder). With an elastic rope the payload gets its own vertical degree
    of freedom on a spring of stiffness k.

Resonance
    The payload's pendulum frequency is ``ω_p = √(g/l)``. The resonance criterion of the source
    paper is ``ω_p = ω_1 / 2`` (a parametric resonance: the swing modulates the rope tension at
    twice its own frequency), i.e. the cable length ``l = 4 g / ω_1²``. ``ω_1`` is the *loaded*
    fundamental, which depends on where the trolley is: it falls from the unloaded value with the
    trolley at a support to its minimum at midspan. Along a move the criterion therefore covers
    a band of cable lengths, and :func:`resonance_band` returns it.

Residual swing
    For small angles on a rigid girder the swing obeys ``l θ̈ + g θ = −a(t)``. A move that
    starts from rest leaves the residual amplitude ``(ω/g) |∫ a(t) e^{iωt} dt|`` with
    ``ω = √(g/l)``. For the symmetric profiles the integral has closed forms
    (:func:`phase_swing_amplitude`); an input shaper multiplies it by ``|H(ω)|``
    (:mod:`cranedyn.motion.shapers`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..model.girder import ModalGirder
from ..motion.swing import pendulum_frequency, rope_stiffness, swing_length

# -- frequencies ---------------------------------------------------------------------------


def loaded_frequencies(
    girder: ModalGirder,
    position: float,
    mass: float,
    rope_stiffness: float | None = None,
    payload_mass: float = 0.0,
) -> np.ndarray:
    """Natural circular frequencies (rad/s) of the girder carrying a point mass at ``position``.

    Parameters
    ----------
    girder : ModalGirder
        The modal basis (N modes).
    position : float
        Trolley position x (m).
    mass : float
        Mass rigidly attached to the girder at x (kg): ``m_c + m_p`` for an inextensible rope,
        ``m_c`` alone when ``rope_stiffness`` is given.
    rope_stiffness : float, optional
        Axial rope stiffness k (N/m). When given, ``payload_mass`` hangs on it as an extra degree
        of freedom (the elastic rope's bouncing).
    payload_mass : float
        m_p (kg), used only with ``rope_stiffness``.

    Returns
    -------
    ndarray, shape (N,) or (N + 1,)
        Ascending circular frequencies (rad/s).
    """
    from scipy.linalg import eigh

    phi, _, _ = girder.shapes(position)
    m_b, omega = girder.modal_mass, girder.omega
    mass_matrix = m_b * np.eye(girder.modes) + mass * np.outer(phi, phi)
    stiffness = np.diag(m_b * omega**2)
    if rope_stiffness is not None:
        k = rope_stiffness
        n = girder.modes + 1
        big_m, big_k = np.zeros((n, n)), np.zeros((n, n))
        big_m[:-1, :-1] = mass_matrix
        big_m[-1, -1] = payload_mass
        big_k[:-1, :-1] = stiffness + k * np.outer(phi, phi)
        big_k[:-1, -1] = big_k[-1, :-1] = -k * phi
        big_k[-1, -1] = k
        mass_matrix, stiffness = big_m, big_k
    eigenvalues = eigh(stiffness, mass_matrix, eigvals_only=True)
    return np.sqrt(np.clip(eigenvalues, 0.0, None))


def scenario_frequencies(scenario, position: float) -> np.ndarray:
    """Loaded natural frequencies (rad/s) of a scenario's crane with the trolley at ``position``.

    These are the crane's: trolley and payload act as masses on the girder for every model
    (the ``force`` model leaves their inertia out, so its simulated girder vibrates at the
    unloaded frequencies instead). With ``elastic_pendulum`` the payload hangs on the rope's
    spring.
    """
    girder = ModalGirder.from_scenario(scenario)
    m_c, m_p = scenario.trolley.mass, scenario.payload.mass
    k = rope_stiffness(scenario)
    if k is not None:
        return loaded_frequencies(girder, position, m_c, k, m_p)
    return loaded_frequencies(girder, position, m_c + m_p)


def resonance_cable_length(girder_frequency: float, gravity: float) -> float:
    """Cable length (m) whose pendulum frequency is half ``girder_frequency`` (rad/s).

    ``√(g/l) = ω_1/2``  gives  ``l = 4 g / ω_1²``.
    """
    return 4.0 * gravity / girder_frequency**2


@dataclass(frozen=True)
class ResonanceBand:
    """The cable lengths at which the paper's resonance criterion holds along a move.

    Attributes
    ----------
    positions : ndarray, shape (n,)
        Trolley positions checked (m).
    fundamental : ndarray, shape (n,)
        Loaded girder fundamental ω_1 at each position (rad/s).
    lengths : ndarray, shape (n,)
        Resonant cable length ``4 g / ω_1²`` at each position (m).
    """

    positions: np.ndarray
    fundamental: np.ndarray
    lengths: np.ndarray

    @property
    def low(self) -> float:
        return float(self.lengths.min())

    @property
    def high(self) -> float:
        return float(self.lengths.max())

    def distance(self, cable_length: float) -> float:
        """Relative distance of ``cable_length`` (m) from the band (0 inside it)."""
        if cable_length < self.low:
            return self.low / cable_length - 1.0
        if cable_length > self.high:
            return cable_length / self.high - 1.0
        return 0.0


def resonance_band(scenario, samples: int = 41) -> ResonanceBand:
    """Resonant cable lengths over the trolley positions the scenario's move visits on the span."""
    from ..motion import trolley_motion

    motion = trolley_motion(scenario)
    span = scenario.girder.length
    duration = scenario.simulation.duration or motion.end_time
    times = np.union1d(np.linspace(0.0, duration, 2001), motion.breakpoints)
    x = np.clip(motion.evaluate(times[times <= duration]).x, 0.0, span)
    lo, hi = float(x.min()), float(x.max())
    positions = np.linspace(lo, hi, samples) if hi > lo else np.array([lo])
    if lo < span / 2 < hi:  # the lowest fundamental is at midspan: always include it
        positions = np.union1d(positions, [span / 2])
    omega1 = np.array([scenario_frequencies(scenario, x)[0] for x in positions])
    g = scenario.simulation.gravity
    return ResonanceBand(positions, omega1, resonance_cable_length(omega1, g))


def resonance_warning(scenario, band: ResonanceBand | None = None) -> str | None:
    """A one-line warning when the cable length is within ``simulation.resonance_margin`` of
    the resonance band of the move, else None. A margin of 0 switches the check off, and the
    models without swing (``force``, ``mass``) never warn. ``band``: the scenario's
    :func:`resonance_band`, if the caller has it already."""
    margin = scenario.simulation.resonance_margin
    if margin <= 0 or scenario.simulation.model not in ("pendulum", "elastic_pendulum"):
        return None  # models without swing cannot show the coupling
    band = resonance_band(scenario) if band is None else band
    length = swing_length(scenario)
    gap = band.distance(length)
    if gap > margin:
        return None
    where = "inside" if gap == 0 else f"within {100 * gap:.3g} % of"
    return (
        f"cable length {length:.4g} m is {where} the resonance band {band.low:.4g}..{band.high:.4g}"
        f" m (pendulum frequency = half the loaded girder fundamental along the move; "
        f"simulation.resonance_margin = {margin:g}); expect strong swing-girder coupling"
    )


@dataclass(frozen=True)
class FrequencyTable:
    """Frequencies of a scenario's crane with the trolley at one position.

    Attributes
    ----------
    position : float
        Trolley position (m).
    unloaded, loaded : ndarray, shape (N,) and (N,) or (N + 1,)
        Circular frequencies (rad/s) without and with the trolley + payload.
    pendulum : float
        Small-angle swing frequency √(g/l) (rad/s).
    resonance_length_unloaded, resonance_length_loaded : float
        Cable lengths (m) where the pendulum frequency is half the unloaded / loaded
        fundamental.
    """

    position: float
    unloaded: np.ndarray
    loaded: np.ndarray
    pendulum: float
    resonance_length_unloaded: float
    resonance_length_loaded: float

    def rows(self) -> list[dict[str, float]]:
        """One dict per mode: mode, unloaded and loaded ω (rad/s) and f (Hz)."""
        out = []
        for i in range(max(len(self.unloaded), len(self.loaded))):
            w0 = float(self.unloaded[i]) if i < len(self.unloaded) else math.nan
            w1 = float(self.loaded[i]) if i < len(self.loaded) else math.nan
            out.append(
                {
                    "mode": i + 1,
                    "unloaded_rad_s": w0,
                    "unloaded_Hz": w0 / (2 * math.pi),
                    "loaded_rad_s": w1,
                    "loaded_Hz": w1 / (2 * math.pi),
                }
            )
        return out


def frequency_table(scenario, position: float | None = None) -> FrequencyTable:
    """Unloaded and loaded frequencies, the pendulum frequency and the resonance cable lengths
    with the trolley at ``position`` (m; default midspan)."""
    girder = ModalGirder.from_scenario(scenario)
    x = girder.length / 2 if position is None else float(position)
    loaded = scenario_frequencies(scenario, x)
    g = scenario.simulation.gravity
    # The lowest vertical mode of the loaded crane; with an elastic rope it is the coupled
    # girder-bounce mode, which is what a tension fluctuation at twice the swing drives.
    fundamental = float(loaded[0])
    return FrequencyTable(
        position=x,
        unloaded=girder.omega.copy(),
        loaded=loaded,
        pendulum=pendulum_frequency(g, swing_length(scenario)),
        resonance_length_unloaded=resonance_cable_length(float(girder.omega[0]), g),
        resonance_length_loaded=resonance_cable_length(fundamental, g),
    )


def frequencies_along_span(scenario, positions: np.ndarray) -> np.ndarray:
    """Loaded frequencies (rad/s) at each trolley position, shape (len(positions), n)."""
    return np.array([scenario_frequencies(scenario, float(x)) for x in positions])


# -- residual swing ------------------------------------------------------------------------


def phase_swing_amplitude(
    profile: str, max_speed: float, accel_time, omega: float, gravity: float
) -> np.ndarray:
    """Swing amplitude (rad) left by one acceleration phase, small angles, rigid girder.

    ``(ω/g) |∫₀^{t_a} a(τ) e^{iωτ} dτ|`` in closed form, with ``a_0 = v_max / t_a`` and
    ``s = ω t_a``:

    - constant: ``(2 a_0 / g) |sin(s/2)|``; zero when t_a is a whole number of periods;
    - sine (half sine, peak ``π a_0 / 2``): ``(a_0/g) π² s |cos(s/2)| / |π² − s²|``
      (limit ``π² a_0 / (4g)`` at ``s = π``); zero at t_a = 1.5, 2.5, ... periods;
    - ramp (triangle, peak ``2 a_0``): ``(a_0/g) s [sin(s/4)/(s/4)]²``; zero at t_a = 2, 4, ...
      periods.

    Parameters
    ----------
    profile : {"constant", "ramp", "sine"}
    max_speed : float
        v_max (m/s).
    accel_time : float or ndarray
        t_a (s).
    omega : float
        Swing frequency (rad/s).
    gravity : float
        g (m/s²).
    """
    t_a = np.asarray(accel_time, dtype=float)
    a0 = max_speed / t_a
    s = omega * t_a
    if profile == "constant":
        return 2 * a0 / gravity * np.abs(np.sin(s / 2))
    if profile == "sine":
        near = np.isclose(s, math.pi, rtol=1e-6, atol=0.0)
        denom = np.where(near, 1.0, math.pi**2 - s**2)
        general = a0 / gravity * math.pi**2 * s * np.abs(np.cos(s / 2)) / np.abs(denom)
        return np.where(near, math.pi**2 * a0 / (4 * gravity), general)
    if profile == "ramp":
        return a0 / gravity * s * np.sinc(s / (4 * math.pi)) ** 2
    raise ValueError(f"no closed form for profile {profile!r}")


def residual_swing_closed_form(
    profile: str,
    max_speed: float,
    accel_time,
    distance: float,
    omega: float,
    gravity: float,
    shaper: str = "none",
    shaper_frequency: float | None = None,
    shaper_damping: float = 0.0,
    shaper_tolerance: float = 0.05,
) -> np.ndarray:
    """Residual swing amplitude (rad) after a whole symmetric move, small angles, rigid girder.

    The deceleration repeats the acceleration with the opposite sign ``t_a + t_c = D / v_max``
    later, so the move's spectrum is the phase's times ``1 − e^{iωD/v_max}``:
    ``θ_res = phase amplitude × 2 |sin(ω D / (2 v_max))|``, times ``|H(ω)|`` of the shaper
    designed for ``shaper_frequency`` (rad/s, default ``omega``).
    """
    from ..motion.shapers import shaper_gain

    phase = phase_swing_amplitude(profile, max_speed, accel_time, omega, gravity)
    factor = 2 * abs(math.sin(omega * distance / (2 * max_speed)))
    design = omega if shaper_frequency is None else shaper_frequency
    return phase * factor * shaper_gain(shaper, omega, design, shaper_damping, shaper_tolerance)


def residual_swing_of_motion(motion, omega: float, gravity: float) -> float:
    """Residual swing amplitude (rad) of any motion that ends at rest, small angles, rigid
    girder: ``(ω/g) |∫ a(t) e^{iωt} dt|`` by Gauss–Legendre quadrature on pieces where the
    acceleration is smooth (between breakpoints and table knots), each at most an eighth of
    a swing period long, so 24 points per piece are exact to round-off."""
    if motion.stop_time is None:
        raise ValueError("the motion never stops, so it has no residual swing")
    edges = np.union1d(_smooth_edges(motion), [0.0, motion.stop_time])
    edges = edges[(edges >= 0) & (edges <= motion.stop_time)]
    longest = 2 * math.pi / omega / 8
    nodes, weights = np.polynomial.legendre.leggauss(24)
    total = 0.0 + 0.0j
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        pieces = max(1, math.ceil((hi - lo) / longest))
        for a_lo, a_hi in zip(
            np.linspace(lo, hi, pieces + 1)[:-1], np.linspace(lo, hi, pieces + 1)[1:], strict=True
        ):
            t = a_lo + (a_hi - a_lo) * (nodes + 1) / 2
            a = motion.evaluate(t).a
            total += (a_hi - a_lo) / 2 * np.sum(weights * a * np.exp(1j * omega * t))
    return float(omega / gravity * abs(total))


def _smooth_edges(motion) -> np.ndarray:
    """Times (s) between which a motion's acceleration is smooth: its breakpoints, the knots
    of a time table, and for a shaped motion those of its base shifted by every delay."""
    own = np.asarray(motion.breakpoints, dtype=float)
    if hasattr(motion, "base") and hasattr(motion, "delays"):
        shifted = np.add.outer(motion.delays, _smooth_edges(motion.base)).ravel()
        return np.union1d(own, shifted)
    if hasattr(motion, "moves") and hasattr(motion, "starts"):  # a move sequence
        parts = [t0 + _smooth_edges(m) for t0, m in zip(motion.starts, motion.moves, strict=True)]
        return np.union1d(own, np.concatenate(parts))
    knots = getattr(motion, "times", None)
    return own if knots is None else np.union1d(own, np.asarray(knots, dtype=float))


def swing_zero_times(profile: str, omega: float, count: int = 3) -> np.ndarray:
    """The first ``count`` acceleration times (s) at which a phase leaves no swing.

    constant: k T; sine: (k + ½) T, k >= 1; ramp: 2 k T; with T = 2π/ω.
    """
    period = 2 * math.pi / omega
    k = np.arange(1, count + 1)
    if profile == "constant":
        return k * period
    if profile == "sine":
        return (k + 0.5) * period
    if profile == "ramp":
        return 2 * k * period
    raise ValueError(profile)


def local_minima(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """x (refined by a parabola through the three samples) of the interior local minima of y."""
    i = np.where((y[1:-1] < y[:-2]) & (y[1:-1] <= y[2:]))[0] + 1
    out = []
    for k in i:
        x0, x1, x2 = x[k - 1 : k + 2]
        y0, y1, y2 = y[k - 1 : k + 2]
        # |sin|-type minima are V-shaped; a parabola on a fine grid still lands within a step.
        denom = (x0 - x1) * (x0 - x2) * (x1 - x2)
        a = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / denom
        b = (x2**2 * (y0 - y1) + x1**2 * (y2 - y0) + x0**2 * (y1 - y2)) / denom
        out.append(-b / (2 * a) if a > 0 and x0 <= -b / (2 * a) <= x2 else x1)
    return np.array(out)
