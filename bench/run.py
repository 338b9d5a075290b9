#!/usr/bin/env python3
"""dsr benchmark driver (Python 3.11+, standard library only).

One run does, in order (each section can be picked with --only / --skip):

  compare  dsr against POV-Ray 3.7 on examples/hydrogen.toml at 1024^2: the
           volume is converted to a df3 density file, the scene to an
           equivalent POV-Ray isosurface scene (same camera, light, material,
           size, no anti-aliasing, all cores), and the same view is rendered
           N times by each with shadows off (POV-Ray lights shadowless) and
           with shadows fast (POV-Ray lights casting shadows); per mode,
           medians of pre-processing, render, total, rays per second, ratio
           dsr/POV-Ray, and whether dsr is at least 50x faster (POV-Ray / dsr,
           render and total); max_gradient is calibrated once (on the shadowed
           scene) for both; plus image comparisons (framing and holes).
  table1   the paper's Table 1 for dsr: hydrogen at 100^2 .. 4000^2, time and
           rays/s, least-squares fit of time against pixel count with R^2.
  sweep    shadow cost: hydrogen at 1024^2 with 0..4 point lights, each k
           rendered with shadows off, fast and naive (generated scene files);
           the headline is fast / off per k (targets: at most 1.3 for one
           light, 2 for four).
  queen    the paper's Table 2: the queen mesh voxelised (examples/
           queen_shadows.toml) at 500^2, plain, with reflections, with 1..4
           lights (fast shadows), and POV-Ray on the mesh as mesh2 (no
           shadows), beside the paper's times.
  scaling  cost against volume size: one object (an implicit torus, voxelised
           at load) sampled at 128^3, 256^3 and 512^3, the same view at
           1024^2, shadows off: voxelisation, classification and render time,
           cells visited, blocks skipped and the dsr process's peak RSS per
           resolution, render growth against voxel growth; then the same torus
           as a 512^3 16-bit raw file (written by this script) rendered against
           the 4 GiB memory limit, and hydrogen's peak RSS for reference.

Results (markdown, with the machine's description) go to
bench/results/<date>-<host>.md and are printed. See bench/README.md.
"""

import argparse
import bisect
import datetime
import json
import math
import os
import platform
import re
import shutil
import socket
import statistics
import struct
import subprocess
import sys
import tempfile
import time
import tomllib
import zlib
from array import array
from pathlib import Path

BENCH = Path(__file__).resolve().parent
REPO = BENCH.parent
sys.path.insert(0, str(BENCH))
import df3  # noqa: E402

HYDROGEN = REPO / "examples" / "hydrogen.toml"
QUEEN = REPO / "examples" / "queen_shadows.toml"

# Jones 1997, Table 1 (275 MHz Alpha): image side, seconds.
PAPER_TABLE1 = {100: 0.65, 400: 10.25, 800: 40.582, 1500: 143.244, 2500: 398.534, 4000: 1017.926}
# Jones 1997, Table 2 (queen, 500x500): seconds.
PAPER_TABLE2 = [
    ("Direct surface rendering", 23.266),
    ("With reflections", 41.182),
    ("With 1 light", 78.297),
    ("With 2 lights", 101.629),
    ("With 3 lights", 119.879),
    ("With 4 lights", 143.794),
    ("POV-Ray rendering", 120.000),
]

FULL = {
    "table1_sizes": [100, 400, 800, 1500, 2500, 4000],
    "compare_size": 1024,
    "sweep_size": 1024,
    "queen_size": 500,
    "queen_lights": [1, 2, 3, 4],
    "scaling_size": 1024,
    "scaling_resolutions": [128, 256, 512],
    "runs": 3,
}
QUICK = {
    "table1_sizes": [32, 64, 96],
    "compare_size": 96,
    "sweep_size": 64,
    "queen_size": 64,
    "queen_lights": [1, 4],
    "scaling_size": 96,
    "scaling_resolutions": [32, 48, 64],
    "runs": 1,
}

# Shadow sweep lights (world coordinates of the hydrogen box [0, 127]^3),
# colour 0.5 each; light k is added for k lights. The fourth sits below.
SWEEP_LIGHTS = [
    [400.0, -300.0, 500.0],
    [-350.0, -150.0, 400.0],
    [250.0, 400.0, 300.0],
    [63.5, 63.5, -400.0],
]

# Queen lights 3 and 4 for Table 2's "with k lights" rows (world
# coordinates, mm; the queen stands on z = -1 in x, y in [-10, 10] x [-20, 0],
# up to z = 54); lights 1 and 2 are queen_shadows.toml's own.
QUEEN_EXTRA_LIGHTS = [
    {"type": "point", "position": [70.0, 60.0, 90.0], "color": [0.3, 0.3, 0.3]},
    {"type": "point", "position": [-40.0, -120.0, 35.0], "color": [0.3, 0.3, 0.3]},
]

# Safety factor on the largest gradient POV-Ray reports having met.
GRADIENT_MARGIN = 1.25

# compare: the dsr shadow modes rendered against POV-Ray (off: POV-Ray's
# lights shadowless; otherwise casting shadows), and the target speed-up:
# POV-Ray time / dsr time at least this, in each mode.
COMPARE_MODES = ("off", "fast")
SPEEDUP_TARGET = 50.0
# sweep: the largest allowed render time with shadows `fast` over the same
# lights with shadows off, by number of lights (the paper's queen: 3.4 for
# one light and 6.2 for four, against its plain render).
SHADOW_COST_TARGETS = {1: 1.3, 4: 2.0}

# scaling: one object at several resolutions. A torus about z in the cube
# [-1.5, 1.5]^3 (cubic bounds, so `resolution` N gives an N^3 grid), seen from
# above at an angle with one point light, shadows off. The implicit field is
# dsr's: minor - (distance to the ring circle), world units, iso 0.
SCALING_TORUS = {"type": "torus", "center": [0.0, 0.0, 0.0], "major": 1.0, "minor": 0.35}
SCALING_BOUNDS = [[-1.5, -1.5, -1.5], [1.5, 1.5, 1.5]]
SCALING_CAMERA = {"eye": [3.2, -2.6, 2.4], "look_at": [0.0, 0.0, -0.1], "up": [0.0, 0.0, 1.0], "fov": 40.0}
SCALING_LIGHT = {"type": "point", "position": [4.0, -3.0, 6.0], "color": [1.0, 1.0, 1.0]}
# The 16-bit file of the same torus: U16_ISO + U16_PER_VOXEL x (the field in
# voxels), rounded and clamped to 0..65535 (a band of about +-32 voxels round
# the surface keeps its exact values; the surface is U16_ISO).
U16_ISO = 32768
U16_PER_VOXEL = 1000.0
# The memory limit for a 512^3 16-bit volume ("within 4 GB"), MiB:
# 4 GiB; 4 GB = 4e9 bytes = 3815 MiB is reported too.
MEMORY_LIMIT_MIB = 4096
MEMORY_LIMIT_GB_MIB = 4e9 / 2**20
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


def log(msg):
    print(msg, file=sys.stderr, flush=True)


# --------------------------------------------------------------------------
# Small helpers


def median(xs):
    return statistics.median(xs) if xs else float("nan")


def fmt_s(x):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    return f"{x:.3f}" if x < 100 else f"{x:.1f}"


def fmt_rate(x):
    if x is None or not x or math.isnan(x):
        return "–"
    if x >= 1e6:
        return f"{x / 1e6:.2f} M"
    if x >= 1e3:
        return f"{x / 1e3:.1f} k"
    return f"{x:.0f}"


def show_path(path):
    """A path relative to the repository when it is inside it (--out may point elsewhere)."""
    path = Path(path).resolve()
    return path.relative_to(REPO) if path.is_relative_to(REPO) else path


def md_table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def linear_fit(xs, ys):
    """Least squares y = a + b x; returns (a, b, r2)."""
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    sxy = sum((x - mx) * (y - my) for x, y in zip(xs, ys))
    b = sxy / sxx
    a = my - b * mx
    ss_res = sum((y - (a + b * x)) ** 2 for x, y in zip(xs, ys))
    ss_tot = sum((y - my) ** 2 for y in ys)
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else 1.0
    return a, b, r2


def fit_text(a, b, r2):
    """'t = a s + b µs x P, R² = r2' with the signs written out."""
    return f"t = {a:.4g} s {'+' if b >= 0 else '-'} {abs(b) * 1e6:.4g} µs x P, R² = {r2:.6f}"


def run_cmd(cmd, cwd=None, env=None):
    """Run, returning (CompletedProcess, wall seconds); raises with the output on failure."""
    t0 = time.perf_counter()
    r = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise RuntimeError(f"command failed ({r.returncode}): {' '.join(map(str, cmd))}\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}")
    return r, wall


# --------------------------------------------------------------------------
# TOML writing (enough for scene files)


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {v!r} as TOML")


def dump_scene(scene):
    """A dsr scene dict as TOML text."""
    lines = []
    for key in ("image", "camera", "render"):
        if key in scene:
            lines.append(f"[{key}]")
            lines += [f"{k} = {toml_value(v)}" for k, v in scene[key].items()]
            lines.append("")
    for key in ("lights", "surfaces", "planes"):
        for item in scene.get(key, []):
            lines.append(f"[[{key}]]")
            lines += [f"{k} = {toml_value(v)}" for k, v in item.items()]
            lines.append("")
    for name, vol in scene.get("volumes", {}).items():
        lines.append(f"[volumes.{name}]")
        lines += [f"{k} = {toml_value(v)}" for k, v in vol.items()]
        lines.append("")
    return "\n".join(lines)


