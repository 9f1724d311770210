"""Fatigue of a stress history: rainflow cycles, EN 1993-1-9 S–N curves, Miner's damage,
and the EN 1993-1-9 / EN 13001-1 numbers a crane engineer reads off them.

Cycle counting is the ``rainflow`` package (ASTM E1049-85, section 5.4.4): it counts the
three-point rule with half cycles for the ranges that hold the starting point and for the
residue, which is what the standard asks for and what ``[-2, 1, -3, 5, -1, 3, -4, 4, -2]``
checks (ranges 3 ½, 4 1½, 6 ½, 8 1, 9 ½). The turning points are picked with numpy first, so
the package loops over the reversals only, not over every time step.

S–N curves (EN 1993-1-9, 7.1 and figure 7.1), for a detail category Δσ_C (MPa at 2·10⁶
cycles), with the ranges factored by γ_Ff and the strength divided by γ_Mf:

- ``N = 2·10⁶ (Δσ_C / Δσ)³`` for Δσ ≥ Δσ_D = (2/5)^(1/3) Δσ_C (5·10⁶ cycles);
- ``N = 5·10⁶ (Δσ_D / Δσ)⁵`` for Δσ_L ≤ Δσ < Δσ_D, Δσ_L = (5/100)^(1/5) Δσ_D (10⁸ cycles);
- no damage below the cut-off Δσ_L;
- ``single_slope``: ``N = 2·10⁶ (Δσ_C / Δσ)³`` for every range (no endurance limit), as in
  crane standards for normal stresses.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..scenario.schema import DETAIL_CATEGORIES

#: cycles at the detail category, the constant-amplitude limit and the cut-off
N_C, N_D, N_L = 2e6, 5e6, 1e8
#: EN 13001-1 reference number of cycles of the stress history parameter
N_REF = 2e6
#: EN 13001-1 S classes S0 ... S9: the upper bound of s_m of each (each class doubles)
S_CLASS_BOUNDS = (0.008, 0.016, 0.032, 0.063, 0.125, 0.25, 0.5, 1.0, 2.0, 4.0)
MPA = 1e6


def reversals(series) -> np.ndarray:
    """The turning points of a history, with its first and last points, shape (r,).

    The same points as ``rainflow.reversals``: repeated values are dropped, then a point is
    kept where the slope changes sign.
    """
    x = np.asarray(series, dtype=float).ravel()
    if x.size < 2:
        return x.copy()
    x = x[np.concatenate(([True], x[1:] != x[:-1]))]
    if x.size < 3:
        return x
    d = np.diff(x)
    turning = np.flatnonzero(d[:-1] * d[1:] < 0) + 1
    return x[np.concatenate(([0], turning, [x.size - 1]))]


def rainflow_cycles(series) -> tuple[np.ndarray, np.ndarray]:
    """Rainflow cycles (ASTM E1049-85) of a history: ``(ranges, counts)``, shape (c,) each.

    ``counts`` is 1 for a full cycle and 0.5 for a half cycle; ranges are in the history's
    unit. A constant history has no cycles.
    """
    import rainflow

    points = reversals(series)
    if points.size < 2:
        return np.zeros(0), np.zeros(0)
    # The last point goes in twice: rainflow.reversals drops the end of a two-point series
    # (a single ramp) but not of a longer one, and a repeated value is skipped otherwise.
    cycles = list(rainflow.extract_cycles([*points.tolist(), float(points[-1])]))
    ranges = np.array([c[0] for c in cycles], dtype=float)
    counts = np.array([c[2] for c in cycles], dtype=float)
    return ranges, counts


@dataclass(frozen=True)
class SNCurve:
    """An EN 1993-1-9 S–N curve for normal stresses.

    Parameters
    ----------
    detail_category : float
        Δσ_C (MPa), one of :data:`~cranedyn.scenario.schema.DETAIL_CATEGORIES`.
    gamma_Ff, gamma_Mf : float
        Partial factors on the stress range and on the fatigue strength.
    curve : str
        ``en1993`` (slopes 3 and 5, cut-off) or ``single_slope`` (slope 3, no limit).
    """

    detail_category: float = 71.0
    gamma_Ff: float = 1.0
    gamma_Mf: float = 1.0
    curve: str = "en1993"

    def __post_init__(self) -> None:
        from ..errors import ScenarioError

        if self.detail_category not in DETAIL_CATEGORIES:
            allowed = ", ".join(str(c) for c in DETAIL_CATEGORIES)
            raise ScenarioError(
                f"fatigue.detail_category = {self.detail_category!r} is not allowed: allowed: "
                f"{allowed} (unit: MPa)"
            )
        if self.curve not in ("en1993", "single_slope"):
            raise ScenarioError(
                f"fatigue.curve = {self.curve!r} is not allowed: allowed: en1993, single_slope"
            )

    @classmethod
    def from_scenario(cls, scenario) -> SNCurve:
        """The curve of a scenario's ``[fatigue]`` section (its defaults when absent)."""
        f = scenario.fatigue_settings
        return cls(float(f.detail_category), f.gamma_Ff, f.gamma_Mf, f.curve)

    @property
    def strength_Pa(self) -> float:
        """Design Δσ_C / γ_Mf (Pa) at 2·10⁶ cycles."""
        return self.detail_category * MPA / self.gamma_Mf

    @property
    def constant_amplitude_limit_Pa(self) -> float:
        """Design Δσ_D = (2/5)^(1/3) Δσ_C / γ_Mf (Pa), at 5·10⁶ cycles."""
        return (N_C / N_D) ** (1 / 3) * self.strength_Pa

    @property
    def cut_off_Pa(self) -> float:
        """Design Δσ_L = (5/100)^(1/5) Δσ_D (Pa), at 10⁸ cycles; 0 for ``single_slope``."""
        if self.curve == "single_slope":
            return 0.0
        return (N_D / N_L) ** (1 / 5) * self.constant_amplitude_limit_Pa

    def damage_per_cycle(self, ranges_Pa) -> np.ndarray:
        """1 / N of each stress range (Pa, unfactored), same shape; 0 below the cut-off."""
        s = self.gamma_Ff * np.abs(np.asarray(ranges_Pa, dtype=float))
        upper = (s / self.strength_Pa) ** 3 / N_C
        if self.curve == "single_slope":
            return upper
        lower = (s / self.constant_amplitude_limit_Pa) ** 5 / N_D
        return np.where(
            s >= self.constant_amplitude_limit_Pa,
            upper,
            np.where(s >= self.cut_off_Pa, lower, 0.0),
        )

    def cycles_to_failure(self, ranges_Pa) -> np.ndarray:
        """N of each stress range (Pa, unfactored); inf below the cut-off."""
        per_cycle = self.damage_per_cycle(ranges_Pa)
        with np.errstate(divide="ignore"):
            return np.where(per_cycle > 0, 1.0 / np.where(per_cycle > 0, per_cycle, 1.0), np.inf)

    def damage(self, ranges_Pa, counts) -> float:
        """Miner's sum Σ n_i / N_i of cycles with ranges (Pa) and counts n_i."""
        return float(np.sum(np.asarray(counts, dtype=float) * self.damage_per_cycle(ranges_Pa)))


