"""The payload's path seen from above: the plan view of a run.

The convention is the model's (docs/model.md, "Spatial moves"): x along the girder (the
trolley's position), y along the runway (the bridge's position), z up; the payload hangs at

    r = (x + l sin θx cos θy,  y + l sin θy,  −l cos θx cos θy)

from the trolley. A planar run is the special case y ≡ 0, θy ≡ 0. Matplotlib is imported
inside the figure functions, so ``import cranedyn`` stays light.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..result import Result


@dataclass(frozen=True)
class PayloadPath:
    """Where the trolley and the payload are, at every saved time of a run.

    Attributes
    ----------
    time : ndarray, shape (n,)
        s.
    trolley_x, trolley_y : ndarray, shape (n,)
        The suspension point: the trolley along the girder x (m) and the bridge along the
        runway y (m; 0 without a ``[bridge]``).
    x, y, z : ndarray, shape (n,)
        The payload (m): ``x + l sin θx cos θy``, ``y + l sin θy``, ``−l cos θx cos θy`` (z
        from the trolley, up positive; the girder's deflection is left out).
    """

    time: np.ndarray
    trolley_x: np.ndarray
    trolley_y: np.ndarray
    x: np.ndarray
    y: np.ndarray
    z: np.ndarray


def rope_lengths(result: Result) -> np.ndarray:
    """The rope length l (m) at every saved row, shape (n,): the ``rope_length`` history a
    hoist sets, else ``payload.cable_length`` throughout."""
    rope = result.histories.get("rope_length")
    if rope is None:
        return np.full(len(result.time), float(result.scenario.payload.cable_length))
    return np.asarray(rope, dtype=float)


def payload_path(result: Result) -> PayloadPath:
    """The trolley's and the payload's positions of a run (:class:`PayloadPath`).

    ``l`` is the rope length of each row (a hoist changes it; else ``payload.cable_length``).
    The models without swing (``force``, ``mass``) carry the payload at the trolley, ``l``
    below it.
    """
    h = result.histories
    n = len(result.time)
    l = rope_lengths(result)
    swings = result.scenario.simulation.model not in ("force", "mass")
    theta_x = h["swing_angle"] if swings else np.zeros(n)
    theta_y = h.get("swing_angle_y", np.zeros(n))
    trolley_x = np.asarray(h["trolley_position"], dtype=float)
    trolley_y = np.asarray(h.get("bridge_position", np.zeros(n)), dtype=float)
    return PayloadPath(
        time=np.asarray(result.time, dtype=float),
        trolley_x=trolley_x,
        trolley_y=trolley_y,
        x=trolley_x + l * np.sin(theta_x) * np.cos(theta_y),
        y=trolley_y + l * np.sin(theta_y),
        z=-l * np.cos(theta_x) * np.cos(theta_y),
    )


def plan_view(result: Result):
    """The plan view of a run: the trolley's and the payload's paths seen from above.

    Left, the whole move in true proportions: the runway rails (x = 0 and x = L), the girder
    where it starts and where it ends, the path of the trolley (the suspension point) and of
    the payload, with the start and the end marked. Right, the payload's offset from the
    suspension point seen from above, ``(l sin θx cos θy, l sin θy)`` in mm, the swing drawn
    at its own scale (it is centimetres on a move of metres), coloured by time; a box marks
    the residual swing (``residual_swing_amplitude_rad``, and across the girder its ``_y``
    twin) after the stop: the free swing stays inside it.
    """
    from matplotlib.figure import Figure

    s = result.scenario
    path = payload_path(result)
    span = s.girder.length
    fig = Figure(figsize=(11.0, 5.4), layout="constrained")
    whole, offset = fig.subplots(1, 2, width_ratios=[1.35, 1])

    y_lo = float(min(path.trolley_y.min(), path.y.min()))
    y_hi = float(max(path.trolley_y.max(), path.y.max()))
    pad = max(0.08 * span, 0.15 * (y_hi - y_lo))
    for rail in (0.0, span):
        whole.axvline(rail, color="0.55", lw=2.5, zorder=0)
    whole.plot([], [], color="0.55", lw=2.5, label="runway rails")
    for k, where in enumerate((path.trolley_y[0], path.trolley_y[-1])):
        whole.plot(
            [0.0, span],
            [where, where],
            color="C0",
            lw=5,
            alpha=0.25 if k == 0 else 0.5,
            solid_capstyle="butt",
            label="girder at the start / at the end" if k else None,
        )
    whole.plot(path.trolley_x, path.trolley_y, color="C1", lw=2.0, label="trolley")
    whole.plot(path.x, path.y, color="C3", lw=1.0, ls="--", label="payload")
    whole.plot(path.trolley_x[0], path.trolley_y[0], "o", color="k", ms=6, label="start")
    whole.plot(path.trolley_x[-1], path.trolley_y[-1], "s", color="k", ms=6, label="end")
    whole.set_xlim(-0.06 * span, 1.06 * span)
    whole.set_ylim(y_lo - pad, y_hi + pad)
    # True proportions by growing the limits ("datalim"), not by shrinking the axes ("box"):
    # a box shrunk after the constrained layout moved this panel's title up against the
    # figure's title and pushed the legend below it off the figure. The limits set above are
    # the least to show; autoscaling back on lets the aspect grow either of them (no warning
    # about fixed limits), and nothing drawn afterwards rescales them.
    whole.set_aspect("equal", adjustable="datalim")
    whole.set_autoscale_on(True)
    whole.set_xlabel("x along the girder (m)")
    whole.set_ylabel("y along the runway (m)")
    whole.set_title("seen from above")
    # below the axes: the paths may cross any part of the runway
    whole.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncols=3, fontsize="small")
    whole.grid(True, alpha=0.3)

    mm = 1e3
    dx, dy = (path.x - path.trolley_x) * mm, (path.y - path.trolley_y) * mm
    points = offset.scatter(dx, dy, c=path.time, s=2, cmap="viridis", zorder=2)
    fig.colorbar(points, ax=offset, label="time t (s)", shrink=0.85)
    offset.plot(dx[0], dy[0], "o", color="k", ms=6, label=f"t = {path.time[0]:.4g} s")
    offset.plot(dx[-1], dy[-1], "s", color="k", ms=6, label=f"t = {path.time[-1]:.4g} s")
    summary = result.summary()
    l = float(rope_lengths(result)[-1])  # the rope after the stop
    residual_x = summary.get("residual_swing_amplitude_rad")
    residual_y = summary.get("residual_swing_amplitude_y_rad", 0.0)
    if residual_x is not None and residual_y is not None:
        from matplotlib.patches import Rectangle

        # the free swing after the stop stays inside the box of its two amplitudes
        half_x, half_y = l * np.sin(residual_x) * mm, l * np.sin(residual_y) * mm
        box = Rectangle(
            (-half_x, -half_y),
            2 * half_x,
            2 * half_y,
            fill=False,
            color="C3",
            lw=1.2,
            ls="--",
            label=f"residual swing {residual_x:.3g} / {residual_y:.3g} rad (x / y)",
        )
        offset.add_patch(box)
    reach = float(max(np.abs(dx).max(), np.abs(dy).max())) or 1.0
    offset.set_xlim(-1.15 * reach, 1.15 * reach)
    offset.set_ylim(-1.15 * reach, 1.15 * reach)
    offset.set_aspect("equal")
    offset.axhline(0, color="0.7", lw=0.5)
    offset.axvline(0, color="0.7", lw=0.5)
    offset.set_xlabel("payload − trolley, x (mm)")
    offset.set_ylabel("payload − trolley, y (mm)")
    offset.set_title("the swing from above")
    offset.legend(loc="upper left", fontsize="x-small")
    offset.grid(True, alpha=0.3)
    fig.suptitle(s.title or "payload path")
    return fig
