"""The work behind ``cranedyn optimize-motion``: the table, JSON, best.toml and the figure."""

from __future__ import annotations

import json
from pathlib import Path

import typer

from ..errors import CranedynError


def _families(text: str) -> list[str]:
    return [f.strip().lower() for f in text.split(",") if f.strip()]


def _fmt(value, spec: str = ".4g") -> str:
    return "-" if value is None else format(value, spec)


def optimize_motion_command(
    scenario_path: Path,
    max_residual: float,
    cable_range: tuple[float, float] | None,
    max_accel: float | None,
    max_jerk: float | None,
    max_speed: float | None,
    max_deflection_ratio: float | None,
    families: str,
    json_: bool,
    out: Path | None,
    plot_dir: Path | None,
    scheduler: str | None,
) -> None:
    """Optimise every family, print the table (or JSON), write best.toml and the figure."""
    from ..analysis.motion_optimize import default_limits, move_scenario, optimize_motion
    from ..result import atomic_write
    from ..scenario import load_scenario

    if out is not None and out.suffix.lower() != ".toml":
        raise CranedynError(
            f"--out: '{out}' is not allowed: the best move is a scenario, give a .toml name"
        )
    scenario = load_scenario(scenario_path)
    limits = default_limits(
        scenario, max_residual, cable_range, max_accel, max_jerk, max_speed, max_deflection_ratio
    )
    report = optimize_motion(scenario, limits, _families(families), scheduler)
    best = report.best
    written = None
    if out is not None:
        chosen = move_scenario(scenario, best.move, limits.cable_range)
        title = f"{scenario.title or 'scenario'}: fastest {best.family} move (optimize-motion)"
        text = chosen.replace({"title": title}).to_toml()
        written = str(atomic_write(out, lambda tmp: tmp.write_text(text)))
    plot = None
    if plot_dir is not None:
        from ..viz.analysis import plot_pareto_front
        from .analysis import _save_figure

        fig = plot_pareto_front(report)
        plot = str(_save_figure(fig, plot_dir / "pareto_front.png"))
    data = {
        "families": [r.to_dict() for r in report.families],
        "best": {**best.to_dict(), "scenario": written},
        "pareto_front": [p.to_dict() for p in report.front],
        "cable_range_m": list(limits.cable_range),
        "limits": {
            "max_residual_rad": limits.max_residual,
            "max_speed_m_s": limits.max_speed,
            "max_accel_m_s2": limits.max_accel,
            "max_jerk_m_s3": limits.max_jerk,
            "max_deflection_ratio": limits.max_deflection_ratio,
        },
        "plot": plot,
    }
    if json_:
        typer.echo(json.dumps(data))
        return
    lo, hi = limits.cable_range
    typer.echo(
        f"{scenario_path}: {scenario.title or 'scenario'}: the fastest move over "
        f"{scenario.motion.distance:g} m with residual swing <= {max_residual:g} rad for cable "
        f"lengths {lo:g}..{hi:g} m"
    )
    typer.echo(
        f"  limits: speed {limits.max_speed:.4g} m/s, acceleration {limits.max_accel:.4g} m/s2, "
        f"jerk {_fmt(limits.max_jerk)} m/s3, deflection ratio {_fmt(limits.max_deflection_ratio)}"
    )
    typer.echo(
        f"  {'family':<10} {'move time (s)':>13} {'worst residual (rad)':>21} "
        f"{'peak accel (m/s2)':>18} {'peak jerk (m/s3)':>17} {'max deflection/L':>17}"
    )
    for r in report.families:
        if not r.feasible:
            typer.echo(f"  {r.family:<10} infeasible: {r.reason}")
            continue
        jerk = "unbounded" if r.peak_jerk_m_s3 is None else f"{r.peak_jerk_m_s3:.4g}"
        typer.echo(
            f"  {r.family:<10} {r.move_time_s:>13.5g} {r.worst_residual_rad:>21.4g} "
            f"{r.peak_accel_m_s2:>18.4g} {jerk:>17} {r.max_deflection_ratio:>17.4g}"
        )
    typer.echo(
        "  (simulated at both ends of the range, at its worst interior length and at the "
        "scenario's own; residual: free-swing amplitude from the energy at the stop)"
    )
    typer.echo(f"  best: {best.family}, {best.move_time_s:.5g} s")
    front = [p for p in report.front if p.on_front]
    if front:
        typer.echo("  Pareto front, move time against robust cable-length range:")
        for p in sorted(front, key=lambda p: p.move_time_s):
            lo, hi = p.robust_range_m
            simulated = _fmt(p.simulated_residual_rad)
            typer.echo(
                f"    {p.family:<10} {p.move_time_s:>8.5g} s  residual <= limit over "
                f"{p.robustness_m:.3g} m of cable length ({lo:.4g}..{hi:.4g} m; simulated at "
                f"the ends: {simulated} rad)"
            )
    if written:
        typer.echo(f"  best move written to {written} (cranedyn run reproduces it)")
    if plot:
        typer.echo(f"  figure written to {plot}")
