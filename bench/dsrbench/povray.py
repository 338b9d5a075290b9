"""POV-Ray: find it (or install Debian's `povray` package), run it on a scene, read its statistics.

Renders use one ray per pixel (`-A`), `+WT<threads>`, 8-bit PNG output
encoded to sRGB like dsr's. Times are POV-Ray's own: parse and bounding
(pre-processing) and trace (render), in seconds. The isosurface's
`max_gradient` report ("maximum gradient found was G") and its "may contain
holes" warning are read back for the compare section's calibration.
"""

import os
import re
import shutil
import subprocess
from pathlib import Path

from .util import log, median, run_cmd


def ensure_povray(allow_install):
    """(path or None, note): POV-Ray on PATH, else installed with apt-get when allowed and possible (root, Debian)."""
    p = shutil.which("povray")
    if not p and allow_install:
        if os.geteuid() != 0 or not shutil.which("apt-get"):
            return None, "povray not found, and apt-get is not usable here (not root or not Debian)"
        log("installing POV-Ray: apt-get install -y povray")
        env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
        r = subprocess.run(["apt-get", "install", "-y", "povray"], env=env, capture_output=True, text=True)
        if r.returncode != 0:
            subprocess.run(["apt-get", "update"], env=env, capture_output=True, text=True)
            r = subprocess.run(["apt-get", "install", "-y", "povray"], env=env, capture_output=True, text=True)
        if r.returncode != 0:
            return None, "apt-get install -y povray failed: " + (r.stderr.strip().splitlines() or ["?"])[-1]
        p = shutil.which("povray")
    if not p:
        return None, "povray not found" + ("" if allow_install else " (--no-install)")
    out = subprocess.run([p, "--version"], capture_output=True, text=True)
    m = re.search(r"POV-Ray (\d+\.\d+[\w.]*)", out.stdout + out.stderr)
    version = m.group(1) if m else "unknown version"
    note = f"POV-Ray {version}"
    if not version.startswith("3.7"):
        note += " (not 3.7: results may differ)"
    return p, note


def parse_pov_seconds(text, label):
    """Seconds of POV-Ray's "<label> Time:" statistics line, 0 when absent."""
    m = re.search(label + r" Time:.*?\(([\d.]+) seconds\)", text)
    return float(m.group(1)) if m else 0.0


GRADIENT_RE = re.compile(
    r"maximum gradient found was ([\d.]+), but max_gradient of\s+the\s+isosurface was set to ([\d.]+)\.\s+(The isosurface may contain holes)?",
    re.S,
)


def povray_render(ctx, pov_path, width, height, out_png):
    """One POV-Ray render (cwd = the scene's folder); times from its own statistics."""
    cmd = [
        ctx["povray"],
        f"+I{pov_path.name}",
        f"+O{Path(out_png).resolve()}",
        f"+W{width}",
        f"+H{height}",
        "-D",  # no display
        "-A",  # no anti-aliasing
        f"+WT{ctx['threads']}",  # work threads
        "+FN8",  # 8-bit PNG
        "File_Gamma=sRGB",  # encode like dsr (linear -> sRGB)
        "-P",  # no pause
    ]
    r, wall = run_cmd(cmd, cwd=pov_path.parent)
    text = r.stdout + r.stderr
    res = {
        "parse_s": parse_pov_seconds(text, "Parse"),
        "bounding_s": parse_pov_seconds(text, "Bounding"),
        "render_s": parse_pov_seconds(text, "Trace"),
        "wall_s": wall,
    }
    res["pre_s"] = res["parse_s"] + res["bounding_s"]
    res["total_s"] = res["pre_s"] + res["render_s"]
    m = re.search(r"Rays:\s+(\d+)", text)
    res["rays_counted"] = int(m.group(1)) if m else None
    g = GRADIENT_RE.search(text)
    res["gradient_found"] = float(g.group(1)) if g else None
    res["holes_warning"] = bool(g and g.group(3))
    res["primary_rays"] = width * height
    return res


def povray_median(ctx, pov_path, width, height, out_png):
    """Median over ctx runs of the times; counters from the last run; holes_warning if any run warned."""
    runs = [povray_render(ctx, pov_path, width, height, out_png) for _ in range(ctx["runs"])]
    res = dict(runs[-1])
    for k in ("parse_s", "bounding_s", "pre_s", "render_s", "total_s", "wall_s"):
        res[k] = median([r[k] for r in runs])
    res["rays_per_s"] = res["primary_rays"] / res["render_s"] if res["render_s"] > 0 else float("nan")
    res["holes_warning"] = any(r["holes_warning"] for r in runs)
    res["runs"] = len(runs)
    return res
