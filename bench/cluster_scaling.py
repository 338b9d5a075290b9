"""Frames per second of a 36-frame 800x800 turntable of examples/hydrogen.toml
with dsr.render_frames on a dask LocalCluster of 1, 2 and 4 worker
processes (one thread each), and the fixed cost per frame.

    bindings/python/.venv/bin/python bench/cluster_scaling.py [--frames 36] [--repeats 3]

Prints a Markdown table (medians of the repeats). No number here is a test:
timings depend on the machine and on what else runs on it.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from pathlib import Path

import dsr
from dask.distributed import Client, LocalCluster

ROOT = Path(__file__).resolve().parents[1]


def timed(f) -> float:
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=36)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--workers", default="1,2,4")
    a = ap.parse_args()
    scene = dsr.Scene.load(ROOT / "examples" / "hydrogen.toml")
    cams = dsr.orbit(scene, a.frames)
    tiny = dsr.Scene.load(ROOT / "examples" / "hydrogen.toml")
    tiny.set_image(width=8, height=8, samples=1)
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    local = [timed(lambda: dsr.render_frames(scene, cams)) for _ in range(a.repeats)]
    print(f"| workers | median s for {a.frames} frames | frames/s | fixed cost per frame (8x8 frames) |")
    print("|---|---|---|---|")
    print(f"| none (local, client=None) | {statistics.median(local):.2f} | {a.frames / statistics.median(local):.2f} | |")
    for n in map(int, a.workers.split(",")):
        with LocalCluster(n_workers=n, processes=True, threads_per_worker=1, dashboard_address=None) as cluster, Client(
            cluster
        ) as client:
            # warm: every worker has built and classified the scene
            dsr.render_frames(scene, cams[: 2 * n], client=client)
            dsr.render_frames(tiny, cams[: 2 * n], client=client)
            runs = [timed(lambda: dsr.render_frames(scene, cams, client=client)) for _ in range(a.repeats)]
            fixed = [timed(lambda: dsr.render_frames(tiny, cams, client=client)) / a.frames for _ in range(a.repeats)]
        m = statistics.median(runs)
        print(f"| {n} | {m:.2f} | {a.frames / m:.2f} | {1000 * statistics.median(fixed):.1f} ms |", flush=True)


if __name__ == "__main__":
    main()
