"""``cranedyn sweep-explore``: one self-contained HTML page to explore a finished sweep.

The page is static Bokeh (BokehJS and its CSS inline, no server, no internet): the summary
table of the store is embedded in the page, and a JavaScript callback (``sweep_page.js``)
redraws the figure when the metric, the axes or the fixed values change. One axis draws lines
(one per value of an optional second axis); two axes draw a heatmap. The other axes are held
at the chosen fixed values. Hovering a point or a cell shows the case's axis values and the
metric.
"""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import CranedynError
from ..result import atomic_write

#: label of the "no second axis" choice
NO_AXIS = "(none)"
#: the figure drawn first when the store has it
PREFERRED_METRIC = "max_midspan_deflection_m"


def _js() -> str:
    return resources.files(__package__).joinpath("sweep_page.js").read_text(encoding="utf-8")


def _shown(value: Any) -> str:
    """An axis value as the page lists it (and matches it): 6 significant digits, or text."""
    if isinstance(value, (float, np.floating)):
        return f"{float(value):.6g}"
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    return str(value)


def page_data(ds) -> dict[str, Any]:
    """What the page embeds: the table of cases and the description of axes and metrics.

    Returns
    -------
    dict
        ``columns``: one list per column (``case``, ``status``, each axis as shown text, and
        each axis's numeric value under ``<axis>#value`` if it is numeric, each metric with
        None for NaN); ``axes``: ``[{name, label, values, numeric}]`` with the values in
        plotting order; ``metrics``: ``[{name, label}]``; ``title``.
    """
    from ..sweep.store import metric_unit, summary_table

    axes = list(ds.attrs.get("axes", []))
    metrics = [m for m in ds.attrs.get("metrics", []) if m in ds.data_vars]
    table = summary_table(ds[["status", "error", *metrics]].load())
    # a metric no case has a number for (a self-weight key without self-weight) is left out
    metrics = [m for m in metrics if np.isfinite(np.asarray(table[m], dtype=float)).any()]
    if not metrics:
        raise CranedynError("sweep store has no metrics yet: no case has completed")
    columns: dict[str, list] = {
        "case": [int(c) for c in table["case"]],
        "status": [str(s) for s in table["status"]],
    }
    axis_info = []
    for name in axes:
        raw = table[name].tolist()
        numeric = all(
            isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)
            for v in raw
        )
        distinct = list(dict.fromkeys(raw))
        if numeric:
            distinct.sort()
            columns[f"{name}#value"] = [float(v) for v in raw]
        columns[name] = [_shown(v) for v in raw]
        unit = ds[name].attrs.get("units")
        axis_info.append(
            {
                "name": name,
                "label": f"{name} ({unit})" if unit and unit not in ("-", "1") else name,
                "values": [_shown(v) for v in distinct],
                "numeric": numeric,
            }
        )
    metric_info = []
    for name in metrics:
        values = np.asarray(table[name], dtype=float)
        columns[name] = [None if not math.isfinite(v) else float(v) for v in values]
        unit = ds[name].attrs.get("units") or metric_unit(name)
        metric_info.append({"name": name, "label": f"{name} ({unit})" if unit else name})
    return {
        "columns": columns,
        "axes": axis_info,
        "metrics": metric_info,
        "title": ds.attrs.get("title") or "sweep",
    }


