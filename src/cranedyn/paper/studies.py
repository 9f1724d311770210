"""The numerical studies of the source paper (its section 4), rerun on shipped scenarios.

The paper ("moving mass with pendulum swing passing a beam") studies, in order:

- 4.1.1 (Fig. 3): a 70 kg moving mass on a 10 m beam, against the moving force and Frýba's
  closed-form series for the moving force;
- 4.1.2 (Fig. 4): the swing of a payload under a 6 m beam, against the closed-form swing of a
  pendulum on a rigid support;
- 4.2.1 (Fig. 5): the QD-300t/31m crane at three maximum speeds (acceleration time 5 s);
- 4.2.2 (Figs. 2 and 6): the three acceleration curves with the acceleration time equal to the
  swing period of a 20 m cable: trolley kinematics and swing phase planes;
- 4.2.3 (Figs. 7-12): midspan deflection with and without payload swing for cable lengths
  6-22 m, for each acceleration curve, and the differences.

Where the paper's parameters are lost, the shipped scenarios use the representative
QD-300t/31m set and say so (``ASSUMED`` in their comments, and in :data:`STUDIES`).

Two of the paper's trends depend on settings its text does not give. Beside the runs above,
each is rerun in a *paper-consistent* variant with settings that reproduce it (keys
``4.2.1p/...`` and ``4.2.3p/...``):

- 4.2.1: the maxima rise with speed (34.65, 34.68, 34.69 mm) when the girder starts at rest,
  undeformed, and is lightly damped (:data:`PAPER_CONSISTENT_SPEEDS`). The load's sudden
  arrival sets the girder vibrating; the heavy trolley carries that vibration toward midspan,
  where it lowers the loaded frequency and so the modal damping's effect; a faster trolley
  gets there with less of it damped out. A static start has nothing to damp out (flat), an
  undamped rest start keeps all of it (about 40 mm, flat).
- 4.2.3: the shortest cable differs most when the acceleration is short against the swing
  period (:data:`PAPER_CONSISTENT_ACCEL_TIME`): the acceleration then acts as an impulse that
  leaves a swing of amplitude ``≈ v_max / √(g l)``, whose wheel-load oscillation
  ``m_p g A² = m_p v_max² / l`` (at twice the swing frequency) falls as 1/l. With 5 s, about the
  6 m cable's swing period, that cable is left nearly still instead.

This module plans the runs (:func:`plan`), runs them (:func:`run_studies`), and reduces them to
the table of key numbers (:func:`table_rows`). It also holds the closed-form references the
figures compare with (:func:`fryba_midspan_deflection`, :func:`rigid_pendulum_swing`,
:func:`linear_residual_swing`), written independently of the simulator.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from ..analysis.frequencies import resonance_cable_length  # the paper's resonance statement, 4.2.3
from ..result import Result
from ..scenario import Scenario, load_scenario

#: the paper's order of the acceleration curves in section 4.2.2 (Fig. 6 (a)-(c))
PROFILES = ("constant", "sine", "ramp")
#: section 4.2.1: maximum trolley speeds (m/s) and the maximum central deflections (mm)
#: the paper reports for them
PAPER_SPEEDS_MAX_DEFLECTION_MM = {0.25: 34.65, 0.3333: 34.68, 0.4167: 34.69}
#: section 4.2.2: peak trolley accelerations (m/s^2) when the acceleration time is the swing
#: period of a 20 m cable
PAPER_PEAK_ACCELERATION = {"constant": 0.0464, "sine": 0.0729, "ramp": 0.0928}
#: section 4.2.3: the paper's cable lengths span 6 m to 22 m
CABLE_LENGTHS = (6.0, 10.0, 14.0, 18.0, 22.0)
QUICK_CABLE_LENGTHS = (6.0, 22.0)
#: a coarse time step (s) and mode count for the quick mode (tests, previews), not for accuracy
QUICK_DT = 0.05
QUICK_MODES = 4
#: seconds simulated after the move of section 4.2.3 ends, to show the free response
SETTLE_TIME = 10.0
#: section 4.2.1, paper-consistent variant: the girder starts at rest, undeformed, with 1.3 %
#: modal damping (a steel crane girder's usual 1-2 %)
PAPER_CONSISTENT_SPEEDS = {"simulation.initial_girder": "rest", "girder.damping_ratio": 0.013}
#: its time step in the quick preview (s): the trend is 0.04 mm, which the coarse quick step
#: would blur (it gives a rise of 0.4 mm); 3 runs at 10 ms cost about a second
PAPER_CONSISTENT_QUICK_DT = 0.01
#: section 4.2.3, paper-consistent variant: the acceleration time (s), short against every
#: studied cable's swing period (4.9 s to 9.4 s)
PAPER_CONSISTENT_ACCEL_TIME = 1.5
#: the label of the variant in the table, the figures and the report
PAPER_CONSISTENT = "paper-consistent"

#: study id -> (title, figures, where its parameters come from)
STUDIES: dict[str, dict[str, str]] = {
    "4.1.1": {
        "title": "Moving-mass validation",
        "figures": "Fig. 3",
        "parameters": "paper (mass, speed, L, A, I); ASSUMED E = 2.07e11 Pa, rho = 7800 kg/m^3",
    },
    "4.1.2": {
        "title": "Payload-swing validation",
        "figures": "Fig. 4",
        "parameters": "paper (L, motion, initial angle); ASSUMED beam, masses, cable 5 m",
    },
    "4.2.1": {
        "title": "Effect of the trolley's speed",
        "figures": "Fig. 5",
        "parameters": "paper (speeds, 5 s acceleration); ASSUMED QD-300t/31m set, cable 10 m",
    },
    "4.2.2": {
        "title": "Effect of the acceleration curve",
        "figures": "Figs. 2 and 6",
        "parameters": "paper (v_max, l = 20 m, g = 9.8, t_a = swing period); ASSUMED crane set",
    },
    "4.2.3": {
        "title": "Influence of the payload swing",
        "figures": "Figs. 7-12",
        "parameters": "paper (cable lengths 6-22 m); ASSUMED crane set, motion of 4.2.1",
    },
}


def example_path(name: str) -> Path:
    """Path of a shipped example scenario, e.g. ``example_path("qd300t31m.toml")``."""
    return Path(str(resources.files("cranedyn") / "examples" / name))


def _symmetric_move_on(base: Scenario, crane: Scenario | None) -> Scenario:
    """``base`` with the girder, trolley, payload mass and gravity of ``crane``.

    The move is scaled with the span (the paper's 2 m start and 27 m travel on 31 m).
    """
    if crane is None:
        return base
    span = crane.girder.length
    return base.replace(
        {
            "girder": crane.girder.model_dump(),
            "trolley": crane.trolley.model_dump(),
            "payload.mass": crane.payload.mass,
            "simulation.gravity": crane.simulation.gravity,
            "simulation.modes": crane.simulation.modes,
            "motion.start": span * 2.0 / 31.0,
            "motion.distance": span * 27.0 / 31.0,
            "title": f"{crane.title or 'user crane'} ({base.title})",
        }
    )


def plan(quick: bool = False, crane: Scenario | None = None) -> dict[str, Scenario]:
    """Every run of the paper's studies, in the order they are run.

    Parameters
    ----------
    quick : bool
        Coarse time step (:data:`QUICK_DT`), :data:`QUICK_MODES` modes and only the cable
        lengths :data:`QUICK_CABLE_LENGTHS`: a preview in seconds, not an accurate result.
    crane : Scenario, optional
        Rerun the crane studies (section 4.2) on this crane (its girder, trolley, payload mass,
        gravity and mode count) instead of the representative QD-300t/31m set.

    Returns
    -------
    dict of str to Scenario
        Keys like ``"4.2.3/sine/l=6"``; ``"4.2.3/<profile>/without"`` runs before the runs
        with swing of the same profile. The paper-consistent variants have the study ids
        ``4.2.1p`` and ``4.2.3p``.
    """
    runs: dict[str, Scenario] = {}
    mass = load_scenario(example_path("moving_mass_70kg.toml"))
    runs["4.1.1/mass"] = mass
    runs["4.1.1/force"] = mass.replace({"simulation.model": "force"})
    runs["4.1.2/swing"] = load_scenario(example_path("swing_validation_6m.toml"))

    qd = _symmetric_move_on(load_scenario(example_path("qd300t31m.toml")), crane)
    for speed in PAPER_SPEEDS_MAX_DEFLECTION_MM:
        runs[f"4.2.1/v={speed:g}"] = qd.replace({"motion.max_speed": speed})
    for speed in PAPER_SPEEDS_MAX_DEFLECTION_MM:
        runs[f"4.2.1p/v={speed:g}"] = qd.replace(
            {"motion.max_speed": speed, **PAPER_CONSISTENT_SPEEDS}
        )

    period = _symmetric_move_on(load_scenario(example_path("qd300t31m_swing_period.toml")), crane)
    for profile in PROFILES:
        runs[f"4.2.2/{profile}"] = period.replace({"motion.profile": profile})

    lengths = QUICK_CABLE_LENGTHS if quick else CABLE_LENGTHS
    short = qd.replace({"motion.accel_time": PAPER_CONSISTENT_ACCEL_TIME})
    for study, crane_move in (("4.2.3", qd), ("4.2.3p", short)):
        for profile in PROFILES:
            move = crane_move.replace({"motion.profile": profile})
            end = _move_end(move)
            move = move.replace({"simulation.duration": end + SETTLE_TIME})
            runs[f"{study}/{profile}/without"] = move.replace({"simulation.model": "mass"})
            for length in lengths:
                runs[f"{study}/{profile}/l={length:g}"] = move.replace(
                    {"payload.cable_length": length}
                )

    if quick:
        for key, scenario in runs.items():
            if key.startswith("4.2.1p"):
                # the variant's 0.04 mm trend needs its own step; all modes are cheap here
                runs[key] = scenario.replace({"simulation.dt": PAPER_CONSISTENT_QUICK_DT})
                continue
            # The short validation runs keep a time step fine enough for their fast beams.
            dt = 0.005 if key.startswith("4.1.1") else QUICK_DT
            modes = min(scenario.simulation.modes, QUICK_MODES)
            runs[key] = scenario.replace({"simulation.dt": dt, "simulation.modes": modes})
    return runs


def _move_end(scenario: Scenario) -> float:
    from ..motion import trolley_motion

    return float(trolley_motion(scenario).end_time)


def _thin_index(n: int, max_points: int = 6000) -> np.ndarray:
    """Every k-th index of n samples (and the last), at most about ``max_points`` of them."""
    stride = max(1, math.ceil(n / max_points))
    return np.unique(np.r_[np.arange(0, n, stride), n - 1])


def thin(result: Result, max_points: int = 6000) -> Result:
    """A copy of ``result`` with at most about ``max_points`` samples, for plotting.

    The summary of the copy is the full-resolution summary (kept in ``extremes``), so
    :meth:`Result.summary` still reports the exact extremes.
    """
    index = _thin_index(len(result.time), max_points)
    return Result(
        scenario=result.scenario,
        time=result.time[index],
        modal_coordinates=result.modal_coordinates[index],
        histories={k: v[index] for k, v in result.histories.items()},
        stop_time=result.stop_time,
        stats=dict(result.stats),
        extremes=result.summary(),
    )


@dataclass
class StudyResults:
    """The runs of :func:`run_studies`, thinned for plotting, and the derived numbers.

    Attributes
    ----------
    runs : dict of str to Result
        Every run of :func:`plan`, thinned with :func:`thin` (their summaries are exact).
    differences : dict of str to (ndarray, ndarray)
        ``"4.2.3/<profile>/l=<l>"`` (and ``"4.2.3p/..."``) -> (time (s), with-minus-without
        midspan deflection (m)), thinned.
    max_difference : dict of str to float
        The same keys -> the largest |with - without| midspan deflection (m) over every step.
    quick : bool
        Whether the runs used the quick settings.
    crane : str or None
        Title of the user's crane the section 4.2 studies ran on; None for the representative
        (assumed) QD-300t/31m set.
    """

    runs: dict[str, Result]
    differences: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    max_difference: dict[str, float] = field(default_factory=dict)
    quick: bool = False
    crane: str | None = None


def run_studies(
    runs: dict[str, Scenario],
    progress: Callable[[str, int, int, float], None] | None = None,
    quick: bool = False,
    crane: str | None = None,
) -> StudyResults:
    """Run every scenario of :func:`plan` (sequentially; the order is deterministic).

    Parameters
    ----------
    runs
        Output of :func:`plan`.
    progress
        Optional ``progress(key, index, count, fraction_of_this_run)``.
    quick, crane
        Recorded in the output (the runs already carry their settings).
    """
    from ..solve.simulate import simulate

    out = StudyResults(runs={}, quick=quick, crane=crane)
    without: dict[tuple[str, str], np.ndarray] = {}
    keys = list(runs)
    for index, key in enumerate(keys):

        def report(done: int, total: int, key=key, index=index) -> None:
            if progress is not None:
                progress(key, index, len(keys), done / max(total, 1))

        result = simulate(runs[key], progress=report)
        parts = key.split("/")
        if parts[0] in ("4.2.3", "4.2.3p"):
            group = (parts[0], parts[1])  # the study and the profile
            if parts[2] == "without":
                without[group] = result.midspan_deflection
            else:
                diff = result.midspan_deflection - without[group]
                out.max_difference[key] = float(np.max(np.abs(diff)))
                index = _thin_index(len(diff))
                out.differences[key] = (result.time[index], diff[index])
        out.runs[key] = thin(result)
    return out


# -- closed-form references (independent of the simulator) ---------------------------------


def fryba_midspan_deflection(
    t: np.ndarray,
    length: float,
    flexural_rigidity: float,
    mass_per_length: float,
    force: float,
    speed: float,
    terms: int = 200,
) -> np.ndarray:
    """Midspan deflection (m) under a constant force crossing an undamped beam at rest.

    Frýba's series (Vibration of Solids and Structures under Moving Loads, 1972, ch. 1): mode
    j obeys ``q̈_j + ω_j² q_j = (2F / ρAL) sin(Ω_j t)`` with ``Ω_j = jπv/L`` while the force is
    on the span (``0 <= t <= L/v``), so from rest
    ``q_j = 2F / (ρAL (ω_j² − Ω_j²)) [sin Ω_j t − (Ω_j/ω_j) sin ω_j t]``; after it leaves,
    each mode vibrates freely.

    Parameters
    ----------
    t : array, shape (n,)
        Times (s) from the moment the force enters at x = 0.
    length, flexural_rigidity, mass_per_length : float
        L (m), EI (N m²), ρA (kg/m).
    force, speed : float
        F (N, downward) and v (m/s).
    terms : int
        Number of modes summed (the midspan terms fall off as 1/j⁴).

    Returns
    -------
    ndarray, shape (n,)
        Downward midspan deflection (m).
    """
    t = np.asarray(t, dtype=float)
    j = np.arange(1, terms + 1)
    omega = (j * np.pi / length) ** 2 * math.sqrt(flexural_rigidity / mass_per_length)
    big = j * np.pi * speed / length
    if np.any(np.isclose(omega, big, rtol=1e-9)):
        raise ValueError("the speed is critical for a mode: the undamped series is singular")
    amp = 2 * force / (mass_per_length * length * (omega**2 - big**2))

    def on_span(tt: np.ndarray):
        tt = tt[:, None]
        q = amp * (np.sin(big * tt) - big / omega * np.sin(omega * tt))
        dq = amp * big * (np.cos(big * tt) - np.cos(omega * tt))
        return q, dq

    t_exit = length / speed
    q, _ = on_span(np.minimum(t, t_exit))
    after = t > t_exit
    if after.any():
        q0, dq0 = on_span(np.array([t_exit]))
        tau = (t[after] - t_exit)[:, None]
        q[after] = q0 * np.cos(omega * tau) + dq0 / omega * np.sin(omega * tau)
    return q @ np.sin(j * np.pi / 2)


def _pieces(motion, end: float) -> list[tuple[float, float]]:
    edges = np.unique(np.r_[0.0, motion.breakpoints[motion.breakpoints < end], end])
    return list(zip(edges[:-1], edges[1:], strict=True))


def rigid_pendulum_swing(
    t: np.ndarray, motion, cable_length: float, gravity: float, theta0: float, rate0: float = 0.0
) -> np.ndarray:
    """Swing angle (rad) of a small-angle pendulum under a rigid support on a prescribed motion.

    ``l θ̈ + g θ = −a(t)`` is solved exactly piece by piece for a piecewise-constant trolley
    acceleration (the ``constant`` profile): on a piece with acceleration ``a_k`` starting at
    ``t_k``, ``θ = −a_k/g + (θ_k + a_k/g) cos ω(t − t_k) + (θ̇_k/ω) sin ω(t − t_k)``,
    ``ω = √(g/l)``.

    Parameters
    ----------
    t : array, shape (n,)
        Increasing times (s).
    motion : TrolleyMotion
        With piecewise-constant acceleration between its breakpoints.
    cable_length, gravity : float
        l (m), g (m/s²).
    theta0, rate0 : float
        θ(0) (rad) and θ̇(0) (rad/s).

    Returns
    -------
    ndarray, shape (n,)
    """
    t = np.asarray(t, dtype=float)
    w = math.sqrt(gravity / cable_length)
    out = np.empty_like(t)
    theta, rate = theta0, rate0
    pieces = _pieces(motion, max(float(t[-1]), 0.0) + 1.0)
    pieces[-1] = (pieces[-1][0], math.inf)
    for lo, hi in pieces:
        probe = np.array([lo, 0.5 * (lo + min(hi, lo + 1.0)), min(hi, lo + 1.0)])
        acc = motion.evaluate(probe, side=+1).a
        if np.ptp(acc[:2]) > 1e-12 * (1 + abs(acc[0])):
            raise ValueError("rigid_pendulum_swing needs a piecewise-constant acceleration")
        eq = -acc[0] / gravity
        mask = (t >= lo) & (t <= hi)
        tau = t[mask] - lo
        out[mask] = eq + (theta - eq) * np.cos(w * tau) + rate / w * np.sin(w * tau)
        if math.isfinite(hi):
            tau = hi - lo
            theta, rate = (
                eq + (theta - eq) * math.cos(w * tau) + rate / w * math.sin(w * tau),
                -(theta - eq) * w * math.sin(w * tau) + rate * math.cos(w * tau),
            )
    return out


def run_swing_reference(result: Result) -> np.ndarray:
    """:func:`rigid_pendulum_swing` at a run's output times, for the run's own scenario."""
    from ..motion import trolley_motion

    s = result.scenario
    return rigid_pendulum_swing(
        result.time,
        trolley_motion(s),
        s.payload.cable_length,
        s.simulation.gravity,
        s.payload.initial_angle,
        s.payload.initial_rate,
    )


def linear_residual_swing(motion, cable_length: float, gravity: float) -> float:
    """Residual swing amplitude (rad) after a move from rest, by small-angle linear theory.

    With ``l θ̈ + g θ = −a(t)`` and the trolley at rest after ``T``, Duhamel's integral gives the
    amplitude ``|∫₀ᵀ a(s) e^{iωs} ds| / (l ω)``, ``ω = √(g/l)``, on a rigid support. The
    integral is taken with adaptive quadrature piece by piece between the motion's
    breakpoints.
    """
    from scipy.integrate import quad

    w = math.sqrt(gravity / cable_length)
    total = 0j
    for lo, hi in _pieces(motion, float(motion.stop_time)):
        mid = 0.5 * (lo + hi)

        def acc(s: float, mid=mid) -> float:
            # the right limit on the piece's own side avoids the jumps at its ends
            return float(motion.evaluate(np.array([s]), side=1 if s < mid else -1).a[0])

        re = quad(lambda s: acc(s) * math.cos(w * s), lo, hi, limit=200)[0]
        im = quad(lambda s: acc(s) * math.sin(w * s), lo, hi, limit=200)[0]
        total += complex(re, im)
    return abs(total) / (cable_length * w)


# -- the table -----------------------------------------------------------------------------


def _row(study, quantity, case, value, unit, paper=None, note="") -> dict[str, Any]:
    return {
        "study": study,
        "quantity": quantity,
        "case": case,
        "value": value,
        "unit": unit,
        "paper": paper,
        "note": note,
    }


def table_rows(res: StudyResults) -> list[dict[str, Any]]:
    """The key numbers of every study, beside the paper's numbers where it gives them.

    Each row: ``study``, ``quantity``, ``case``, ``value``, ``unit``, ``paper`` (None if the
    paper gives no number) and ``note`` (where the parameters come from).
    """
    from ..model.girder import ModalGirder
    from ..motion import trolley_motion

    rows: list[dict[str, Any]] = []
    runs = res.runs
    assumed = "ASSUMED parameters" if res.crane is None else f"crane: {res.crane}"

    # 4.1.1: moving mass, moving force, Frýba
    mass, force = runs["4.1.1/mass"], runs["4.1.1/force"]
    s = mass.scenario
    g = ModalGirder.from_scenario(s)
    weight = (s.trolley.mass + s.payload.mass) * s.simulation.gravity
    t_ref = np.linspace(0.0, float(mass.time[-1]), 2001)
    fryba = fryba_midspan_deflection(
        t_ref, g.length, g.flexural_rigidity, g.mass_per_length, weight, s.motion.max_speed
    )
    static = weight * g.length**3 / (48 * g.flexural_rigidity)
    note = "paper mass/speed/beam; ASSUMED E, rho"
    for label, value in [
        ("moving mass (simulated)", mass.summary()["max_midspan_deflection_m"]),
        ("moving force (simulated)", force.summary()["max_midspan_deflection_m"]),
        ("moving force (Fryba series)", float(fryba.max())),
        ("static, load at midspan (PL^3/48EI)", static),
    ]:
        rows.append(_row("4.1.1", "max midspan deflection", label, value * 1e3, "mm", None, note))

    # 4.1.2: swing against the rigid-support closed form
    swing = runs["4.1.2/swing"]
    ref = run_swing_reference(swing)
    note = "paper motion and initial angle; ASSUMED beam, masses, cable"
    rows.append(
        _row(
            "4.1.2",
            "max |swing angle|",
            "simulated",
            float(np.abs(swing.swing_angle).max()),
            "rad",
            None,
            note,
        )
    )
    rows.append(
        _row(
            "4.1.2",
            "max |simulated - rigid-support closed form|",
            "swing angle",
            float(np.abs(swing.swing_angle - ref).max()),
            "rad",
            None,
            note,
        )
    )

    # 4.2.1: speeds, as the examples run and in the paper-consistent variant; the paper's
    # deflections belong to its crane, not to a user's
    variant = f"{PAPER_CONSISTENT}: "
    differs = "" if res.crane is None else "; the paper's crane differs"
    for study, quantity, note in (
        ("4.2.1", "max midspan deflection", assumed + differs),
        (
            "4.2.1p",
            variant + "max midspan deflection",
            f"rest start, zeta = 1.3 %; {assumed}{differs}",
        ),
    ):
        for speed, paper in PAPER_SPEEDS_MAX_DEFLECTION_MM.items():
            r = runs[f"{study}/v={speed:g}"]
            value = r.summary()["max_midspan_deflection_m"] * 1e3
            shown = paper if res.crane is None else None
            rows.append(_row("4.2.1", quantity, f"v_max = {speed:g} m/s", value, "mm", shown, note))

    # 4.2.2: acceleration curves with t_a = swing period
    for profile in PROFILES:
        r = runs[f"4.2.2/{profile}"]
        summ = r.summary()
        rows.append(
            _row(
                "4.2.2",
                "peak trolley acceleration",
                profile,
                summ["max_abs_trolley_acceleration_m_s2"],
                "m/s^2",
                PAPER_PEAK_ACCELERATION[profile],
                "paper motion",
            )
        )
    for profile in PROFILES:
        r = runs[f"4.2.2/{profile}"]
        summ = r.summary()
        rows.append(
            _row(
                "4.2.2",
                "max |swing angle|",
                profile,
                summ["max_abs_swing_angle_rad"],
                "rad",
                None,
                assumed,
            )
        )
        rows.append(
            _row(
                "4.2.2",
                "residual swing amplitude",
                profile,
                summ["residual_swing_amplitude_rad"],
                "rad",
                None,
                assumed,
            )
        )
        s = r.scenario
        rows.append(
            _row(
                "4.2.2",
                "residual swing amplitude, linear rigid-support theory",
                profile,
                linear_residual_swing(
                    trolley_motion(s), s.payload.cable_length, s.simulation.gravity
                ),
                "rad",
                None,
                "closed form",
            )
        )

    # 4.2.3: with minus without swing, as the examples run and in the paper-consistent variant
    short = f"t_a = {PAPER_CONSISTENT_ACCEL_TIME:g} s; {assumed}"
    for study, prefix, note in (("4.2.3", "", assumed), ("4.2.3p", variant, short)):
        for key, value in res.max_difference.items():
            key_study, profile, length = key.split("/")
            if key_study != study:
                continue
            rows.append(
                _row(
                    "4.2.3",
                    prefix + "max |with - without swing| midspan deflection",
                    f"{profile}, {length.replace('l=', 'l = ')} m",
                    value * 1e3,
                    "mm",
                    None,
                    note,
                )
            )

    # resonance statement (4.2.3): girder fundamental frequency, resonance cable length
    s = runs["4.2.1/v=0.4167"].scenario
    g = ModalGirder.from_scenario(s)
    grav = s.simulation.gravity
    omega_1 = float(g.omega[0])
    m = s.trolley.mass + s.payload.mass
    omega_loaded = omega_1 * math.sqrt(g.modal_mass / (g.modal_mass + m))
    # (frequency, its row's quantity and case, the resonance length row's quantity and case)
    for omega, frequency, formula, length, rule in (
        (
            omega_1,
            "girder fundamental frequency omega_1 (unloaded)",
            "(pi/L)^2 sqrt(EI/rho A)",
            "resonance cable length 4g/omega_1^2 (unloaded)",
            "sqrt(g/l) = omega_1/2",
        ),
        (
            omega_loaded,
            "girder fundamental frequency, load at midspan (one mode)",
            "omega_1 sqrt(m_b / (m_b + m_c + m_p))",
            "resonance cable length, load at midspan (one mode)",
            "sqrt(g/l) = omega/2",
        ),
    ):
        rows.append(_row("4.2.3", frequency, formula, omega, "rad/s", None, assumed))
        length_m = resonance_cable_length(omega, grav)
        rows.append(_row("4.2.3", length, rule, length_m, "m", None, assumed))
    return rows
