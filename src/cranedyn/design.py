"""Moved: this module is now :mod:`cranedyn.model.design`; the old path keeps working."""

import warnings

from .model.design import *  # noqa: F403

warnings.warn(
    "cranedyn.design has moved to cranedyn.model.design; import it from there",
    DeprecationWarning,
    stacklevel=2,
)