def load_scene(path):
    """Parse a scene file, making volume paths absolute so the dict can be written elsewhere."""
    path = Path(path).resolve()
    with open(path, "rb") as f:
        scene = tomllib.load(f)
    for vol in scene.get("volumes", {}).values():
        for key in ("file", "mesh"):
            if key in vol:
                vol[key] = str((path.parent / vol[key]).resolve())
    return scene


def write_scene(scene, path):
    Path(path).write_text(dump_scene(scene))
    return Path(path)


# --------------------------------------------------------------------------
# PNG reading (8-bit RGB / RGBA, non-interlaced) for image comparisons


def read_png(path):
    """(width, height, bytes RGB) of an 8-bit non-interlaced PNG."""
    data = Path(path).read_bytes()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"{path}: not a PNG")
    pos, idat = 8, []
    w = h = depth = ctype = inter = None
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        typ, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if typ == b"IHDR":
            w, h, depth, ctype, _, _, inter = struct.unpack(">IIBBBBB", body)
        elif typ == b"IDAT":
            idat.append(body)
        elif typ == b"IEND":
            break
    if depth != 8 or inter != 0 or ctype not in (2, 6):
        raise ValueError(f"{path}: only 8-bit non-interlaced RGB/RGBA PNGs are read (depth {depth}, type {ctype})")
    bpp = 3 if ctype == 2 else 4
    raw = zlib.decompress(b"".join(idat))
    stride = w * bpp
    prev = bytearray(stride)
    out = bytearray()
    i = 0
    for _ in range(h):
        f = raw[i]
        line = bytearray(raw[i + 1:i + 1 + stride])
        i += 1 + stride
        if f == 1:
            for x in range(bpp, stride):
                line[x] = (line[x] + line[x - bpp]) & 255
        elif f == 2:
            for x in range(stride):
                line[x] = (line[x] + prev[x]) & 255
        elif f == 3:
            for x in range(stride):
                a = line[x - bpp] if x >= bpp else 0
                line[x] = (line[x] + ((a + prev[x]) >> 1)) & 255
        elif f == 4:
            for x in range(stride):
                a = line[x - bpp] if x >= bpp else 0
                b = prev[x]
                c = prev[x - bpp] if x >= bpp else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if (pa <= pb and pa <= pc) else (b if pb <= pc else c)
                line[x] = (line[x] + pred) & 255
        if bpp == 4:
            out += bytes(line[k] for k in range(stride) if k % 4 != 3)
        else:
            out += line
        prev = line
    return w, h, bytes(out)


def foreground_mask(img, background, tol):
    """One byte per pixel of packed RGB `img`: 1 where a channel is more than `tol` from the background, else 0."""
    n = len(img) // 3
    acc = 0
    for c in range(3):
        table = bytes(1 if abs(v - background[c]) > tol else 0 for v in range(256))
        acc |= int.from_bytes(img[c::3].translate(table), "little")
    return acc.to_bytes(n, "little")


