"""An animation of one run: the girder's deflected shape, the trolley and the swinging payload.

A planar run is drawn in elevation (x along the girder, z up). A spatial run (a ``[bridge]``
section or a spherical swing) adds the plan view beside it (x along the girder, y along the
runway): the runway rails, the girder where the bridge has carried it, the trolley, the rope
and the payload seen from above, with the payload's path so far. In elevation the payload is
drawn at its projection ``x + l sin θx cos θy``, ``−l cos θx cos θy``.

The deflection is exaggerated by a stated factor (it is millimetres on a span of metres) and so,
if it is very small, is the swing angle; both factors are written on every frame, with the
time and the current midspan deflection and swing angle. Frames are written to a GIF by
matplotlib's animation module with the pillow writer.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..errors import CranedynError
from ..result import Result, atomic_write
from .spatial import rope_lengths

#: file extensions the pillow writer handles as animations
FORMATS = (".gif",)


def nice_factor(value: float) -> float:
    """The largest of 1, 2, 5 × 10^k that does not exceed ``value`` (and at least 1)."""
    if not math.isfinite(value) or value <= 1:
        return 1.0
    exp = math.floor(math.log10(value))
    for mantissa in (5, 2, 1):
        if mantissa * 10**exp <= value:
            return float(mantissa * 10**exp)
    return float(10**exp)


def frame_indices(time: np.ndarray, frames: int) -> np.ndarray:
    """Indices of ``frames`` samples evenly spaced in time (the last sample included)."""
    targets = np.linspace(time[0], time[-1], max(frames, 2))
    return np.clip(np.searchsorted(time, targets), 0, len(time) - 1)


def drawing_scales(result: Result, girder, x: np.ndarray) -> tuple[float, float]:
    """Round exaggeration factors for drawing a run: ``(deflection, swing angle)``.

    The deflection factor draws the largest deflection over ``x`` (m) at no more than 8 % of
    the span; the swing factor is 1 unless the largest swing is below 5°, then it draws it at
    up to 15° (only the pendulum model swings on a rigid cable of fixed length).
    """
    span = result.scenario.girder.length
    q = result.modal_coordinates
    w_max = float(np.max(np.abs(result.midspan_deflection))) or 1e-12
    w_all = np.abs(girder.deflection(q[frame_indices(result.time, 200)], x)).max() or w_max
    theta_max = float(np.max(np.abs(result.swing_angle)))
    if "swing_angle_y" in result.histories:  # a spatial run: the larger of the two swings
        theta_max = max(theta_max, float(np.max(np.abs(result.histories["swing_angle_y"]))))
    swings = result.scenario.simulation.model == "pendulum"
    small = math.radians(5.0)
    swing_scale = (
        nice_factor(math.radians(15.0) / theta_max) if swings and 0 < theta_max < small else 1.0
    )
    return nice_factor(0.08 * span / w_all), swing_scale


def build_scene(
    result: Result,
    frames: int = 120,
    scale: float | None = None,
    swing_scale: float | None = None,
):
    """The figure of the animation and a function that draws frame k on it.

    Parameters
    ----------
    result : Result
    frames : int
        Number of frames, evenly spaced over the run.
    scale : float, optional
        Deflection exaggeration factor; default: the largest round factor that draws the
        largest deflection at no more than 8 % of the span.
    swing_scale : float, optional
        Swing-angle exaggeration factor; default: 1 unless the largest swing is below 5°,
        then a round factor that draws it at up to 15°.

    Returns
    -------
    (Figure, callable, int, dict)
        The figure, ``draw(k)`` for ``k`` in ``range(count)``, the frame count, and the
        factors used, ``{"scale": ..., "swing_scale": ...}``.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle, Rectangle

    from ..model.girder import ModalGirder

    s = result.scenario
    girder = ModalGirder.from_scenario(s)
    span = s.girder.length
    h = result.histories
    rope = rope_lengths(result)  # per saved row: a hoist changes it
    l = float(rope.max())
    x = np.linspace(0.0, span, 201)
    q = result.modal_coordinates
    auto_scale, auto_swing_scale = drawing_scales(result, girder, x)
    scale = auto_scale if scale is None else scale
    swing_scale = auto_swing_scale if swing_scale is None else swing_scale
    swings = s.simulation.model == "pendulum"
    spatial = "bridge_position" in h
    n = len(result.time)
    theta_y = h["swing_angle_y"] if spatial else np.zeros(n)

    margin = 0.06 * span
    depth = (l if swings else 0.0) + 0.12 * span
    top = 0.25 * span  # room above the girder for the time and deflection readout
    x_range, y_range = span + 2 * margin, depth + 0.05 * span + top
    if spatial:
        # the plan's runway stretch: the bridge's travel and the drawn swing about it
        bridge = h["bridge_position"]
        reach = l * math.sin(min(math.pi / 2, swing_scale * _largest_swing(h))) + 2 * margin
        plan_lo, plan_hi = float(bridge.min()) - reach, float(bridge.max()) + reach
        y_range = max(y_range, plan_hi - plan_lo)
    # the axes keep true proportions, so the figure takes the scene's aspect ratio
    height = min(max(5.8 * y_range / x_range + 1.2, 3.5), 8.0)
    if spatial:  # two panels of ~6 in each, under a two-line title
        height = min(max(6.0 * y_range / x_range + 1.8, 4.0), 9.0)
    fig = Figure(figsize=(13.0 if spatial else 7.0, height), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 2, 1) if spatial else fig.add_subplot()
    ax.set_xlim(-margin, span + margin)
    ax.set_ylim(-depth - 0.05 * span, top)
    ax.set_aspect("equal")
    ax.set_xlabel("position along the girder x (m)")
    ax.set_ylabel("height (m)")
    title = f"{s.title or 'cranedyn run'}\ndeflection drawn ×{scale:g}" + (
        f", swing angle drawn ×{swing_scale:g}" if swings and swing_scale != 1 else ""
    )
    if spatial:
        fig.suptitle(title)
        ax.set_title("elevation (seen along the runway)")
    else:
        ax.set_title(title)
    for support in (0.0, span):
        ax.plot([support], [0.0], marker="^", color="k", markersize=12, clip_on=False)
    ax.plot([0, span], [0, 0], color="0.8", lw=1, ls="--", label="undeformed girder")
    (beam,) = ax.plot([], [], color="C0", lw=3, label="deflected girder")
    trolley_w, trolley_h = 0.04 * span, 0.025 * span
    trolley = Rectangle((0, 0), trolley_w, trolley_h, color="C1", label="trolley")
    ax.add_patch(trolley)
    (cable,) = ax.plot([], [], color="0.3", lw=1)
    payload = Circle((0, 0), 0.025 * span, color="C3", label="payload", visible=swings)
    ax.add_patch(payload)
    text = ax.text(
        0.02,
        0.97,
        "",
        transform=ax.transAxes,
        va="top",
        family="monospace",
        fontsize=9,
        bbox={"facecolor": "white", "alpha": 0.85, "edgecolor": "0.8"},
    )
    plan = None
    if spatial:
        plan = _PlanScene(fig, result, swing_scale, (-margin, span + margin), (plan_lo, plan_hi))
    # below the axes: the payload may swing anywhere inside them
    fig.legend(loc="outside lower center", ncols=7 if spatial else 4, fontsize="small")
    index = frame_indices(result.time, frames)

    def draw(k: int):
        i = index[k]
        y = -scale * girder.deflection(q[i], x)
        beam.set_data(x, y)
        xc = float(h["trolley_position"][i])
        yc = -scale * float(girder.deflection(q[i], xc)) if 0 <= xc <= span else 0.0
        trolley.set_xy((xc - trolley_w / 2, yc))
        theta, across = float(h["swing_angle"][i]) * swing_scale, float(theta_y[i]) * swing_scale
        length = float(rope[i])
        px = xc + length * math.sin(theta) * math.cos(across)
        py = yc - length * math.cos(theta) * math.cos(across)
        cable.set_data([xc, px] if swings else [], [yc, py] if swings else [])
        payload.center = (px, py)
        lines = [
            f"t = {result.time[i]:8.2f} s",
            f"midspan deflection = {1e3 * h['midspan_deflection'][i]:8.3f} mm",
        ]
        if swings and spatial:
            lines.append(f"swing angle θx = {h['swing_angle'][i]:+.5f} rad")
            lines.append(f"swing angle θy = {theta_y[i]:+.5f} rad")
        elif swings:
            lines.append(f"swing angle = {h['swing_angle'][i]:+.5f} rad")
        text.set_text("\n".join(lines))
        if plan is not None:
            return beam, trolley, cable, payload, text, *plan.draw(i)
        return beam, trolley, cable, payload, text

    # Lay the figure out once: the artists move, the axes do not, and re-running the layout
    # engine on every frame would cost most of the rendering time.
    draw(0)
    fig.canvas.draw()
    fig.set_layout_engine("none")
    return fig, draw, len(index), {"scale": scale, "swing_scale": swing_scale}


