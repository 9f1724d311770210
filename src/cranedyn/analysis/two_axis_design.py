"""Anti-sway motion design on two axes: the trolley's traverse (x, ``[motion]``) and the
bridge's travel (y, ``[bridge]``) shaped together.

For small angles the spherical swing splits into two planar pendulums, one along each axis
(docs/model.md, "Spatial moves"), so each drive is designed against the swing along its own
axis, at that axis's frequency:

- along x (the girder), the frequency the trolley's shaper is designed for today,
  ``√(g/l)`` with the static rope stretch of an elastic rope
  (:func:`cranedyn.motion.shapers.design_frequency`);
- along y (the runway), the same ``√(g/l)`` on a laterally rigid girder; with lateral girder
  modes (``simulation.lateral_modes`` > 0 and ``girder.lateral_second_moment``), the lowest
  frequency of the pendulum hanging from the laterally flexible girder
  (:func:`lateral_swing_frequency`), which is lower.

Each option (profile × shaper, the same on both axes) gets the residual swing in each plane
from linear theory (closed form), and from the full spherical simulation the summary's
``residual_swing_amplitude_rad`` (θx) and ``residual_swing_amplitude_y_rad`` (θy), both taken
when the later of the two axes stops.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..motion import bridge_motion, crane_motion
from ..motion.shapers import design_frequency, shaper_gain
from .frequencies import (
    pendulum_frequency,
    residual_swing_closed_form,
    residual_swing_of_motion,
    swing_length,
)
from .motion_design import SHAPERS, SYMMETRIC, _theory, is_symmetric


@dataclass(frozen=True)
class TwoAxisOption:
    """One candidate move on both axes and the swing it leaves in each plane.

    Attributes
    ----------
    profile, shaper : str
        The same on both axes (``profile`` is ``"own"`` when an axis keeps its own profile:
        a table, an S-curve or a move sequence).
    residual_swing_theory_rad, residual_swing_theory_y_rad : float
        Linear theory on a rigid girder, in the girder's plane (θx, the trolley's move at
        the swing frequency along x) and across it (θy, the bridge's move at the frequency
        along y).
    residual_swing_amplitude_rad, residual_swing_amplitude_y_rad : float or None
        The spherical simulation's summary keys of the same names (None if not simulated).
    peak_acceleration_m_s2, peak_acceleration_y_m_s2 : float
        Largest |a| of the trolley and of the bridge.
    move_time_s : float
        Time until both axes rest.
    """

    profile: str
    shaper: str
    residual_swing_theory_rad: float
    residual_swing_theory_y_rad: float
    residual_swing_amplitude_rad: float | None
    residual_swing_amplitude_y_rad: float | None
    peak_acceleration_m_s2: float
    peak_acceleration_y_m_s2: float
    move_time_s: float

    def to_dict(self) -> dict:
        return dict(self.__dict__)


def is_two_axis(scenario) -> bool:
    """Whether a scenario moves on both axes: it has a ``[bridge]`` section that travels."""
    bridge = getattr(scenario, "bridge", None)
    return bridge is not None and bridge.travels


def lateral_swing_frequency(
    length: float,
    lateral_rigidity: float,
    mass_per_length: float,
    modes: int,
    position: float,
    trolley_mass: float,
    payload_mass: float,
    cable_length: float,
    gravity: float,
) -> float:
    """Lowest natural frequency (rad/s) of the payload swinging across a laterally flexible
    girder: small angles, the trolley at ``position`` (m).

    The girder's lateral sine modes r_i (modal mass ``m_b = ρAL/2``, frequencies
    ``(iπ/L)²√(EI_z/ρA)``) carry the trolley ``m_c`` at ``y_t = φᵀr`` and the payload at
    ``y_t + l θy``. Lagrange's equations for small motions give ``M ü + K u = 0`` with
    ``u = [r; θy]``::

        M = [[m_b I + (m_c + m_p) φφᵀ, m_p l φ], [m_p l φᵀ, m_p l²]]
        K = diag(m_b ω_i², m_p g l)

    The swing is the lowest mode; on a rigid girder (EI_z → ∞) it tends to ``√(g/l)`` from
    below.

    Parameters
    ----------
    length, lateral_rigidity, mass_per_length : float
        Span L (m), EI_z (N m²), ρA (kg/m).
    modes : int
        Number of lateral modes N (>= 1).
    position, trolley_mass, payload_mass, cable_length, gravity : float
        x (m), m_c (kg), m_p (kg), l (m), g (m/s²).
    """
    from scipy.linalg import eigh

    from ..model.girder import ModalGirder

    girder = ModalGirder(length, lateral_rigidity, mass_per_length, modes)
    phi, _, _ = girder.shapes(position)
    m_b, m_p, n = girder.modal_mass, payload_mass, modes
    mass, stiffness = np.zeros((n + 1, n + 1)), np.zeros((n + 1, n + 1))
    mass[:n, :n] = m_b * np.eye(n) + (trolley_mass + m_p) * np.outer(phi, phi)
    mass[:n, n] = mass[n, :n] = m_p * cable_length * phi
    mass[n, n] = m_p * cable_length**2
    stiffness[:n, :n] = np.diag(m_b * girder.omega**2)
    stiffness[n, n] = m_p * gravity * cable_length
    lowest = eigh(stiffness, mass, eigvals_only=True, subset_by_index=[0, 0])[0]
    return math.sqrt(max(float(lowest), 0.0))


def swing_frequencies(scenario) -> tuple[float, float]:
    """The small-angle swing frequencies (rad/s) along x and along y of a scenario's crane.

    x: ``√(g/l)`` at the swing length (the cable plus an elastic rope's static stretch);
    y: the same on a laterally rigid girder, else :func:`lateral_swing_frequency` with the
    trolley where it stops.
    """
    g = scenario.simulation.gravity
    length = swing_length(scenario)
    along_x = pendulum_frequency(g, length)
    modes = getattr(scenario.simulation, "lateral_modes", 0) or 0
    rigidity = getattr(scenario.girder, "lateral_second_moment", None)
    if modes <= 0 or rigidity is None:
        return along_x, along_x
    gd = scenario.girder
    motion = crane_motion(scenario)
    stop = motion.stop_time if motion.stop_time is not None else motion.end_time
    position = float(motion.evaluate(np.array([stop])).x[0])
    along_y = lateral_swing_frequency(
        gd.length,
        gd.youngs_modulus * rigidity,
        gd.density * gd.area,
        modes,
        min(max(position, 0.0), gd.length),
        scenario.trolley.mass,
        scenario.payload.mass,
        length,
        g,
    )
    return along_x, along_y


def bridge_theory(scenario, omega_y: float) -> float:
    """Linear residual swing across the girder (rad) of a scenario's bridge move at the swing
    frequency ``omega_y`` (rad/s): the planar closed form for a constant, ramp or sine move
    (the start delay changes only the phase), quadrature of the motion otherwise."""
    b, g = scenario.bridge, scenario.simulation.gravity
    if b.profile in SYMMETRIC:
        return float(
            residual_swing_closed_form(
                b.profile,
                b.max_speed,
                b.accel_time,
                abs(b.distance),
                omega_y,
                g,
                b.shaper,
                design_frequency(scenario, None, b),
                b.shaper_damping,
                b.shaper_tolerance,
            )
        )
    return residual_swing_of_motion(bridge_motion(scenario), omega_y, g)


def _bridge_shaper_frequency(scenario, omega_x: float, omega_y: float) -> float:
    """The frequency (rad/s) :func:`two_axis_options` designs the bridge's shaper for: the
    bridge section's own ``shaper_frequency`` or ``shaper_cable_range`` if given, else the
    swing frequency along y (√(g/l) on a laterally rigid girder)."""
    b = scenario.bridge
    own = b.shaper_frequency is not None or b.shaper_cable_range is not None
    if own or math.isclose(omega_y, omega_x, rel_tol=1e-12):
        return design_frequency(scenario, None, b)
    return omega_y


def two_axis_sensitivity(scenario, length_ratios=None, shapers: tuple[str, ...] = SHAPERS):
    """The residual swing in each plane when the real cable length is ``ratio`` × the
    scenario's, each axis's shaper designed for the scenario's length (as
    :func:`two_axis_options` designs it): the cable-length sensitivity of both shapers.

    Linear theory: the move's unshaped residual at the real swing frequency of its axis (along
    x √(g/l'), along y :func:`swing_frequencies` of the crane with the cable l', lower with
    lateral girder modes) times the shaper's residual fraction ``V(ω) = |Σ A_j e^{iωt_j}|`` at
    that frequency (:func:`cranedyn.motion.shapers.shaper_gain`; ZV undamped:
    ``|cos(πω/(2ω_d))|``). A bridge table is not shaped: its fraction is 1.

    Parameters
    ----------
    scenario : Scenario
        With a ``[bridge]`` that travels; each axis keeps its own profile.
    length_ratios : array_like, optional
        l' / l; default 101 values from 0.5 to 1.5.
    shapers : tuple of str
        Default none, zv, zvd.

    Returns
    -------
    dict
        ``length_ratio``, ``cable_length_m`` (l'), ``swing_frequency_rad_s`` and
        ``swing_frequency_y_rad_s`` (at l'), ``design_frequency_rad_s`` and
        ``design_frequency_y_rad_s`` (what the shapers cancel), and per plane ``"x"`` (θx, the
        trolley's move) and ``"y"`` (θy, the bridge's) per shaper ``residual_rad`` and
        ``fraction`` (V), arrays of the ratios' shape.
    """
    ratios = np.linspace(0.5, 1.5, 101) if length_ratios is None else np.asarray(length_ratios)
    omega_x, omega_y = swing_frequencies(scenario)
    m, b = scenario.motion, scenario.bridge
    design_x = design_frequency(scenario)
    design_y = _bridge_shaper_frequency(scenario, omega_x, omega_y)
    shape_bridge = b.profile != "table"
    base = scenario.replace({"motion.shaper": "none", "bridge.shaper": "none"})
    length = scenario.payload.cable_length
    out: dict = {
        "length_ratio": ratios,
        "cable_length_m": ratios * length,
        "design_frequency_rad_s": design_x,
        "design_frequency_y_rad_s": design_y,
    }
    along = {"x": [], "y": []}
    unshaped = {"x": [], "y": []}
    for ratio in ratios:
        real = base.replace({"payload.cable_length": float(ratio * length)})
        wx, wy = swing_frequencies(real)
        along["x"].append(wx)
        along["y"].append(wy)
        unshaped["x"].append(_theory(real, wx))
        unshaped["y"].append(bridge_theory(real, wy))
    out["swing_frequency_rad_s"] = np.array(along["x"])
    out["swing_frequency_y_rad_s"] = np.array(along["y"])
    sections = {"x": (m, design_x, True), "y": (b, design_y, shape_bridge)}
    for plane, (section, design, shaped) in sections.items():
        out[plane] = {}
        for shaper in shapers:
            fraction = np.ones(len(ratios))
            if shaped:
                fraction = shaper_gain(
                    shaper,
                    np.array(along[plane]),
                    design,
                    section.shaper_damping,
                    section.shaper_tolerance,
                )
            out[plane][shaper] = {
                "residual_rad": np.array(unshaped[plane]) * fraction,
                "fraction": np.asarray(fraction, dtype=float),
            }
    return out


def two_axis_options(
    scenario,
    simulate: bool = True,
    settle: float = 0.0,
    profiles: tuple[str, ...] | None = None,
    shapers: tuple[str, ...] = SHAPERS,
) -> list[TwoAxisOption]:
    """Every profile × shaper option for both axes of a scenario's spatial move.

    Parameters
    ----------
    scenario : Scenario
        With a ``[bridge]`` section that travels (and so ``simulation.swing =
        "spherical"``). Each axis keeps its speed, acceleration time and distance; the
        profile (constant, ramp, sine, when both axes have one of these; else each keeps its
        own) and the shaper (none, ZV, ZVD, on both axes) vary. The trolley's shaper is
        designed for the swing frequency along x as today; the bridge's for the frequency
        along y (:func:`swing_frequencies`; set as ``bridge.shaper_frequency`` when it
        differs from ``√(g/l)``, i.e. with lateral girder modes), unless the sections give
        their own ``shaper_frequency`` or ``shaper_cable_range``.
    simulate : bool
        Also run each option in the spherical model.
    settle : float
        Extra simulated time after the stop (s); none is needed (the residual swing comes from
        the state at the stop).
    profiles, shapers : tuple of str, optional
        Only these profiles (of constant, ramp, sine; default all three when both axes have
        one of them) and shapers (default none, zv, zvd).

    Returns
    -------
    list of TwoAxisOption
    """
    if not is_two_axis(scenario):
        raise ValueError("two_axis_options needs a scenario whose [bridge] travels")
    b = scenario.bridge
    omega_x, omega_y = swing_frequencies(scenario)
    both_symmetric = is_symmetric(scenario) and b.profile in SYMMETRIC
    if not both_symmetric:
        profiles = ("own",)
    elif profiles is None:
        profiles = SYMMETRIC
    # a table's positions are the path: the schema does not shape a bridge table
    shape_bridge = b.profile != "table"
    rigid_y = math.isclose(omega_y, omega_x, rel_tol=1e-12)
    options = []
    for profile in profiles:
        for shaper in shapers:
            changes: dict = {"motion.shaper": shaper}
            if shape_bridge:
                changes["bridge.shaper"] = shaper
                if not rigid_y and b.shaper_frequency is None and b.shaper_cable_range is None:
                    changes["bridge.shaper_frequency"] = omega_y
            if profile != "own":
                changes["motion.profile"] = profile
                changes["bridge.profile"] = profile
            option = scenario.replace(changes)
            motion = crane_motion(option)
            simulated: tuple = (None, None)
            if simulate:
                from ..solve.simulate import simulate as run

                result = run(option.replace({"simulation.duration": motion.stop_time + settle}))
                summary = result.summary()
                simulated = (
                    summary["residual_swing_amplitude_rad"],
                    summary["residual_swing_amplitude_y_rad"],
                )
            options.append(
                TwoAxisOption(
                    profile,
                    shaper,
                    _theory(option, omega_x),
                    bridge_theory(option, omega_y),
                    *simulated,
                    float(motion.trolley.peak_acceleration),
                    float(motion.bridge.peak_acceleration),
                    float(motion.stop_time),
                )
            )
    return options
