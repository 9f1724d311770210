"""The live explorer: a Bokeh server application, one :class:`Explorer` per browser tab.

Why Bokeh server and not Panel: the page needs a handful of widgets, five plots and two
buttons, all of which Bokeh has; Panel would add a second layer (and its own templates and
extension resources) on top of the same Bokeh document. Bokeh alone serves BokehJS and its CSS
from its own ``/static/`` route, so the page loads nothing from the internet, and the same
library writes the self-contained HTML of ``cranedyn sweep-explore``.

Every change of a control submits a run to a :class:`~.runner.LatestRunner`: the run happens
on a worker thread, a newer change supersedes it (never queued behind it), and the finished
run is drawn on the server's event loop with one document update.
"""

from __future__ import annotations

import logging
import math
import time
from functools import partial
from pathlib import Path

import numpy as np

from ..errors import CranedynError
from .batch import one_message
from .controls import ChoiceControl, build_scenario, controls_for
from .decimate import envelope_rows
from .readouts import number, readouts, readouts_html
from .runner import LatestRunner, Superseded

log = logging.getLogger(__name__)

#: points along the girder for the deflected shape
SHAPE_POINTS = 101
#: width and height (pixels) of each time plot; the rows sent follow the width
PLOT_WIDTH, PLOT_HEIGHT = 460, 250
#: the time histories the plots draw: column name -> (history, factor to the shown unit)
HISTORY_COLUMNS = {
    "midspan": ("midspan_deflection", 1e3),  # mm
    "trolley": ("trolley_deflection", 1e3),  # mm
    "theta": ("swing_angle", 1.0),  # rad
    "rate": ("swing_rate", 1.0),  # rad/s
    "wheel": ("wheel_load", 1e-3),  # kN
}
#: seconds before the first progress update of a run (a quicker run shows none: a status
#: line would cost the page a relayout), and between the next ones
PROGRESS_EVERY = 0.5

# The command holds the scenario between its first line and its closing "TOML" line.
_DOWNLOAD_JS = """
const lines = source.text.split("\\n");
const toml = lines.slice(1, lines.length - 2).join("\\n") + "\\n";
const blob = new Blob([toml], {type: "application/toml"});
const link = document.createElement("a");
link.href = URL.createObjectURL(blob);
link.download = filename;
document.body.appendChild(link);
link.click();
link.remove();
setTimeout(() => URL.revokeObjectURL(link.href), 1000);
"""

_COPY_JS = """
const text = source.text;
const fallback = () => {
  const area = document.createElement("textarea");
  area.value = text;
  document.body.appendChild(area);
  area.select();
  document.execCommand("copy");
  area.remove();
};
if (navigator.clipboard && window.isSecureContext) {
  navigator.clipboard.writeText(text).catch(fallback);
} else {
  fallback();
}
button.label = "copied: cranedyn run command";
setTimeout(() => { button.label = "copy the cranedyn run command"; }, 1500);
"""


def run_command(toml_text: str) -> str:
    """A shell command (POSIX sh) that runs the scenario ``toml_text`` with no file around."""
    return f"cranedyn run /dev/stdin --json <<'TOML'\n{toml_text.rstrip()}\nTOML\n"


def _decimals(step: float, value: float | None) -> int:
    """Decimals to show a slider value: those of the step, or of the value (up to 6)."""
    places = max(0, -math.floor(math.log10(step)))
    if value is not None and value != 0:
        for extra in range(places, 7):
            if abs(round(value, extra) - value) <= 1e-9 * abs(value):
                return max(places, extra)
        return 6
    return places


