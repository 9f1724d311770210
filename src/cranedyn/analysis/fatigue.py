"""Fatigue of the girder over a duty: move classes with yearly counts, summed by Miner's rule.

One move of each class gives its rainflow cycles at every section
(:func:`cranedyn.model.fatigue.section_fatigue`); a year of duty is Σ count_per_year × the
damage of one move, at each section, and the worst section is the one with the largest sum.
From it: the damage per year, the life 1 / (damage per year), the damage over the design life,
each class's share, the EN 13001-1 stress history parameter s_m of the design life's cycles,
and, when the same duty was also run through the quasi-static ``force`` model, the share of
the damage that the dynamics (payload swing, trolley and girder inertia) add.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ScenarioError
from ..model.fatigue import (
    SectionFatigue,
    SNCurve,
    section_fatigue,
    stress_history_class,
    stress_history_parameter,
)


def require_section_modulus(scenario, where: str = "the fatigue analysis") -> None:
    """Raise a one-line ScenarioError unless the girder has a section modulus."""
    if scenario.section_moduli() is None:
        raise ScenarioError(
            f"girder.section_modulus: missing required value for {where}; give the elastic "
            "section modulus W = I / z_max of the detail, one number or one per section "
            "(unit: m^3)"
        )


def move_fatigue(result, curve: SNCurve | None = None) -> SectionFatigue:
    """Rainflow cycles and Miner's damage of one run at each of its sections.

    ``curve`` defaults to the scenario's ``[fatigue]`` curve. Raises ScenarioError without
    ``girder.section_modulus``.
    """
    require_section_modulus(result.scenario)
    curve = curve if curve is not None else SNCurve.from_scenario(result.scenario)
    return section_fatigue(
        result.scenario.sections, result.section_histories()["section_stress"], curve
    )


def stress_cycles(result) -> list[tuple[np.ndarray, np.ndarray]]:
    """Per section, the rainflow ``(ranges (Pa), counts)`` of a run's stress histories: what a
    worker sends back for a duty (the S–N curve is applied where the classes are summed)."""
    return list(move_fatigue(result).cycles)


@dataclass(frozen=True)
class ClassResult:
    """One move class of a duty: its yearly count and the cycles of one move per section.

    Attributes
    ----------
    name : str
    count_per_year : float
    cycles : list of (ranges, counts), or None
        Per section, stress ranges (Pa) and counts of one move (the dynamic model); None when
        only the damage is known (a sweep store as a duty).
    quasi_static : list of (ranges, counts) or None
        The same through the ``force`` model, when it was run.
    """

    name: str
    count_per_year: float
    cycles: Sequence[tuple[np.ndarray, np.ndarray]] | None
    quasi_static: Sequence[tuple[np.ndarray, np.ndarray]] | None = None


@dataclass(frozen=True)
class DutyFatigue:
    """The fatigue of the girder under a duty. Build it with :func:`duty_fatigue`.

    Attributes
    ----------
    sections : ndarray, shape (S,)
        x (m).
    classes : tuple of ClassResult
    curve : SNCurve
    design_life_years : float
    damage_per_move : ndarray, shape (C, S)
        Miner's damage of one move of each class at each section.
    quasi_static_damage_per_move : ndarray, shape (C, S), or None
    """

    sections: np.ndarray
    classes: tuple[ClassResult, ...]
    curve: SNCurve
    design_life_years: float
    damage_per_move: np.ndarray
    quasi_static_damage_per_move: np.ndarray | None
    note: str = ""

    # -- the duty's numbers ------------------------------------------------------------------
    @property
    def counts(self) -> np.ndarray:
        """Moves per year of each class, shape (C,)."""
        return np.array([c.count_per_year for c in self.classes], dtype=float)

    @property
    def damage_per_year_by_section(self) -> np.ndarray:
        """Σ count_per_year × damage per move at each section, shape (S,)."""
        return self.counts @ self.damage_per_move

    @property
    def worst(self) -> int:
        """Index of the section with the largest damage per year."""
        return int(np.argmax(self.damage_per_year_by_section))

    @property
    def damage_per_year(self) -> float:
        return float(self.damage_per_year_by_section[self.worst])

    @property
    def life_years(self) -> float | None:
        """1 / damage per year; None (unlimited) when the duty does no damage."""
        return 1.0 / self.damage_per_year if self.damage_per_year > 0 else None

    @property
    def design_life_damage(self) -> float:
        return self.damage_per_year * self.design_life_years

    @property
    def quasi_static_damage_per_year(self) -> float | None:
        """Damage per year of the same duty through the ``force`` model, at its worst section."""
        if self.quasi_static_damage_per_move is None:
            return None
        return float(np.max(self.counts @ self.quasi_static_damage_per_move))

    @property
    def dynamics_share(self) -> float | None:
        """1 − quasi-static / dynamic damage per year: the part of the damage the dynamics add
        (negative if the dynamics relieve the girder); None without a comparison or damage."""
        quasi = self.quasi_static_damage_per_year
        if quasi is None or self.damage_per_year <= 0:
            return None
        return 1.0 - quasi / self.damage_per_year

    @property
    def has_cycles(self) -> bool:
        """Whether the cycles of every class are known (not only their damage)."""
        return all(c.cycles is not None for c in self.classes)

    def design_life_cycles(self, section: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """All stress ranges (Pa) at a section (default: the worst) and their counts over the
        design life; empty when the cycles are not known."""
        j = self.worst if section is None else section
        ranges, counts = [np.zeros(0)], [np.zeros(0)]
        for c in self.classes if self.has_cycles else ():
            r, n = c.cycles[j]
            ranges.append(r)
            counts.append(n * c.count_per_year * self.design_life_years)
        return np.concatenate(ranges), np.concatenate(counts)

    @property
    def s_m(self) -> float | None:
        """EN 13001-1 stress history parameter of the design life at the worst section (m = 3);
        None when the cycles are not known."""
        return stress_history_parameter(*self.design_life_cycles()) if self.has_cycles else None

    @property
    def s_class(self) -> str | None:
        return None if self.s_m is None else stress_history_class(self.s_m)

    def class_rows(self) -> list[dict[str, Any]]:
        """Per class: name, count_per_year, damage_per_move and damage_per_year at the worst
        section, and share of the duty's damage per year."""
        j, total = self.worst, self.damage_per_year
        rows = []
        for c, damage in zip(self.classes, self.damage_per_move[:, j], strict=True):
            per_year = float(c.count_per_year * damage)
            rows.append(
                {
                    "name": c.name,
                    "count_per_year": float(c.count_per_year),
                    "damage_per_move": float(damage),
                    "damage_per_year": per_year,
                    "share": per_year / total if total > 0 else 0.0,
                }
            )
        return rows

    def to_dict(self) -> dict[str, Any]:
        """The JSON report: the keys of ``cranedyn fatigue --json``."""
        rows = self.class_rows()
        if self.quasi_static_damage_per_move is not None:
            quasi = self.counts @ self.quasi_static_damage_per_move
            for row, per_move in zip(
                rows, self.quasi_static_damage_per_move[:, int(np.argmax(quasi))], strict=True
            ):
                row["quasi_static_damage_per_move"] = float(per_move)
        quasi_year = self.quasi_static_damage_per_year
        return {
            "damage_per_year": self.damage_per_year,
            "life_years": self.life_years,
            "design_life_damage": self.design_life_damage,
            "worst_section_m": (
                float(self.sections[self.worst]) if np.isfinite(self.sections[self.worst]) else None
            ),
            "classes": rows,
            "design_life_years": self.design_life_years,
            "sections_m": [float(x) for x in self.sections],
            "damage_per_year_by_section": [float(d) for d in self.damage_per_year_by_section],
            "quasi_static_damage_per_year": quasi_year,
            "quasi_static_life_years": (
                None if quasi_year is None else (1.0 / quasi_year if quasi_year > 0 else None)
            ),
            "dynamics_share": self.dynamics_share,
            "max_stress_range_Pa": (
                float(max(self.design_life_cycles()[0], default=0.0)) if self.has_cycles else None
            ),
            "s_m": self.s_m,
            "s_class": self.s_class,
            "detail_category_MPa": float(self.curve.detail_category),
            "gamma_Ff": self.curve.gamma_Ff,
            "gamma_Mf": self.curve.gamma_Mf,
            "curve": self.curve.curve,
            "note": self.note,
        }


