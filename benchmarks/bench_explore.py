"""Update latency of ``cranedyn explore`` in a real browser: slider release to redrawn page.

    python benchmarks/bench_explore.py [--drags 12]

Starts the explorer on the representative QD-300t/31m move (70 s, dt = 1 ms, 10 modes) on a
free loopback port, opens it in Debian's headless chromium (Playwright, ``/usr/bin/chromium``),
and drags the cable-length and max-speed sliders in turn. Each latency runs from the
browser's ``pointerup`` to the animation frame after the readouts change (the plots and the
readouts arrive in one document update). Prints every latency, the median and the worst, the
run times the page reports, and the machine's load average. The browser test
(tests/test_explore_browser.py) measures the same for two drags on every test run.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from browser import (  # noqa: E402
    CHROMIUM,
    CHROMIUM_ARGS,
    LATENCY_PROBE,
    drag_slider,
    explorer_server,
    wait_for_explorer,
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--drags", type=int, default=12)
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    with explorer_server() as url, sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        page = browser.new_page(viewport={"width": 1400, "height": 1240})
        page.goto(url)
        wait_for_explorer(page)
        page.evaluate(LATENCY_PROBE)
        latencies, runs = [], []
        for k in range(args.drags):
            control = ("cable_length", "max_speed")[k % 2]
            dx = (30, -24, -30, 24)[k % 4]  # each slider back and forth
            latencies.append(drag_slider(page, control, dx))
            runs.append(page.locator("td[data-key=run_time]").inner_text())
        browser.close()
    for ms, run in zip(latencies, runs, strict=True):
        print(f"  {ms:7.1f} ms   (run: {run})")
    print(
        f"{len(latencies)} drags: median {statistics.median(latencies):.0f} ms, "
        f"worst {max(latencies):.0f} ms; load average {os.getloadavg()[0]:.2f} "
        f"on {os.cpu_count()} cores"
    )


if __name__ == "__main__":
    main()