class Explorer:
    """The widgets, plots and runner of one browser session.

    Parameters
    ----------
    doc : bokeh.document.Document
    base : Scenario
        The starting scenario (the controls start at its values).
    download_name : str
        File name offered when the scenario is downloaded.
    """

    def __init__(self, doc, base, download_name: str = "scenario.toml"):
        from bokeh.layouts import column, row
        from bokeh.models import Button, CustomJS, Div, PreText, TabPanel, Tabs

        self.doc = doc
        self.base = base.to_dict()
        self.controls = controls_for(base)
        self.runner = LatestRunner()
        self.runs = 0
        self.shown = None  # the displayed run: dict with result, girder, scales
        self.widgets = {c.name: self._widget(c) for c in self.controls}
        # Every model changed by a run is one message to the page, and the page redraws
        # after each: a run changes as few models as it can (status and error stay empty).
        self.status = Div(name="status", text="starting…", width=900)
        self.error = Div(name="error", text="", width=900, styles={"color": "#b00020"})
        self.readouts = Div(name="readouts", text="", width=900)
        self.command = PreText(name="run_command", text="", width=900)
        download = Button(label="download the scenario (TOML)", name="download", width=280)
        download.js_on_click(
            CustomJS(args={"source": self.command, "filename": download_name}, code=_DOWNLOAD_JS)
        )
        copy = Button(label="copy the cranedyn run command", name="copy", width=280)
        copy.js_on_click(CustomJS(args={"source": self.command, "button": copy}, code=_COPY_JS))
        plots, self.time_slider = self._plots()
        exported = column(
            Div(
                text="<b>the equivalent command</b> (POSIX shell; prints the summary as JSON); "
                "between its first and last line, the scenario of the numbers on screen:"
            ),
            self.command,
        )
        tabs = Tabs(
            tabs=[
                TabPanel(child=plots, title="plots"),
                TabPanel(child=exported, title="scenario and command"),
            ]
        )
        side = column(
            Div(text="<h2 style='margin:0'>cranedyn explore</h2>"),
            *self.widgets.values(),
            download,
            copy,
            width=300,
        )
        main = column(self.status, self.error, self.readouts, tabs)
        doc.add_root(row(side, main))
        doc.title = "cranedyn explore"
        doc.on_session_destroyed(lambda context: self.runner.close(timeout=0))
        self.request()

    # -- widgets ---------------------------------------------------------------------------
    def _widget(self, control):
        from bokeh.models import NumericInput, Select, Slider, Spinner

        common = {
            "title": control.title,
            "value": control.value,
            "name": control.name,
            "css_classes": [f"cd-{control.name}"],
            "width": 280,
        }
        # a slider runs when released, not on every pixel of a drag; the others on a change
        event = "value"
        if isinstance(control, ChoiceControl):
            widget = Select(options=list(control.options), **common)
        elif control.integer:
            widget = Spinner(low=control.start, high=control.end, step=control.step, **common)
        elif control.optional:
            widget = NumericInput(mode="float", placeholder=f"empty: {control.empty}", **common)
        else:
            places = _decimals(control.step, control.value)
            number_format = "0[.]" + "0" * places if places else "0"
            widget = Slider(start=control.start, end=control.end, step=control.step,
                            format=number_format, **common)  # fmt: skip
            event = "value_throttled"
        widget.on_change(event, self._changed)
        return widget

    def values(self) -> dict:
        """The shown value of every control, by control name."""
        return {name: widget.value for name, widget in self.widgets.items()}

    def _changed(self, attr, old, new) -> None:
        self.request()

    # -- running ---------------------------------------------------------------------------
    def request(self) -> None:
        """Submit a run of the controls' scenario (superseding any earlier one).

        The status says "running" only from the first progress report, half a second into a
        run: a quick run is drawn before that, and a page relayout meanwhile would slow it.
        """
        self.runner.submit(partial(self._job, self.values()))

    def _push(self, method, *args) -> None:
        self.doc.add_next_tick_callback(partial(method, *args))

    def _job(self, values: dict, check) -> None:
        """Worker thread: build, validate and run; hand the outcome to the event loop."""
        from ..model.girder import ModalGirder
        from ..solve.simulate import simulate
        from ..viz.animate import drawing_scales

        last = [time.perf_counter()]

        def progress(done: int, total: int) -> None:
            check()  # ends a superseded run here, at its next chunk of steps
            now = time.perf_counter()
            if now - last[0] >= PROGRESS_EVERY and done < total:
                last[0] = now
                self._push(self._show_progress, done / max(total, 1))

        try:
            scenario = build_scenario(self.base, values, self.controls)
            check()
            started = time.perf_counter()
            result = simulate(scenario, progress=progress)
            elapsed = time.perf_counter() - started
            summary = result.summary()
            rows = readouts(summary, scenario, elapsed)
        except Superseded:
            raise
        except CranedynError as exc:
            check()
            self._push(self._show_error, " ".join(str(exc).split()))
            return
        except Exception as exc:  # a bug: say so in the page rather than go silent
            log.exception("explorer run failed")
            check()
            self._push(self._show_error, f"unexpected error: {type(exc).__name__}: {exc}")
            return
        histories = plotted_histories(result)
        girder = ModalGirder.from_scenario(scenario)
        x = np.linspace(0.0, scenario.girder.length, SHAPE_POINTS)
        scale, swing_scale = drawing_scales(result, girder, x)
        toml_text = scenario.to_toml()
        shown = {
            "result": result,
            "histories": histories,
            "summary": summary,
            "girder": girder,
            "x": x,
            "scale": scale,
            "swing_scale": swing_scale,
            "readouts": rows,
            "toml": toml_text,
        }
        check()
        self._push(self._show_result, shown)

    # -- drawing (event loop) --------------------------------------------------------------
    def _show_progress(self, fraction: float) -> None:
        self.status.text = f"running… {100 * fraction:.0f} %"

    def _show_error(self, message: str) -> None:
        kept = " (showing the last good result)" if self.shown is not None else ""
        with one_message(self.doc):
            self.error.text = f"error: {message}{kept}"
            self.status.text = "error: the last change was not run"

    def _show_result(self, shown: dict) -> None:
        with one_message(self.doc):
            self.runs += 1
            self.shown = shown
            result = shown["result"]
            self.histories.data = shown["histories"]
            self.time_slider.end = float(result.time[-1])
            at = float(shown["summary"]["time_of_max_midspan_deflection_s"])
            if self.time_slider.value != at:
                self.time_slider.value = at  # its callback draws the shape
            else:
                self._draw_shape(at)
            self.command.text = run_command(shown["toml"])
            self.error.text = ""
            self.status.text = ""
            superseded = self.runner.superseded
            status = (
                f"run {self.runs}"
                + (f" ({superseded} superseded run(s) dropped)" if superseded else "")
                + f"; time histories every {result.scenario.simulation.output_every} step(s)"
                + f", {len(shown['histories']['t'])} of {len(result.time)} rows drawn"
            )
            self.readouts.text = (
                f'<div data-run="{self.runs}"><p style="margin:0;color:#555555">{status}</p>'
                + readouts_html(shown["readouts"])
                + "</div>"
            )

    def _draw_shape(self, t: float) -> None:
        shown = self.shown
        if shown is None:
            return
        result, girder, x = shown["result"], shown["girder"], shown["x"]
        scenario = result.scenario
        k = int(np.clip(np.searchsorted(result.time, t), 0, len(result.time) - 1))
        q = result.modal_coordinates[k]
        scale, swing_scale = shown["scale"], shown["swing_scale"]
        w = girder.deflection(q, x)
        self.shape.data = {"x": x, "y": -scale * w}
        xc = float(result.trolley_position[k])
        on_span = 0.0 <= xc <= scenario.girder.length
        yc = -scale * float(girder.deflection(q, xc)) if on_span else 0.0
        theta = float(result.swing_angle[k]) * swing_scale
        l = scenario.payload.cable_length
        xp, yp = xc + l * math.sin(theta), yc - l * math.cos(theta)
        self.bodies.data = dict(self.bodies.data, x=[xc, xp], y=[yc, yp])
        self.now.data = {
            "t": [float(result.time[k])],
            "theta": [float(result.swing_angle[k])],
            "rate": [float(result.swing_rate[k])],
        }
        swing = f", swing angle drawn ×{swing_scale:g}" if swing_scale != 1 else ""
        # a label inside the plot, not its title: a new title text would make the page lay
        # out the whole document again, a label is only repainted
        self.shape_label.text = (
            f"t = {number(float(result.time[k]), unit='s')} "
            f"(deflection drawn ×{scale:g}{swing}); midspan deflection "
            f"{number(float(result.midspan_deflection[k]), 1e3, 'mm')}"
        )
        margin = 0.06 * scenario.girder.length
        left, top = -margin, 0.12 * scenario.girder.length
        self.shape_figure.x_range.update(start=left, end=scenario.girder.length + margin)
        self.shape_figure.y_range.update(start=-1.15 * l - 0.05 * scenario.girder.length, end=top)
        self.shape_label.update(x=left, y=top)

    # -- plots -----------------------------------------------------------------------------
    def _plots(self):
        from bokeh.layouts import column, gridplot
        from bokeh.models import ColumnDataSource, HoverTool, Label, Range1d, Slider
        from bokeh.plotting import figure

        empty = {"t": [], "midspan": [], "trolley": [], "theta": [], "rate": [], "wheel": []}
        self.histories = ColumnDataSource(empty, name="histories")
        size = {"width": PLOT_WIDTH, "height": PLOT_HEIGHT}
        tools = "pan,box_zoom,wheel_zoom,reset,save"

        def time_figure(title: str, y_label: str, **extra):
            """A plot over the run's time, the same size as its neighbours."""
            return figure(
                title=title, x_axis_label="time t (s)", y_axis_label=y_label, tools=tools,
                **size, **extra,
            )  # fmt: skip

        deflection = time_figure(
            "girder deflection", "deflection (mm, downward +)", name="deflection_plot"
        )
        deflection.line("t", "midspan", source=self.histories, legend_label="midspan", line_width=2)
        deflection.line(
            "t",
            "trolley",
            source=self.histories,
            color="#d95f02",
            legend_label="under the trolley",
            line_dash="dashed",
        )
        deflection.legend.location = "bottom_center"
        wheel = time_figure("wheel load", "wheel load (kN)", x_range=deflection.x_range)
        wheel.line("t", "wheel", source=self.histories, color="#7570b3", line_width=2)
        swing = time_figure("swing angle", "swing angle θ (rad)", x_range=deflection.x_range)
        swing.line("t", "theta", source=self.histories, color="#1b9e77", line_width=2)
        phase = figure(
            title="swing phase plane",
            x_axis_label="swing angle θ (rad)",
            y_axis_label="swing rate dθ/dt (rad/s)",
            tools=tools,
            **size,
        )
        phase.line("theta", "rate", source=self.histories, color="#1b9e77")
        # the time the slider picks: a marker on the time plots and on the phase plane
        self.now = ColumnDataSource({"t": [], "theta": [], "rate": []}, name="now")
        phase.scatter("theta", "rate", source=self.now, size=9, color="#e7298a")
        for fig, fields in (
            (deflection, ("midspan", "trolley")),
            (wheel, ("wheel",)),
            (swing, ("theta",)),
        ):
            fig.add_tools(
                HoverTool(
                    tooltips=[("t", "@t{0.000} s")] + [(f, f"@{f}{{0.00000}}") for f in fields]
                )
            )
        for fig in (deflection, wheel, swing):
            fig.vspan(x="t", source=self.now, line_color="#e7298a", line_width=1)
        shape = figure(
            title="deflected girder (exaggerated: the factor is in the top-left label)",
            x_axis_label="position along the girder x (m)",
            y_axis_label="height (m; deflection exaggerated)",
            width=940,
            height=300,
            x_range=Range1d(0, 1),
            y_range=Range1d(-1, 1),
            tools=tools,
            name="shape_plot",
        )
        self.shape = ColumnDataSource({"x": [], "y": []})
        # trolley and payload, the cable between them
        self.bodies = ColumnDataSource(
            {
                "x": [0.0, 0.0],
                "y": [0.0, 0.0],
                "part": ["trolley", "payload"],
                "marker": ["square", "circle"],
                "color": ["#d95f02", "#e7298a"],
                "size": [16, 18],
            },
            name="bodies",
        )
        length = self.base["girder"]["length"]
        shape.line(
            [0, length],
            [0, 0],
            color="#bbbbbb",
            line_dash="dashed",
            legend_label="undeformed girder",
        )
        shape.scatter([0, length], [0, 0], marker="triangle", size=14, color="black")
        shape.line("x", "y", source=self.shape, line_width=4, legend_label="deflected girder")
        shape.line("x", "y", source=self.bodies, color="#555555")
        shape.scatter(
            "x", "y", source=self.bodies, marker="marker", size="size", color="color",
            legend_field="part",
        )  # fmt: skip
        self.shape_label = Label(
            x=0.0, y=0.0, x_offset=6, y_offset=-6, text="", text_baseline="top",
            text_font_size="12px", name="shape_label",
        )  # fmt: skip
        shape.add_layout(self.shape_label)
        shape.legend.orientation = "horizontal"
        shape.add_layout(shape.legend[0], "above")  # the payload swings anywhere inside
        self.shape_figure = shape
        slider = Slider(
            title="time (s)",
            start=0.0,
            end=1.0,
            value=0.0,
            step=0.001,
            width=940,
            name="time_slider",
            format="0[.]000",
        )
        slider.on_change("value", lambda attr, old, new: self._draw_shape(new))
        grid = gridplot([[deflection, wheel], [swing, phase]], toolbar_location="right")
        return column(grid, shape, slider), slider


