"""The prescribed trolley motion: profiles, time tables, input shapers and the time grid."""

from .bridge import CraneMotion, bridge_motion, crane_motion
from .build import trolley_motion
from .grid import MAX_STEPS, TimeGrid, check_step_count
from .profiles import (
    Kinematics,
    MoveSequence,
    SCurveMove,
    SCurveTimes,
    SymmetricMove,
    TableMotion,
    TrolleyMotion,
    UniformMotion,
    scurve_times,
)
from .shapers import (
    SHAPER_KINDS,
    ShapedMotion,
    band_centre_frequency,
    design_frequency,
    shaped_motion,
    shaper_gain,
    shaper_impulses,
)
from .swing import cable_length_at, free_swing_amplitude
from .tables import check_table, read_table

__all__ = [
    "MAX_STEPS",
    "SHAPER_KINDS",
    "CraneMotion",
    "Kinematics",
    "MoveSequence",
    "SCurveMove",
    "SCurveTimes",
    "ShapedMotion",
    "SymmetricMove",
    "TableMotion",
    "TimeGrid",
    "TrolleyMotion",
    "UniformMotion",
    "check_step_count",
    "band_centre_frequency",
    "bridge_motion",
    "cable_length_at",
    "check_table",
    "crane_motion",
    "design_frequency",
    "free_swing_amplitude",
    "read_table",
    "scurve_times",
    "shaped_motion",
    "shaper_gain",
    "shaper_impulses",
    "trolley_motion",
]