def stress_history_parameter(ranges, counts, m: float = 3.0) -> float:
    """EN 13001-1 s_m = ν k_m = Σ n_i (Δσ_i / Δσ̂)^m / N_ref, Δσ̂ the largest range.

    ``ranges`` in any unit (only their ratios count), ``counts`` the cycles of the whole
    design life; 0 for no cycles.
    """
    ranges, counts = np.asarray(ranges, dtype=float), np.asarray(counts, dtype=float)
    if ranges.size == 0 or ranges.max() <= 0:
        return 0.0
    return float(np.sum(counts * (ranges / ranges.max()) ** m) / N_REF)


def stress_history_class(s_m: float) -> str:
    """The EN 13001-1 class of s_m: ``S0`` (s_m ≤ 0.008) ... ``S9`` (2 < s_m ≤ 4), or
    ``above S9``."""
    for k, bound in enumerate(S_CLASS_BOUNDS):
        if s_m <= bound:
            return f"S{k}"
    return "above S9"


@dataclass(frozen=True)
class SectionFatigue:
    """Rainflow cycles and damage of one move at each section.

    Attributes
    ----------
    sections : ndarray, shape (S,)
        x (m).
    cycles : list of (ranges, counts)
        Per section: stress ranges (Pa) and their counts (1 or 0.5).
    damage : ndarray, shape (S,)
        Miner's damage of the move at each section.
    """

    sections: np.ndarray
    cycles: Sequence[tuple[np.ndarray, np.ndarray]]
    damage: np.ndarray

    @property
    def worst(self) -> int:
        """Index of the section with the largest damage (the first of equals)."""
        return int(np.argmax(self.damage))

    @property
    def max_range_Pa(self) -> float:
        """The largest stress range (Pa) at any section."""
        return max((float(r.max()) for r, _ in self.cycles if r.size), default=0.0)


def section_fatigue(sections, stress: np.ndarray, curve: SNCurve) -> SectionFatigue:
    """Count and damage the stress histories ``stress`` (Pa, shape (n, S)) at ``sections``."""
    stress = np.asarray(stress, dtype=float).reshape(len(stress), -1)
    cycles = [rainflow_cycles(stress[:, j]) for j in range(stress.shape[1])]
    damage = np.array([curve.damage(r, c) for r, c in cycles])
    return SectionFatigue(np.asarray(sections, dtype=float), cycles, damage)


def fatigue_summary(result) -> dict[str, float | None]:
    """The fatigue keys of a run's summary (``None`` without ``girder.section_modulus``).

    ``max_stress_range_Pa``: the largest rainflow stress range at any section;
    ``fatigue_damage``: Miner's damage of the move at the worst section for the scenario's
    ``[fatigue]`` curve; ``fatigue_worst_section_m``: that section.
    """
    sc = result.scenario
    if sc.section_moduli() is None:
        return dict.fromkeys(("max_stress_range_Pa", "fatigue_damage", "fatigue_worst_section_m"))
    found = section_fatigue(
        sc.sections, result.section_histories()["section_stress"], SNCurve.from_scenario(sc)
    )
    return {
        "max_stress_range_Pa": found.max_range_Pa,
        "fatigue_damage": float(found.damage[found.worst]),
        "fatigue_worst_section_m": float(found.sections[found.worst]),
    }
