"""Figures of a sweep store: a metric over one axis (lines) or over two axes (a heatmap)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import CranedynError, did_you_mean


def _pick(name: str, allowed: Sequence[str], what: str, option: str) -> str:
    if name in allowed:
        return name
    hint = did_you_mean(name, allowed, cutoff=0.5)
    raise CranedynError(
        f"{option} = {name!r} is not {what} of this sweep{hint} (allowed: {', '.join(allowed)})"
    )


def _label(ds, name: str) -> str:
    """``long name (unit)`` of an axis or a metric: the scenario field's description (up to
    its first remark in brackets or after a semicolon) or the metric's words, one unit."""
    from .store import metric_long_name, metric_unit

    attrs = ds[name].attrs
    if name in ds.attrs.get("metrics", []):
        words, unit = metric_long_name(name), metric_unit(name)
    else:
        words = str(attrs.get("long_name") or name)
        words = words.split(" (")[0].split(";")[0].strip() or name
        unit = attrs.get("units")
    return f"{words} ({unit})" if unit else words


#: line styles and markers that keep coincident lines visible one over another
_STYLES = (("-", "o"), ("--", "s"), (":", "^"), ("-.", "D"), ((0, (5, 1)), "v"))


def _coincident(curves: list[np.ndarray]) -> list[int | None]:
    """For each curve, the index of an earlier curve it lies on (to 1e-9 of the data's
    range, NaN where both are NaN), or None."""
    finite = np.concatenate([c[np.isfinite(c)] for c in curves] or [np.zeros(1)])
    span = float(np.ptp(finite)) if finite.size else 0.0
    scale = max(span, float(np.max(np.abs(finite))) if finite.size else 0.0, 1e-300)
    out: list[int | None] = []
    for i, c in enumerate(curves):
        match = None
        for j in range(i):
            same_nan = np.array_equal(np.isnan(c), np.isnan(curves[j]))
            if same_nan and np.allclose(c, curves[j], rtol=0, atol=1e-9 * scale, equal_nan=True):
                match = j
                break
        out.append(match)
    return out


