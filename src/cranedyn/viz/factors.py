"""Figures of the dynamic-factor report (``cranedyn factors --plot DIR``).

Each function builds a :class:`matplotlib.figure.Figure` directly (no pyplot) and returns it.
"""

from __future__ import annotations

import numpy as np

from .analysis import _figure


def _mark_events(ax, result):
    s = result.scenario
    lift = result.summary().get("lift_off_time_s")
    if lift is not None:
        ax.axvline(lift, color="tab:red", ls="--", lw=1, label=f"lift-off, t = {lift:.4g} s")
    if s.payload.release_time is not None:
        ax.axvline(
            s.payload.release_time, color="tab:purple", ls="--", lw=1,
            label=f"release of {s.payload.release_mass:g} kg",
        )  # fmt: skip


def plot_lift_off(result):
    """Rope force (kN), girder deflection (mm) and load height (mm) against time, with the
    lift-off and the release marked: three panels sharing the time axis."""
    s = result.scenario
    t = result.time
    weight = s.payload.mass * s.simulation.gravity
    fig, axes = _figure(7.0, 7.5, nrows=3, sharex=True)
    ax = axes[0]
    ax.plot(t, result["rope_tension"] / 1e3, color="tab:blue", label="rope force")
    ax.axhline(weight / 1e3, color="k", ls=":", lw=1, label=f"m_p g = {weight / 1e3:.4g} kN")
    _mark_events(ax, result)
    ax.set_ylabel("rope force (kN)")
    summary = result.summary()
    parts = [
        f"{name} = {summary[key]:.4g}"
        for name, key in (("φ2", "phi2_simulated"), ("first peak", "phi2_first_peak"),
                          ("φ3", "phi3_simulated"))
        if summary.get(key) is not None
    ]  # fmt: skip
    ax.set_title(
        "Rope force, girder deflection and load height"
        + (f" ({', '.join(parts)})" if parts else ""),
        fontsize=10,
    )
    ax.legend(fontsize=8, loc="best")
    ax = axes[1]
    ax.plot(t, 1e3 * result["midspan_deflection"], label="midspan")
    ax.plot(t, 1e3 * result["trolley_deflection"], ls="--", label="under the trolley")
    _mark_events(ax, result)
    ax.set_ylabel("girder deflection (mm, down)")
    ax.legend(fontsize=8, loc="best")
    ax = axes[2]
    ax.plot(t, 1e3 * result["load_height"], color="tab:green", label="load height")
    _mark_events(ax, result)
    ax.set_ylabel("load height (mm, up from t = 0)")
    ax.set_xlabel("time t (s)")
    ax.legend(fontsize=8, loc="best")
    for a in axes:
        a.grid(True, alpha=0.3)
    return fig


def plot_phi2_curve(curve: dict, drive_class: str = "HD1"):
    """Simulated φ2 (first peak and overall) against the hoisting speed, with EN 13001-2's
    lines for HC1..HC4, CMAA 70's 1 + HLF and the classical rigid-support closed form."""
    from ..analysis import factors as std

    fig, ax = _figure()
    speeds = np.asarray(curve["speed_m_s"], float)
    top = float(max(speeds.max() if speeds.size else 1.0, 0.1)) * 1.05
    v = np.linspace(0.0, top, 101)
    for name in std.HOISTING_CLASSES:
        ax.plot(
            v, [std.phi2_standard(name, x, drive_class) for x in v], lw=1, ls="-", alpha=0.7,
            label=f"EN 13001-2 {name} ({drive_class})",
        )  # fmt: skip
    ax.plot(v, [1 + std.cmaa_hoist_load_factor(x) for x in v], "k:", lw=1, label="CMAA 70: 1 + HLF")

    def values(key):
        return np.array([np.nan if x is None else x for x in curve[key]], float)

    ax.plot(speeds, values("classical"), "x--", color="0.4", label="closed form 1 + v ω / g")
    ax.plot(speeds, values("phi2_first_peak"), "o-", color="tab:red", label="simulated, first peak")
    ax.plot(speeds, values("phi2_simulated"), "s-", color="tab:blue", mfc="none",
            label="simulated, max over the run")  # fmt: skip
    ax.set_xlabel("hoisting speed v_h (m/s)")
    ax.set_ylabel("φ2 = max rope force / m_p g (1)")
    ax.set_title("φ2 against the hoisting speed: simulation and the standards", fontsize=10)
    ax.legend(fontsize=7, ncols=2)
    ax.grid(True, alpha=0.3)
    return fig


def plot_drive_force(result):
    """The trolley's drive force (kN) against time, beside the rigid-load force (m_c + m_p) a."""
    s = result.scenario
    fig, ax = _figure()
    t = result.time
    rigid = (s.trolley.mass + s.payload.mass) * result["trolley_acceleration"]
    ax.plot(t, result["drive_force"] / 1e3, label="drive force m_c a − T sin θ")
    ax.plot(t, rigid / 1e3, ls="--", label="rigid load (m_c + m_p) a")
    phi5 = result.summary().get("phi5_simulated")
    ax.set_title(
        "Trolley drive force" + ("" if phi5 is None else f" (φ5 = {phi5:.4g})"), fontsize=10
    )
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("horizontal drive force (kN)")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    return fig
