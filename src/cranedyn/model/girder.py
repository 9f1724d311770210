"""Modal basis of the simply supported girder.

``w(x, t) = Σ φ_i(x) q_i(t)`` with ``φ_i = sin(iπx/L)`` on [0, L] and zero outside, so a trolley
that has left the span loads nothing. Every mode has the modal mass ``m_b = ρAL/2`` and the
circular frequency ``ω_i = (iπ/L)² √(EI/ρA)``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ModalGirder:
    """Sine-mode basis of a simply supported Euler–Bernoulli beam.

    Parameters
    ----------
    length : float
        Span L (m).
    flexural_rigidity : float
        EI (N m²).
    mass_per_length : float
        ρA (kg/m).
    modes : int
        Number of modes N.
    damping_ratio : float or tuple of float
        Modal damping ratio ζ: one for every mode, or one per mode (length ``modes``).
    """

    length: float
    flexural_rigidity: float
    mass_per_length: float
    modes: int
    damping_ratio: float | tuple[float, ...] = 0.0

    @classmethod
    def from_scenario(cls, scenario) -> ModalGirder:
        """The girder of a scenario, with the ratio of each mode from whichever damping the
        scenario gives (:mod:`cranedyn.scenario.damping`)."""
        girder, n = scenario.girder, scenario.simulation.modes
        if cls is ModalGirder:
            try:
                # A run asks for it several times (model, summary, warnings), and the cases
                # of a sweep mostly share their girder: an immutable value, made once.
                return _modal_girder(girder, n)
            except TypeError:  # a girder section that cannot be hashed
                pass
        return cls._build(girder, n)

    @classmethod
    def _build(cls, g, n: int) -> ModalGirder:
        from ..scenario.damping import damping_ratios, modal_frequencies

        rigidity, mu = g.youngs_modulus * g.second_moment, g.density * g.area
        zeta = damping_ratios(g, modal_frequencies(g.length, rigidity, mu, n))
        return cls(g.length, rigidity, mu, n, tuple(float(z) for z in zeta))

    @property
    def damping_ratios(self) -> np.ndarray:
        """ζ_i (1) of every mode, shape (N,)."""
        return np.broadcast_to(np.asarray(self.damping_ratio, dtype=float), (self.modes,)).copy()

    @property
    def wavenumbers(self) -> np.ndarray:
        """``iπ/L`` (1/m), shape (N,)."""
        return np.arange(1, self.modes + 1) * np.pi / self.length

    @property
    def modal_mass(self) -> float:
        """``m_b = ρAL/2`` (kg), the same for every mode."""
        return self.mass_per_length * self.length / 2

    @property
    def omega(self) -> np.ndarray:
        """Natural circular frequencies ``ω_i = (iπ/L)²√(EI/ρA)`` (rad/s), shape (N,)."""
        return self.wavenumbers**2 * np.sqrt(self.flexural_rigidity / self.mass_per_length)

    def shapes(
        self, x: float, on_span: bool | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``φ, φ', φ''`` at position ``x`` (m); each shape (N,), units 1, 1/m, 1/m².

        ``on_span`` overrides the test ``0 <= x <= L``; the integrator passes it so that the
        slope jump at a support is taken from the side the step lies on.
        """
        k = self.wavenumbers
        inside = (0.0 <= x <= self.length) if on_span is None else on_span
        if not inside:
            zero = np.zeros(self.modes)
            return zero, zero.copy(), zero.copy()
        s, c = np.sin(k * x), np.cos(k * x)
        return s, k * c, -(k**2) * s

    def deflection(self, q: np.ndarray, x: float | np.ndarray) -> np.ndarray:
        """Deflection w (m, downward positive) at positions ``x`` for modal coordinates ``q``.

        ``q`` has shape (..., N); the result has shape (..., len(x)) or (...) for scalar x.
        """
        x = np.asarray(x, dtype=float)
        phi = np.sin(np.multiply.outer(x, self.wavenumbers))  # (..., N)
        phi = np.where(((x >= 0) & (x <= self.length))[..., None], phi, 0.0)
        return np.asarray(q) @ phi.T if phi.ndim > 1 else np.asarray(q) @ phi

    def moment(self, q: np.ndarray, x: float | np.ndarray) -> np.ndarray:
        """Bending moment M = EI Σ (iπ/L)² sin(iπx/L) q_i (N m, sagging positive); shapes as
        :meth:`deflection`."""
        x = np.asarray(x, dtype=float)
        k = self.wavenumbers
        curv = k**2 * np.sin(np.multiply.outer(x, k))
        return self.flexural_rigidity * (np.asarray(q) @ (curv.T if curv.ndim > 1 else curv))

    def static_coordinates(self, force: float, x: float) -> np.ndarray:
        """Modal coordinates (m) of static equilibrium under a point load ``force`` (N) at ``x``."""
        phi, _, _ = self.shapes(x)
        return phi * force / (self.modal_mass * self.omega**2)


@functools.lru_cache(maxsize=64)
def _modal_girder(girder, modes: int) -> ModalGirder:
    """:meth:`ModalGirder.from_scenario` of a scenario's (frozen, hashable) girder section."""
    return ModalGirder._build(girder, modes)
