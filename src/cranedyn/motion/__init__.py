"""The prescribed motions: the trolley's (profiles, time tables, input shapers), the hoist's
rope length, and the time grid."""

from .bridge import CraneMotion, bridge_motion, crane_motion
from .build import grid_breakpoints, run_duration, trolley_motion
from .grid import MAX_STEPS, TimeGrid, check_step_count
from .hoist import ProfileHoist, RopeLength, TableHoist, rope_length
from .profiles import (
    Kinematics,
    MoveSequence,
    RestMotion,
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
    "ProfileHoist",
    "RestMotion",
    "RopeLength",
    "SCurveMove",
    "SCurveTimes",
    "TableHoist",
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
    "grid_breakpoints",
    "read_table",
    "rope_length",
    "run_duration",
    "scurve_times",
    "shaped_motion",
    "shaper_gain",
    "shaper_impulses",
    "trolley_motion",
]
