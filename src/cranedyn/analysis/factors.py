"""The crane standards' dynamic factors, and their classical closed forms.

Values of EN 13001-2 (crane load actions; EN 1991-3 tables 2.4 and 2.5 give the same φ2 table)
and CMAA 70, as collected in ``docs/factors.md``:

- φ2 (hoisting a grounded load) ``= φ2,min + β2 v_h`` with β2, φ2,min by hoisting class
  HC1..HC4, and v_h (m/s) picked by the hoist drive class HD1..HD5 (HD1: v_h,max; HD2, HD3:
  the creep speed v_h,cs; HD4: ½ v_h,max; HD5: 0; for HD3 and HD5 φ2,min = 1.05 whatever the
  class);
- φ3 (sudden release of Δm of a load m) ``= 1 − (Δm/m)(1 + β3)``, β3 = 0.5 for a slow release
  (grabs), 1.0 for a rapid one (magnets);
- φ5 (drive acceleration): typical ranges, recalled from the standard's text (no public copy of
  the table was at hand): show them as typical;
- CMAA 70's hoist load factor ``HLF = 0.005 × (hoist speed in ft/min)``, with
  0.15 <= HLF <= 0.5 (the factor is 1 + HLF).

The closed forms are the answers the simulation is checked against (``tests``), in SI units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import CranedynError, did_you_mean

#: EN 13001-2 hoisting classes: (β2 in s/m, φ2,min)
HOISTING_CLASSES: dict[str, tuple[float, float]] = {
    "HC1": (0.17, 1.05),
    "HC2": (0.34, 1.10),
    "HC3": (0.51, 1.15),
    "HC4": (0.68, 1.20),
}

#: EN 13001-2 hoist drive classes and the hoisting speed each uses for φ2
DRIVE_CLASSES: dict[str, str] = {
    "HD1": "v_h,max: the drive may start at full speed",
    "HD2": "v_h,cs: the operator starts at creep speed",
    "HD3": "v_h,cs: creep speed kept until the load is lifted (control)",
    "HD4": "0.5 v_h,max: stepless speed control",
    "HD5": "0: stepless control with the load lifted at zero speed",
}

#: β3 of φ3 for a slow release (grabs) and a rapid one (magnets)
RELEASE_BETA3: dict[str, float] = {"slow (grab)": 0.5, "rapid (magnet)": 1.0}

#: typical φ5 ranges (recalled, not from a public copy of EN 13001-2): (low, high, when)
PHI5_RANGES: tuple[tuple[float, float, str], ...] = (
    (1.0, 1.0, "centrifugal forces"),
    (1.0, 1.5, "drive forces that change smoothly"),
    (1.5, 2.0, "sudden changes of the drive force"),
    (3.0, 3.0, "drives with considerable backlash"),
)

#: CMAA 70 hoist load factor per ft/min of hoist speed, and its bounds
CMAA_HLF_PER_FPM, CMAA_HLF_MIN, CMAA_HLF_MAX = 0.005, 0.15, 0.50
FT_PER_MIN = 0.3048 / 60  # m/s


def checked_class(name: str, table: dict, option: str) -> str:
    """``name`` as the table spells it (``"hc2"`` -> ``"HC2"``); a one-line CranedynError
    naming ``option``, the allowed classes and the nearest one for any other."""
    key = name.strip().upper()
    if key not in table:
        raise CranedynError(
            f"{option} = {name!r} is not allowed: allowed {', '.join(table)}"
            + did_you_mean(key, list(table), cutoff=0.5)
        )
    return key


def hoisting_speed(drive_class: str, max_speed: float, creep_speed: float) -> float:
    """The hoisting speed v_h (m/s) EN 13001-2 uses for φ2 with a hoist drive class.

    Parameters
    ----------
    drive_class : {"HD1", ..., "HD5"}
    max_speed : float
        v_h,max, the steady hoisting speed (m/s).
    creep_speed : float
        v_h,cs, the slow speed the load is picked up at (m/s).
    """
    key = checked_class(drive_class, DRIVE_CLASSES, "--drive-class")
    return {
        "HD1": max_speed,
        "HD2": creep_speed,
        "HD3": creep_speed,
        "HD4": 0.5 * max_speed,
        "HD5": 0.0,
    }[key]


def phi2_standard(hoisting_class: str, speed: float, drive_class: str = "HD1") -> float:
    """EN 13001-2 φ2 = φ2,min + β2 v_h for a hoisting class at hoisting speed v_h (m/s); with
    drive class HD3 or HD5 φ2,min is 1.05 whatever the class."""
    beta2, phi2_min = HOISTING_CLASSES[
        checked_class(hoisting_class, HOISTING_CLASSES, "--hoisting-class")
    ]
    if checked_class(drive_class, DRIVE_CLASSES, "--drive-class") in ("HD3", "HD5"):
        phi2_min = 1.05
    return phi2_min + beta2 * abs(speed)


def hoisting_class_of(phi2: float, speed: float, drive_class: str = "HD1") -> str:
    """The lightest hoisting class whose φ2 at v_h (m/s) covers a φ2 value: ``"HC1"`` ..
    ``"HC4"``, or ``"above HC4"``."""
    for name in HOISTING_CLASSES:
        if phi2 <= phi2_standard(name, speed, drive_class) + 1e-12:
            return name
    return "above HC4"


def phi3_standard(released: float, mass: float, beta3: float) -> float:
    """EN 13001-2 φ3 = 1 − (Δm/m)(1 + β3) for Δm (kg) released from m (kg)."""
    return 1.0 - released / mass * (1.0 + beta3)


#: the row of :data:`PHI5_RANGES` that is not a drive's: a simulated φ5 is one of a drive
PHI5_NOT_A_DRIVE = "centrifugal forces"


def phi5_range_of(phi5: float) -> tuple[float, float, str] | None:
    """The first typical φ5 range of a drive (:data:`PHI5_RANGES` without the centrifugal
    forces' 1.0) that contains a value, or None."""
    for low, high, when in PHI5_RANGES:
        if when != PHI5_NOT_A_DRIVE and low - 1e-9 <= phi5 <= high + 1e-9:
            return low, high, when
    return None


def cmaa_hoist_load_factor(speed: float) -> float:
    """CMAA 70's hoist load factor HLF (1) for a hoist speed (m/s): 0.005 per ft/min, kept
    within [0.15, 0.5]; the load is multiplied by 1 + HLF."""
    hlf = CMAA_HLF_PER_FPM * abs(speed) / FT_PER_MIN
    return min(max(hlf, CMAA_HLF_MIN), CMAA_HLF_MAX)


# -- closed forms -------------------------------------------------------------------------------
def lift_off_peak_force(mass: float, gravity: float, stiffness: float, speed: float) -> float:
    """Peak rope force (N) when a rope of stiffness k (N/m) reeling in at v_h (m/s) lifts a
    grounded mass m (kg) off a rigid support: ``m g + v_h √(k m)``.

    The force rises as k v_h t until it reaches m g; the load then leaves the ground at rest
    while the hook moves at v_h, so it oscillates about its hanging equilibrium with velocity
    amplitude v_h and frequency √(k/m).
    """
    return mass * gravity + abs(speed) * math.sqrt(stiffness * mass)


def release_min_force(mass: float, released: float, gravity: float) -> float:
    """Least rope force (N) after Δm (kg) of a mass m (kg) hanging on a spring drops off at
    once: ``m g − 2 Δm g`` (the remaining mass oscillates about its new equilibrium with the
    amplitude Δm g / k). Below zero the rope goes slack instead."""
    return mass * gravity - 2.0 * released * gravity


def series_stiffness(*stiffnesses: float) -> float:
    """Stiffness (N/m) of springs in series: ``1 / Σ 1/k``."""
    return 1.0 / sum(1.0 / k for k in stiffnesses)


def phi5_step_acceleration(trolley_mass: float, payload_mass: float) -> float:
    """φ5 of a step acceleration of a trolley with a pendulum on a rigid support, through the
    acceleration phase: ``(m_c + 2 m_p) / (m_c + m_p)`` (small swing angles)."""
    return (trolley_mass + 2 * payload_mass) / (trolley_mass + payload_mass)


def phi5_step_move_worst(trolley_mass: float, payload_mass: float) -> float:
    """φ5 over a whole move of step acceleration and deceleration when the swing left by the
    acceleration adds in the deceleration: ``(m_c + 4 m_p) / (m_c + m_p)`` (small angles)."""
    return (trolley_mass + 4 * payload_mass) / (trolley_mass + payload_mass)


@dataclass(frozen=True)
class Phi2Row:
    """One hoisting class's EN 13001-2 φ2 at the hoisting speed of a drive class."""

    hoisting_class: str
    beta2: float
    phi2_min: float
    speed: float
    phi2: float

    def to_dict(self) -> dict:
        return {
            "hoisting_class": self.hoisting_class,
            "beta2_s_per_m": self.beta2,
            "phi2_min": self.phi2_min,
            "hoisting_speed_m_s": self.speed,
            "phi2": self.phi2,
        }


def phi2_table(speed: float, drive_class: str = "HD1") -> list[Phi2Row]:
    """EN 13001-2 φ2 of every hoisting class at the hoisting speed v_h (m/s)."""
    rows = []
    for name, (beta2, _) in HOISTING_CLASSES.items():
        phi2 = phi2_standard(name, speed, drive_class)
        rows.append(Phi2Row(name, beta2, phi2 - beta2 * abs(speed), abs(speed), phi2))
    return rows
