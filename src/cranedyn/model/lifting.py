"""The simulated dynamic factors of a run: φ2 (lift-off), φ3 (release), φ5 (drive).

Definitions (docs/factors.md), with m_p the payload mass before any release and F the rope
force:

- ``phi2_simulated``: max F from lift-off to the end of the run, / (m_p g). With the girder
  and the rope beating it grows with the run's length, so ``phi2_first_peak`` gives the first
  peak: max F within one bounce period of the load after lift-off (:func:`bounce_period`),
  / (m_p g);
- ``lift_off_time_s``: when the rope force reaches the weight and the load leaves the floor
  (located inside the step by the integrator);
- ``phi3_simulated``: min F from the release on, / (m_p g); 0 when the rope goes slack;
- ``phi5_simulated``: max |drive force| / ((m_c + m_p) max |a|), the drive force being the
  horizontal force the trolley drive delivers, ``m_c a + m_p ẍ_p``;
- ``max_drive_force_N``: max |drive force|; ``min_rope_force_N``: min F.

Keys that do not apply to a run (no grounded load, no release, a trolley that never
accelerates) are None.
"""

from __future__ import annotations

from typing import Any

import numpy as np

#: the summary keys of this module, in order
LIFTING_KEYS = (
    "phi2_simulated",
    "phi2_first_peak",
    "lift_off_time_s",
    "phi3_simulated",
    "phi5_simulated",
    "max_drive_force_N",
    "min_rope_force_N",
)


def bounce_period(scenario, length: float) -> float:
    """The period (s) of the load bouncing on the rope after lift-off, ``2π √(m_p / k)``, with
    k the rope's stiffness at the rope length l (m) in series with the girder's static
    stiffness under the trolley's start (N modes)."""
    from ..motion import trolley_motion
    from .girder import ModalGirder

    p = scenario.payload
    rope = p.rope_stiffness if p.rope_stiffness is not None else p.rope_falls * p.rope_EA / length
    girder = ModalGirder.from_scenario(scenario)
    phi, _, _ = girder.shapes(float(trolley_motion(scenario).evaluate(0.0).x))
    flexibility = 1.0 / rope + float(np.sum(phi**2 / (girder.modal_mass * girder.omega**2)))
    return 2 * np.pi * np.sqrt(p.mass * flexibility)


def lifting_summary(result, extremes: dict[str, Any]) -> dict[str, Any]:
    """The keys of :data:`LIFTING_KEYS` for a :class:`~cranedyn.result.Result`.

    ``extremes`` holds what the integrator measured over every step (the located
    ``lift_off_time_s``, and ``max_drive_force_N`` where available) and the summary's
    ``min_rope_tension_N``: ``min_rope_force_N`` is that same number under the issue's name.
    """
    s = result.scenario
    t = np.asarray(result.time)
    h = result.histories
    weight = s.payload.mass * s.simulation.gravity
    rope = np.asarray(h["rope_tension"], float)
    out: dict[str, Any] = dict.fromkeys(LIFTING_KEYS)
    scale = 1e-9 * max(1.0, float(t[-1]))
    lift = extremes.get("lift_off_time_s")
    if s.payload.initial == "grounded" and lift is not None:
        out["lift_off_time_s"] = float(lift)
        after = t >= lift - scale
        # Until lift-off the rope pulls less than the load's weight (the event fires when it
        # reaches it), so the run's largest rope force, which the integrators take at every
        # step (exact also for decimated rows), is the largest after lift-off; unless part of
        # the load was released before, which lowers the weight the event compares with.
        released_before = s.payload.release_time is not None and s.payload.release_time < lift
        largest = extremes.get("max_rope_tension_N")
        if largest is None or released_before:
            largest = rope[after].max()
        out["phi2_simulated"] = float(largest) / weight
        # The girder's own vibration ripples the force: its first local maximum need not be
        # the load's. The first peak is the largest force within one bounce of the load.
        length = float(np.interp(lift, t, h["rope_length"]))
        first = after & (t <= lift + bounce_period(s, length))
        out["phi2_first_peak"] = float(rope[first].max()) / weight
    if s.payload.release_time is not None:
        after = rope[t >= s.payload.release_time - scale]
        out["phi3_simulated"] = max(float(after.min()), 0.0) / weight
    # From the histories only what the integrator did not take over every step.
    drive = extremes.get("max_drive_force_N")
    if drive is None:
        drive = np.abs(np.asarray(h["drive_force"], float)).max()
    out["max_drive_force_N"] = float(drive)
    out["min_rope_force_N"] = float(extremes["min_rope_tension_N"])
    accel = extremes.get("max_abs_trolley_acceleration_m_s2")
    if accel is None:
        accel = np.abs(h["trolley_acceleration"]).max()
    accel = float(accel)
    if accel > 0:
        out["phi5_simulated"] = out["max_drive_force_N"] / (
            (s.trolley.mass + s.payload.mass) * accel
        )
    return out
