"""The prescribed trolley motion: profiles, time tables, input shapers and the time grid."""

from .build import trolley_motion
from .grid import MAX_STEPS, TimeGrid, check_step_count
from .profiles import Kinematics, SymmetricMove, TableMotion, TrolleyMotion, UniformMotion
from .shapers import ShapedMotion, design_frequency, shaped_motion, shaper_gain, shaper_impulses
from .tables import check_table, read_table

__all__ = [
    "MAX_STEPS",
    "Kinematics",
    "ShapedMotion",
    "SymmetricMove",
    "TableMotion",
    "TimeGrid",
    "TrolleyMotion",
    "UniformMotion",
    "check_step_count",
    "check_table",
    "design_frequency",
    "read_table",
    "shaped_motion",
    "shaper_gain",
    "shaper_impulses",
    "trolley_motion",
]