def plotted_histories(result) -> dict[str, np.ndarray]:
    """The columns of the plots' data source: the rows :func:`~.decimate.envelope_rows` keeps
    for the plots' width, in the shown units, as float32 (7 digits are more than a plot
    shows, and half the bytes of float64)."""
    h = result.histories
    values = {name: h[key] * factor for name, (key, factor) in HISTORY_COLUMNS.items()}
    rows = envelope_rows(result.time, list(values.values()), PLOT_WIDTH)
    return {"t": result.time[rows].astype(np.float32)} | {
        name: column[rows].astype(np.float32) for name, column in values.items()
    }


def make_document(base, download_name: str):
    """The Bokeh application handler: a fresh :class:`Explorer` for each session."""

    def modify(doc) -> None:
        Explorer(doc, base, download_name)

    return modify


def _check_address(host: str, port: int) -> None:
    """A one-line error for an address that cannot be listened on (port in use, unknown
    host), found with a socket of our own: tornado's binder leaks its socket on failure."""
    import socket

    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
        family, kind, proto, _, address = infos[0]
        with socket.socket(family, kind, proto) as probe:
            probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as tornado binds
            probe.bind(address)
    except OSError as exc:
        raise CranedynError(
            f"--port {port}: cannot listen on {host}:{port} ({exc.strerror or exc})"
        ) from None