def compare_images(path_a, path_b, background, tol=3):
    """Foreground masks (pixel not within `tol` of the background colour) and colour differences.

    The masks are byte strings combined as big integers, so a 1024x1024
    comparison takes well under a second of pure Python (the PNG decoding,
    about a second per image when its rows are filtered, dominates).
    """
    wa, ha, a = read_png(path_a)
    wb, hb, b = read_png(path_b)
    if (wa, ha) != (wb, hb):
        raise ValueError(f"image sizes differ: {wa}x{ha} vs {wb}x{hb}")
    n = wa * ha
    ma = foreground_mask(a, background, tol)
    mb = foreground_mask(b, background, tol)
    # b mirrored left-right: a wrong handedness shows as a better match
    # against it than against b itself.
    mb_m = b"".join(mb[wa * y:wa * (y + 1)][::-1] for y in range(ha))

    def mirror(k):
        return (k // wa) * wa + (wa - 1 - k % wa)

    def ones(mask):
        return [m.start() for m in re.finditer(b"\x01", mask)]

    def bbox(mask):
        rows = [y for y in range(ha) if 1 in mask[wa * y:wa * (y + 1)]]
        if not rows:
            return None
        xs = [(mask.find(1, wa * y, wa * (y + 1)) - wa * y, mask.rfind(1, wa * y, wa * (y + 1)) - wa * y) for y in rows]
        return (min(x for x, _ in xs), rows[0], max(x for _, x in xs), rows[-1])

    def masks_and_mad(m1, m2, index2):
        """Common foreground, union, pixels in one mask only, and the mean abs. difference of a and b (pixel index2(k)) on the common foreground."""
        i1, i2 = int.from_bytes(m1, "little"), int.from_bytes(m2, "little")
        both = ones((i1 & i2).to_bytes(n, "little"))
        union = (i1 | i2).to_bytes(n, "little").count(1)
        mismatch = (i1 ^ i2).to_bytes(n, "little").count(1)
        total = 0
        for k in both:
            j = index2(k)
            total += abs(a[3 * k] - b[3 * j]) + abs(a[3 * k + 1] - b[3 * j + 1]) + abs(a[3 * k + 2] - b[3 * j + 2])
        mad = total / (3 * len(both)) if both else float("nan")
        return len(both), union, mismatch, mad

    nb, union, mismatch, mad = masks_and_mad(ma, mb, lambda k: k)
    nb_m, union_m, _, mad_m = masks_and_mad(ma, mb_m, mirror)
    return {
        "size": [wa, ha],
        "fg_a": ma.count(1),
        "fg_b": mb.count(1),
        "mask_mismatch": mismatch,
        "iou": nb / union if union else 1.0,
        "mad": mad,
        "bbox_a": bbox(ma),
        "bbox_b": bbox(mb),
        "iou_mirrored": nb_m / union_m if union_m else 1.0,
        "mad_mirrored": mad_m,
    }


def linear_to_srgb8(c):
    c = min(max(c, 0.0), 1.0)
    s = 12.92 * c if c <= 0.0031308 else 1.055 * c ** (1 / 2.4) - 0.055
    return int(round(s * 255))


# --------------------------------------------------------------------------
# Machine description


def machine_info(dsr):
    cpu = None
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    if cpu is None and shutil.which("lscpu"):
        out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        m = re.search(r"Model name:\s*(.+)", out)
        cpu = m.group(1).strip() if m else None
    mem = None
    try:
        m = re.search(r"MemTotal:\s*(\d+) kB", Path("/proc/meminfo").read_text())
        mem = f"{int(m.group(1)) / 1048576:.1f} GiB" if m else None
    except OSError:
        pass

    def git(*args):
        r = subprocess.run(["git", "-C", str(REPO), *args], capture_output=True, text=True)
        return r.stdout.strip() if r.returncode == 0 else None

    commit = git("rev-parse", "HEAD")
    dirty = git("status", "--porcelain", "--untracked-files=no")
    dsr_version = subprocess.run([dsr, "--version"], capture_output=True, text=True).stdout.strip()
    rustc = shutil.which("rustc")
    rustc_v = subprocess.run([rustc, "--version"], capture_output=True, text=True).stdout.strip() if rustc else None
    try:
        affinity = len(os.sched_getaffinity(0))
    except AttributeError:
        affinity = os.cpu_count()
    return {
        "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
        "host": socket.gethostname(),
        "cpu": cpu or platform.processor() or "unknown",
        "cores": os.cpu_count(),
        "cores_usable": affinity,
        "memory": mem,
        "os": platform.platform(),
        "commit": (commit or "unknown") + (" (with uncommitted changes)" if dirty else ""),
        "branch": git("rev-parse", "--abbrev-ref", "HEAD"),
        "dsr": dsr_version,
        "rustc": rustc_v,
        "python": platform.python_version(),
        "load": " ".join(f"{x:.2f}" for x in os.getloadavg()),
    }


def machine_md(m, args):
    rows = [
        ("Date", m["date"]),
        ("Host", m["host"]),
        ("CPU", m["cpu"]),
        ("Cores", f"{m['cores']} ({m['cores_usable']} usable by this process); threads used: {args.threads}"),
        ("Memory", m["memory"]),
        ("OS", m["os"]),
        ("dsr commit", f"{m['commit']} on {m['branch']}"),
        ("dsr", m["dsr"]),
        ("rustc", m["rustc"]),
        ("Load average at start (1, 5, 15 min)", m["load"]),
        ("Runs per measurement (median)", args.runs),
    ]
    return md_table(["", ""], rows)


# --------------------------------------------------------------------------
# dsr


def find_dsr(path):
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
    r = subprocess.run([dsr, name, "--help"], capture_output=True, text=True)
    return r.returncode == 0


# --------------------------------------------------------------------------
# POV-Ray


def ensure_povray(allow_install):
    """(path or None, note)."""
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


def pov_vec(v):
    return "<" + ", ".join(repr(float(x)) for x in v) + ">"


def pov_material(surf, color):
    """POV-Ray pigment and finish lines for a dsr surface's Phong material (two-space indent)."""
    return (
        f"  pigment {{ rgb {pov_vec(color)} }}\n"
        "  finish {\n"
        f"    ambient {surf.get('ambient', 0.1)!r}\n"
        f"    diffuse {surf.get('diffuse', 0.7)!r}\n"
        f"    phong {surf.get('specular', 0.3)!r}\n"
        f"    phong_size {surf.get('shininess', 32.0)!r}\n"
        "    specular 0\n"
        "  }"
    )


def pov_camera(cam, width, height):
    """POV-Ray camera block for a dsr perspective `[camera]` dict (right-handed, z up, vertical fov)."""
    fov = cam.get("fov", 40.0)
    up = cam.get("up", [0.0, 0.0, 1.0])
    aspect = width / height
    # dsr's fov is vertical; POV-Ray's angle is horizontal (measured across
    # the right vector, whose length is the aspect ratio).
    angle = math.degrees(2.0 * math.atan(aspect * math.tan(math.radians(fov) / 2.0)))
    return f"""// dsr is right-handed with z up. POV-Ray is left-handed: the negative right
// vector flips it to right-handed (look_at keeps that handedness), sky gives
// the up direction, and angle is the horizontal field of view.
camera {{
  perspective
  location {pov_vec(cam['eye'])}
  up y
  right -x*{aspect!r}
  sky {pov_vec(up)}
  angle {angle!r}
  look_at {pov_vec(cam['look_at'])}
}}"""


def pov_lights(scene):
    """POV-Ray light_source lines for a dsr scene dict's point lights (or its headlight); shadowless when shadows are off."""
    shadows = scene.get("render", {}).get("shadows", "fast")
    lights = scene.get("lights") or [{"type": "point", "position": scene["camera"]["eye"]}]
    light_txt = []
    for L in lights:
        if L.get("type", "point") != "point":
            raise ValueError("POV-Ray conversion: only point lights")
        col = [c * L.get("intensity", 1.0) for c in L.get("color", [1.0, 1.0, 1.0])]
        light_txt.append(
            f"light_source {{ {pov_vec(L['position'])} color rgb {pov_vec(col)}{' shadowless' if shadows == 'off' else ''} }}"
        )
    return "\n".join(light_txt)


def pov_scene(scene, df3_name, vol_info, width, height, max_gradient):
    """POV-Ray 3.7 scene text equivalent to the dsr scene dict (one volume, one surface, point lights)."""
    img = scene.get("image", {})
    if img.get("samples", 1) != 1:
        raise ValueError("POV-Ray conversion: samples > 1 is not supported (anti-aliasing is off)")
    if scene.get("planes"):
        raise ValueError("POV-Ray conversion: planes are not supported")
    cam = scene.get("camera")
    if not cam or cam.get("projection", "perspective") != "perspective":
        raise ValueError("POV-Ray conversion needs an explicit perspective [camera]")
    vols = scene.get("volumes", {})
    surfs = scene.get("surfaces", [])
    if len(vols) != 1 or len(surfs) != 1:
        raise ValueError("POV-Ray conversion: exactly one volume and one surface")
    (vol,) = vols.values()
    if "transform" in vol:
        raise ValueError("POV-Ray conversion: volume transforms are not supported")
    surf = surfs[0]
    if surf.get("texture") or surf.get("reflectivity", 0.0):
        raise ValueError("POV-Ray conversion: textures and reflections are not supported")

    bg = img.get("background", [0.1, 0.1, 0.14])

    nx, ny, nz = vol_info["dims"]
    sx, sy, sz = vol.get("spacing", [1.0, 1.0, 1.0])
    ox, oy, oz = vol.get("origin", [0.0, 0.0, 0.0])
    lo, hi = vol_info["lo"], vol_info["hi"]
    iso = surf["iso"]
    color = surf.get("color", [0.9, 0.72, 0.35])
    box_hi = [ox + (nx - 1) * sx, oy + (ny - 1) * sy, oz + (nz - 1) * sz]
    return f"""// Generated by bench/run.py from a dsr scene: do not edit.
#version 3.7;
global_settings {{ assumed_gamma 1.0 }}   // colours are linear, like dsr's
background {{ rgb {pov_vec(bg)} }}

{pov_camera(cam, width, height)}

{pov_lights(scene)}

// density_file samples the unit cube: sample i of n sits at i/n (trilinear
// with interpolate 1; the last cell wraps round to sample 0), and values are
// 16-bit/65535. So world (x, y, z) reads the file at ((x-ox)/(sx*nx), ...),
// which puts sample i at world ox + i*sx, and the box stops at the last
// sample; {lo!r} + {hi - lo!r}*D gives back the input's units.
#declare Vol = function {{ pattern {{ density_file df3 "{df3_name}" interpolate 1 }} }}

isosurface {{
  // inside (negative) where the value is above iso, as in dsr
  function {{ {iso!r} - ({lo!r} + {hi - lo!r} * Vol((x - {ox!r}) / {sx * nx!r}, (y - {oy!r}) / {sy * ny!r}, (z - {oz!r}) / {sz * nz!r})) }}
  threshold 0
  contained_by {{ box {{ {pov_vec([ox, oy, oz])}, {pov_vec(box_hi)} }} }}
  max_gradient {max_gradient!r}
{pov_material(surf, color)}
}}
"""


def read_stl_binary(path):
    """(vertices, faces, triangles in the file, degenerate faces dropped) of a binary STL.

    80-byte header, u32 triangle count, then 50 bytes per triangle (normal,
    three vertices as little-endian f32, u16 attribute). Identical vertices
    are welded (exact float equality), and faces left with a repeated vertex
    are dropped (POV-Ray would drop them with a warning).
    """
    data = Path(path).read_bytes()
    if len(data) < 84:
        raise ValueError(f"{path}: too short for a binary STL")
    (n,) = struct.unpack_from("<I", data, 80)
    if len(data) != 84 + 50 * n:
        raise ValueError(f"{path}: size {len(data)} is not 84 + 50 x {n}: not a binary STL (ASCII STL is not read here)")
    index, verts, faces = {}, [], []
    for i in range(n):
        v = struct.unpack_from("<9f", data, 84 + 50 * i + 12)
        face = []
        for k in range(0, 9, 3):
            p = v[k:k + 3]
            j = index.get(p)
            if j is None:
                j = index[p] = len(verts)
                verts.append(p)
            face.append(j)
        if len(set(face)) == 3:
            faces.append(face)
    return verts, faces, n, n - len(faces)


def pov_mesh_scene(scene, verts, faces, width, height):
    """POV-Ray 3.7 scene: the triangle mesh as mesh2 (flat triangles) with the dsr scene's camera, lights, material, background."""
    if scene.get("planes"):
        raise ValueError("POV-Ray conversion: planes are not supported")
    cam = scene.get("camera")
    if not cam or cam.get("projection", "perspective") != "perspective":
        raise ValueError("POV-Ray conversion needs an explicit perspective [camera]")
    (surf,) = scene["surfaces"]
    bg = scene.get("image", {}).get("background", [0.1, 0.1, 0.14])
    color = surf.get("color", [0.9, 0.72, 0.35])

    def vec(p):
        return "<" + ",".join(f"{x:.9g}" for x in p) + ">"

    vtxt = ",\n".join("    " + vec(p) for p in verts)
    ftxt = ",\n".join(f"    <{a},{b},{c}>" for a, b, c in faces)
    return f"""// Generated by bench/run.py from a dsr scene and its STL mesh: do not edit.
#version 3.7;
global_settings {{ assumed_gamma 1.0 }}   // colours are linear, like dsr's
background {{ rgb {pov_vec(bg)} }}

{pov_camera(cam, width, height)}

{pov_lights(scene)}

// The mesh in its own (world) coordinates, as dsr voxelises it:
// {len(verts)} welded vertices, {len(faces)} flat triangles.
mesh2 {{
  vertex_vectors {{
    {len(verts)},
{vtxt}
  }}
  face_indices {{
    {len(faces)},
{ftxt}
  }}
{pov_material(surf, color)}
}}
"""


def parse_pov_seconds(text, label):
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
    runs = [povray_render(ctx, pov_path, width, height, out_png) for _ in range(ctx["runs"])]
    res = dict(runs[-1])
    for k in ("parse_s", "bounding_s", "pre_s", "render_s", "total_s", "wall_s"):
        res[k] = median([r[k] for r in runs])
    res["rays_per_s"] = res["primary_rays"] / res["render_s"] if res["render_s"] > 0 else float("nan")
    res["holes_warning"] = any(r["holes_warning"] for r in runs)
    res["runs"] = len(runs)
    return res


# --------------------------------------------------------------------------
# Sections


def ratio(a, b):
    """a / b to three decimals, or a dash when b is zero."""
    return f"{a / b:.3f}" if b else "–"


def comparison_rows(dr, pr, dsr_label, pov_label, ratio_label):
    """Table rows of a dsr and a POV-Ray timing and their ratios."""

    def row(label, r):
        return [label, fmt_s(r["pre_s"]), fmt_s(r["render_s"]), fmt_s(r["total_s"]), fmt_s(r["wall_s"]), fmt_rate(r["rays_per_s"])]

    keys = ["pre_s", "render_s", "total_s", "wall_s", "rays_per_s"]
    return [row(dsr_label, dr), row(pov_label, pr), [ratio_label] + [ratio(dr[k], pr[k]) for k in keys]]


def div(a, b):
    """a / b as a float, nan when b is not positive (a time ratio: POV-Ray / dsr, fast / off)."""
    return a / b if b > 0 else float("nan")


def verdict(ok):
    return "**met**" if ok else "**not met**"


def image_comparison_rows(cs, npix):
    """Rows of the image comparison table, one value column per compare_images result in `cs`."""
    specs = [
        ("foreground pixels dsr / POV-Ray", lambda c: f"{c['fg_a']} / {c['fg_b']}"),
        ("pixels in one mask only", lambda c: f"{c['mask_mismatch']} ({100 * c['mask_mismatch'] / npix:.3f}% of the image)"),
        ("mask IoU", lambda c: f"{c['iou']:.4f}"),
        ("foreground bounding box dsr", lambda c: str(c["bbox_a"])),
        ("foreground bounding box POV-Ray", lambda c: str(c["bbox_b"])),
        ("mean abs. difference (sRGB 0–255, common foreground)", lambda c: f"{c['mad']:.2f}"),
        ("the same against POV-Ray mirrored left-right: IoU, mean abs. diff.", lambda c: f"{c['iou_mirrored']:.4f}, {c['mad_mirrored']:.2f}"),
    ]
    return [[label] + [f(c) for c in cs] for label, f in specs]


def section_compare(ctx):
    args = ctx["args"]
    lines = ["## dsr against POV-Ray 3.7 (hydrogen, `examples/hydrogen.toml`), shadows off and on", ""]
    povray, note = ensure_povray(not args.no_install)
    if not povray:
        msg = f"Skipped: {note}."
        log("compare: " + msg)
        return "\n".join(lines + [msg, ""])
    ctx["povray"] = povray
    base = load_scene(args.scene)
    img = base.get("image", {})
    size = args.compare_size
    width = size or img.get("width", 512)
    height = size or img.get("height", 512)
    base.setdefault("image", {})
    base["image"]["width"], base["image"]["height"] = width, height
    work = ctx["work"]

    (vol,) = base["volumes"].values()
    if vol.get("endian", "little") not in ("little", "big") or "dims" not in vol:
        return "\n".join(lines + ["Skipped: the POV-Ray conversion reads raw volumes (dims, dtype) only.", ""])
    df3_path = work / "volume.df3"
    log(f"compare: converting {vol['file']} to df3")
    info = df3.convert(
        vol["file"], str(df3_path), tuple(vol["dims"]), vol.get("dtype", "u8"), vol.get("endian", "little"), vol.get("header_bytes", 0)
    )
    spacing = vol.get("spacing", [1.0, 1.0, 1.0])
    # |d/dx| of the trilinear interpolant within a cell is a blend of the
    # four x-edge differences, so the gradient's length is at most sqrt(3)
    # times the largest neighbour difference over the smallest spacing.
    bound = math.ceil(math.sqrt(3.0) * info["max_neighbour_difference"] / min(spacing))

    # One scene per shadow mode: dsr's [render] shadows, and POV-Ray's lights
    # shadowless for off, casting shadows otherwise (pov_lights).
    scenes = {}
    for mode in COMPARE_MODES:
        s = json.loads(json.dumps(base))
        s.setdefault("render", {})["shadows"] = mode
        scenes[mode] = s

    def make_pov(name, scene, mg):
        p = work / name
        p.write_text(pov_scene(scene, df3_path.name, info, width, height, mg))
        return p

    # The calibration runs once, on the shadowed scene (its isosurface
    # evaluations are the shadowless render's plus the shadow rays'), and its
    # max_gradient serves both modes.
    cal_mode = COMPARE_MODES[-1]
    gradient_note = []
    found = None
    ref_png = work / f"povray_{cal_mode}_reference.png"
    if args.max_gradient == "auto":
        log(f"compare: calibrating max_gradient (POV-Ray, shadows {cal_mode}, at {width}x{height} with the safe bound {bound})")
        ref = povray_render(ctx, make_pov("calibrate.pov", scenes[cal_mode], float(bound)), width, height, ref_png)
        found = ref["gradient_found"]
        if found is None:
            mg = float(bound)
            gradient_note.append(f"POV-Ray reported no gradient with max_gradient {bound}; the bound is used.")
        else:
            mg = float(min(bound, math.ceil(found * GRADIENT_MARGIN)))
        gradient_note.append(
            f"max_gradient = {mg:g} for both modes: POV-Ray, run once at {width}x{height} with shadows (`{cal_mode}` scene) "
            f"and the safe analytic bound {bound} (sqrt(3) x the largest neighbour difference "
            f"{info['max_neighbour_difference']:g} per unit spacing), reported a largest gradient met of {found}; "
            f"the value used is {GRADIENT_MARGIN} times that, rounded up."
        )
    else:
        mg = float(args.max_gradient)
        gradient_note.append(f"max_gradient = {mg:g} (given; the safe analytic bound is {bound}).")

    results = {}
    for mode in COMPARE_MODES:
        dsr_scene = write_scene(scenes[mode], work / f"compare_{mode}.toml")
        pov = make_pov(f"compare_{mode}.pov", scenes[mode], mg)
        if ctx["out_dir"]:
            shutil.copy(pov, ctx["out_dir"] / f"hydrogen_{mode}.pov")
        log(f"compare: POV-Ray x{ctx['runs']} at {width}x{height}, shadows {mode}, max_gradient {mg:g}")
        pr = povray_median(ctx, pov, width, height, work / f"povray_{mode}.png")
        log(f"compare: dsr x{ctx['runs']} at {width}x{height}, shadows {mode}")
        dr = dsr_median(ctx, dsr_scene, out_png=work / f"dsr_{mode}.png")
        sr, st = div(pr["render_s"], dr["render_s"]), div(pr["total_s"], dr["total_s"])
        results[mode] = {
            "dsr": dr,
            "povray": pr,
            "speedup_render": sr,
            "speedup_total": st,
            "target_met_render": sr >= SPEEDUP_TARGET,
            "target_met_total": st >= SPEEDUP_TARGET,
        }
        if pr["holes_warning"]:
            gradient_note.append(f"**Shadows {mode}: POV-Ray warned that the isosurface may contain holes with this max_gradient.**")
        elif pr["gradient_found"] is not None:
            gradient_note.append(f"Timed runs, shadows {mode}: largest gradient met {pr['gradient_found']}, below max_gradient (no holes warning).")

    label = {"off": ("dsr, shadows off", "POV-Ray, lights shadowless"), "fast": ("dsr, shadows fast", "POV-Ray, lights with shadows")}
    rows = []
    for mode in COMPARE_MODES:
        dl, pl = label.get(mode, (f"dsr, shadows {mode}", f"POV-Ray, shadows {mode}"))
        rows += comparison_rows(results[mode]["dsr"], results[mode]["povray"], dl, pl, f"dsr / POV-Ray, shadows {mode}")
    lights = base.get("lights")
    light_txt = f"the scene's {len(lights)} point light(s)" if lights else "one light at the eye (dsr's headlight)"
    lines += [
        f"{width}x{height}, one ray per pixel, {ctx['threads']} threads, median of {ctx['runs']} run(s); seconds. "
        f"{note}; dsr intersection `{base.get('render', {}).get('intersection', 'exact')}`; {light_txt}. "
        "The same view is rendered twice: dsr shadows `off` with POV-Ray's lights `shadowless`, and dsr shadows "
        "`fast` with POV-Ray's lights casting shadows.",
        "",
        md_table(["renderer", "pre-processing", "render", "total", "wall (process)", "primary rays/s"], rows),
        "",
    ]
    for mode in COMPARE_MODES:
        r = results[mode]
        lines.append(
            f"* **{SPEEDUP_TARGET:g}x target, shadows {mode}**: POV-Ray / dsr = {r['speedup_render']:.1f}x on render time: "
            f"{verdict(r['target_met_render'])}; on total time (pre-processing + render) {r['speedup_total']:.1f}x: "
            f"{verdict(r['target_met_total'])}."
        )
    if "off" in results and "fast" in results:
        d = div(results["fast"]["dsr"]["render_s"], results["off"]["dsr"]["render_s"])
        pv = div(results["fast"]["povray"]["render_s"], results["off"]["povray"]["render_s"])
        lines.append(f"* Cost of shadows on this view (render time, shadows on / off): dsr {d:.3f}, POV-Ray {pv:.3f}.")
    lines += [
        "",
        "* dsr pre-processing = `load_s + preprocess_s` (read the volume, classify cells), render = `render_s`.",
        "* POV-Ray pre-processing = parse + bounding time (parsing reads the df3), render = trace time, from its statistics.",
        "* total = pre-processing + render; wall = the whole process as seen by this script (start-up included).",
        "* rays/s = width x height / render time (primary rays; shadow rays are not counted).",
        "",
    ]
    lines += ["* " + g for g in gradient_note] + [""]

    # Image evidence: framing (masks, bounding boxes, mirrored) and holes.
    bg = [linear_to_srgb8(c) for c in base["image"].get("background", [0.1, 0.1, 0.14])]
    comparisons = {}
    if width * height <= args.compare_pixels_max:
        for mode in COMPARE_MODES:
            log(f"compare: comparing images, shadows {mode}")
            comparisons[mode] = compare_images(work / f"dsr_{mode}.png", work / f"povray_{mode}.png", bg)
        lines += [
            "Image comparison, dsr against POV-Ray in each mode (foreground = not the background colour; "
            "with shadows the colour difference includes the shadows'):",
            "",
            md_table([""] + [f"shadows {m}" for m in COMPARE_MODES], image_comparison_rows([comparisons[m] for m in COMPARE_MODES], width * height)),
            "",
        ]
        if ref_png.exists():
            h = compare_images(work / f"povray_{cal_mode}.png", ref_png, bg)
            comparisons["holes_check"] = h
            lines += [
                f"Holes check: POV-Ray with shadows (`{cal_mode}`) at max_gradient {mg:g} against the safe bound {bound}: "
                f"{h['mask_mismatch']} pixel(s) in one mask only, mean abs. difference {h['mad']:.3f} "
                "(a difference here means holes in the surface or light leaking through it).",
                "",
            ]
    else:
        lines += [f"(Image comparison skipped above {args.compare_pixels_max} pixels; see --compare-pixels-max.)", ""]
    if ctx["out_dir"]:
        for mode in COMPARE_MODES:
            shutil.copy(work / f"dsr_{mode}.png", ctx["out_dir"] / f"hydrogen_dsr_{mode}.png")
            shutil.copy(work / f"povray_{mode}.png", ctx["out_dir"] / f"hydrogen_povray_{mode}.png")
        lines += [f"Images and the POV-Ray scenes: `{show_path(ctx['out_dir'])}/hydrogen_*`.", ""]
    ctx["json"]["compare"] = {
        "size": [width, height],
        "target_speedup": SPEEDUP_TARGET,
        "max_gradient": mg,
        "gradient_bound": bound,
        "gradient_found": found,
        "calibrated_with_shadows": cal_mode if args.max_gradient == "auto" else None,
        "modes": results,
        "image_comparison": comparisons,
    }
    return "\n".join(lines)


def section_table1(ctx):
    args = ctx["args"]
    sizes = args.sizes
    scene = load_scene(args.scene)
    path = write_scene(scene, ctx["work"] / "table1.toml")
    lines = [
        "## Table 1: render time against image size (dsr, hydrogen)",
        "",
        f"`{Path(args.scene).name}` at N x N, {ctx['threads']} threads, median of {ctx['runs']} run(s), the sizes in turn in every round; "
        "render = `render_s`, total = load + classify + render. The paper's times are a 275 MHz Alpha, one CPU.",
        "",
    ]
    rows, xs, ys, ys_total = [], [], [], []
    # the sizes in turn in every round, so that a drift in the machine's
    # speed does not bend the line
    log(f"table1: {', '.join(f'{n}x{n}' for n in sizes)} interleaved x{ctx['runs']}")
    results = dsr_medians_interleaved(ctx, {n: (path, n, n) for n in sizes})
    for n in sizes:
        r = results[n]
        xs.append(n * n)
        ys.append(r["render_s"])
        ys_total.append(r["total_s"])
        paper = PAPER_TABLE1.get(n)
        rows.append(
            [
                f"{n}x{n}",
                f"{n * n:,}",
                fmt_s(r["pre_s"]),
                fmt_s(r["render_s"]),
                fmt_s(r["total_s"]),
                fmt_rate(r["rays_per_s"]),
                f"{r['cells_visited'] / r['primary_rays']:.1f}",
                fmt_s(paper) if paper else "",
                fmt_rate(n * n / paper) if paper else "",
            ]
        )
        ctx["json"].setdefault("table1", []).append({"size": n, **r})
    lines.append(
        md_table(["image", "pixels", "pre-processing s", "render s", "total s", "rays/s", "cells/ray", "paper s", "paper rays/s"], rows)
    )
    lines.append("")
    if len(xs) >= 2:
        a, b, r2 = linear_fit(xs, ys)
        at, bt, r2t = linear_fit(xs, ys_total)
        lines += [
            "Least-squares fit of time against pixel count P:",
            "",
            f"* render: {fit_text(a, b, r2)}",
            f"* total: {fit_text(at, bt, r2t)}",
        ]
        pxs = [k * k for k in PAPER_TABLE1]
        pa, pb, pr2 = linear_fit(pxs, list(PAPER_TABLE1.values()))
        lines += [f"* the paper's Table 1: {fit_text(pa, pb, pr2)}", ""]
    return "\n".join(lines)


def section_sweep(ctx):
    """Shadow cost: 0..4 lights, each k rendered with shadows off, fast and naive; fast / off per k is the headline."""
    args = ctx["args"]
    n = args.sweep_size
    base = load_scene(args.scene)
    lines = [
        "## Shadows: cost against the same lights unshadowed, fast and naive (hydrogen)",
        "",
        f"`{Path(args.scene).name}` at {n}x{n} with k point lights of colour 0.5 at "
        + ", ".join(f"L{i + 1} = {p}" for i, p in enumerate(SWEEP_LIGHTS))
        + " (lights 1..k), each k rendered with shadows `off`, `fast` and `naive`, the three in turn in every round "
        "(so a drift in the machine's speed weighs on all three alike); k = 0 is the scene without lights "
        f"(dsr's headlight) and shadows off. {ctx['threads']} threads, median of {ctx['runs']} run(s).",
        "",
    ]
    res = {}
    for k in range(0, len(SWEEP_LIGHTS) + 1):
        paths = {}
        for mode in ("off",) if k == 0 else ("off", "fast", "naive"):
            s = json.loads(json.dumps(base))
            s.setdefault("render", {})["shadows"] = mode
            s["lights"] = [{"type": "point", "position": p, "color": [0.5, 0.5, 0.5]} for p in SWEEP_LIGHTS[:k]]
            if not s["lights"]:
                del s["lights"]
            paths[k, mode] = (write_scene(s, ctx["work"] / f"sweep_{k}_{mode}.toml"), n, n)
        log(f"sweep: {k} light(s), shadows {', '.join(m for _, m in paths)} interleaved x{ctx['runs']}")
        res.update(dsr_medians_interleaved(ctx, paths))

    t0 = res[0, "off"]["render_s"]
    summary, rows = [], []
    verdicts = []
    for k in range(1, len(SWEEP_LIGHTS) + 1):
        off = res[k, "off"]["render_s"]
        fast = res[k, "fast"]["render_s"]
        naive = res[k, "naive"]["render_s"]
        cost = div(fast, off)
        target = SHADOW_COST_TARGETS.get(k)
        ok = cost <= target if target is not None else None
        summary.append(
            [
                k,
                fmt_s(off),
                fmt_s(fast),
                f"**{cost:.3f}**",
                f"{div(naive, off):.3f}",
                f"≤ {target:g}" if target is not None else "–",
                ("yes" if ok else "**no**") if target is not None else "",
            ]
        )
        if target is not None:
            verdicts.append(f"* {k} light{'s' if k > 1 else ''}: fast / off = {cost:.3f}, target ≤ {target:g}: {verdict(ok)}.")
        for mode in ("off", "fast", "naive"):
            res[k, mode]["vs_off"] = div(res[k, mode]["render_s"], off)
    for k in range(0, len(SWEEP_LIGHTS) + 1):
        for mode in ("off",) if k == 0 else ("off", "fast", "naive"):
            r = res[k, mode]
            rel = div(r["render_s"], t0)
            per_light = (r["render_s"] - t0) / (k * t0) if k and t0 else None
            rows.append(
                [
                    k,
                    mode,
                    fmt_s(r["render_s"]),
                    f"{r['vs_off']:.3f}" if k else "",
                    f"{rel:.3f}",
                    f"{per_light:.3f}" if per_light is not None else "",
                    f"{r.get('shadow_rays', 0):,}",
                    f"{r.get('shadow_occluded_interior', 0):,}" if mode == "fast" else "",
                    f"{r.get('shadow_occluded_shell', 0):,}" if mode == "fast" else "",
                    f"{r.get('shadow_lit_empty', 0):,}" if mode == "fast" else "",
                    f"{r.get('shadow_exact_tests', 0):,}" if mode != "off" else "",
                ]
            )
            ctx["json"].setdefault("sweep", []).append({"lights": k, "shadows": mode, **r})
    lines += [
        "Cost of shadows: render time with shadows over the same lights without (the targets: at most 1.3 for one "
        "light, 2 for four):",
        "",
        md_table(["lights", "off s", "fast s", "fast / off", "naive / off", "target (fast / off)", "met"], summary),
        "",
        *verdicts,
        "",
        "All renders:",
        "",
        md_table(
            [
                "lights",
                "shadows",
                "render s",
                "vs. off (same lights)",
                "vs. k = 0",
                "extra per light (x k = 0)",
                "shadow rays",
                "interior",
                "shell",
                "lit, no exact test",
                "exact tests",
            ],
            rows,
        ),
        "",
        "The paper's Table 2 (queen, 500x500): plain 23.3 s, 1 light 78.3 s, 2: 101.6 s, 3: 119.9 s, 4: 143.8 s, "
        "that is 3.4 times the plain render with one light and 6.2 with four (the first light adds 2.4 plain renders, "
        "each further one about 1). fast / off above compares shadows against the same lights unshadowed, so the "
        "shading of the extra lights is not counted as shadow cost.",
        "",
    ]
    return "\n".join(lines)


def section_queen(ctx):
    """The paper's Table 2: the queen chess piece, voxelised, plain / reflections / 1..4 lights, and POV-Ray on the mesh."""
    args = ctx["args"]
    n = args.queen_size
    work = ctx["work"]
    title = "## Table 2: the queen (voxelised mesh), with reflections and shadows, against POV-Ray"
    lines = [title, ""]
    if not dsr_has_subcommand(ctx["dsr"], "voxelise"):
        msg = "Skipped: `dsr voxelise` is not available in this build (the queen is a voxelised mesh)."
        log("queen: " + msg)
        return "\n".join(lines + [msg, ""])
    base = load_scene(QUEEN)
    ((vname, vol),) = base["volumes"].items()
    mesh = Path(vol["mesh"])
    resolution = vol.get("resolution", 128)
    lights = (base.get("lights", []) + QUEEN_EXTRA_LIGHTS)[:4]
    depth = base.get("render", {}).get("max_depth", 10)
    refl = {"surface": base["surfaces"][0].get("reflectivity", 0.0), "planes": [p.get("reflectivity", 0.0) for p in base.get("planes", [])]}

    def variant(name, k, floor, shadows):
        s = json.loads(json.dumps(base))
        s["render"] = dict(s.get("render", {}), intersection="linear", shadows=shadows, max_depth=depth if floor else 0)
        s["lights"] = [dict(L) for L in lights[:k]]
        if not floor:
            s.pop("planes", None)
            for surf in s["surfaces"]:
                surf["reflectivity"] = 0.0
        return s, write_scene(s, work / f"queen_{name}.toml")

    # (key, label, paper label, lights, floor + reflections, shadows)
    specs = [
        ("plain", "Direct surface rendering (1 light, no shadows, no floor, no reflections)", "Direct surface rendering", 1, False, "off"),
        ("reflections", f"With reflections (floor plane, max_depth {depth}, no shadows)", "With reflections", 1, True, "off"),
    ]
    for k in args.queen_lights:
        specs.append((f"lights{k}", f"With {k} light{'s' if k > 1 else ''} (reflections + shadows `fast`)", f"With {k} light{'s' if k > 1 else ''}", k, True, "fast"))
    paper = dict(PAPER_TABLE2)
    rows, results, scenes = [], {}, {}
    for key, label, plabel, k, floor, shadows in specs:
        s, path = variant(key, k, floor, shadows)
        scenes[key] = s
        log(f"queen: {key} at {n}x{n} x{ctx['runs']}")
        r = dsr_median(ctx, path, n, n, out_png=work / f"queen_{key}.png")
        results[key] = r
        t0, p0 = results["plain"]["total_s"], paper["Direct surface rendering"]
        rows.append(
            [
                label,
                fmt_s(r["load_s"]),
                fmt_s(r["preprocess_s"]),
                fmt_s(r["render_s"]),
                fmt_s(r["total_s"]),
                f"{r['total_s'] / t0:.2f}" if t0 else "–",
                f"{r.get('shadow_rays', 0):,}" if shadows != "off" else "",
                fmt_s(paper[plabel]),
                f"{paper[plabel] / p0:.2f}",
            ]
        )
        ctx["json"].setdefault("queen", {}).setdefault("dsr", []).append({"row": key, "lights": k, "floor": floor, "shadows": shadows, **r})

    light_txt = "; ".join(f"L{i + 1} {L['position']} colour {L.get('color', [1.0, 1.0, 1.0])}" for i, L in enumerate(lights))
    lines += [
        f"`{QUEEN.relative_to(REPO)}` (mesh `{mesh.name}`, voxelised in the scene at resolution {resolution} along the "
        f"longest axis) at {n}x{n} (`--width/--height`; the scene's vertical fov {base['camera'].get('fov', 40.0)}°), "
        f"intersection `linear` (the paper's), {ctx['threads']} threads, median of {ctx['runs']} run(s); seconds. "
        f"Lights (1..k): {light_txt}. Reflectivity: queen {refl['surface']}, floor {refl['planes']}.",
        "",
        md_table(
            ["row", "voxelisation + load", "pre-processing", "render", "total", "total / plain", "shadow rays", "paper", "paper / plain"],
            rows,
        ),
        "",
        "* voxelisation + load = `load_s` (the scene voxelises the mesh on every run), pre-processing = `preprocess_s` "
        "(cell classification), render = `render_s`, total = their sum.",
        "* The light rows are cumulative on the reflections scene (the queen on its checker floor with reflections, "
        "as in Figure 2(a)), with shadows from every light; the plain row is the queen alone, lit by L1.",
        "",
    ]

    # POV-Ray on the triangle mesh, as in the paper ("rendered using POV-Ray with no shadows").
    povray = ctx.get("povray")
    pnote = None
    if not povray:
        povray, pnote = ensure_povray(not args.no_install)
        ctx["povray"] = povray
    if not povray:
        msg = f"POV-Ray comparison skipped: {pnote}."
        log("queen: " + msg)
        lines += [msg, ""]
        return "\n".join(lines)
    t_conv = time.perf_counter()
    verts, faces, ntri, dropped = read_stl_binary(mesh)
    plain = scenes["plain"]
    pov = work / "queen.pov"
    pov.write_text(pov_mesh_scene(plain, verts, faces, n, n))
    t_conv = time.perf_counter() - t_conv
    log(f"queen: POV-Ray (mesh2, {len(verts)} vertices, {len(faces)} triangles) x{ctx['runs']} at {n}x{n}")
    pov_png = work / "queen_povray.png"
    pr = povray_median(ctx, pov, n, n, pov_png)
    dr = results["plain"]

    prow = comparison_rows(dr, pr, "dsr, plain (voxelised)", "POV-Ray (mesh2)", "dsr plain / POV-Ray") + [
        ["paper: dsr plain / POV-Ray", "", "", ratio(paper["Direct surface rendering"], paper["POV-Ray rendering"]), "", ""],
    ]
    lines += [
        f"POV-Ray ({pnote or 'as in the compare section'}) on the same mesh as a `mesh2` of {len(verts):,} welded vertices "
        f"and {len(faces):,} flat triangles ({ntri:,} in the STL{f', {dropped} degenerate dropped' if dropped else ''}; "
        f"STL to POV-Ray conversion {t_conv:.2f} s, not counted), the plain row's camera, light (`shadowless`, as the "
        f"paper's POV-Ray render had no shadows), material and background, {n}x{n}, one ray per pixel (`-A`), "
        f"{ctx['threads']} threads, median of {ctx['runs']} run(s); seconds. The paper: POV-Ray {fmt_s(paper['POV-Ray rendering'])} s.",
        "",
        md_table(["renderer", "pre-processing", "render", "total", "wall (process)", "primary rays/s"], prow),
        "",
        "* dsr pre-processing = voxelisation + load + classification; POV-Ray pre-processing = parse + bounding "
        "(parsing reads the mesh2), render = trace time, from its statistics.",
        "",
    ]
    bg = [linear_to_srgb8(c) for c in plain["image"].get("background", [0.1, 0.1, 0.14])]
    dsr_png = work / "queen_plain.png"
    if n * n <= args.compare_pixels_max:
        log("queen: comparing images")
        c = compare_images(dsr_png, pov_png, bg)
        lines += [
            "Framing (dsr plain against POV-Ray; foreground = not the background colour; the voxelised surface "
            f"is not the mesh exactly, so the silhouettes differ at the {resolution}-sample grid's scale):",
            "",
            md_table(["", "value"], image_comparison_rows([c], n * n)),
            "",
        ]
        ctx["json"]["queen"]["image_comparison"] = c
    else:
        lines += [f"(Image comparison skipped above {args.compare_pixels_max} pixels; see --compare-pixels-max.)", ""]
    lines += [
        "Differs from the paper: the machine (above; the paper's is a 275 MHz Alpha, one CPU) and thread count; "
        f"this queen mesh (CC BY, MakeALot), voxelised at {resolution} samples along its longest axis (the paper gives "
        "no resolution) and on every run (inside `load_s`); lights 3 and 4 are this script's; POV-Ray 3.7 with flat triangles.",
        "",
    ]
    if ctx["out_dir"]:
        last = f"lights{args.queen_lights[-1]}" if args.queen_lights else "reflections"
        shutil.copy(dsr_png, ctx["out_dir"] / "queen_dsr_plain.png")
        shutil.copy(work / f"queen_{last}.png", ctx["out_dir"] / f"queen_dsr_{last}.png")
        shutil.copy(pov_png, ctx["out_dir"] / "queen_povray.png")
        lines += [f"Images: `{show_path(ctx['out_dir'])}/queen_*.png` (the POV-Ray scene is kept with `--keep`).", ""]
    ctx["json"]["queen"]["povray"] = {**pr, "vertices": len(verts), "triangles": len(faces), "convert_s": t_conv}
    return "\n".join(lines)


def write_torus_u16(path, n, bounds=SCALING_BOUNDS, torus=SCALING_TORUS):
    """Write SCALING_TORUS sampled on an n^3 grid over cubic `bounds` as a little-endian u16 raw file (x fastest).

    Sample (i, j, k) sits at lo + (i, j, k) h with h = (hi - lo) / (n - 1),
    as dsr's implicit voxelisation puts them, and holds
    U16_ISO + U16_PER_VOXEL (minor - d) / h, rounded and clamped to 0..65535,
    d the distance to the ring circle: dsr's implicit field in voxels, scaled.
    Pure Python, fast enough for 512^3 (a few seconds) because little is
    computed per voxel: the box is symmetric in x, y and z about the torus's
    centre, so a row is its first half and that half mirrored, a slab its
    first half rows and those mirrored, and slab n-1-k is slab k (kept until
    written twice); along a half row the distance from the axis is monotonic,
    so the samples that are not 0 form one run found by bisection, and only
    they are computed (floats, then array('H')); every other row is a shared
    zero row. Returns the spacing h.
    """
    lo, hi = bounds[0][0], bounds[1][0]
    if any(b != lo for b in bounds[0]) or any(b != hi for b in bounds[1]) or list(torus["center"]) != [(lo + hi) / 2] * 3:
        raise ValueError("write_torus_u16: cubic bounds centred on the torus only")
    major, minor, c = torus["major"], torus["minor"], torus["center"][0]
    h = (hi - lo) / (n - 1)
    xs = [lo + i * h - c for i in range(n)]
    half = (n + 1) // 2
    scale = U16_PER_VOXEL / h  # u16 units per world unit
    reach = minor + U16_ISO / scale  # at this distance from the ring and beyond, 0
    zero_half = array("H", bytes(2 * half))
    zero_row = bytes(2 * n)
    zero_slab = zero_row * n
    # Distance from the z axis over the first half of a row, per row j < half
    # (decreasing in i), and its negation for bisect (increasing).
    rho = [[math.hypot(x, xs[j]) for x in xs[:half]] for j in range(half)]
    neg = [[-r for r in row] for row in rho]
    swap = sys.byteorder != "little"
    hypot = math.hypot

    def row_bytes(j, z):
        w2 = reach * reach - z * z
        if w2 <= 0:
            return zero_row
        w = math.sqrt(w2)  # not 0 where |rho - major| < w
        i0 = bisect.bisect_right(neg[j], -(major + w))
        i1 = bisect.bisect_left(neg[j], -(major - w)) if major > w else half
        if i0 >= i1:
            return zero_row
        r = rho[j]
        seg = []
        for i in range(i0, i1):
            v = U16_ISO + (minor - hypot(r[i] - major, z)) * scale
            seg.append(0 if v <= 0 else 65535 if v >= 65535 else int(v + 0.5))
        a = array("H", zero_half)
        a[i0:i1] = array("H", seg)
        b = a[::-1] if n % 2 == 0 else a[-2::-1]
        if swap:
            a.byteswap()
            b.byteswap()
        return a.tobytes() + b.tobytes()

    kept = {}
    with open(path, "wb") as f:
        for k in range(n):
            kk = min(k, n - 1 - k)
            slab = kept.pop(kk, None)
            if slab is None:
                z = xs[kk]
                if reach * reach - z * z <= 0:
                    slab = zero_slab
                else:
                    rows = [row_bytes(j, z) for j in range(half)]
                    slab = b"".join(rows + rows[::-1][n % 2:])
                if k == kk and kk != n - 1 - kk:
                    kept[kk] = slab
            f.write(slab)
    return h


def scaling_scene(volume, iso):
    """The scaling section's scene: the torus view, one point light, shadows off, with `volume` as volumes.torus."""
    return {
        "image": {"background": [0.1, 0.1, 0.14]},
        "camera": dict(SCALING_CAMERA),
        "render": {"shadows": "off"},
        "lights": [dict(SCALING_LIGHT)],
        "volumes": {"torus": volume},
        "surfaces": [{"volume": "torus", "iso": iso, "color": [0.9, 0.72, 0.35], "diffuse": 0.7, "specular": 0.3, "shininess": 32.0}],
    }


def fmt_mib(x):
    return f"{x:.0f}" if x >= 10 else f"{x:.2f}"


def section_scaling(ctx):
    """Cost against volume size: one torus at N^3 for each resolution, the same view; a 16-bit file of the largest; memory."""
    args = ctx["args"]
    n_img = args.scaling_size
    res_list = args.scaling_resolutions
    work = ctx["work"]
    lines = ["## Scaling: the same object at 2x and 4x the resolution per axis, and memory", ""]
    t = SCALING_TORUS
    lines += [
        f"One object, an implicit torus (`implicit = {toml_value(t)}`, dsr's field minor - distance to the ring, "
        f"iso 0) in the cube `bounds = {SCALING_BOUNDS}`, voxelised by dsr at load with `resolution` N (samples along "
        f"each axis, the bounds being cubic: an N³ f32 grid), for N = {', '.join(map(str, res_list))}; the same view "
        f"(eye {SCALING_CAMERA['eye']}, look_at {SCALING_CAMERA['look_at']}, fov {SCALING_CAMERA['fov']}°) at "
        f"{n_img}x{n_img}, one point light at {SCALING_LIGHT['position']}, shadows off, intersection `exact` (the default), "
        f"{ctx['threads']} threads, median of {ctx['runs']} run(s) for times. Peak RSS: {rss_method()}, the largest over the runs.",
        "",
    ]
    rows, results = [], []
    for n in res_list:
        vol = {"implicit": dict(t), "bounds": SCALING_BOUNDS, "resolution": n}
        path = write_scene(scaling_scene(vol, 0.0), work / f"scaling_{n}.toml")
        log(f"scaling: implicit torus at {n}^3, {n_img}x{n_img} x{ctx['runs']}")
        r = dsr_median(ctx, path, n_img, n_img, out_png=work / f"scaling_{n}.png", rss=True)
        r["resolution"], r["voxels"], r["source"] = n, n**3, "implicit, f32"
        results.append(r)
    base = results[0]

    def row(label, r):
        return [
            label,
            f"{r['voxels']:,}",
            f"{r['voxels'] / base['voxels']:.3g}x",
            fmt_s(r["load_s"]),
            fmt_s(r["preprocess_s"]),
            fmt_s(r["render_s"]),
            f"{div(r['render_s'], base['render_s']):.3f}x",
            fmt_s(r["total_s"]),
            f"{r['cells_visited']:,}",
            f"{r['blocks_skipped']:,}",
            f"{r['peak_rss_mib']:.0f}",
        ]

    for r in results:
        rows.append(row(f"{r['resolution']}³ implicit (f32)", r))

    # The largest resolution again as a 16-bit raw file of the same torus.
    n16 = res_list[-1]
    raw = work / f"torus_{n16}_u16.raw"
    log(f"scaling: writing the torus as a {n16}^3 u16 raw file ({fmt_mib(2 * n16**3 / 2**20)} MiB)")
    t0 = time.perf_counter()
    h = write_torus_u16(raw, n16)
    gen_s = time.perf_counter() - t0
    lo = SCALING_BOUNDS[0]
    vol16 = {"file": str(raw), "dims": [n16] * 3, "dtype": "u16", "endian": "little", "spacing": [h] * 3, "origin": list(lo)}
    path16 = write_scene(scaling_scene(vol16, float(U16_ISO)), work / f"scaling_{n16}_u16.toml")
    log(f"scaling: u16 raw torus at {n16}^3, {n_img}x{n_img} x{ctx['runs']}")
    png16 = work / f"scaling_{n16}_u16.png"
    try:
        r16 = dsr_median(ctx, path16, n_img, n_img, out_png=png16, rss=True)
    finally:
        if not args.keep:
            raw.unlink(missing_ok=True)
    r16["resolution"], r16["voxels"], r16["source"] = n16, n16**3, "raw u16"
    r16["generate_s"], r16["file_mib"] = gen_s, 2 * n16**3 / 2**20
    rows.append(row(f"{n16}³ raw file, **u16**", r16))

    # Hydrogen at the same size, for reference.
    hyd = load_scene(args.scene)
    hyd.setdefault("render", {})["shadows"] = "off"
    hpath = write_scene(hyd, work / "scaling_hydrogen.toml")
    log(f"scaling: {Path(args.scene).name} at {n_img}x{n_img} x{ctx['runs']}")
    rh = dsr_median(ctx, hpath, n_img, n_img, rss=True)
    (hvol,) = hyd["volumes"].values()
    hdims = hvol.get("dims")

    lines += [
        md_table(
            [
                "volume",
                "voxels",
                "voxels vs. first",
                "voxelisation / load s",
                "pre-processing s",
                "render s",
                "render vs. first",
                "total s",
                "cells visited",
                "blocks skipped",
                "peak RSS MiB",
            ],
            rows,
        ),
        "",
        "* voxelisation / load = `load_s` (the implicit rows evaluate the torus at every sample; the u16 row reads the "
        "file and converts it to f32), pre-processing = `preprocess_s` (cell classification, min/max blocks), "
        "render = `render_s`, total = their sum; cells visited and blocks skipped (empty 8³ min/max blocks stepped over) "
        "from `--stats`.",
        f"* The u16 file: {n16}³ samples, {fmt_mib(r16['file_mib'])} MiB, written by this script in {gen_s:.1f} s of pure Python "
        f"(`write_torus_u16`: value {U16_ISO} + {U16_PER_VOXEL:g} x (minor - distance) / spacing, rounded and clamped to "
        f"0..65535, so about ±{U16_ISO / U16_PER_VOXEL:.0f} voxels round the surface are exact; the surface is iso {U16_ISO}); "
        f"same spacing ({h:.6g}) and origin as the implicit grid, so the same samples and the same view. "
        + ("It is kept in the work folder (`--keep`)." if args.keep else "It is deleted after the render."),
        "",
    ]

    # Same object? The u16 render against the f32 render at the same resolution.
    bg = [linear_to_srgb8(c) for c in scaling_scene({}, 0.0)["image"]["background"]]
    cmp16 = None
    if n_img * n_img <= args.compare_pixels_max:
        log("scaling: comparing the u16 and f32 images")
        cmp16 = compare_images(work / f"scaling_{n16}.png", png16, bg)
        lines += [
            f"The u16 image against the {n16}³ implicit one: {cmp16['mask_mismatch']} pixel(s) in one foreground mask only "
            f"(IoU {cmp16['iou']:.4f}), mean abs. difference {cmp16['mad']:.2f} (sRGB 0–255) on the common foreground"
            + (": the same object." if cmp16["iou"] >= 0.99 else ": **the images differ** (not the same object?)."),
            "",
        ]

    # Verdicts.
    last = results[-1]
    vox_ratio = last["voxels"] / base["voxels"]
    axis_ratio = last["resolution"] / base["resolution"]
    render_ratio = div(last["render_s"], base["render_s"])
    slower = render_ratio <= axis_ratio
    lines += [
        f"* **Render time against voxel count**: from {base['resolution']}³ to {last['resolution']}³ "
        f"({axis_ratio:g}x per axis, {vox_ratio:g}x the voxels) the render time grows {render_ratio:.2f}x "
        f"({fmt_s(base['render_s'])} s to {fmt_s(last['render_s'])} s)"
        + (f"; the u16 file at {n16}³: {div(r16['render_s'], base['render_s']):.2f}x" if base["render_s"] else "")
        + f". \"Render time grows far slower than the voxel count\": {verdict(slower)} (taken as: at most the per-axis "
        f"factor {axis_ratio:g}x, what a ray crossing every cell along its path would cost, against {vox_ratio:g}x).",
        f"* Pre-processing is not render time: voxelisation and classification visit every sample, so they are expected to "
        f"grow with the voxels. Measured: voxelisation {fmt_s(base['load_s'])} s to {fmt_s(last['load_s'])} s "
        f"({div(last['load_s'], base['load_s']):.1f}x), classification {fmt_s(base['preprocess_s'])} s to "
        f"{fmt_s(last['preprocess_s'])} s ({div(last['preprocess_s'], base['preprocess_s']):.1f}x), total (both + render) "
        f"{fmt_s(base['total_s'])} s to {fmt_s(last['total_s'])} s ({div(last['total_s'], base['total_s']):.1f}x).",
        "",
        "Memory (peak resident set of the dsr process):",
        "",
    ]
    within = r16["peak_rss_mib"] <= MEMORY_LIMIT_MIB
    within_gb = r16["peak_rss_mib"] <= MEMORY_LIMIT_GB_MIB
    mem_rows = [
        [f"{n16}³ **u16** raw file", fmt_mib(n16**3 * 4 / 2**20), f"{r16['peak_rss_mib']:.0f}", f"{MEMORY_LIMIT_MIB}", "yes" if within else "**no**"],
        [f"{n16}³ implicit (f32)", fmt_mib(n16**3 * 4 / 2**20), f"{last['peak_rss_mib']:.0f}", "", ""],
        [
            f"{Path(args.scene).name}" + (f" ({'x'.join(map(str, hdims))} {hvol.get('dtype', '')})" if hdims else ""),
            fmt_mib(math.prod(hdims) * 4 / 2**20) if hdims else "–",
            f"{rh['peak_rss_mib']:.0f}",
            "",
            "",
        ],
    ]
    lines += [
        md_table(["volume", "samples as f32 MiB", "peak RSS MiB", "limit MiB", "within"], mem_rows),
        "",
        f"* **{n16}³ 16-bit volume within 4 GiB**: peak RSS {r16['peak_rss_mib']:.0f} MiB against {MEMORY_LIMIT_MIB} MiB: "
        f"{verdict(within)} (and against 4 GB = {MEMORY_LIMIT_GB_MIB:.0f} MiB: {verdict(within_gb)}). dsr holds every "
        f"volume as f32, so the {fmt_mib(r16['file_mib'])} MiB file becomes {fmt_mib(n16**3 * 4 / 2**20)} MiB of samples.",
        f"* {Path(args.scene).name} at {n_img}x{n_img}, shadows off: peak RSS {rh['peak_rss_mib']:.0f} MiB, render "
        f"{fmt_s(rh['render_s'])} s ({rh['primary_hits']:,} of {rh['primary_rays']:,} primary rays hit; the torus at "
        f"{last['resolution']}³: {last['primary_hits']:,}).",
        "",
    ]
    if args.quick:
        lines += [f"(--quick: {n16}³ is not 512³, so neither line above answers the issue; run without --quick.)", ""]
    ctx["json"]["scaling"] = {
        "size": [n_img, n_img],
        "torus": SCALING_TORUS,
        "bounds": SCALING_BOUNDS,
        "rss_method": rss_method(),
        "implicit": results,
        "u16": r16,
        "u16_vs_f32_image": cmp16,
        "hydrogen": rh,
        "render_ratio": render_ratio,
        "voxel_ratio": vox_ratio,
        "render_grows_slower_than_axis_factor": slower,
        "memory_limit_mib": MEMORY_LIMIT_MIB,
        "u16_within_limit": within,
    }
    if ctx["out_dir"]:
        for n in res_list:
            shutil.copy(work / f"scaling_{n}.png", ctx["out_dir"] / f"scaling_torus_{n}.png")
        shutil.copy(png16, ctx["out_dir"] / f"scaling_torus_{n16}_u16.png")
        lines += [f"Images: `{show_path(ctx['out_dir'])}/scaling_torus_*.png`.", ""]
    return "\n".join(lines)


SECTIONS = {"compare": section_compare, "table1": section_table1, "sweep": section_sweep, "queen": section_queen, "scaling": section_scaling}


# --------------------------------------------------------------------------


def main(argv=None):
    p = argparse.ArgumentParser(description="dsr benchmarks: POV-Ray comparison, the paper's Tables 1 and 2, shadow sweep, volume-size scaling and memory.")
    p.add_argument("--quick", action="store_true", help="tiny sizes and one run (checks the tooling, not a measurement)")
    p.add_argument("--runs", "-n", type=int, help="runs per measurement, the median is reported (default 3; --quick 1)")
    p.add_argument("--sizes", help="Table 1 image sides, comma separated (default 100,400,800,1500,2500,4000)")
    p.add_argument("--compare-size", type=int, help="side of the POV-Ray comparison image (default 1024; --quick 96)")
    p.add_argument("--sweep-size", type=int, help="side of the shadow sweep image (default 1024; --quick 64)")
    p.add_argument("--queen-size", type=int, help="side of the queen (Table 2) images (default 500)")
    p.add_argument("--scaling-size", type=int, help="side of the scaling section's images (default 1024; --quick 96)")
    p.add_argument("--scaling-resolutions", help="scaling: samples per axis, comma separated; the last is also the u16 file (default 128,256,512; --quick 32,48,64)")
    p.add_argument("--threads", type=int, default=os.cpu_count(), help="threads for both renderers (default: all cores)")
    p.add_argument("--max-gradient", default="auto", help="POV-Ray isosurface max_gradient, or auto (calibrate; default)")
    p.add_argument("--scene", default=str(HYDROGEN), help="the scene (default examples/hydrogen.toml)")
    p.add_argument("--dsr", help="dsr binary (default target/release/dsr, built if missing)")
    p.add_argument("--only", help="comma-separated sections: " + ",".join(SECTIONS))
    p.add_argument("--skip", default="", help="comma-separated sections to leave out")
    p.add_argument("--no-install", action="store_true", help="do not apt-get install povray when missing")
    p.add_argument("--out", help="results file (default bench/results/<date>-<host>[-quick].md)")
    p.add_argument("--no-write", action="store_true", help="print the results only")
    p.add_argument("--keep", action="store_true", help="keep the work folder (scenes, df3, images, the scaling section's u16 file)")
    p.add_argument(
        "--compare-pixels-max", type=int, default=2048 * 2048, help="largest image compared pixel by pixel (pure Python, 1 to 2 s a comparison at 1024x1024; default 2048x2048)"
    )
    args = p.parse_args(argv)

    preset = QUICK if args.quick else FULL
    args.runs = args.runs or preset["runs"]
    args.sizes = [int(s) for s in args.sizes.split(",")] if args.sizes else preset["table1_sizes"]
    args.compare_size = args.compare_size or preset["compare_size"]
    args.sweep_size = args.sweep_size or preset["sweep_size"]
    args.queen_size = args.queen_size or preset["queen_size"]
    args.queen_lights = preset["queen_lights"]
    args.scaling_size = args.scaling_size or preset["scaling_size"]
    args.scaling_resolutions = [int(s) for s in args.scaling_resolutions.split(",")] if args.scaling_resolutions else preset["scaling_resolutions"]
    if any(n < 2 for n in args.scaling_resolutions):
        p.error("--scaling-resolutions: at least 2 samples per axis")
    if args.runs < 1:
        p.error("--runs must be at least 1")
    names = args.only.split(",") if args.only else list(SECTIONS)
    names = [n for n in names if n not in args.skip.split(",")]
    for n in names:
        if n not in SECTIONS:
            p.error(f"unknown section {n!r} (one of {', '.join(SECTIONS)})")

    dsr = find_dsr(args.dsr)
    m = machine_info(dsr)
    stamp = datetime.date.today().isoformat()
    host = re.sub(r"[^A-Za-z0-9._-]", "_", m["host"])
    out = Path(args.out) if args.out else BENCH / "results" / f"{stamp}-{host}{'-quick' if args.quick else ''}.md"
    out_dir = None if args.no_write else out.with_suffix("")
    if out_dir:
        out_dir.mkdir(parents=True, exist_ok=True)

    work = Path(tempfile.mkdtemp(prefix="dsr-bench-"))
    ctx = {"args": args, "dsr": dsr, "threads": args.threads, "runs": args.runs, "work": work, "out_dir": out_dir, "json": {}}
    doc = [
        "# dsr benchmarks" + (" (--quick: tooling check, not a measurement)" if args.quick else ""),
        "",
        machine_md(m, args),
        "",
        f"Command: `python3 bench/run.py {' '.join(argv if argv is not None else sys.argv[1:])}`",
        "",
    ]
    t_start = time.perf_counter()
    try:
        for name in names:
            text = SECTIONS[name](ctx)
            doc.append(text)
    finally:
        if args.keep:
            log(f"work folder kept: {work}")
        else:
            shutil.rmtree(work, ignore_errors=True)
    doc.append(f"Benchmark wall time: {time.perf_counter() - t_start:.1f} s.\n")
    text = "\n".join(doc)
    if not args.no_write:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(text)
        (out_dir / "results.json").write_text(json.dumps({"machine": m, **ctx["json"]}, indent=1, default=str))
        log(f"results written to {show_path(out)}")
    print("\n" + text)


if __name__ == "__main__":
    main()
