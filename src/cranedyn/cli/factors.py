"""The work behind ``cranedyn factors``: simulate, compare with EN 13001-2 and CMAA 70, report.

:mod:`cranedyn.cli.app` only declares the options and calls :func:`factors_command`.
"""

from __future__ import annotations

import json
from pathlib import Path

import typer


def _number(value) -> str:
    return "-" if value is None else f"{value:.4g}"


def factors_command(
    scenario_path: Path,
    hoisting_class: str | None,
    drive_class: str | None,
    json_: bool,
    plot_dir: Path | None,
    quiet: bool = False,
) -> None:
    """Simulate a scenario and print (or write as JSON) its dynamic factors beside the
    standards' values; with ``plot_dir`` also the figures."""
    from ..analysis import factors as std
    from ..analysis.factor_report import factor_report, phi2_speed_curve
    from ..scenario import load_scenario
    from ..solve.simulate import simulate
    from .analysis import _save_figure
    from .progress import ProgressBar
    from .study import output_folder

    if hoisting_class is not None:
        hoisting_class = std.checked_class(hoisting_class, std.HOISTING_CLASSES, "--hoisting-class")
    drive_class = std.checked_class(drive_class or "HD1", std.DRIVE_CLASSES, "--drive-class")
    if plot_dir is not None:
        output_folder(plot_dir, "--plot")
    scenario = load_scenario(scenario_path)
    with ProgressBar("simulating", enabled=False if quiet else None) as bar:
        result = simulate(scenario, progress=bar.steps)
    report = factor_report(result, hoisting_class, drive_class)
    curve = None
    if scenario.payload.initial == "grounded" and scenario.hoist.profile != "table":
        with ProgressBar("phi2 sweep", enabled=False if quiet else None) as bar:
            curve = phi2_speed_curve(scenario, progress=bar.steps)
        report["phi2_speed_curve"] = curve
    if plot_dir is not None:
        from ..viz.factors import plot_drive_force, plot_lift_off, plot_phi2_curve

        files = [_save_figure(plot_lift_off(result), plot_dir / "lift_off.png")]
        if curve is not None and curve["speed_m_s"]:
            files.append(
                _save_figure(plot_phi2_curve(curve, drive_class), plot_dir / "phi2_speed.png")
            )
        if report.get("phi5") is not None:
            files.append(_save_figure(plot_drive_force(result), plot_dir / "drive_force.png"))
        report["plots"] = [str(f) for f in files]
    if json_:
        typer.echo(json.dumps(report))
        return
    _print_report(scenario_path, scenario, report)


def _print_report(path, scenario, report) -> None:
    echo = typer.echo
    echo(f"{path}: {scenario.title or 'scenario'} (model {scenario.simulation.model})")
    phi2 = report.get("phi2")
    if phi2 is not None:
        echo("  phi2, hoisting a grounded load (EN 13001-2: phi2 = phi2,min + beta2 v_h)")
        if phi2["lift_off_time_s"] is None:
            echo("    the load did not lift off within the run: lengthen simulation.duration")
        else:
            echo(
                f"    lift-off at t = {phi2['lift_off_time_s']:.6g} s, hook speed "
                f"{phi2['hoisting_speed_at_lift_off_m_s']:.4g} m/s"
            )
            echo(
                f"    simulated: first peak after lift-off {_number(phi2['first_peak'])}, max "
                f"over the run {_number(phi2['simulated'])} (the girder and rope beat; the "
                "standard's phi2 is the lift-off peak)"
            )
            echo(
                f"    closed form 1 + v_h omega / g (rope and girder in series, rigid "
                f"support): {_number(phi2['classical_rigid_support'])}"
            )
        echo(
            f"    EN 13001-2 with drive class {report['drive_class']}: v_h = "
            f"{phi2['hoisting_speed_used_m_s']:.4g} m/s (v_h,max = "
            f"{phi2['hoisting_speed_max_m_s']:.4g} m/s)"
        )
        for row in phi2["standard"]:
            echo(
                f"      {row['hoisting_class']}: beta2 = {row['beta2_s_per_m']:.2f}, phi2,min = "
                f"{row['phi2_min']:.2f} -> phi2 = {row['phi2']:.4g}"
            )
        if phi2["class_of_first_peak"] is not None:
            echo(
                f"    the simulated first peak corresponds to {phi2['class_of_first_peak']}; the "
                f"max over the run to {phi2['class_of_simulated']}"
            )
        echo(f"    CMAA 70 hoist load factor: 1 + HLF = {phi2['cmaa_hoist_load_factor']:.4g}")
        curve = report.get("phi2_speed_curve")
        if curve and curve["speed_m_s"]:
            echo("    phi2 against the hoisting speed (built-in sweep):")
            for v, first, top in zip(
                curve["speed_m_s"], curve["phi2_first_peak"], curve["phi2_simulated"], strict=True
            ):
                echo(f"      v_h = {v:.4g} m/s: first peak {_number(first)}, max {_number(top)}")
    echo(
        "  girder dynamic amplification (max / static midspan deflection): "
        + _number(report["girder_daf"])
    )
    phi3 = report.get("phi3")
    if phi3 is not None:
        std = ", ".join(f"{k} {v:.4g}" for k, v in phi3["standard"].items())
        echo(
            f"  phi3, release of {100 * phi3['released_fraction']:.3g} % of the load at t = "
            f"{phi3['release_time_s']:.6g} s: simulated {_number(phi3['simulated'])}; EN 13001-2 "
            f"{std}; instant-release closed form {phi3['closed_form_instant_release']:.4g}"
        )
    phi5 = report.get("phi5")
    if phi5 is not None:
        where = phi5["typical_range"]
        inside = (
            "outside the typical ranges"
            if where is None
            else (f"in the typical range {where['low']:g}-{where['high']:g} ({where['when']})")
        )
        echo(
            f"  phi5, trolley drive: simulated {phi5['simulated']:.4g} (max drive force "
            f"{phi5['max_drive_force_N'] / 1e3:.4g} kN), {inside}; step acceleration on a rigid "
            f"support {phi5['closed_form_step_acceleration']:.4g}, worst whole move "
            f"{phi5['closed_form_step_move_worst']:.4g}"
        )
    for f in report.get("plots", []):
        echo(f"  figure written to {f}")
