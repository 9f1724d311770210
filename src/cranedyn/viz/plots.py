"""Figures of runs and of the paper's studies.

Every function builds a :class:`matplotlib.figure.Figure` directly (no pyplot, so no global
state, no GUI backend and nothing is ever shown) and returns it; save it with
``fig.savefig(path)`` or :func:`save_figure`. Matplotlib is imported inside the functions so
``import cranedyn`` stays light. Deflections are drawn in mm (downward positive, as in the
model), angles in rad.
"""

from __future__ import annotations

import textwrap
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from ..result import Result, atomic_write

MM = 1e3  # m -> mm
#: the paper's labels of the motion phases in its Fig. 6
PHASE_MARKS = (("A", "acceleration begins"), ("B", "cruise begins"), ("C", "deceleration begins"))


def _figure(rows: int = 1, cols: int = 1, size=(8.0, 4.5), **kwargs):
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False, **kwargs)
    return fig, axes


def _figure_only(size=(8.0, 4.5)):
    """A figure without axes (for layouts of its own), constrained layout."""
    from matplotlib.figure import Figure

    return Figure(figsize=size, layout="constrained")


def save_figure(fig, path: str | Path, dpi: int = 120) -> Path:
    """Save a figure atomically; the format follows the extension of ``path``."""
    path = Path(path)
    fmt = path.suffix.lstrip(".") or "png"
    return atomic_write(path, lambda tmp: fig.savefig(tmp, format=fmt, dpi=dpi))


def _title(result: Result) -> str:
    s = result.scenario
    return s.title or f"{s.simulation.model} model, L = {s.girder.length:g} m"


def phase_times(scenario) -> dict[str, float]:
    """Times (s) at which the motion phases begin: A (accelerate), B (cruise), C (decelerate).

    Empty for motions without phases (``uniform``, ``table``).
    """
    m = scenario.motion
    if m.moves is not None or m.profile not in ("constant", "ramp", "sine", "scurve"):
        return {}
    from ..motion import trolley_motion

    motion = trolley_motion(scenario)
    motion = getattr(motion, "base", motion)  # a shaped move: the phases of its profile
    if m.profile == "scurve":
        t1 = motion.segments.accel_phase
        return {"A": 0.0, "B": t1, "C": t1 + motion.segments.cruise_time}
    return {"A": 0.0, "B": motion.accel_time, "C": motion.accel_time + motion.cruise_time}


def time_histories(result: Result):
    """Eight panels of one run against time.

    Midspan and under-trolley deflection (mm), swing angle (rad), trolley position (m), speed
    (m/s) and acceleration (m/s²), the change of wheel load and rope tension from their static
    values (kN), and the midspan moment (MN m) with the static correction (the summary's
    design moment) beside the modal sum alone.
    """
    t = result.time
    h = result.histories
    fig, axes = _figure(4, 2, size=(10.0, 9.0), sharex=True)
    ax = axes.ravel()
    ax[0].plot(t, h["midspan_deflection"] * MM, label="midspan")
    ax[0].plot(t, h["trolley_deflection"] * MM, "--", label="under the trolley")
    ax[0].set_ylabel("deflection (mm, downward +)")
    ax[0].set_title("girder deflection")
    ax[0].legend(loc="best", fontsize="small")
    spatial = "swing_angle_y" in h
    ax[1].plot(t, h["swing_angle"], color="C2", label="θx, along the girder" if spatial else "θ")
    if spatial:
        ax[1].plot(t, h["swing_angle_y"], color="C9", label="θy, across the girder")
    ax[1].set_ylabel("swing angle θ (rad)")
    ax[1].set_title("payload swing")
    ax[1].legend(loc="best", fontsize="small")
    if not swings(result):
        model = result.scenario.simulation.model
        ax[1].text(
            0.5,
            0.5,
            f"no swing in the '{model}' model\n(payload fixed to the trolley)",
            transform=ax[1].transAxes,
            ha="center",
            va="center",
            color="0.4",
        )
    panels = [
        (ax[2], h["trolley_position"], "position x_c (m)", "trolley position", 1.0),
        (ax[3], h["trolley_velocity"], "speed v (m/s)", "trolley speed", 1.0),
        (ax[4], h["trolley_acceleration"], "acceleration a (m/s²)", "trolley acceleration", 1.0),
    ]
    for i, (a, y, ylabel, title, scale) in enumerate(panels):
        a.plot(t, y * scale, color=f"C{i + 3}", label=title)
        a.set_ylabel(ylabel)
        a.set_title(title)
    # The loads barely move about their static values: drawn as the change from static, with
    # the static value in the title, so the dynamics are visible.
    s = result.scenario
    g = s.simulation.gravity
    on = h["wheel_load"] != 0  # zero while the trolley is off the span
    for a, y, static, symbol, title, colour in (
        (ax[5], h["wheel_load"], (s.trolley.mass + s.payload.mass) * g, "P", "wheel load", 6),
        (ax[6], h["rope_tension"], s.payload.mass * g, "T", "rope tension", 7),
    ):
        change = np.where(on, y - static, np.nan) if symbol == "P" else y - static
        a.plot(t, change * 1e-3, color=f"C{colour}")
        a.axhline(0, color="0.6", lw=0.6)
        a.set_ylabel(f"{symbol} − static (kN)")
        a.set_title(f"{title}: change from static {static * 1e-3:.5g} kN")
    moment = result.midspan_moment_corrected()
    ax[7].plot(t, moment * 1e-6, color="C8", label="with the static correction (design)")
    ax[7].plot(
        t,
        h["midspan_moment"] * 1e-6,
        "--",
        color="0.4",
        lw=1.0,
        label=f"modal sum of {s.simulation.modes} modes",
    )
    ax[7].set_ylabel("moment M (MN m)")
    ax[7].set_title("midspan bending moment")
    ax[7].legend(loc="lower center", fontsize="x-small")
    for a in ax:
        a.grid(True, alpha=0.3)
        # nearly constant loads would otherwise be drawn as "+2.94e3" offsets
        a.ticklabel_format(axis="y", useOffset=False)
    for a in axes[-1]:
        a.set_xlabel("time t (s)")
    fig.suptitle(_title(result))
    return fig