def _largest_swing(h: dict) -> float:
    """The largest |θx| or |θy| (rad) of a run's histories."""
    return max(float(np.max(np.abs(h[name]))) for name in ("swing_angle", "swing_angle_y"))


class _PlanScene:
    """The plan view of a spatial run's animation (right of the elevation): runway rails at
    x = 0 and x = L, the girder at the bridge's position, the trolley, the rope and the
    payload seen from above, the trolley's whole path and the payload's path so far (both
    with the swing drawn ×``swing_scale``)."""

    def __init__(self, fig, result: Result, swing_scale: float, x_limits, y_limits):
        from matplotlib.patches import Circle, Rectangle

        s, h = result.scenario, result.histories
        span, l = s.girder.length, rope_lengths(result)
        ax = fig.add_subplot(1, 2, 2)
        ax.set_xlim(*x_limits)
        ax.set_ylim(*y_limits)
        ax.set_aspect("equal")
        ax.set_xlabel("position along the girder x (m)")
        ax.set_ylabel("position along the runway y (m)")
        ax.set_title("plan (seen from above)")
        for rail in (0.0, span):
            ax.axvline(rail, color="0.55", lw=2.5, zorder=0)
        ax.plot([], [], color="0.55", lw=2.5, label="runway rails")
        self.xc, self.yc = h["trolley_position"], h["bridge_position"]
        theta = swing_scale * h["swing_angle"]
        across = swing_scale * h["swing_angle_y"]
        self.px = self.xc + l * np.sin(theta) * np.cos(across)
        self.py = self.yc + l * np.sin(across)
        ax.plot(self.xc, self.yc, color="C1", lw=0.8, alpha=0.5, label="trolley path")
        (self.trail,) = ax.plot([], [], color="C3", lw=0.8, ls="--", label="payload path")
        (self.girder,) = ax.plot([0.0, span], [0.0, 0.0], color="C0", lw=5, solid_capstyle="butt")
        self.width, self.depth = 0.04 * span, 0.05 * span
        self.trolley = Rectangle((0, 0), self.width, self.depth, color="C1", zorder=3)
        ax.add_patch(self.trolley)
        (self.cable,) = ax.plot([], [], color="0.3", lw=1, zorder=4)
        self.payload = Circle((0, 0), 0.025 * span, color="C3", zorder=5)
        ax.add_patch(self.payload)
        self.span = span

    def draw(self, i: int):
        xc, yc = float(self.xc[i]), float(self.yc[i])
        self.girder.set_data([0.0, self.span], [yc, yc])
        self.trolley.set_xy((xc - self.width / 2, yc - self.depth / 2))
        self.cable.set_data([xc, self.px[i]], [yc, self.py[i]])
        self.payload.center = (float(self.px[i]), float(self.py[i]))
        self.trail.set_data(self.px[: i + 1], self.py[: i + 1])
        return self.girder, self.trolley, self.cable, self.payload, self.trail


