"""Helpers of the browser tests: Debian's chromium driven by Playwright, never a download.

The tests run when ``/usr/bin/chromium`` and the ``playwright`` package are there (``.ci/run``
installs chromium); elsewhere they are skipped locally and fail on CI (``CI`` set), so CI
cannot pass without running them. ``-m 'not browser'`` skips them on purpose.
"""

from __future__ import annotations

import ipaddress
import os
import re
import shutil
import subprocess
import sys
from contextlib import contextmanager
from pathlib import Path
from urllib.parse import urlsplit

import pytest

CHROMIUM = "/usr/bin/chromium"
#: a quiet headless chromium: no GPU, and none of the background calls home
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]
#: schemes of requests that never leave the page (object URLs of a download, inline data)
LOCAL_SCHEMES = ("blob", "data", "about", "file")


def require_browser() -> None:
    """Skip (locally) or fail (on CI) when chromium or Playwright is missing."""
    problems = []
    if not (Path(CHROMIUM).exists() or shutil.which("chromium")):
        problems.append(f"{CHROMIUM} is missing (apt-get install chromium)")
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        problems.append("the playwright package is missing (pip install '.[test]')")
    if problems:
        message = "; ".join(problems)
        if os.environ.get("CI"):
            pytest.fail(f"browser tests cannot run on CI: {message}")
        pytest.skip(message)


def is_loopback(url: str) -> bool:
    """Whether a request URL stays on this machine (a loopback host, or a local scheme)."""
    parts = urlsplit(url)
    if parts.scheme in LOCAL_SCHEMES:
        return True
    host = parts.hostname or ""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def not_blank(png: bytes) -> tuple[int, float]:
    """(distinct colours, grey-level standard deviation) of a screenshot."""
    import io

    import numpy as np
    from PIL import Image

    image = Image.open(io.BytesIO(png)).convert("RGB")
    pixels = np.asarray(image).reshape(-1, 3)
    colours = len(np.unique(pixels[:: max(1, len(pixels) // 200_000)], axis=0))
    return colours, float(pixels.mean(axis=1).std())


#: in-page probe: time from the last pointer release to the frame after the readouts change
LATENCY_PROBE = """() => {
  const readouts = Bokeh.documents[0].get_model_by_name("readouts");
  const probe = {release: null, drawn: null, text: readouts.text};
  window.__latency = probe;
  window.addEventListener("pointerup", () => {
    probe.release = performance.now(); probe.drawn = null; probe.text = readouts.text;
  }, true);
  const watch = () => {
    if (probe.release !== null && probe.drawn === null && readouts.text !== probe.text) {
      probe.text = readouts.text;
      requestAnimationFrame(() => { probe.drawn = performance.now(); });
    }
    requestAnimationFrame(watch);
  };
  requestAnimationFrame(watch);
}"""


def wait_for_explorer(page, timeout_ms: float = 90_000) -> None:
    """Wait until the explorer page shows its first run."""
    page.wait_for_function(
        "() => window.Bokeh && Bokeh.documents.length > 0 && "
        "Bokeh.documents[0].get_model_by_name('readouts').text.includes('data-run')",
        timeout=timeout_ms,
    )


def drag_slider(page, control: str, dx: float) -> float:
    """Drag a slider's handle by ``dx`` pixels, wait for the redraw; the latency (ms)."""
    value = f"() => Bokeh.documents[0].get_model_by_name('{control}').value"
    before = page.evaluate(value)
    handle = page.locator(f".cd-{control} .noUi-handle")
    box = handle.bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(x, y)
    page.mouse.down()
    page.mouse.move(x + dx, y, steps=4)
    page.mouse.up()
    assert page.evaluate(value) != before, f"the drag did not move {control} from {before}"
    page.wait_for_function("() => window.__latency.drawn !== null", timeout=60_000)
    return page.evaluate("() => window.__latency.drawn - window.__latency.release")


def run_shown(page) -> int:
    """The number of the run the page shows (0 before the first)."""
    return page.evaluate(
        "() => Number((Bokeh.documents[0].get_model_by_name('readouts').text"
        '.match(/data-run="(\\d+)"/) || [0, 0])[1])'
    )


def wait_for_run(page, after: int, error: str = "", timeout_ms: float = 60_000) -> None:
    """Wait until the page shows a run newer than ``after``, or an error other than
    ``error`` (the one shown before the change)."""
    page.wait_for_function(
        """([after, error]) => {
          const doc = Bokeh.documents[0];
          const match = doc.get_model_by_name('readouts').text.match(/data-run="(\\d+)"/);
          const shown = doc.get_model_by_name('error').text;
          return (match && Number(match[1]) > after)
            || (shown.startsWith('error:') && shown !== error);
        }""",
        arg=[after, error],
        timeout=timeout_ms,
    )


@contextmanager
def explorer_server(*scenario: str, stderr=subprocess.DEVNULL):
    """``cranedyn explore [SCENARIO]`` on a free loopback port; yields the URL it prints on the
    first line of stdout, and stops the server on exit."""
    with subprocess.Popen(
        [sys.executable, "-m", "cranedyn", "explore", *scenario, "--port", "0", "--no-browser"],
        stdout=subprocess.PIPE,
        stderr=stderr,
        text=True,
    ) as process:
        try:
            line = process.stdout.readline()
            match = re.search(r"http://127\.0\.0\.1:\d+/", line)
            if match is None:
                raise RuntimeError(f"cranedyn explore printed no URL on stdout: {line!r}")
            yield match.group(0)
        finally:
            process.terminate()
            process.wait(timeout=20)
