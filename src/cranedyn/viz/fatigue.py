"""Figures of a duty's fatigue: the stress-range histogram, damage by class and by section.

Each function takes a :class:`cranedyn.analysis.fatigue.DutyFatigue` and returns a matplotlib
Figure (Agg); the caller saves it.
"""

from __future__ import annotations

import numpy as np

MPA = 1e6


def _figure(width: float = 7.0, height: float = 4.2):
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), layout="constrained")


def _histogram(report, cycles, bins: np.ndarray) -> np.ndarray:
    """Cycles per year in each bin of the factored stress range γ_Ff Δσ (MPa)."""
    total = np.zeros(len(bins) - 1)
    for c, (ranges, counts) in zip(report.classes, cycles, strict=True):
        factored = report.curve.gamma_Ff * ranges / MPA
        total += c.count_per_year * np.histogram(factored, bins=bins, weights=counts)[0]
    return total


def plot_stress_range_histogram(report, bins: int = 40):
    """Cycles per year against the factored stress range at the worst section, with the
    design knees of the S–N curve (and the quasi-static duty, when it was run)."""
    fig = _figure()
    ax = fig.add_subplot()
    j = report.worst
    dynamic = [c.cycles[j] for c in report.classes]
    largest = max((float(r.max()) for r, _ in dynamic if r.size), default=1.0)
    top = report.curve.gamma_Ff * largest / MPA * 1.02
    edges = np.linspace(0.0, top, bins + 1)
    ax.stairs(_histogram(report, dynamic, edges), edges, fill=True, alpha=0.6, label="dynamic")
    if report.quasi_static_damage_per_move is not None:
        quasi = [c.quasi_static[j] for c in report.classes]
        ax.stairs(
            _histogram(report, quasi, edges), edges, color="k", lw=1.2, label="quasi-static (force)"
        )
    curve = report.curve
    knees = [
        (curve.strength_Pa, "Δσ_C / γ_Mf", "-"),
        (curve.constant_amplitude_limit_Pa, "Δσ_D", "--"),
        (curve.cut_off_Pa, "Δσ_L (cut-off)", ":"),
    ]
    for value, label, style in knees:
        if 0 < value / MPA <= top * 1.5:
            ax.axvline(value / MPA, color="C3", ls=style, lw=1, label=label)
    ax.set_yscale("log")
    ax.set_xlabel("factored stress range γ_Ff Δσ (MPa)")
    ax.set_ylabel("cycles per year")
    ax.set_title(
        f"Stress-range spectrum at x = {report.sections[j]:.4g} m (detail category "
        f"{curve.detail_category:g})"
    )
    ax.legend(fontsize=8)
    return fig


def plot_damage_by_class(report):
    """Damage per year of each move class at the worst section, dynamic and quasi-static."""
    rows = report.class_rows()
    fig = _figure(7.0, 1.6 + 0.35 * len(rows))
    ax = fig.add_subplot()
    y = np.arange(len(rows))
    dynamic = [r["damage_per_year"] for r in rows]
    height = 0.4 if report.quasi_static_damage_per_move is not None else 0.7
    ax.barh(y, dynamic, height=height, label="dynamic")
    if report.quasi_static_damage_per_move is not None:
        quasi = report.counts * report.quasi_static_damage_per_move[:, report.worst]
        ax.barh(y + height, quasi, height=height, color="0.6", label="quasi-static (force)")
    ax.set_yticks(y + (height / 2 if report.quasi_static_damage_per_move is not None else 0))
    ax.set_yticklabels([r["name"] for r in rows], fontsize=8)
    ax.invert_yaxis()
    ax.set_xlabel("Miner damage per year (1/year)")
    ax.set_title(f"Damage by move class at x = {report.sections[report.worst]:.4g} m")
    for k, r in enumerate(rows):
        ax.annotate(f" {100 * r['share']:.1f} %", (dynamic[k], y[k]), va="center", fontsize=7)
    ax.margins(x=0.12)
    ax.ticklabel_format(axis="x", style="sci", scilimits=(-2, 3))
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    return fig


def plot_damage_by_section(report):
    """Damage per year at each section, dynamic and quasi-static."""
    fig = _figure()
    ax = fig.add_subplot()
    x = report.sections
    ax.plot(x, report.damage_per_year_by_section, "o-", ms=9, label="dynamic")
    if report.quasi_static_damage_per_move is not None:
        ax.plot(
            x,
            report.counts @ report.quasi_static_damage_per_move,
            "s--",
            ms=4,
            color="0.3",
            label="quasi-static (force)",
        )
    ax.axvline(x[report.worst], color="C3", lw=0.8, ls=":", label="worst section")
    ax.set_xlabel("section x (m)")
    ax.set_ylabel("Miner damage per year (1/year)")
    ax.set_title("Damage by section")
    ax.set_ylim(bottom=0)
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 3))
    ax.legend(fontsize=8)
    return fig
