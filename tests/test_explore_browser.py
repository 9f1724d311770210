"""The explorer and the sweep page in a real browser (Debian's chromium, driven by Playwright).

The explorer test plays a user: it starts ``cranedyn explore`` on a free loopback port, drags
the cable-length and max-speed sliders, and checks that what the page shows is what
``cranedyn run --json`` gives on the scenario the page exports (downloaded, and through the
copied command). It measures the update latency from the slider's release to the first frame
showing the new readouts and reports it at the end of the session (no assertion on time: the
machine is shared). The sweep test opens the HTML file of ``cranedyn sweep-explore`` from disk.

Screenshots go to the test's temporary folder; with ``CRANEDYN_SCREENSHOT_DIR=docs/images``
they are also written there (the README's pictures).
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from contextlib import contextmanager
from pathlib import Path

import pytest
from browser import (
    CHROMIUM,
    CHROMIUM_ARGS,
    LATENCY_PROBE,
    drag_slider,
    explorer_server,
    is_loopback,
    not_blank,
    require_browser,
    run_shown,
    wait_for_explorer,
    wait_for_run,
)
from test_cli_errors import cli

pytestmark = pytest.mark.browser

#: explorer update latencies measured in this pytest run (ms), reported in the terminal summary
LATENCIES: list[float] = []


def _screenshot_dirs(tmp_path: Path) -> list[Path]:
    extra = os.environ.get("CRANEDYN_SCREENSHOT_DIR")
    return [tmp_path] + ([Path(extra)] if extra else [])


@pytest.fixture(scope="module")
def chromium():
    require_browser()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        yield browser
        browser.close()


@contextmanager
def _explore(tmp_path: Path, *scenario: str):
    """The explorer's URL, its stderr in ``explore.log`` of the test's folder."""
    with (tmp_path / "explore.log").open("w") as stderr:
        with explorer_server(*scenario, stderr=stderr) as url:
            yield url


@pytest.fixture
def explorer_url(tmp_path):
    """The explorer on the default scenario (the QD-300t/31m move)."""
    with _explore(tmp_path) as url:
        yield url


def _run_json(path: Path) -> tuple[dict, str]:
    """The summary ``cranedyn run --json`` prints, and its stderr (the resonance warning)."""
    out = subprocess.run(
        [sys.executable, "-m", "cranedyn", "run", str(path), "--json"],
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(out.stdout), out.stderr


def _readouts(page) -> dict[str, tuple[str, str]]:
    """``{summary key: (shown text, exact value)}`` of the readouts table."""
    cells = page.locator("td[data-key]")
    return {
        cells.nth(i).get_attribute("data-key"): (
            cells.nth(i).inner_text().strip(),
            cells.nth(i).get_attribute("data-value"),
        )
        for i in range(cells.count())
    }


def _first_number(text: str) -> str:
    return re.search(r"-?\d+(\.\d+)?(e[-+]?\d+)?", text).group(0)


#: summary key -> factor from SI to the unit the page shows
SHOWN = {
    "max_midspan_deflection_m": 1e3,  # mm
    "max_trolley_deflection_m": 1e3,  # mm
    "dynamic_amplification_factor": 1.0,
    "deflection_ratio": 1.0,
    "max_abs_swing_angle_rad": 1.0,
    "residual_swing_amplitude_rad": 1.0,
    "max_wheel_load_N": 1e-3,  # kN
}


def _check_against_run(shown: dict, summary: dict) -> None:
    for key, factor in SHOWN.items():
        text, value = shown[key]
        # the exact number behind the text is the summary's, to the last bit
        assert float(value) == summary[key], key
        # the text shows it to 5 significant digits (34.644 mm, not 35 mm)
        number = _first_number(text)
        assert float(number) == float(f"{summary[key] * factor:.5g}"), (key, text)
        digits = len(number.lstrip("-").replace(".", "").lstrip("0"))
        assert digits >= 4 or float(number) == float(f"{summary[key] * factor:.3g}"), text


def test_explorer_in_chromium(chromium, explorer_url, tmp_path):
    context = chromium.new_context(viewport={"width": 1400, "height": 1240}, accept_downloads=True)
    context.grant_permissions(["clipboard-read", "clipboard-write"], origin=explorer_url)
    requests: list[str] = []
    context.on("request", lambda request: requests.append(request.url))
    page = context.new_page()
    page.on("websocket", lambda ws: requests.append(ws.url))
    page.goto(explorer_url)
    wait_for_explorer(page)
    first = _readouts(page)
    page.evaluate(LATENCY_PROBE)
    latencies = [drag_slider(page, "cable_length", 40), drag_slider(page, "max_speed", 30)]
    LATENCIES.extend(latencies)
    moved = _readouts(page)
    assert moved["max_midspan_deflection_m"] != first["max_midspan_deflection_m"]

    # the downloaded scenario holds the moved values and gives the numbers on screen
    with page.expect_download() as download:
        page.get_by_text("download the scenario (TOML)").click()
    exported = tmp_path / download.value.suggested_filename
    download.value.save_as(exported)
    assert exported.name == "qd300t31m-explore.toml"
    import tomllib

    scenario = tomllib.loads(exported.read_text())
    assert scenario["payload"]["cable_length"] != 10.0
    assert scenario["motion"]["max_speed"] != 0.4167
    summary, stderr = _run_json(exported)
    _check_against_run(moved, summary)
    # the resonance readout is what cranedyn run warns (or says there is no warning)
    resonance = moved["resonance"][0]
    # (the run's own warnings, e.g. dt_too_coarse_modes, are lines of their own)
    warned = [line for line in stderr.splitlines() if line.startswith("warning: cable")]
    assert resonance == warned[0] if warned else resonance.startswith("none")

    # the copied command runs the same scenario with no file around
    page.get_by_text("copy the cranedyn run command").click()
    command = page.evaluate("() => navigator.clipboard.readText()")
    assert command.startswith("cranedyn run /dev/stdin --json")
    bin_dir = Path(sys.executable).parent
    env = dict(os.environ, PATH=f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}")
    copied = subprocess.run(
        ["bash", "-c", command], capture_output=True, text=True, check=True, env=env
    )
    assert json.loads(copied.stdout) == summary

    png = page.screenshot()
    colours, spread = not_blank(png)
    assert colours > 100 and spread > 10, (colours, spread)
    for folder in _screenshot_dirs(tmp_path):
        folder.mkdir(parents=True, exist_ok=True)
        (folder / "explore.png").write_bytes(png)

    # an impossible move: the error in one line on the page, the last good result kept
    handle = page.locator(".cd-distance .noUi-handle").bounding_box()
    page.mouse.move(handle["x"] + handle["width"] / 2, handle["y"] + handle["height"] / 2)
    page.mouse.down()
    page.mouse.move(0, handle["y"] + handle["height"] / 2, steps=4)
    page.mouse.up()
    page.wait_for_function(
        "() => Bokeh.documents[0].get_model_by_name('error').text.startsWith('error:')",
        timeout=60_000,
    )
    message = page.evaluate("() => Bokeh.documents[0].get_model_by_name('error').text")
    assert message.startswith("error: motion.distance = ")
    assert message.endswith("(showing the last good result)")
    assert "\n" not in message and "Traceback" not in message
    assert page.get_by_text(message).is_visible()
    assert _readouts(page) == moved

    page.close()
    context.close()
    outside = sorted({url for url in requests if not is_loopback(url)})
    assert not outside, f"requests left the loopback address: {outside}"
    assert any(url.startswith("ws://127.0.0.1") for url in requests)  # the live connection


def _pick(page, control: str, label: str) -> None:
    """Choose ``label`` in a drop-down and wait until the page shows its run (or error)."""
    run, error = run_shown(page), _error(page)
    page.locator(f".cd-{control} select").select_option(label=label)
    wait_for_run(page, run, error)


def _error(page) -> str:
    return page.evaluate("() => Bokeh.documents[0].get_model_by_name('error').text")


def test_profile_switches_away_from_a_table_and_back(chromium, tmp_path):
    """Opened on a table move, every other profile runs, and the table comes back as it was."""
    from cranedyn.explore.controls import PROFILE_LABELS
    from cranedyn.paper.studies import example_path

    labels = PROFILE_LABELS | {"table": "table (from the scenario)"}
    with _explore(tmp_path, str(example_path("table_move.toml"))) as url:
        context = chromium.new_context(viewport={"width": 1400, "height": 1240})
        page = context.new_page()
        page.goto(url)
        wait_for_explorer(page)
        assert _error(page) == ""
        table = _readouts(page)
        for profile in ("constant", "scurve", "uniform", "sine", "table"):
            _pick(page, "profile", labels[profile])
            assert _error(page) == "", (profile, _error(page))
            command = page.evaluate(
                "() => Bokeh.documents[0].get_model_by_name('run_command').text"
            )
            assert f'profile = "{profile}"' in command
            table_keys = re.findall(r"^(file|times|positions|spline) = ", command, re.M)
            assert bool(table_keys) == (profile == "table"), command
        # back on the table: the numbers of the first run (the run time aside)
        back = _readouts(page)
        del back["run_time"], table["run_time"]
        assert back == table
        # a combination the schema refuses: one line on the page, the last result kept
        _pick(page, "shaper", "ZV")
        assert _error(page) == ""
        _pick(page, "profile", "uniform")
        assert _error(page).startswith("error: motion.shaper = 'zv' is not allowed")
        assert page.get_by_text(_error(page)).is_visible()
        context.close()


@pytest.fixture(scope="module")
def sweep_store(tmp_path_factory):
    """A finished 2 x 2 x 2 sweep of short, coarse runs, on an in-process dask cluster."""
    import logging

    from distributed import Client, LocalCluster
    from sweep_helpers import sweep_dict

    from cranedyn.sweep.run import run_sweep
    from cranedyn.sweep.spec import load_sweep

    sweep = load_sweep(
        sweep_dict(
            {
                "payload.mass": [100000.0, 300000.0],
                "payload.cable_length": [4.0, 12.0],
                "motion.profile": ["constant", "sine"],
            }
        )
    )
    store = tmp_path_factory.mktemp("sweep") / "study.zarr"
    with (
        LocalCluster(
            n_workers=1,
            threads_per_worker=1,
            processes=False,
            dashboard_address=":0",
            silence_logs=logging.CRITICAL,
        ) as cluster,
        Client(cluster) as client,
    ):
        report = run_sweep(sweep, store, client=client, progress=False)
    assert report.done == 8
    return store


def _plotted(page, source: str, column: str) -> list[float]:
    return page.evaluate(
        f"() => Array.from(Bokeh.documents[0].get_model_by_name('{source}').data.{column})"
    )


def test_sweep_page_from_disk(chromium, sweep_store, tmp_path, capsys):
    from cranedyn.sweep.store import open_sweep, summary_table

    page_file = tmp_path / "explorer.html"
    code, out, err = cli(capsys, "sweep-explore", sweep_store, "-o", page_file)
    assert code == 0 and str(page_file) in out, err
    table = summary_table(open_sweep(sweep_store).load())

    def expected(metric: str, **fixed) -> list[float]:
        """The metric over payload.mass, one line per cable length (the page's order)."""
        rows = table
        for key, value in fixed.items():
            rows = rows[rows[key] == value]
        rows = rows.sort_values(["payload.cable_length", "payload.mass"])
        return [float(v) for v in rows[metric]]

    context = chromium.new_context(viewport={"width": 1200, "height": 620})
    requests: list[str] = []
    context.on("request", lambda request: requests.append(request.url))
    page = context.new_page()
    page.goto(page_file.as_uri())
    page.wait_for_function(
        "() => window.Bokeh && Bokeh.documents.length > 0 && "
        "Bokeh.documents[0].get_model_by_name('points').data.y.length > 0",
        timeout=60_000,
    )
    # first view: the deflection over the mass, a line per cable length, constant profile
    deflection = expected("max_midspan_deflection_m", **{"motion.profile": "constant"})
    assert _plotted(page, "points", "y") == deflection
    page.locator(".cd-metric select").select_option(label="max_abs_swing_angle_rad (rad)")
    swing = expected("max_abs_swing_angle_rad", **{"motion.profile": "constant"})
    page.wait_for_function(
        "(y) => Bokeh.documents[0].get_model_by_name('points').data.y[0] === y", arg=swing[0]
    )
    assert _plotted(page, "points", "y") == swing != deflection
    # a fixed value of the third axis: the sine profile's cases
    page.locator(".cd-fixed-2 select").select_option(label="sine")
    sine = expected("max_abs_swing_angle_rad", **{"motion.profile": "sine"})
    page.wait_for_function(
        "(y) => Bokeh.documents[0].get_model_by_name('points').data.y[0] === y", arg=sine[0]
    )
    assert _plotted(page, "points", "y") == sine
    # two axes as a heatmap: every cell of the sine cases, hover on
    page.locator(".cd-mode select").select_option(label="a heatmap")
    page.wait_for_function(
        "() => Bokeh.documents[0].get_model_by_name('heatmap_plot').visible === true"
    )
    assert sorted(_plotted(page, "cells", "value")) == sorted(sine)
    # hover the bottom-left cell (the lightest payload on the shortest cable): its case
    box = page.locator(".cd-heatmap").bounding_box()
    page.mouse.move(box["x"] + 0.3 * box["width"], box["y"] + 0.75 * box["height"])
    rows = table[(table["motion.profile"] == "sine") & (table["payload.mass"] == 100000.0)]
    value = float(rows[rows["payload.cable_length"] == 4.0]["max_abs_swing_angle_rad"].iloc[0])
    shown = page.evaluate("(v) => Number(v).toPrecision(6)", value)
    page.get_by_text(shown, exact=True).wait_for(timeout=30_000)
    assert page.get_by_text("payload.cable_length:").is_visible()
    png = page.screenshot()
    colours, spread = not_blank(png)
    assert colours > 50 and spread > 10, (colours, spread)
    for folder in _screenshot_dirs(tmp_path):
        (folder / "sweep_explore.png").write_bytes(png)
    context.close()
    assert all(url.startswith("file://") for url in requests), requests
