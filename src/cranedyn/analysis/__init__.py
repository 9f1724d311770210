"""Analyses built on the model: frequencies and resonance, and anti-sway motion design (on
one axis, :mod:`.motion_design`, and on two, :mod:`.two_axis_design`).

``cranedyn.analysis`` keeps the names it had as a module (the frequency and resonance
functions of :mod:`cranedyn.analysis.frequencies`)."""

from .frequencies import (
    FrequencyTable,
    ResonanceBand,
    frequencies_along_span,
    frequency_table,
    loaded_frequencies,
    local_minima,
    pendulum_frequency,
    phase_swing_amplitude,
    residual_swing_closed_form,
    residual_swing_of_motion,
    resonance_band,
    resonance_cable_length,
    resonance_warning,
    rope_stiffness,
    scenario_frequencies,
    swing_length,
    swing_zero_times,
)
from .two_axis_design import (
    TwoAxisOption,
    is_two_axis,
    lateral_swing_frequency,
    swing_frequencies,
    two_axis_options,
    two_axis_sensitivity,
)

__all__ = [
    "TwoAxisOption",
    "FrequencyTable",
    "ResonanceBand",
    "frequencies_along_span",
    "frequency_table",
    "is_two_axis",
    "lateral_swing_frequency",
    "loaded_frequencies",
    "local_minima",
    "pendulum_frequency",
    "phase_swing_amplitude",
    "resonance_band",
    "resonance_cable_length",
    "resonance_warning",
    "residual_swing_closed_form",
    "residual_swing_of_motion",
    "rope_stiffness",
    "scenario_frequencies",
    "swing_frequencies",
    "swing_length",
    "swing_zero_times",
    "two_axis_options",
    "two_axis_sensitivity",
]
