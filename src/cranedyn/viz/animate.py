"""An animation of one run: the girder's deflected shape, the trolley and the swinging payload.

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
    span, l = s.girder.length, s.payload.cable_length
    x = np.linspace(0.0, span, 201)
    q = result.modal_coordinates
    auto_scale, auto_swing_scale = drawing_scales(result, girder, x)
    scale = auto_scale if scale is None else scale
    swing_scale = auto_swing_scale if swing_scale is None else swing_scale
    swings = s.simulation.model == "pendulum"

    margin = 0.06 * span
    depth = (l if swings else 0.0) + 0.12 * span
    top = 0.25 * span  # room above the girder for the time and deflection readout
    x_range, y_range = span + 2 * margin, depth + 0.05 * span + top
    # the axes keep true proportions, so the figure takes the scene's aspect ratio
    height = min(max(5.8 * y_range / x_range + 1.2, 3.5), 8.0)
    fig = Figure(figsize=(7.0, height), layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.set_xlim(-margin, span + margin)
    ax.set_ylim(-depth - 0.05 * span, top)
    ax.set_aspect("equal")
    ax.set_xlabel("position along the girder x (m)")
    ax.set_ylabel("height (m)")
    ax.set_title(
        f"{s.title or 'cranedyn run'}\ndeflection drawn ×{scale:g}"
        + (f", swing angle drawn ×{swing_scale:g}" if swings and swing_scale != 1 else "")
    )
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
    # below the axes: the payload may swing anywhere inside them
    fig.legend(loc="outside lower center", ncols=4, fontsize="small")
    index = frame_indices(result.time, frames)
    h = result.histories

    def draw(k: int):
        i = index[k]
        y = -scale * girder.deflection(q[i], x)
        beam.set_data(x, y)
        xc = float(h["trolley_position"][i])
        yc = -scale * float(girder.deflection(q[i], xc)) if 0 <= xc <= span else 0.0
        trolley.set_xy((xc - trolley_w / 2, yc))
        theta = float(h["swing_angle"][i]) * swing_scale
        px, py = xc + l * math.sin(theta), yc - l * math.cos(theta)
        cable.set_data([xc, px] if swings else [], [yc, py] if swings else [])
        payload.center = (px, py)
        lines = [
            f"t = {result.time[i]:8.2f} s",
            f"midspan deflection = {1e3 * h['midspan_deflection'][i]:8.3f} mm",
        ]
        if swings:
            lines.append(f"swing angle = {h['swing_angle'][i]:+.5f} rad")
        text.set_text("\n".join(lines))
        return beam, trolley, cable, payload, text

    # Lay the figure out once: the artists move, the axes do not, and re-running the layout
    # engine on every frame would cost most of the rendering time.
    draw(0)
    fig.canvas.draw()
    fig.set_layout_engine("none")
    return fig, draw, len(index), {"scale": scale, "swing_scale": swing_scale}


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
