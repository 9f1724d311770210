"""Moved: this module is now :mod:`cranedyn.analysis.motion_design`; the old path keeps working."""

import warnings

from .analysis.motion_design import *  # noqa: F403

warnings.warn(
    "cranedyn.motion_design has moved to cranedyn.analysis.motion_design; import it from there",
    DeprecationWarning,
    stacklevel=2,
)
