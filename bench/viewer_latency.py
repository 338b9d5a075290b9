#!/usr/bin/env python3
"""Latency of `dsr view` in a real browser (headless Chromium via Playwright).

Measures, on `examples/hydrogen.toml` at 512² (or --scene/--size):
* preview frames shown per second while the mouse drags across the image
  (a move every 16 ms, as a 60 Hz pointer sends them);
* the time from releasing the mouse to the final (anti-aliased) frame being
  shown in the page, and to the full-resolution one-ray-per-pixel frame;
* the time from an isovalue slider move (an `input` event, as while the
  slider is dragged) to its first (quarter-resolution) frame being shown;
  the cell classes of the new isovalue are computed in that time.

Needs `pip install playwright` and a Chromium (`apt-get install chromium`);
not part of the test suite (no timings in tests). Prints medians over
--runs repetitions.

    python3 bench/viewer_latency.py [--cli target/release/dsr] [--runs 7]
"""

from __future__ import annotations

import argparse
import shutil
import signal
import statistics
import subprocess
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

OBSERVE = """() => {
  window.shown = [];
  if (window.observing) return;
  window.observing = true;
  const v = document.getElementById('view');
  new MutationObserver(() => window.shown.push({ t: performance.now(), q: v.dataset.quality, s: v.dataset.stage,
    ms: +(document.getElementById('stats').textContent.match(/([0-9.]+) ms/) || [0, 0])[1] }))
    .observe(v, { attributes: true, attributeFilter: ['data-frame'] });
}"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cli", default=str(REPO / "target" / "release" / "dsr"))
    ap.add_argument("--scene", default=str(REPO / "examples" / "hydrogen.toml"))
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--chromium", default=shutil.which("chromium") or "chromium")
    a = ap.parse_args()
    from playwright.sync_api import sync_playwright

    proc = subprocess.Popen(
        [a.cli, "view", a.scene, "--port", "0", "--no-browser", "--width", str(a.size), "--height", str(a.size)],
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
    )
    url = proc.stdout.readline().strip()
    try:
        with sync_playwright() as p:
            b = p.chromium.launch(executable_path=a.chromium, args=["--no-sandbox"])
            page = b.new_page(viewport={"width": a.size + 400, "height": a.size + 100})
            page.goto(url)
            final = "n => document.getElementById('view').dataset.quality === 'final' && +document.getElementById('view').dataset.frame > n"
            page.wait_for_function(final, arg=0, timeout=60_000)
            box = page.locator("#view").bounding_box()
            cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
            fps, to_final, to_full, full_ms, final_ms, iso_first = [], [], [], [], [], []
            for run in range(a.runs):
                n = int(page.get_attribute("#view", "data-frame"))
                page.evaluate(OBSERVE)
                page.mouse.move(cx, cy)
                page.mouse.down()
                t0 = page.evaluate("performance.now()")
                moves = 60
                for i in range(moves):
                    page.mouse.move(cx + 120 * ((i % 30) / 30 - 0.5), cy + 30 * ((-1) ** run))
                    page.wait_for_timeout(16)
                t1 = page.evaluate("performance.now()")
                page.mouse.up()
                page.wait_for_function(final, arg=n, timeout=60_000)
                shown = page.evaluate("window.shown")
                previews = [f for f in shown if t0 <= f["t"] <= t1 and f["q"] == "preview"]
                fps.append(len(previews) / ((t1 - t0) / 1e3))
                after = [f for f in shown if f["t"] > t1]
                fin = next(f for f in after if f["q"] == "final")
                to_final.append(fin["t"] - t1)
                final_ms.append(fin["ms"])
                full = next((f for f in after if f["s"] == "full"), None)
                if full:
                    to_full.append(full["t"] - t1)
                    full_ms.append(full["ms"])
                # an isovalue change: time to the first frame it produces
                n = int(page.get_attribute("#view", "data-frame"))
                page.evaluate(OBSERVE)
                t2 = page.evaluate("performance.now()")
                # as while the slider is dragged: an `input` event only (a preview), then `change`
                page.evaluate(
                    "v => { const s = document.getElementById('iso-0'); s.value = v;"
                    " s.dispatchEvent(new Event('input')); setTimeout(() => s.dispatchEvent(new Event('change')), 300); }",
                    str(20 + 5 * ((run % 2) + 1)),
                )
                page.wait_for_function(final, arg=n, timeout=60_000)
                shown = page.evaluate("window.shown")
                iso_first.append(shown[0]["t"] - t2)
            b.close()
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(20)
    med = statistics.median
    print(f"scene {a.scene} at {a.size}x{a.size}, {a.runs} runs (medians)")
    print(f"  preview frames shown while dragging: {med(fps):.1f} per second")
    print(f"  mouse up -> full-resolution frame shown: {med(to_full):.0f} ms (render {med(full_ms):.0f} ms)" if to_full else "")
    print(f"  mouse up -> final frame shown: {med(to_final):.0f} ms (render of the last stage {med(final_ms):.0f} ms)")
    print(f"  isovalue slider move -> first (1/4) frame shown: {med(iso_first):.0f} ms")


if __name__ == "__main__":
    main()
