"""Figures of the engineering analyses.

Each function builds a :class:`matplotlib.figure.Figure` directly (no pyplot, so no global
state and no display; ``fig.savefig`` renders with Agg) and returns it.
"""

from __future__ import annotations

import numpy as np


def _figure(width: float = 7.0, height: float = 4.2, ncols: int = 1, nrows: int = 1, **kw):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), layout="constrained")
    axes = fig.subplots(nrows, ncols, **kw)
    return fig, axes


def plot_frequencies(scenario, modes: int = 3, samples: int = 61):
    """Loaded girder frequencies (Hz) against the trolley position, with the unloaded ones,
    the pendulum frequency and twice it (the resonance criterion)."""
    from ..analysis.frequencies import frequencies_along_span, frequency_table

    table = frequency_table(scenario)
    span = scenario.girder.length
    x = np.linspace(0.0, span, samples)
    freq = frequencies_along_span(scenario, x) / (2 * np.pi)
    fig, ax = _figure()
    for i in range(min(modes, freq.shape[1])):
        (line,) = ax.plot(x, freq[:, i], label=f"loaded mode {i + 1}")
        if i < len(table.unloaded):
            ax.axhline(
                table.unloaded[i] / (2 * np.pi), color=line.get_color(), ls=":", lw=1,
                label=f"unloaded mode {i + 1}",
            )  # fmt: skip
    fp = table.pendulum / (2 * np.pi)
    ax.axhline(2 * fp, color="k", ls="--", lw=1, label=f"2 × pendulum frequency ({2 * fp:.3g} Hz)")
    ax.set_yscale("log")
    ax.set_xlabel("trolley position x (m)")
    ax.set_ylabel("natural frequency (Hz)")
    ax.set_title("Girder natural frequencies with the trolley + payload at x", fontsize=10)
    ax.legend(fontsize=8, ncols=3, loc="upper center", bbox_to_anchor=(0.5, -0.15))
    ax.grid(True, which="both", alpha=0.3)
    return fig


def plot_residual_swing_map(scenario, swing_map: dict | None = None):
    """Residual swing (mrad) against the acceleration time (in swing periods) per profile,
    with the theoretical zeros marked."""
    from ..analysis.motion_design import SYMMETRIC, residual_swing_map

    data = residual_swing_map(scenario) if swing_map is None else swing_map
    period = data["period"]
    fig, ax = _figure()
    for profile in SYMMETRIC:
        (line,) = ax.plot(
            data["accel_time"] / period, 1e3 * data[profile]["residual"], label=profile
        )
        zeros = data[profile]["zeros"] / period
        ax.plot(zeros, np.zeros_like(zeros), "o", color=line.get_color(), mfc="none")
    current = scenario.motion.accel_time / period
    ax.axvline(
        current, color="0.5", ls=":", label=f"scenario t_a = {scenario.motion.accel_time:g} s"
    )
    ax.set_xlabel(f"acceleration time t_a / swing period T  (T = {period:.3g} s)")
    ax.set_ylabel("residual swing amplitude (mrad)")
    ax.set_title("Residual swing after the move (small angles; circles: theoretical zeros)",
                 fontsize=10)  # fmt: skip
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    ax.set_ylim(bottom=0)
    return fig


def plot_shaper_sensitivity(scenario, curve: dict | None = None, simulated: dict | None = None):
    """Residual swing fraction |H| of ZV and ZVD shapers against the real / design cable
    length, with optional simulated points ``{shaper: (ratios, fractions)}``."""
    from ..analysis.motion_design import sensitivity_curve

    data = sensitivity_curve(scenario) if curve is None else curve
    ratio = data["length_ratio"]
    fig, ax = _figure()
    for shaper in ("zv", "zvd"):
        (line,) = ax.plot(ratio, 100 * data[shaper]["fraction"], label=f"{shaper} (theory)")
        if simulated and shaper in simulated:
            r, f = simulated[shaper]
            ax.plot(r, 100 * np.asarray(f), "o", color=line.get_color(), mfc="none",
                    label=f"{shaper} (simulation)")  # fmt: skip
    ax.axvspan(0.9, 1.1, color="0.9", zorder=0, label="±10 % cable length")
    ax.set_xlabel("real cable length / design cable length")
    ax.set_ylabel("residual swing / unshaped residual swing (%)")
    ax.set_title("Robustness of the input shapers to cable-length error", fontsize=10)
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(True, alpha=0.3)
    return fig


def plot_shaped_moves(results: dict):
    """Trolley acceleration and swing angle against time for ``{label: Result}``."""
    fig, (top, bottom) = _figure(7.0, 5.5, nrows=2, sharex=True)
    for label, result in results.items():
        top.plot(result.time, result.trolley_acceleration, label=label)
        bottom.plot(result.time, 1e3 * result.swing_angle, label=label)
    top.set_ylabel("trolley acceleration (m/s²)")
    bottom.set_ylabel("swing angle (mrad)")
    bottom.set_xlabel("time (s)")
    top.set_title("Unshaped and shaped moves: acceleration and payload swing", fontsize=10)
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    return fig