def phase_plane(result: Result, ax=None, title: str | None = None, legend: bool = True):
    """The swing phase plane (θ, θ̇), with the points A/B/C where the motion phases begin.

    Draws on ``ax`` if given (and returns its figure), else on a new figure.
    """
    standalone = ax is None
    if standalone:
        fig, axes = _figure(size=(6.5, 6.0))
        ax = axes[0, 0]
    else:
        fig = ax.figure
    theta, rate = result.histories["swing_angle"], result.histories["swing_rate"]
    ax.plot(theta, rate, lw=1.0, label="trajectory")
    for i, (name, when) in enumerate(phase_times(result.scenario).items()):
        k = int(np.argmin(np.abs(result.time - when)))
        ax.plot(theta[k], rate[k], "o", color=f"C{i + 1}", label=f"{name}: {PHASE_MARKS[i][1]}")
        # the three points may coincide (a move that cancels its own swing): spread the labels
        offset = ((-14, 6), (6, 6), (6, -14))[i]
        ax.annotate(
            name, (theta[k], rate[k]), textcoords="offset points", xytext=offset, fontweight="bold"
        )
    ax.plot(theta[-1], rate[-1], "s", color="k", label=f"end, t = {result.time[-1]:.4g} s")
    ax.axhline(0, color="0.7", lw=0.5)
    ax.axvline(0, color="0.7", lw=0.5)
    ax.set_xlabel("swing angle θ (rad)")
    ax.set_ylabel("swing rate dθ/dt (rad/s)")
    # the run's title wrapped: a long one ran past the edge of the 6.5 in wide figure
    ax.set_title(title or "swing phase plane\n" + textwrap.fill(_title(result), 60))
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(5))
    if legend and standalone:
        # below the axes: the trajectory fills the plane and a legend inside would hide it
        fig.legend(loc="outside lower center", ncols=3, fontsize="small")
    elif legend:
        ax.legend(loc="best", fontsize="small")
    ax.grid(True, alpha=0.3)
    return fig


