"""The work behind ``cranedyn modes`` and ``cranedyn design-motion``: text, JSON and figures.

:mod:`cranedyn.cli` only declares the options and calls these functions.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import typer

from ..errors import CranedynError


def _save_figure(fig, path: Path) -> Path:
    from ..result import atomic_write

    suffix = path.suffix.lstrip(".").lower() or "png"
    if suffix not in ("png", "pdf", "svg"):
        raise CranedynError(
            f"--plot: '{path}' has the suffix '.{suffix}'; allowed: .png, .pdf, .svg"
        )
    return atomic_write(path, lambda tmp: fig.savefig(tmp, format=suffix, dpi=130))


def modes_command(scenario_path: Path, position: float | None, plot: Path | None, json_: bool):
    """Print the frequency table of a scenario's crane (trolley at ``position``, default
    midspan), the pendulum frequency and the resonance cable lengths."""
    from ..analysis.frequencies import frequency_table, resonance_band, swing_length
    from ..scenario import load_scenario

    scenario = load_scenario(scenario_path)
    span = scenario.girder.length
    if position is not None and not 0 <= position <= span:
        raise CranedynError(
            f"--position = {position!r} is not allowed: must lie on the span [0, {span}] (unit: m)"
        )
    table = frequency_table(scenario, position)
    band = resonance_band(scenario)
    length = swing_length(scenario)
    data = {
        "position_m": table.position,
        "modes": table.rows(),
        "pendulum_rad_s": table.pendulum,
        "pendulum_Hz": table.pendulum / (2 * math.pi),
        "swing_length_m": length,
        "resonance_cable_length_unloaded_m": table.resonance_length_unloaded,
        "resonance_cable_length_loaded_m": table.resonance_length_loaded,
        "resonance_band_m": [band.low, band.high],
        "distance_from_resonance_band": band.distance(length),
    }
    if plot is not None:
        from ..viz.analysis import plot_frequencies

        data["plot"] = str(_save_figure(plot_frequencies(scenario), plot))
    if json_:
        typer.echo(json.dumps(data))
        return
    typer.echo(
        f"{scenario_path}: {scenario.title or 'scenario'} (model {scenario.simulation.model}, "
        f"trolley + payload at x = {table.position:.4g} m)"
    )
    typer.echo(f"  {'mode':>4}  {'unloaded rad/s':>14} {'Hz':>9}  {'loaded rad/s':>14} {'Hz':>9}")
    for row in data["modes"]:
        typer.echo(
            f"  {row['mode']:>4}  {row['unloaded_rad_s']:>14.6g} {row['unloaded_Hz']:>9.4g}  "
            f"{row['loaded_rad_s']:>14.6g} {row['loaded_Hz']:>9.4g}"
        )
    typer.echo(
        f"  pendulum frequency sqrt(g/l): {table.pendulum:.6g} rad/s = "
        f"{data['pendulum_Hz']:.4g} Hz (l = {length:.4g} m)"
    )
    typer.echo(
        "  resonance cable length 4 g / w1^2 (pendulum frequency = half the fundamental): "
        f"{table.resonance_length_loaded:.4g} m loaded here, "
        f"{table.resonance_length_unloaded:.4g} m unloaded"
    )
    gap = band.distance(length)
    if gap == 0:
        where = "lies inside it"
    elif gap > 1:
        where = f"is {gap + 1:.3g} times {'longer' if length > band.high else 'shorter'} than it"
    else:
        where = f"is {100 * gap:.3g} % away from it"
    typer.echo(
        f"  resonance band along the move: {band.low:.4g}..{band.high:.4g} m; the cable {where}"
    )
    if plot is not None:
        typer.echo(f"  figure written to {data['plot']}")


def design_motion_command(
    scenario_path: Path, simulate: bool, plot_dir: Path | None, json_: bool
) -> None:
    """Print the profile × shaper comparison, the residual-swing minima, and write figures."""
    from ..analysis.motion_design import (
        design_options,
        is_symmetric,
        residual_swing_map,
        sensitivity_curve,
    )
    from ..scenario import load_scenario

    scenario = load_scenario(scenario_path)
    if scenario.motion.profile == "uniform" and scenario.motion.moves is None:
        raise CranedynError(
            "motion.profile = 'uniform' is not allowed for design-motion: the trolley never "
            "stops, so there is no residual swing; allowed: constant, ramp, sine, table"
        )
    from ..analysis.two_axis_design import is_two_axis

    if is_two_axis(scenario):
        return _two_axis_design(scenario_path, scenario, simulate, plot_dir, json_)
    options = design_options(scenario, simulate=simulate)
    symmetric = is_symmetric(scenario)
    swing_map = residual_swing_map(scenario) if symmetric else None
    curve = sensitivity_curve(scenario)
    data = {
        "options": [o.to_dict() for o in options],
        "sensitivity_at_10_percent": {
            shaper: {
                f"{r:g}": float(np.interp(r, curve["length_ratio"], curve[shaper]["fraction"]))
                for r in (0.9, 1.1)
            }
            for shaper in ("zv", "zvd")
        },
    }
    if swing_map is not None:
        data["period_s"] = swing_map["period"]
        data["minima_s"] = {
            p: {"map": swing_map[p]["minima"].tolist(), "theory": swing_map[p]["zeros"].tolist()}
            for p in ("constant", "ramp", "sine")
        }
    if plot_dir is not None:
        from ..viz.analysis import plot_residual_swing_map, plot_shaper_sensitivity

        files = []
        if swing_map is not None:
            fig = plot_residual_swing_map(scenario, swing_map)
            files.append(_save_figure(fig, plot_dir / "residual_swing_map.png"))
        fig = plot_shaper_sensitivity(scenario, curve)
        files.append(_save_figure(fig, plot_dir / "shaper_sensitivity.png"))
        data["plots"] = [str(f) for f in files]
    if json_:
        typer.echo(json.dumps(data))
        return
    typer.echo(f"{scenario_path}: {scenario.title or 'scenario'}")
    header = (
        f"  {'profile':<9} {'shaper':<6} {'residual swing (rad)':>21} {'simulated (rad)':>16} "
        f"{'peak accel (m/s2)':>18} {'move time (s)':>14}"
    )
    typer.echo(header)
    for o in options:
        sim = (
            "-"
            if o.residual_swing_simulated_rad is None
            else f"{o.residual_swing_simulated_rad:.4g}"
        )
        typer.echo(
            f"  {o.profile:<9} {o.shaper:<6} {o.residual_swing_theory_rad:>21.4g} {sim:>16} "
            f"{o.peak_acceleration_m_s2:>18.4g} {o.move_time_s:>14.5g}"
        )
    model = scenario.simulation.model
    model = model if model in ("pendulum", "elastic_pendulum") else "pendulum"
    typer.echo("  (residual swing: small-angle theory on a rigid girder; simulated: amplitude")
    typer.echo(f"   of the free swing after the stop in the coupled '{model}' model)")
    if swing_map is not None:
        typer.echo(
            f"  zero residual swing at acceleration times (s), swing period "
            f"{data['period_s']:.4g} s:"
        )
        for p, v in data["minima_s"].items():
            found = ", ".join(f"{t:.4g}" for t in v["map"]) or "none in range"
            theory = ", ".join(f"{t:.4g}" for t in v["theory"]) or "none in range"
            typer.echo(f"    {p:<9} map minima {found}; theory {theory}")
    s = data["sensitivity_at_10_percent"]
    typer.echo(
        "  residual left at -10 % / +10 % cable length: "
        + "; ".join(f"{k} {100 * v['0.9']:.3g} % / {100 * v['1.1']:.3g} %" for k, v in s.items())
    )
    for f in data.get("plots", []):
        typer.echo(f"  figure written to {f}")


def _two_axis_design(
    scenario_path: Path, scenario, simulate: bool, plot_dir: Path | None, json_: bool
) -> None:
    """``design-motion`` for a scenario that moves on both axes: each profile × shaper on the
    trolley and the bridge together, with the residual swing in both planes."""
    from ..analysis.two_axis_design import (
        swing_frequencies,
        two_axis_options,
        two_axis_sensitivity,
    )

    options = two_axis_options(scenario, simulate=simulate)
    along_x, along_y = swing_frequencies(scenario)
    curve = two_axis_sensitivity(scenario)
    data = {
        "two_axis": True,
        "swing_frequency_rad_s": along_x,
        "swing_frequency_y_rad_s": along_y,
        "options": [o.to_dict() for o in options],
        "cable_sensitivity": _listed(curve),
        "sensitivity_at_10_percent": {
            plane: {
                shaper: {
                    f"{r:g}": float(
                        np.interp(r, curve["length_ratio"], curve[plane][shaper]["fraction"])
                    )
                    for r in (0.9, 1.1)
                }
                for shaper in ("zv", "zvd")
            }
            for plane in ("x", "y")
        },
    }
    if plot_dir is not None:
        from ..viz.analysis import plot_two_axis_options, plot_two_axis_sensitivity

        path = _save_figure(plot_two_axis_options(scenario, options), plot_dir / "two_axis.png")
        sensitivity = _save_figure(
            plot_two_axis_sensitivity(scenario, curve), plot_dir / "two_axis_sensitivity.png"
        )
        data["plots"] = [str(path), str(sensitivity)]
    if json_:
        typer.echo(json.dumps(data))
        return
    typer.echo(f"{scenario_path}: {scenario.title or 'scenario'} (trolley and bridge)")
    typer.echo(
        f"  swing frequency along x {along_x:.6g} rad/s, along y {along_y:.6g} rad/s"
        + (" (laterally rigid girder)" if along_x == along_y else " (lateral girder modes)")
    )
    typer.echo(
        f"  {'profile':<9} {'shaper':<6} {'theory x (rad)':>14} {'theory y (rad)':>14} "
        f"{'simulated x':>12} {'simulated y':>12} {'peak ax':>8} {'peak ay':>8} "
        f"{'move time (s)':>13}"
    )

    def shown(value):
        return "-" if value is None else f"{value:.4g}"

    for o in options:
        typer.echo(
            f"  {o.profile:<9} {o.shaper:<6} {o.residual_swing_theory_rad:>14.4g} "
            f"{o.residual_swing_theory_y_rad:>14.4g} {shown(o.residual_swing_amplitude_rad):>12} "
            f"{shown(o.residual_swing_amplitude_y_rad):>12} {o.peak_acceleration_m_s2:>8.4g} "
            f"{o.peak_acceleration_y_m_s2:>8.4g} {o.move_time_s:>13.5g}"
        )
    typer.echo("  (theory: small angles on a rigid girder, each axis at its own swing frequency;")
    typer.echo("   simulated: residual_swing_amplitude_rad (x) and residual_swing_amplitude_y_rad")
    typer.echo("   (y) of the spherical model, taken when both axes have stopped; accel in m/s2)")
    _print_cable_sensitivity(scenario, tuple(curve["x"]))
    for f in data.get("plots", []):
        typer.echo(f"  figure written to {f}")


def _listed(value):
    """``value`` with its arrays as lists (for JSON), recursively through dicts."""
    if isinstance(value, dict):
        return {key: _listed(v) for key, v in value.items()}
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value


#: real / design cable lengths the two-axis report prints (the JSON and the figure hold 101)
_REPORTED_RATIOS = (0.8, 0.9, 1.0, 1.1, 1.2)


def _print_cable_sensitivity(scenario, shapers: tuple[str, ...]) -> None:
    """The residual swing in each plane at a few real cable lengths, shapers designed for the
    scenario's (linear theory, :func:`two_axis_sensitivity` at those lengths)."""
    from ..analysis.two_axis_design import two_axis_sensitivity

    table = two_axis_sensitivity(scenario, np.array(_REPORTED_RATIOS), shapers)
    typer.echo(
        f"  cable-length sensitivity ({scenario.motion.profile} trolley, "
        f"{scenario.bridge.profile} bridge): residual swing (rad) when the cable is l' and "
        f"both shapers are designed for l = {scenario.payload.cable_length:g} m"
    )
    heads = [f"{plane} {s}" for plane in ("x", "y") for s in shapers]
    typer.echo(f"  {'l (m)':>7} {'l/l0':>5} " + " ".join(f"{h:>9}" for h in heads))
    for k, ratio in enumerate(_REPORTED_RATIOS):
        row = " ".join(
            f"{table[plane][s]['residual_rad'][k]:>9.3g}" for plane in ("x", "y") for s in shapers
        )
        typer.echo(f"  {table['cable_length_m'][k]:>7.4g} {ratio:>5.2f} {row}")
