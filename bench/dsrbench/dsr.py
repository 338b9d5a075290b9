"""The dsr driver: one `dsr render` with `--stats`, medians over runs, peak resident set.

A render's result is its `--stats` JSON (load_s, preprocess_s, render_s and
the counters) plus `pre_s` = load + preprocess, `total_s` = pre + render,
`wall_s` (the process as this script sees it) and, when asked, `peak_rss_mib`.
Medians are taken per time; counters come from the last run. `ctx` is the
run's context dict (see `cli.main`): the binary, threads, runs, work folder.
"""

import json
import subprocess
import sys
from pathlib import Path

from . import REPO
from .util import log, median, run_cmd

# Peak resident set of a child: GNU time's %M (KiB), else a fresh Python child
# that runs the command and reads getrusage(RUSAGE_CHILDREN).ru_maxrss.
TIME_BIN = "/usr/bin/time"
RSS_CHILD = (
    "import resource, subprocess, sys\n"
    "r = subprocess.run(sys.argv[2:])\n"
    "kib = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss // (1024 if sys.platform == 'darwin' else 1)\n"
    "open(sys.argv[1], 'w').write(str(kib))\n"
    "sys.exit(r.returncode)\n"
)


def find_dsr(path):
    """The dsr binary: `path`, else target/release/dsr (built with cargo when missing)."""
    dsr = Path(path) if path else REPO / "target" / "release" / "dsr"
    if not dsr.exists():
        if path:
            sys.exit(f"dsr binary {dsr} not found")
        log("target/release/dsr missing: cargo build --release -p dsr-cli")
        subprocess.run(["cargo", "build", "--release", "-p", "dsr-cli"], cwd=REPO, check=True)
    return str(dsr)


def rss_method():
    """How peak_rss_mib is measured (for the results)."""
    if Path(TIME_BIN).exists():
        return f"`{TIME_BIN} -f %M` (maximum resident set size of the dsr process)"
    return "`getrusage(RUSAGE_CHILDREN).ru_maxrss` in a fresh Python child that runs only dsr"


def dsr_render(ctx, scene, width=None, height=None, extra=(), out_png=None, rss=False):
    """One dsr render; returns its stats plus wall time (and peak_rss_mib, the process's peak resident set, with rss)."""
    work = ctx["work"]
    stats = work / "dsr_stats.json"
    out = out_png or work / "dsr.png"
    cmd = [ctx["dsr"], "render", str(scene), "-o", str(out), "--stats", str(stats), "--threads", str(ctx["threads"]), "--quiet"]
    if width:
        cmd += ["--width", str(width)]
    if height:
        cmd += ["--height", str(height)]
    cmd += list(extra)
    rss_file = work / "dsr_rss.txt"
    if rss:
        rss_file.unlink(missing_ok=True)
        if Path(TIME_BIN).exists():
            cmd = [TIME_BIN, "-f", "%M", "-o", str(rss_file)] + cmd
        else:
            cmd = [sys.executable, "-c", RSS_CHILD, str(rss_file)] + cmd
    _, wall = run_cmd(cmd)
    s = json.loads(stats.read_text())
    s["pre_s"] = s["load_s"] + s["preprocess_s"]
    s["total_s"] = s["pre_s"] + s["render_s"]
    s["wall_s"] = wall
    if rss:
        # GNU time writes the KiB as the file's last line.
        s["peak_rss_mib"] = int(rss_file.read_text().split()[-1]) / 1024
    return s


def dsr_median(ctx, scene, width=None, height=None, extra=(), out_png=None, rss=False):
    """Median over ctx runs of pre, render, total and wall times; counters from the last run; with rss the largest peak RSS."""
    runs = [dsr_render(ctx, scene, width, height, extra, out_png, rss) for _ in range(ctx["runs"])]
    return summarise_runs(runs, rss)


def dsr_medians_interleaved(ctx, jobs):
    """dsr_median of several renders (a dict key -> (scene path, width,
    height)), run in turn (round 1 of every render, then round 2, ...), so
    that a drift in the machine's speed during the measurement weighs on
    every render alike and their ratios stay fair."""
    runs = {key: [] for key in jobs}
    for _ in range(ctx["runs"]):
        for key, (scene, width, height) in jobs.items():
            runs[key].append(dsr_render(ctx, scene, width, height))
    return {key: summarise_runs(r, False) for key, r in runs.items()}


def summarise_runs(runs, rss):
    """Medians of the times of `runs` (dsr_render results), counters from the last."""
    res = dict(runs[-1])
    for k in ("load_s", "preprocess_s", "pre_s", "render_s", "total_s", "wall_s"):
        res[k] = median([r[k] for r in runs])
    if rss:
        res["peak_rss_mib"] = max(r["peak_rss_mib"] for r in runs)
    res["rays_per_s"] = res["primary_rays"] / res["render_s"] if res["render_s"] > 0 else float("nan")
    res["runs"] = len(runs)
    return res


def dsr_has_subcommand(dsr, name):
    """Whether this dsr build has the subcommand `name` (its --help succeeds)."""
    r = subprocess.run([dsr, name, "--help"], capture_output=True, text=True)
    return r.returncode == 0