def plot_pareto_front(report):
    """Move time against robustness (the width of the cable-length range with residual swing
    within the limit) for every family and design range of an ``optimize-motion`` report, the
    Pareto front joined, and the simulated best move of each family."""
    fig, ax = _figure()
    colours = {}
    for family in dict.fromkeys(p.family for p in report.front):
        pts = [p for p in report.front if p.family == family]
        (line,) = ax.plot([p.robustness_m for p in pts], [p.move_time_s for p in pts], "o",
                          mfc="none", label=f"{family} (closed form)")  # fmt: skip
        colours[family] = line.get_color()
    front = sorted((p for p in report.front if p.on_front), key=lambda p: p.robustness_m)
    if front:
        ax.plot([p.robustness_m for p in front], [p.move_time_s for p in front], "k-", lw=1,
                drawstyle="steps-pre", label="Pareto front")  # fmt: skip
    lo, hi = report.limits.cable_range
    for r in report.families:
        if r.feasible:
            ax.plot(r.robustness_m, r.move_time_s, "*", ms=11, color=colours.get(r.family, "k"),
                    mec="k", mew=0.5)  # fmt: skip
    ax.plot([], [], "*", color="0.6", mec="k", mew=0.5, ms=11,
            label=f"optimised for {lo:g}..{hi:g} m (simulated)")  # fmt: skip
    # Moves far slower than the front would squash it: clip the axis, mark them at its top.
    shown = [p.move_time_s for p in front] + [r.move_time_s for r in report.families if r.feasible]
    if shown:
        bottom, top = min(shown), max(shown)
        top += 0.25 * (top - bottom) + 0.5
        above = [p for p in report.front if p.move_time_s > top]
        for p in above:
            ax.plot(p.robustness_m, top, "^", color=colours[p.family], clip_on=False)
        if above:
            ax.plot([], [], "^", color="0.5", label="slower (off the scale)")
        ax.set_ylim(bottom - 0.5, top)
    ax.set_xlabel("robust range: width of cable lengths with residual ≤ limit (m)")
    ax.set_ylabel("move time (s)")
    limit = 1e3 * report.limits.max_residual
    ax.set_title(f"Fastest moves against robustness (residual swing ≤ {limit:.3g} mrad)",
                 fontsize=10)  # fmt: skip
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(True, alpha=0.3)
    return fig


def plot_two_axis_options(scenario, options):
    """Residual swing in each plane of every two-axis option (:class:`TwoAxisOption` list):
    bars of the simulated amplitudes (θx, θy; the closed form where not simulated) on a
    logarithmic scale, with the closed form as a tick on each bar."""
    fig, ax = _figure(width=8.0, height=4.4)
    labels = [f"{o.profile}\n{o.shaper}" for o in options]
    x = np.arange(len(options))
    width = 0.38
    floor = 1e-9  # rad: a shaped move's residual is round-off in theory; draw it at the floor
    for k, (plane, sim, theory) in enumerate(
        (
            ("θx (along the girder)", "residual_swing_amplitude_rad", "residual_swing_theory_rad"),
            ("θy (across it)", "residual_swing_amplitude_y_rad", "residual_swing_theory_y_rad"),
        )
    ):
        found = [getattr(o, sim) for o in options]
        closed = np.maximum([getattr(o, theory) for o in options], floor)
        shown = [c if f is None else max(f, floor) for f, c in zip(found, closed, strict=True)]
        where = x + (k - 0.5) * width
        ax.bar(where, shown, width, color=f"C{k}", label=f"{plane}, simulated")
        tick = "closed form (below 1e-9 rad: drawn at 1e-9)" if k else None
        ax.plot(where, closed, "_", color="k", ms=14, mew=1.5, label=tick)
    ax.set_yscale("log")
    ax.set_ylim(floor / 2, None)
    ax.set_xticks(x, labels, fontsize=8)
    ax.set_ylabel("residual swing amplitude (rad)")
    ax.set_title(
        f"{scenario.title or 'two-axis move'}\n"
        "residual swing in each plane, both drives shaped alike",
        fontsize=9,
    )
    fig.legend(fontsize=8, loc="outside lower center", ncols=3)  # the bars fill the axes
    ax.grid(True, axis="y", alpha=0.3)
    return fig


def plot_two_axis_sensitivity(scenario, curve: dict | None = None):
    """Residual swing (mrad) in each plane against the real cable length, each axis's shapers
    designed for the scenario's length (:func:`~cranedyn.analysis.two_axis_sensitivity`): the
    cable-length sensitivity of the trolley's (θx) and the bridge's (θy) shaper."""
    from ..analysis.two_axis_design import two_axis_sensitivity

    data = two_axis_sensitivity(scenario) if curve is None else curve
    length = data["cable_length_m"]
    design = scenario.payload.cable_length
    fig, axes = _figure(width=10.0, height=4.2, ncols=2, sharey=True)
    planes = (("x", "θx, along the girder (the trolley's shaper)"),
              ("y", "θy, across the girder (the bridge's shaper)"))  # fmt: skip
    styles = {"none": {"color": "0.45", "ls": "--"}}
    for ax, (plane, title) in zip(axes, planes, strict=True):
        for shaper, values in data[plane].items():
            ax.plot(length, 1e3 * values["residual_rad"], label=shaper, **styles.get(shaper, {}))
        ax.axvspan(0.9 * design, 1.1 * design, color="0.92", zorder=0, label="±10 % cable length")
        ax.axvline(design, color="k", lw=0.8, ls=":", label=f"design l = {design:g} m")
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("real cable length l' (m)")
        ax.grid(True, alpha=0.3)
        ax.set_ylim(bottom=0)
    axes[0].set_ylabel("residual swing amplitude (mrad)")
    axes[0].legend(fontsize=8, loc="upper left")
    fig.suptitle(
        f"{scenario.title or 'two-axis move'}\nresidual swing when the cable is not the design "
        "length (small angles)",
        fontsize=9,
    )
    return fig