def build_animation(
    result: Result,
    frames: int = 120,
    fps: int = 15,
    scale: float | None = None,
    swing_scale: float | None = None,
):
    """The run as a :class:`matplotlib.animation.FuncAnimation` (for notebooks and GUIs).

    Arguments as :func:`build_scene`; ``fps`` sets the frame interval. Returns the animation
    and the factors used.
    """
    from matplotlib.animation import FuncAnimation

    fig, draw, count, factors = build_scene(result, frames, scale, swing_scale)
    return FuncAnimation(fig, draw, frames=count, interval=1000 / fps, blit=False), factors


def write_animation(
    result: Result,
    path: str | Path,
    frames: int = 120,
    fps: int = 15,
    scale: float | None = None,
    swing_scale: float | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> dict:
    """Render the animation of :func:`build_animation` to a GIF file, atomically.

    Returns the factors used, ``{"scale": ..., "swing_scale": ..., "path": Path}``.
    """
    from matplotlib.animation import PillowWriter

    path = Path(path)
    if path.suffix.lower() not in FORMATS:
        raise CranedynError(
            f"animation: output '{path}' must end in {', '.join(FORMATS)} (a GIF written with "
            "pillow)"
        )
    if path.is_dir():
        raise CranedynError(f"animation: output '{path}' is a folder, expected a .gif file")
    if frames < 2 or fps < 1:
        raise CranedynError(
            f"animation: frames = {frames} and fps = {fps} are not allowed: frames must be >= 2 "
            "and fps >= 1"
        )
    fig, draw, count, factors = build_scene(result, frames, scale, swing_scale)

    def write(tmp: Path) -> None:
        writer = PillowWriter(fps=fps)
        with writer.saving(fig, tmp, dpi=90):
            for k in range(count):
                draw(k)
                writer.grab_frame()
                if progress is not None:
                    progress(k + 1, count)

    # The writer picks the format from the extension, so the temporary file keeps it.
    atomic_write(path, write, keep_suffix=True)
    return {**factors, "path": path}
