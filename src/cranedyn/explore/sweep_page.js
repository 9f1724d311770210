// Redraw the sweep page: body of a Bokeh CustomJS callback (see sweep_page.py for the args).
// Rows of `cases` are the sweep's cases; an axis column holds the value as listed in the
// page (text), and "<axis>#value" holds the number of a numeric axis.
const col = cases.data;
const n = col.case.length;
const PALETTE = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                 "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"];
const name = metric.value;
const metric_label = metrics.find((m) => m.name === name).label;
const xa = axes.find((a) => a.name === x.value);
let sa = second.value === no_axis ? null : axes.find((a) => a.name === second.value);
const notes = [];
if (sa !== null && sa.name === xa.name) {
  notes.push("the second axis is the x axis: drawn as one line");
  sa = null;
}
const heat = sa !== null && mode.value === "heatmap";
const plotted = (a) => a.name === xa.name || (sa !== null && a.name === sa.name);

// the rows at the fixed values of the axes not plotted
const held = [];
for (let i = 0; i < axes.length; i++) {
  fixed[i].disabled = plotted(axes[i]);
  if (!plotted(axes[i])) held.push([axes[i], fixed[i].value]);
}
const rows = [];
for (let r = 0; r < n; r++) {
  if (held.every(([a, v]) => col[a.name][r] === v)) rows.push(r);
}

const shown = (v) => (v === null || Number.isNaN(v) ? "n/a (failed case)" : Number(v).toPrecision(6));
const value = (r) => (col[name][r] === null ? NaN : col[name][r]);
const position = (a, r) => (a.numeric ? col[a.name + "#value"][r] : a.values.indexOf(col[a.name][r]));
function hover_columns(rs) {
  const out = {case: rs.map((r) => col.case[r]), metric_label: rs.map(() => metric_label),
               y_text: rs.map((r) => shown(col[name][r]))};
  for (const a of axes) out[a.name] = rs.map((r) => col[a.name][r]);
  return out;
}
function labels(axis_model, a, index_ticker) {
  // A text axis, and every heatmap axis, is drawn at positions 0..k-1 labelled with the
  // values; a numeric axis of the line plot at its values (number_ticker).
  if (index_ticker !== null || !a.numeric) {
    axis_model.ticker = index_ticker !== null ? index_ticker : lines_x_index;
    axis_model.ticker.ticks = a.values.map((_, i) => i);
    axis_model.major_label_overrides = new Map(a.values.map((v, i) => [i, v]));
  } else {
    axis_model.ticker = number_ticker;
    axis_model.major_label_overrides = new Map();
  }
  axis_model.axis_label = a.label;
}

const failed = rows.filter((r) => col.status[r] !== "done").length;
if (failed > 0) notes.push(`${failed} case(s) not done: left blank`);
if (rows.length === 0) notes.push("no case has these fixed values");

lines_fig.visible = !heat;
heat_fig.visible = heat;
const where = held.map(([a, v]) => `${a.name} = ${v}`).join(", ");
if (!heat) {
  const groups = sa === null ? [[null, rows]]
    : sa.values.map((v) => [v, rows.filter((r) => col[sa.name][r] === v)]).filter(([, g]) => g.length > 0);
  const xs = [], ys = [], colors = [], names = [];
  const pts = {x: [], y: [], color: []};
  const pts_rows = [];
  groups.forEach(([v, g], k) => {
    const sorted = g.slice().sort((p, q) => position(xa, p) - position(xa, q));
    const color = PALETTE[k % PALETTE.length];
    xs.push(sorted.map((r) => position(xa, r)));
    ys.push(sorted.map(value));
    colors.push(color);
    names.push(v === null ? metric_label : `${sa.name} = ${v}`);
    for (const r of sorted) {
      pts.x.push(position(xa, r));
      pts.y.push(value(r));
      pts.color.push(color);
      pts_rows.push(r);
    }
  });
  lines.data = {xs: xs, ys: ys, color: colors, label: names};
  points.data = Object.assign(pts, hover_columns(pts_rows));
  labels(lines_x, xa, null);
  lines_y.axis_label = metric_label;
  lines_fig.title.text = `${metric_label} over ${xa.name}` + (where ? `; ${where}` : "");
} else {
  const cell = {x: [], y: [], value: []};
  for (const r of rows) {
    cell.x.push(xa.values.indexOf(col[xa.name][r]));
    cell.y.push(sa.values.indexOf(col[sa.name][r]));
    cell.value.push(value(r));
  }
  cells.data = Object.assign(cell, hover_columns(rows));
  const finite = cell.value.filter((v) => Number.isFinite(v));
  const low = finite.length ? Math.min(...finite) : 0;
  const high = finite.length ? Math.max(...finite) : 1;
  const pad = high > low ? 0 : Math.max(Math.abs(low) * 1e-9, 1e-300);
  mapper.low = low - pad;
  mapper.high = high + pad;
  colorbar.title = metric_label;
  labels(heat_x, xa, heat_x_index);
  labels(heat_y, sa, heat_y_index);
  heat_fig.title.text = `${metric_label} over ${xa.name} and ${sa.name}` + (where ? `; ${where}` : "");
}
note.text = notes.join("; ");