def sweep_page(ds, source: str = "") -> str:
    """The HTML text of the page for an opened sweep store (``open_sweep``)."""
    from bokeh.document import Document
    from bokeh.embed import file_html
    from bokeh.events import DocumentReady
    from bokeh.layouts import column, row
    from bokeh.models import (
        ColorBar,
        ColumnDataSource,
        CustomJS,
        Div,
        FixedTicker,
        HoverTool,
        LinearColorMapper,
        Select,
    )
    from bokeh.palettes import Viridis256
    from bokeh.plotting import figure
    from bokeh.resources import INLINE

    data = page_data(ds)
    axes, metrics = data["axes"], data["metrics"]
    names = [m["name"] for m in metrics]
    metric = PREFERRED_METRIC if PREFERRED_METRIC in names else names[0]
    table = ColumnDataSource(data["columns"], name="cases")
    width = 300
    metric_select = Select(
        title="metric",
        value=metric,
        name="metric",
        width=width,
        options=[(m["name"], m["label"]) for m in metrics],
        css_classes=["cd-metric"],
    )
    axis_options = [(a["name"], a["label"]) for a in axes]
    x_select = Select(
        title="x axis",
        value=axes[0]["name"],
        options=axis_options,
        name="x",
        width=width,
        css_classes=["cd-x"],
    )
    second_select = Select(
        title="second axis",
        value=axes[1]["name"] if len(axes) > 1 else NO_AXIS,
        options=[(NO_AXIS, "(none)")] + axis_options,
        name="second",
        width=width,
        css_classes=["cd-second"],
    )
    mode_select = Select(
        title="draw the second axis as",
        value="lines",
        name="mode",
        options=[("lines", "one line per value"), ("heatmap", "a heatmap")],
        width=width,
        css_classes=["cd-mode"],
    )
    fixed = {
        a["name"]: Select(
            title=f"fixed value of {a['label']}",
            value=a["values"][0],
            options=a["values"],
            name=f"fixed:{a['name']}",
            width=width,
            css_classes=[f"cd-fixed-{i}"],
        )
        for i, a in enumerate(axes)
    }
    hover_rows = [("case", "@case")] + [(a["name"], f"@{{{a['name']}}}") for a in axes]
    hover_rows += [("metric", "@metric_label"), ("value", "@y_text")]

    lines_source = ColumnDataSource({"xs": [], "ys": [], "color": [], "label": []}, name="lines")
    points_source = ColumnDataSource(_empty_points(axes), name="points")
    lines_fig = figure(width=820, height=520, name="lines_plot", tools="pan,box_zoom,reset,save")
    # axis values as the page lists them (300000, not 3.000e+5); log-spaced axes stay linear
    lines_fig.xaxis[0].formatter.use_scientific = False
    lines_fig.multi_line(
        "xs", "ys", color="color", line_width=2, legend_field="label", source=lines_source
    )
    dots = lines_fig.scatter("x", "y", color="color", size=9, source=points_source)
    lines_fig.add_tools(HoverTool(renderers=[dots], tooltips=hover_rows))
    lines_fig.add_layout(lines_fig.legend[0], "right")

    cells_source = ColumnDataSource(_empty_points(axes) | {"value": []}, name="cells")
    mapper = LinearColorMapper(palette=Viridis256, low=0.0, high=1.0, nan_color="#dddddd")
    heat_fig = figure(
        width=820,
        height=520,
        name="heatmap_plot",
        visible=False,
        tools="pan,box_zoom,reset,save",
        css_classes=["cd-heatmap"],
    )
    cells = heat_fig.rect(
        "x",
        "y",
        width=1.0,
        height=1.0,
        source=cells_source,
        fill_color={"field": "value", "transform": mapper},
        line_color="white",
    )
    heat_fig.add_tools(HoverTool(renderers=[cells], tooltips=hover_rows))
    colorbar = ColorBar(color_mapper=mapper, width=14)
    heat_fig.add_layout(colorbar, "right")
    note = Div(text="", name="note", width=820, styles={"color": "#555555"})

    args = {
        "cases": table,
        "axes": axes,
        "metrics": metrics,
        "metric": metric_select,
        "x": x_select,
        "second": second_select,
        "mode": mode_select,
        "fixed": list(fixed.values()),
        "lines": lines_source,
        "points": points_source,
        "cells": cells_source,
        "lines_fig": lines_fig,
        "heat_fig": heat_fig,
        "mapper": mapper,
        "colorbar": colorbar,
        "lines_x": lines_fig.xaxis[0],
        "lines_y": lines_fig.yaxis[0],
        "heat_x": heat_fig.xaxis[0],
        "heat_y": heat_fig.yaxis[0],
        "number_ticker": lines_fig.xaxis[0].ticker,
        "lines_x_index": FixedTicker(ticks=[]),
        "heat_x_index": FixedTicker(ticks=[]),
        "heat_y_index": FixedTicker(ticks=[]),
        "note": note,
        "no_axis": NO_AXIS,
    }
    update = CustomJS(args=args, code=_js())
    for widget in (metric_select, x_select, second_select, mode_select, *fixed.values()):
        widget.js_on_change("value", update)
    heading = Div(
        text=f"<h2 style='margin:0'>{_escape(data['title'])}</h2>"
        f"<p>{len(data['columns']['case'])} cases"
        + (f" from <code>{_escape(source)}</code>" if source else "")
        + "; hover a point for its case</p>",
        width=width,
    )
    controls = column(heading, metric_select, x_select, second_select, mode_select, *fixed.values())
    layout = row(controls, column(note, lines_fig, heat_fig))
    doc = Document(title=f"{data['title']}: cranedyn sweep explorer")
    doc.add_root(layout)
    # the first figure is drawn by the same callback as any change, once the page is ready
    doc.js_on_event(DocumentReady, update)
    return file_html(doc, INLINE, title=doc.title)


def _empty_points(axes: list[dict]) -> dict[str, list]:
    columns = ["x", "y", "color", "case", "metric_label", "y_text"]
    return {name: [] for name in columns + [a["name"] for a in axes]}


def _escape(text: str) -> str:
    import html

    return html.escape(str(text))


def write_sweep_page(store: str | Path, out: str | Path) -> Path:
    """Write the explorer page of the sweep store ``store`` to ``out`` (atomically)."""
    from ..sweep.store import open_sweep

    text = sweep_page(open_sweep(store), source=Path(store).name)
    return atomic_write(out, lambda tmp: tmp.write_text(text, encoding="utf-8"))