def motion_profiles(
    scenarios: Mapping[str, object], duration: float | None = None, title: str | None = None
):
    """The paper's Fig. 2: acceleration, speed and position of several trolley moves.

    ``scenarios`` maps a legend label to a scenario; the kinematics come from the motion
    alone (no simulation).
    """
    from ..motion import trolley_motion

    fig, axes = _figure(3, 1, size=(8.0, 8.0), sharex=True)
    for i, (label, scenario) in enumerate(scenarios.items()):
        motion = trolley_motion(scenario)
        end = duration or motion.end_time * 1.05
        t = np.unique(np.r_[np.linspace(0.0, end, 2001), motion.breakpoints])
        # both one-sided limits at the breakpoints draw the jumps of a(t) as vertical lines
        left, right = motion.evaluate(t, side=-1), motion.evaluate(t, side=+1)
        tt = np.repeat(t, 2)
        aa = np.ravel(np.column_stack([left.a, right.a]))
        peak = float(np.max(np.abs(aa)))
        axes[0, 0].plot(tt, aa, color=f"C{i}", label=f"{label} (peak {peak:.4f} m/s²)")
        axes[1, 0].plot(t, left.v, color=f"C{i}", label=label)
        axes[2, 0].plot(t, left.x - left.x[0], color=f"C{i}", label=label)
    for ax, ylabel, panel in zip(
        axes[:, 0],
        ("acceleration a (m/s²)", "speed v (m/s)", "displacement x_c − x_c(0) (m)"),
        ("trolley acceleration", "trolley speed", "trolley displacement"),
        strict=True,
    ):
        ax.set_ylabel(ylabel)
        ax.set_title(panel)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize="small")
    axes[-1, 0].set_xlabel("time t (s)")
    if title:
        fig.suptitle(title)
    return fig


def moving_mass_validation(mass: Result, force: Result, t_ref, w_ref, static: float | None = None):
    """The paper's Fig. 3: midspan deflection under a moving mass, a moving force and the
    closed-form moving-force series (``t_ref`` in s, ``w_ref`` in m)."""
    fig, axes = _figure(size=(8.0, 4.8))
    ax = axes[0, 0]
    s = mass.scenario
    m = s.trolley.mass + s.payload.mass
    ax.plot(mass.time, mass.midspan_deflection * MM, label=f"moving mass {m:g} kg (simulated)")
    ax.plot(force.time, force.midspan_deflection * MM, "--", label="moving force (simulated)")
    ax.plot(
        t_ref,
        np.asarray(w_ref) * MM,
        ":",
        color="k",
        lw=2,
        label="moving force, Frýba's series (closed form)",
    )
    if static is not None:
        ax.axhline(static * MM, color="0.5", lw=0.8, label="static deflection, load at midspan")
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("midspan deflection (mm, downward +)")
    ax.set_title(
        f"moving-mass validation: {m:g} kg at {s.motion.max_speed:g} m/s, L = {s.girder.length:g} m"
    )
    ax.legend(loc="best", fontsize="small")
    ax.grid(True, alpha=0.3)
    return fig


def swing_validation(result: Result, theta_ref):
    """The paper's Fig. 4: simulated swing angle against a reference on the same times."""
    fig, axes = _figure(2, 1, size=(8.0, 6.0), sharex=True, height_ratios=[3, 1])
    theta_ref = np.asarray(theta_ref)
    ax = axes[0, 0]
    ax.plot(result.time, result.swing_angle, label="simulated (flexible girder, nonlinear)")
    ax.plot(
        result.time, theta_ref, "--", color="k", label="closed form (rigid support, small angles)"
    )
    for name, when in phase_times(result.scenario).items():
        ax.axvline(when, color="0.6", lw=0.8)
        ax.annotate(
            name,
            (when, 1.0),
            xycoords=("data", "axes fraction"),
            xytext=(3, -12),
            textcoords="offset points",
        )
    ax.set_ylabel("swing angle θ (rad)")
    s = result.scenario
    ax.set_title(
        f"swing validation: L = {s.girder.length:g} m, l = {s.payload.cable_length:g} m, "
        f"θ(0) = {s.payload.initial_angle:g} rad"
    )
    low, high = ax.get_ylim()
    ax.set_ylim(low - 0.3 * (high - low), high)  # room for the legend below the curves
    ax.legend(loc="lower center", fontsize="small", ncols=2)
    ax.grid(True, alpha=0.3)
    axes[1, 0].plot(result.time, result.swing_angle - theta_ref, color="C3")
    axes[1, 0].set_ylabel("difference (rad)")
    axes[1, 0].set_xlabel("time t (s)")
    axes[1, 0].grid(True, alpha=0.3)
    return fig