def duty_fatigue(
    classes: Sequence[ClassResult],
    sections: Sequence[float],
    curve: SNCurve,
    design_life_years: float,
    note: str = "",
    damage_per_move: np.ndarray | None = None,
) -> DutyFatigue:
    """Sum the classes of a duty by Miner's rule at each section.

    Parameters
    ----------
    classes
        One per move class, each with the cycles of one move at every one of ``sections``.
    sections
        x (m), length S.
    curve
        The S–N curve (detail category, partial factors).
    design_life_years
        For the design-life damage and s_m.
    damage_per_move : ndarray, shape (C, S), optional
        The damage of one move of each class at each section, when the classes carry no
        cycles (a sweep store as a duty).
    """
    classes = tuple(classes)
    if not classes:
        raise ScenarioError("duty: no move classes; give at least one [[classes]] table")

    def damages(which: str) -> np.ndarray:
        return np.array(
            [[curve.damage(r, n) for r, n in getattr(c, which)] for c in classes], dtype=float
        ).reshape(len(classes), len(sections))

    quasi = damages("quasi_static") if all(c.quasi_static is not None for c in classes) else None
    if damage_per_move is None:
        damage_per_move = damages("cycles")
    return DutyFatigue(
        sections=np.asarray(sections, dtype=float),
        classes=classes,
        curve=curve,
        design_life_years=float(design_life_years),
        damage_per_move=np.asarray(damage_per_move, dtype=float).reshape(
            len(classes), len(sections)
        ),
        quasi_static_damage_per_move=quasi,
        note=note,
    )
