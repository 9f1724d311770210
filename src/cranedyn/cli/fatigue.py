"""The work behind ``cranedyn fatigue``: run a duty, print the life, write JSON and figures."""

from __future__ import annotations

import json
from pathlib import Path

import typer


def fatigue_command(
    duty_file: Path,
    json_: bool,
    plot_dir: Path | None,
    scheduler: str | None,
    workers: int | None,
    quasi_static: bool,
    quiet: bool,
) -> dict:
    """Load and run a duty; print its report (text or JSON); write the figures to ``plot_dir``.

    The options are checked before anything runs: a duty can take minutes.
    """
    from ..errors import CranedynError
    from ..sweep.duty import load_duty, run_duty
    from .study import output_folder

    if plot_dir is not None:
        output_folder(plot_dir, "--plot")
    if workers is not None and workers < 1:
        raise CranedynError(
            f"--workers = {workers!r} is not allowed: must be a whole number >= 1 (worker "
            "processes of the local cluster)"
        )
    if workers is not None and scheduler is not None:
        raise CranedynError(
            "--workers sizes the local cluster only; an existing cluster (--scheduler) sets its "
            "own workers"
        )
    duty = load_duty(duty_file)
    report = run_duty(
        duty,
        quasi_static=quasi_static,
        scheduler=scheduler,
        workers=workers,
        progress=not quiet,
    )
    data = report.to_dict()
    if plot_dir is not None:
        data["plots"] = [str(p) for p in write_figures(report, plot_dir)]
    if json_:
        typer.echo(json.dumps(data))
        return data
    _print(duty_file, duty, data)
    return data


def write_figures(report, folder: Path) -> list[Path]:
    """The duty's figures as PNG files in ``folder`` (each written atomically)."""
    from ..result import atomic_write
    from ..viz.fatigue import (
        plot_damage_by_class,
        plot_damage_by_section,
        plot_stress_range_histogram,
    )

    figures = {"damage_by_class.png": plot_damage_by_class(report)}
    if report.has_cycles:
        figures["stress_range_histogram.png"] = plot_stress_range_histogram(report)
        figures["damage_by_section.png"] = plot_damage_by_section(report)
    return [
        atomic_write(folder / name, lambda tmp, fig=fig: fig.savefig(tmp, format="png", dpi=130))
        for name, fig in figures.items()
    ]


def _life(years: float | None) -> str:
    return "unlimited (no damage)" if years is None else f"{years:.4g} years"


def _print(duty_file: Path, duty, data: dict) -> None:
    typer.echo(f"{duty_file}: {duty.title or 'duty'}")
    typer.echo(
        f"  detail category {data['detail_category_MPa']:g} MPa ({data['curve']}, "
        f"gamma_Ff {data['gamma_Ff']:g}, gamma_Mf {data['gamma_Mf']:g}); worst section "
        + ("-" if data["worst_section_m"] is None else f"x = {data['worst_section_m']:.4g} m")
    )
    typer.echo(f"  {'class':<28} {'moves/year':>11} {'damage/move':>12} {'damage/year':>12} share")
    for row in data["classes"]:
        typer.echo(
            f"  {row['name'][:28]:<28} {row['count_per_year']:>11.6g} "
            f"{row['damage_per_move']:>12.4g} {row['damage_per_year']:>12.4g} "
            f"{100 * row['share']:5.1f} %"
        )
    typer.echo(f"  damage per year       {data['damage_per_year']:.4g}")
    typer.echo(f"  life                  {_life(data['life_years'])}")
    typer.echo(
        f"  design life damage    {data['design_life_damage']:.4g} over "
        f"{data['design_life_years']:g} years"
        + (
            " (exceeds 1: the detail fails within the design life)"
            if data["design_life_damage"] > 1
            else ""
        )
    )
    if data["quasi_static_damage_per_year"] is not None:
        share = data["dynamics_share"]
        typer.echo(
            f"  quasi-static (force)  {data['quasi_static_damage_per_year']:.4g} per year, life "
            f"{_life(data['quasi_static_life_years'])}; share of the dynamics "
            + ("-" if share is None else f"{100 * share + 0.0:.2f} %")
        )
    if data["s_m"] is not None:
        typer.echo(f"  EN 13001-1 s_m        {data['s_m']:.4g} (class {data['s_class']}, guidance)")
    if data["note"]:
        typer.echo(f"  note: {data['note']}")
    for path in data.get("plots", []):
        typer.echo(f"  figure written to {path}")
