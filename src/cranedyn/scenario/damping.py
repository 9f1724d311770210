"""The girder's damping as engineers give it: one ratio, a ratio per mode, or Rayleigh damping.

The girder is a diagonal modal system, so damping enters as one ratio ζ_i per mode, the modal
damping ``c_i = 2 ζ_i ω_i m_b``. The scenario can give it as

- ``girder.damping_ratio``: one ζ for every mode;
- ``girder.modal_damping = [ζ_1, ζ_2, ...]``: a ratio per mode (modes beyond the list take its
  last value; a longer list than ``simulation.modes`` is cut);
- Rayleigh damping ``C = α M + β K``: ``girder.rayleigh_alpha`` (1/s) and
  ``girder.rayleigh_beta`` (s), or the two frequencies ``girder.rayleigh_frequencies`` (Hz)
  at which the ratios ``girder.rayleigh_ratios`` hold. Mode by mode it is
  ``ζ_i = α / (2 ω_i) + β ω_i / 2`` (Chopra, Dynamics of Structures, 11.4).

These functions are pure arithmetic on the scenario's numbers, in the scenario layer so that
loading a scenario can check them; :class:`cranedyn.model.girder.ModalGirder` uses them.
"""

from __future__ import annotations

import math

import numpy as np


def modal_frequencies(length: float, rigidity: float, mass_per_length: float, modes: int):
    """Circular frequencies ``ω_i = (iπ/L)² √(EI/ρA)`` (rad/s) of the simply supported girder,
    shape (modes,)."""
    k = np.arange(1, modes + 1) * np.pi / length
    return k**2 * np.sqrt(rigidity / mass_per_length)


def rayleigh_coefficients(frequencies_hz, ratios) -> tuple[float, float]:
    """``(α, β)`` of Rayleigh damping with the ratios ``ζ_1, ζ_2`` at the frequencies
    ``f_1, f_2`` (Hz): the solution of ``α / (2ω_j) + β ω_j / 2 = ζ_j``, ω_j = 2π f_j."""
    w1, w2 = (2 * math.pi * float(f) for f in frequencies_hz)
    z1, z2 = (float(z) for z in ratios)
    det = w2**2 - w1**2
    alpha = 2 * w1 * w2 * (z1 * w2 - z2 * w1) / det
    beta = 2 * (z2 * w2 - z1 * w1) / det
    return alpha, beta


def damping_ratios(girder, omega: np.ndarray) -> np.ndarray:
    """ζ_i (1) of every mode, shape like ``omega`` (rad/s), from a scenario's girder section."""
    n = len(omega)
    modal = getattr(girder, "modal_damping", None)
    if modal:
        values = list(modal)[:n]
        zeta = np.array(values + [values[-1]] * (n - len(values)), dtype=float)
    else:
        zeta = np.full(n, float(girder.damping_ratio))
    alpha, beta = rayleigh_of(girder)
    return zeta + alpha / (2 * omega) + beta * omega / 2


def rayleigh_of(girder) -> tuple[float, float]:
    """``(α, β)`` the girder section gives (zeros without Rayleigh damping)."""
    freqs = getattr(girder, "rayleigh_frequencies", None)
    if freqs is not None:
        return rayleigh_coefficients(freqs, girder.rayleigh_ratios)
    return (
        float(getattr(girder, "rayleigh_alpha", None) or 0.0),
        float(getattr(girder, "rayleigh_beta", None) or 0.0),
    )
