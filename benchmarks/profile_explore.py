"""Where the explorer's update latency goes: the server's share, the page's, what is sent.

    python benchmarks/profile_explore.py [--drags 12]

Starts ``cranedyn explore`` on the QD-300t/31m move and drags the cable-length and max-speed
sliders in Debian's headless chromium, as ``bench_explore.py`` does. For each drag it splits
the latency (``pointerup`` to the frame after the new readouts) at the first PATCH-DOC
message the page receives: before it, the event's way to the server, the run and the
message's way back (the server's share); after it, handling the messages and redrawing (the
page's share). It counts the PATCH-DOC messages and the bytes received up to the redraw, and
reads the page's main-thread time from chromium's performance metrics (CDP
``Performance.getMetrics``: all tasks, and of them script, layout and style) from just
before the drag to 150 ms after the redraw, the drag's own handling included. Prints the
medians and the load average.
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

#: records every websocket message the page receives: (time, bytes, is a PATCH-DOC header)
FRAME_PROBE = """
window.__frames = [];
const NativeSocket = window.WebSocket;
window.WebSocket = function (...args) {
  const socket = new NativeSocket(...args);
  socket.addEventListener("message", (e) => {
    const text = typeof e.data === "string";
    const size = text ? e.data.length : (e.data.byteLength || e.data.size || 0);
    window.__frames.push([performance.now(), size, text && e.data.includes('"PATCH-DOC"')]);
  });
  return socket;
};
window.WebSocket.prototype = NativeSocket.prototype;
Object.assign(window.WebSocket, NativeSocket);
"""

METRICS = ("TaskDuration", "ScriptDuration", "LayoutDuration", "RecalcStyleDuration")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--drags", type=int, default=12)
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    rows = []
    load = [os.getloadavg()[0]]
    with explorer_server() as url, sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        page = browser.new_page(viewport={"width": 1400, "height": 1240})
        page.add_init_script(FRAME_PROBE)
        page.goto(url)
        wait_for_explorer(page)
        page.evaluate(LATENCY_PROBE)
        cdp = page.context.new_cdp_session(page)
        cdp.send("Performance.enable")

        def metrics() -> dict[str, float]:
            got = cdp.send("Performance.getMetrics")["metrics"]
            return {m["name"]: 1e3 * m["value"] for m in got if m["name"] in METRICS}

        for k in range(args.drags):
            page.wait_for_timeout(200)
            page.evaluate("() => { window.__frames = []; }")
            before = metrics()
            control = ("cable_length", "max_speed")[k % 2]
            dx = (30, -24, -30, 24)[k % 4]  # each slider back and forth, as bench_explore.py
            latency = drag_slider(page, control, dx)
            page.wait_for_timeout(150)
            after = metrics()
            probe = "() => [window.__latency.release, window.__latency.drawn]"
            release, drawn = page.evaluate(probe)
            frames = [f for f in page.evaluate("() => window.__frames") if release <= f[0]]
            shown = [f for f in frames if f[0] <= drawn]
            patches = [f[0] for f in shown if f[2]]
            first = patches[0] if patches else drawn
            rows.append(
                {
                    "latency": latency,
                    "server": first - release,
                    "page": drawn - first,
                    "patches": len(patches),
                    "kB": sum(f[1] for f in shown) / 1e3,
                }
                | {name: after[name] - before[name] for name in METRICS}
            )
        browser.close()
    load.append(os.getloadavg()[0])
    for row in rows:
        print(
            f"  {row['latency']:6.1f} ms = server {row['server']:5.1f} + page {row['page']:5.1f}"
            f"; {row['patches']} PATCH-DOC, {row['kB']:.1f} kB; main thread "
            f"{row['TaskDuration']:.0f} ms (script {row['ScriptDuration']:.0f})"
        )

    def median(key: str) -> float:
        return statistics.median(row[key] for row in rows)

    print(
        f"{len(rows)} drags, medians: latency {median('latency'):.0f} ms (worst "
        f"{max(r['latency'] for r in rows):.0f}) = server {median('server'):.0f} + page "
        f"{median('page'):.0f}; {median('patches'):.0f} PATCH-DOC, {median('kB'):.1f} kB a run; "
        f"page main thread {median('TaskDuration'):.0f} ms (script {median('ScriptDuration'):.0f}, "
        f"style {median('RecalcStyleDuration'):.0f}, layout {median('LayoutDuration'):.0f}); "
        f"load average {load[0]:.2f}-{load[1]:.2f} on {os.cpu_count()} cores"
    )


if __name__ == "__main__":
    main()