def serve(
    scenario_path: Path | None,
    host: str = "127.0.0.1",
    port: int = 5006,
    open_browser: bool = True,
    echo=print,
) -> None:
    """Serve the explorer until interrupted; prints the URL first.

    Parameters
    ----------
    scenario_path : Path or None
        Scenario to start from (default: the representative QD-300t/31m move).
    host : str
        Address to listen on (default: loopback only).
    port : int
        TCP port; 0 picks a free one (the printed URL says which).
    open_browser : bool
        Open the page in the default web browser.
    echo : callable
        Prints a line (``typer.echo``).
    """
    from bokeh.application import Application
    from bokeh.application.handlers.function import FunctionHandler
    from bokeh.server.server import BaseServer
    from bokeh.server.tornado import BokehTornado
    from bokeh.server.util import bind_sockets
    from tornado.httpserver import HTTPServer
    from tornado.ioloop import IOLoop

    from ..paper.studies import example_path
    from ..scenario import load_scenario

    source = scenario_path if scenario_path is not None else example_path("qd300t31m.toml")
    base = load_scenario(source)
    download_name = f"{Path(source).stem}-explore.toml"
    _check_address(host, port)
    sockets, port = bind_sockets(host, port)
    origins = sorted({f"{host}:{port}", f"localhost:{port}", f"127.0.0.1:{port}"})
    application = Application(FunctionHandler(make_document(base, download_name)))
    tornado_app = BokehTornado({"/": application}, extra_websocket_origins=origins)
    http_server = HTTPServer(tornado_app)
    http_server.add_sockets(sockets)
    io_loop = IOLoop.current()
    server = BaseServer(io_loop, tornado_app, http_server)
    server.start()
    shown_host = f"[{host}]" if ":" in host else host
    url = f"http://{shown_host}:{port}/"
    echo(f"cranedyn explore: {url} (serving {source}; Ctrl+C stops)")
    if open_browser:
        import webbrowser

        io_loop.add_callback(webbrowser.open, url)
    try:
        io_loop.start()
    except KeyboardInterrupt:
        echo("stopped")
    finally:
        server.stop()