def _zoom_on_peak(ax, curves) -> None:
    """Limit ``ax`` to the neighbourhood of the maximum of ``curves`` [(t, y), ...].

    The first curve sets the time of the peak; the window spans the times where it stays
    within the spread of the curves' peaks, widened by half.
    """
    t0, y0 = curves[0]
    tops = [float(np.max(y)) for _, y in curves]
    top = max(tops)
    bottom = top - max(3 * (top - min(tops)), 1e-3 * abs(top), 1e-9)
    above = np.flatnonzero(y0 >= bottom)
    lo, hi = (t0[above[0]], t0[above[-1]]) if above.size else (t0[0], t0[-1])
    half = max(0.75 * (hi - lo), 0.01 * (t0[-1] - t0[0]))
    mid = 0.5 * (lo + hi)
    ax.set_xlim(mid - half, mid + half)
    ax.set_ylim(bottom, top + 0.25 * (top - bottom))


def _peak_window(t: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """A time window (s) around the maximum of ``y``: the stretch where it stays within 2 % of
    its peak-to-trough range below the maximum, widened to at least 4 % of the run."""
    k = int(np.argmax(y))
    band = 0.02 * float(np.ptp(y)) or 1e-12
    near = y >= y[k] - band
    lo = hi = k
    while lo > 0 and near[lo - 1]:
        lo -= 1
    while hi < len(y) - 1 and near[hi + 1]:
        hi += 1
    half = max(0.75 * (t[hi] - t[lo]), 0.02 * (t[-1] - t[0]))
    mid = float(t[k])
    return mid - half, mid + half


def deflection_comparison(results: Mapping[str, Result], title: str, paper_mm=None):
    """Midspan deflection of several runs, one curve each (the paper's Fig. 5).

    Below the full histories, one panel per run zooms on the neighbourhood in time of that
    run's own maximum (the peaks come at different times). ``paper_mm`` optionally maps the
    same labels to a published maximum (mm), drawn there as a dotted horizontal line.
    """
    n = len(results)
    fig = _figure_only(size=(max(8.0, 3.2 * n), 7.4))
    grid = fig.add_gridspec(2, n, height_ratios=[3, 2])
    full = fig.add_subplot(grid[0, :])
    zooms, extent = [], []
    for i, (label, r) in enumerate(results.items()):
        t, w = r.time, r.midspan_deflection * MM
        peak = r.summary()["max_midspan_deflection_m"] * MM
        full.plot(t, w, color=f"C{i}", label=f"{label}: max {peak:.3f} mm")
        zoom = fig.add_subplot(grid[1, i])
        lo, hi = _peak_window(t, w)
        inside = (t >= lo) & (t <= hi)
        zoom.plot(t[inside], w[inside], color=f"C{i}")
        zoom.plot([t[int(np.argmax(w))]], [peak], "o", color=f"C{i}", ms=4)
        values = [peak, *w[inside]]
        if paper_mm and label in paper_mm:
            zoom.axhline(paper_mm[label], color="k", ls=":", lw=1.2)
            zoom.annotate(
                f"paper: {paper_mm[label]:.2f} mm",
                (0.02, paper_mm[label]),
                xycoords=("axes fraction", "data"),
                textcoords="offset points",
                xytext=(0, 3),
                fontsize="x-small",
            )
            values.append(paper_mm[label])
        zooms.append(zoom)
        extent += values
        zoom.set_xlim(lo, hi)
        zoom.set_title(f"{label}: near its maximum", fontsize="small")
        zoom.set_xlabel("time t (s)")
        zoom.ticklabel_format(axis="y", useOffset=False)
        zoom.grid(True, alpha=0.3)
        zoom.set_ylabel("midspan deflection (mm, downward +)" if i == 0 else "(mm)")
    # one deflection scale for every zoom: the peaks compare across the panels
    span = max(extent) - min(extent)
    for zoom in zooms:
        zoom.set_ylim(min(extent) - 0.1 * span, max(extent) + 0.25 * span)
    full.set_xlabel("time t (s)")
    full.set_ylabel("midspan deflection (mm, downward +)")
    full.grid(True, alpha=0.3)
    full.set_title(title)
    full.legend(loc="lower center", fontsize="small")
    return fig


def phase_planes(results: Mapping[str, Result], title: str):
    """Several phase planes side by side (the paper's Fig. 6), with one shared legend."""
    n = len(results)
    fig, axes = _figure(1, n, size=(5.0 * n, 5.2))
    for ax, (label, r) in zip(axes[0], results.items(), strict=True):
        phase_plane(r, ax=ax, title=label, legend=False)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    labels = [lb if not lb.startswith("end") else "end of the run" for lb in labels]
    fig.legend(handles, labels, loc="outside lower center", ncols=len(labels), fontsize="small")
    fig.suptitle(title)
    return fig


def with_without(with_swing: Mapping[str, Result], without: Result, title: str):
    """Midspan deflection with swing (solid, one per label) and without (dashed): Figs. 7/9/10.

    The lower panel zooms on the maximum, where the curves separate a little.
    """
    fig, axes = _figure(2, 1, size=(8.0, 7.0), height_ratios=[3, 2])
    curves = []
    for ax in axes[:, 0]:
        for i, (label, r) in enumerate(with_swing.items()):
            ax.plot(
                r.time,
                r.midspan_deflection * MM,
                color=f"C{i}",
                lw=1.0,
                label=f"with swing, {label}",
            )
            curves.append((r.time, r.midspan_deflection * MM))
        ax.plot(
            without.time,
            without.midspan_deflection * MM,
            "--",
            color="k",
            lw=1.2,
            label="without swing (payload fixed to the trolley)",
        )
        ax.set_xlabel("time t (s)")
        ax.set_ylabel("midspan deflection (mm, downward +)")
        ax.grid(True, alpha=0.3)
    axes[0, 0].set_title(title)
    axes[0, 0].legend(loc="lower center", fontsize="small")
    axes[1, 0].set_title("near the maximum")
    _zoom_on_peak(axes[1, 0], [(without.time, without.midspan_deflection * MM)] + curves)
    return fig


def differences(curves: Mapping[str, Sequence[np.ndarray]], title: str):
    """With-minus-without midspan deflection (mm): Figs. 8/11/12, one panel per cable.

    ``curves`` maps a label to ``(time (s), difference (m))``. Small multiples with a shared
    time axis; each panel's title names its cable and its largest difference, so no legend
    covers the data. Each panel has its own deflection scale (the differences grow with the
    cable length by orders of magnitude).
    """
    n = len(curves)
    cols = 1 if n <= 3 else 2
    rows = -(-n // cols)
    fig, axes = _figure(
        rows, cols, size=(8.0 if cols == 1 else 11.0, 1.9 * rows + 1.0), sharex=True
    )
    flat = axes.ravel()
    for i, (label, (t, d)) in enumerate(curves.items()):
        d = np.asarray(d) * MM
        ax = flat[i]
        ax.plot(t, d, color=f"C{i}", lw=1.0)
        ax.axhline(0, color="0.6", lw=0.6)
        ax.set_title(f"{label}: max |Δ| {np.max(np.abs(d)):.3g} mm", fontsize="small")
        ax.set_ylabel("Δ (mm)")
        ax.grid(True, alpha=0.3)
    for ax in flat[n:]:
        ax.set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel("time t (s)")
    if n % cols:
        flat[n - 1].xaxis.set_tick_params(labelbottom=True)
        flat[n - 1].set_xlabel("time t (s)")
    fig.suptitle(f"{title}\nmidspan deflection with swing − without (mm)")
    return fig


def run_figures(result: Result, out: str | Path, stem: str = "") -> list[Path]:
    """Write the time histories and the phase plane of one run as PNG files into ``out``.

    The phase plane is left out for the models without swing (``force``, ``mass``). A spatial
    run (a ``[bridge]`` or a spherical swing) adds the plan view, the payload's path seen from
    above (:func:`cranedyn.viz.spatial.plan_view`), as ``plan_view.png``.
    """
    out = Path(out)
    prefix = f"{stem}_" if stem else ""
    paths = [save_figure(time_histories(result), out / f"{prefix}time_histories.png")]
    if swings(result):
        paths.append(save_figure(phase_plane(result), out / f"{prefix}phase_plane.png"))
    if "bridge_position" in result.histories:
        from .spatial import plan_view

        paths.append(save_figure(plan_view(result), out / f"{prefix}plan_view.png"))
    return paths


def swings(result: Result) -> bool:
    """Whether the run's model lets the payload swing (not ``force`` or ``mass``)."""
    return result.scenario.simulation.model not in ("force", "mass")