def _fit(ax, values: np.ndarray, axis: str) -> None:
    """Limits fitted to the data (5 % margins), also when the data hardly vary; no offset
    notation on the ticks."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return
    lo, hi = float(v.min()), float(v.max())
    pad = 0.05 * (hi - lo) if hi > lo else 0.01 * max(abs(lo), 1e-12)
    (ax.set_ylim if axis == "y" else ax.set_xlim)(lo - pad, hi + pad)
    ax.ticklabel_format(axis=axis, useOffset=False, style="sci", scilimits=(-3, 4))


def _parse_value(ds, key: str, text: Any) -> Any:
    """The axis value a ``--select KEY=VALUE`` text names (numbers match to 1e-9 relative)."""
    values = list(dict.fromkeys(ds[key].values.tolist()))
    if all(isinstance(v, str) for v in values):
        if str(text) in values:
            return str(text)
    else:
        try:
            number = float(text)
        except ValueError:
            number = math.nan
        for v in values:
            if math.isclose(float(v), number, rel_tol=1e-9, abs_tol=1e-12):
                return v
    shown = ", ".join(f"{v:.6g}" if isinstance(v, float) else str(v) for v in values[:12])
    raise CranedynError(f"--select {key} = {text!r} is not a value of this axis (values: {shown})")


def _centres_to_edges(centres: np.ndarray, log: bool) -> np.ndarray:
    """Cell edges around sorted cell centres (geometric midpoints on a log axis)."""
    c = np.log(centres) if log else centres.astype(float)
    if len(c) == 1:
        half = 0.5 * abs(c[0]) if c[0] != 0 else 0.5
        edges = np.array([c[0] - half, c[0] + half])
    else:
        mid = (c[1:] + c[:-1]) / 2
        edges = np.concatenate([[c[0] - (mid[0] - c[0])], mid, [c[-1] + (c[-1] - mid[-1])]])
    return np.exp(edges) if log else edges


def plot_sweep(
    ds,
    metric: str,
    x: str,
    hue: str | None = None,
    y: str | None = None,
    select: Mapping[str, Any] | None = None,
):
    """Draw a metric of a sweep.

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`cranedyn.sweep.store.open_sweep`.
    metric
        A summary metric of the store, e.g. ``max_midspan_deflection_m``.
    x
        The axis along the horizontal axis.
    hue
        An axis drawn as one line per value (line plot).
    y
        A second axis: draw a heatmap over ``x`` and ``y`` instead of lines.
    select
        Values that fix the remaining axes, ``{key: value}``.

    Returns
    -------
    matplotlib.figure.Figure
        Failed or missing cases show as gaps.
    """
    from matplotlib.figure import Figure

    from .store import summary_table

    axes = list(ds.attrs.get("axes", []))
    metrics = list(ds.attrs.get("metrics", []))
    if not metrics:
        raise CranedynError("sweep store has no metrics yet: no case has completed")
    metric = _pick(metric, metrics, "a metric", "--metric")
    x = _pick(x, axes, "an axis", "--x")
    if hue is not None and y is not None:
        raise CranedynError("give --hue (lines) or --y (heatmap), not both")
    second = hue if hue is not None else y
    if second is not None:
        second = _pick(second, axes, "an axis", "--hue" if hue is not None else "--y")
        if second == x:
            raise CranedynError(f"--x and {'--hue' if hue else '--y'} are both '{x}'")
    table = summary_table(ds[["status", "error", metric]].load())
    chosen = {}
    for key, value in (select or {}).items():
        key = _pick(key, axes, "an axis", "--select")
        if key in (x, second):
            raise CranedynError(f"--select {key}: this axis is already plotted")
        chosen[key] = _parse_value(ds, key, value)
        table = table[table[key] == chosen[key]]
    for key in axes:
        if key in (x, second) or key in chosen:
            continue
        values = list(dict.fromkeys(table[key].tolist()))
        if len(values) > 1:
            shown = ", ".join(f"{v:.6g}" if isinstance(v, float) else str(v) for v in values[:6])
            raise CranedynError(
                f"axis '{key}' also varies ({shown}); fix it with --select {key}=VALUE, or plot "
                "it with --hue/--y"
            )
    keys = [x] + ([second] if second else [])
    if table.duplicated(subset=keys).any():
        raise CranedynError(f"several cases share the same {', '.join(keys)}; use --select")

    failed = int((table["status"] == "failed").sum())
    fig = Figure(figsize=(7.0, 4.8), layout="constrained")
    ax = fig.add_subplot()
    log_x = ds[x].attrs.get("scale") == "log"
    x_text = table[x].map(lambda v: isinstance(v, str)).any()
    x_order = list(dict.fromkeys(table[x].tolist()))
    if not x_text:
        x_order = sorted(x_order)

    def positions(values):
        return [x_order.index(v) for v in values] if x_text else list(values)

    notes_extra = []
    if y is None:
        groups = [(None, table)] if hue is None else list(table.groupby(hue, sort=True))
        frames = [g.set_index(x).reindex(x_order).reset_index() for _, g in groups]
        curves = [np.asarray(f[metric], dtype=float) for f in frames]
        same = _coincident(curves)
        names = [
            None if hue is None else f"{v:.4g}" if isinstance(v, float) else str(v)
            for v, _ in groups
        ]
        for k, (group, curve) in enumerate(zip(frames, curves, strict=True)):
            style, marker = _STYLES[k % len(_STYLES)]
            label = names[k]
            if same[k] is not None and label is not None:
                # drawn dashed over the other, with a hollow marker, and said in the legend
                label += f" (= {names[same[k]]})"
            ax.plot(
                positions(group[x]),
                curve,
                linestyle=style,
                marker=marker,
                markersize=7 - 1.5 * min(k, 3),
                markerfacecolor="none" if same[k] is not None else None,
                label=label,
            )
        hidden = [
            f"{names[k]} lies on {names[same[k]]}"
            for k in range(len(curves))
            if same[k] is not None
        ]
        if hidden and hue is not None:
            notes_extra.append(f"{_label(ds, hue)}: {', '.join(hidden)}")
        if hue is not None:
            # outside the axes: a legend over the lines would hide data
            ax.legend(
                title=_label(ds, hue), fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1)
            )
        ax.set_ylabel(_label(ds, metric))
        if log_x and not x_text:
            ax.set_xscale("log")
        _fit(ax, np.concatenate(curves), "y")
        if not x_text and not log_x:
            _fit(ax, np.asarray(x_order, dtype=float), "x")
    else:
        grid = table.pivot(index=y, columns=x, values=metric)
        grid = grid.reindex(columns=x_order)
        y_text = any(isinstance(v, str) for v in grid.index)
        if not y_text:
            grid = grid.sort_index()
        log_y = ds[y].attrs.get("scale") == "log"
        xe = (
            np.arange(len(x_order) + 1) - 0.5
            if x_text
            else _centres_to_edges(np.asarray(x_order, dtype=float), log_x)
        )
        ye = (
            np.arange(len(grid.index) + 1) - 0.5
            if y_text
            else _centres_to_edges(np.asarray(grid.index, dtype=float), log_y)
        )
        mesh = ax.pcolormesh(xe, ye, np.ma.masked_invalid(grid.to_numpy(float)), shading="flat")
        fig.colorbar(mesh, ax=ax, label=_label(ds, metric))
        ax.set_ylabel(_label(ds, y))
        if y_text:
            ax.set_yticks(range(len(grid.index)), [str(v) for v in grid.index])
        elif log_y:
            ax.set_yscale("log")
        if log_x and not x_text:
            ax.set_xscale("log")
    if x_text:
        ax.set_xticks(range(len(x_order)), [str(v) for v in x_order])
    ax.set_xlabel(_label(ds, x))
    title = ds.attrs.get("title") or "sweep"
    notes = [f"{k} = {v}" for k, v in chosen.items()] + notes_extra
    if failed:
        notes.append(f"{failed} failed case(s) left blank")
    ax.set_title(title + ("\n" + "; ".join(notes) if notes else ""), fontsize="medium")
    return fig


def plot_command(
    store: str | Path,
    metric: str,
    x: str,
    hue: str | None,
    y: str | None,
    select: Sequence[str],
    out: str | Path | None,
) -> Path:
    """``cranedyn sweep-plot``: draw and save the figure (format from the suffix)."""
    from ..result import atomic_write
    from .store import open_sweep

    fixed = {}
    for item in select:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise CranedynError(f"--select {item!r} is not allowed: write KEY=VALUE")
        fixed[key.strip()] = value.strip()
    fig = plot_sweep(open_sweep(store), metric, x, hue=hue, y=y, select=fixed)
    out = Path(out) if out is not None else Path(f"{metric}.png")
    suffix = out.suffix.lstrip(".").lower() or "png"
    if suffix not in fig.canvas.get_supported_filetypes():
        raise CranedynError(
            f"--out '{out}': unknown figure format '{suffix}' (allowed: png, pdf, svg, ...)"
        )
    return atomic_write(out, lambda tmp: fig.savefig(tmp, format=suffix, dpi=150))
