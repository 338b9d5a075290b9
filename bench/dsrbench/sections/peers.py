"""Section peers: dsr (exact and linear intersection) beside OpenVDB's level-set ray tracer and POV-Ray's isosurface, on the same views.

For each view of `--peer-scenes` (default the framed hydrogen of issue 20,
`examples/hydrogen_framed.toml`, about 28% of the pixels hit, and the
small-object view `examples/hydrogen_paper.toml`, about 4%) at `--peer-size`
(default 1024²), shadows off, one ray per pixel, `--threads`:

* dsr with `intersection = "exact"` and `"linear"` (`dsr render --stats`,
  render = `render_s`, coverage = primary_hits / primary_rays);
* OpenVDB (`openvdb.py`, `bench/openvdb/vdb_bench.cpp`): the volume as a
  FloatGrid, `levelSetRebuild` at the isovalue, `LevelSetRayIntersector` over
  the same pixels, diffuse shading; render = its traversal loop, build =
  grid + rebuild; coverage = its hits / rays;
* POV-Ray 3.7 (`povray.py`, `povscene.py`, as the compare section but lights
  shadowless): render = trace time; coverage from its image (foreground
  pixels, `images.foreground_mask`), as it reports no hit count.

The renders run in rounds (dsr exact, dsr linear, OpenVDB, POV-Ray, then
again), each a fresh process, so that the machine's drift weighs on all
alike; POV-Ray runs in the first `--pov-runs` rounds only (default all).
Every row gives renderer, render seconds (median), primary Mrays/s,
coverage, image size, threads, machine and dsr commit; the ratios are of
medians from the same run. Each renderer's image goes to the results folder
with its mask compared to dsr exact's (IoU). OpenVDB is skipped with a
one-line message when g++, its headers or its build fail; POV-Ray likewise.
"""

import math
import os
import re
import shutil
import subprocess
from pathlib import Path

from .. import REPO, df3
from ..dsr import dsr_render, summarise_runs
from ..images import compare_images, foreground_mask, linear_to_srgb8
from ..openvdb import ensure_vdb_bench, peer_volume, read_ppm, vdb_args, vdb_render, write_f32_raw
from ..png import encode_rgb, read_rgb
from ..povray import ensure_povray, povray_render
from ..povscene import pov_scene
from ..report import fmt_s, md_table
from ..scenefile import load_scene, write_scene
from ..util import div, log, median, show_path

DEFAULT_SCENES = ["examples/hydrogen_framed.toml", "examples/hydrogen_paper.toml"]
GRADIENT_MARGIN = 1.25
RENDERERS = ("dsr exact", "dsr linear", "OpenVDB", "POV-Ray")
# dsr's render_timing example (in-process median), when built.
RENDER_TIMING = REPO / "target" / "release" / "examples" / "render_timing"


def image_coverage(png_path, background, tol=3):
    """Fraction of the image's pixels that are foreground (more than `tol` from the sRGB background)."""
    w, h, px = read_rgb(png_path)
    return foreground_mask(px, background, tol).count(1) / (w * h)


def short_commit():
    """`git rev-parse --short HEAD`, with `+dirty` when tracked files have changes."""
    def git(*a):
        r = subprocess.run(["git", "-C", str(REPO), *a], capture_output=True, text=True)
        return r.stdout.strip() if r.returncode == 0 else ""

    c = git("rev-parse", "--short", "HEAD") or "unknown"
    return c + ("+dirty" if git("status", "--porcelain", "--untracked-files=no") else "")


def machine_label(m):
    """A short machine description for every row: host, cores, CPU model."""
    return f"{m.get('host', '?')} ({m.get('cores', '?')} cores, {m.get('cpu', '?')})"


def fmt_cov(x):
    """Coverage as a percentage with one decimal (a dash when unknown)."""
    return "–" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{100 * x:.1f}%"


def fmt_mrays(x):
    """Primary rays per second in millions, two decimals (three below 1)."""
    if x is None or not x or math.isnan(x):
        return "–"
    return f"{x / 1e6:.2f}" if x >= 1e6 else f"{x / 1e6:.3f}"


def peer_rows(view, results, width, height, threads, machine, commit):
    """Table rows, one per renderer present in `results` (name -> dict with render_s, rays_per_s, coverage, build_s, runs)."""
    rows = []
    for name in [n for n in RENDERERS if n in results] + [n for n in results if n not in RENDERERS]:
        r = results[name]
        rows.append(
            [
                f"`{view}`",
                name,
                fmt_s(r["render_s"]),
                fmt_mrays(r.get("rays_per_s")),
                fmt_cov(r.get("coverage")),
                f"{width}x{height}",
                threads,
                fmt_s(r.get("build_s")),
                r.get("runs", "–"),
                machine,
                commit,
            ]
        )
    return rows


PEER_HEADER = ["view", "renderer", "render s (median)", "primary Mrays/s", "coverage", "image", "threads", "build / pre-processing s", "runs", "machine", "dsr commit"]


def round_ratios(a, b):
    """Per-round ratios a[i] / b[i] of two renderers' render times from the same rounds (the shorter list's length)."""
    return [x / y for x, y in zip(a, b) if y > 0]


def ratio_rows(view, results):
    """Ratios of render times in the same run: each other renderer over dsr exact, and POV-Ray over OpenVDB;
    the ratio of the medians, and the median (min–max) of the per-round ratios."""
    pairs = [(n, "dsr exact") for n in ("dsr linear", "OpenVDB", "POV-Ray")] + [("POV-Ray", "OpenVDB")]
    rows = []
    for num, den in pairs:
        if num not in results or den not in results:
            continue
        a, b = results[num], results[den]
        per = round_ratios(a.get("render_runs_s", []), b.get("render_runs_s", []))
        per_txt = f"{median(per):.2f} ({min(per):.2f}–{max(per):.2f}, {len(per)} rounds)" if per else "–"
        rows.append([f"`{view}`", f"{num} / {den}", f"{div(a['render_s'], b['render_s']):.2f}", per_txt])
    return rows


RATIO_HEADER = ["view", "ratio", "of the median render times", "median of the per-round ratios (min–max)"]


def montage(paths, labels_out, tile, crop=None):
    """A 2-column grid PNG (bytes) of same-size PNG images: each cropped to `crop` = (x0, y0, side) or, without, every
    (width // tile)-th pixel, to tile x tile pixels; `labels_out` gets the order of the images (row-major)."""
    imgs = []
    for p in paths:
        w, h, px = read_rgb(p)
        if crop:
            x0, y0, side = crop
            step = max(1, side // tile)
        else:
            x0, y0, side = 0, 0, min(w, h)
            step = max(1, side // tile)
        rows = []
        for ty in range(tile):
            y = y0 + ty * step
            row = bytearray()
            for tx in range(tile):
                k = 3 * (y * w + x0 + tx * step)
                row += px[k:k + 3]
            rows.append(bytes(row))
        imgs.append(rows)
        labels_out.append(Path(p).stem)
    cols = 2
    nrows = (len(imgs) + cols - 1) // cols
    blank = bytes(3 * tile)
    out = bytearray()
    for r in range(nrows):
        for ty in range(tile):
            for c in range(cols):
                i = r * cols + c
                out += imgs[i][ty] if i < len(imgs) else blank
    return encode_rgb(cols * tile, nrows * tile, bytes(out))


def render_timing(scene_path, size, runs, threads):
    """dsr's render_timing example on a scene: (median s, coverage) or None when it is not built or fails."""
    if not RENDER_TIMING.exists():
        return None
    env = dict(os.environ, RAYON_NUM_THREADS=str(threads))
    r = subprocess.run([str(RENDER_TIMING), str(scene_path), str(size), str(runs), "off"], capture_output=True, text=True, env=env)
    m = re.search(r"median ([\d.]+) s .*coverage ([\d.]+)%", r.stdout)
    if r.returncode != 0 or not m:
        return None
    return float(m.group(1)), float(m.group(2)) / 100


def run(ctx):
    """The peers section's markdown; its numbers go to ctx["json"]["peers"]."""
    args = ctx["args"]
    work, threads, runs = ctx["work"], ctx["threads"], ctx["runs"]
    pov_runs = min(args.pov_runs or runs, runs)
    size = args.peer_size
    lines = ["## dsr beside OpenVDB and POV-Ray (same views, same run)", ""]
    vdb, vdb_note = ensure_vdb_bench(not args.no_install)
    if not vdb:
        log(f"peers: OpenVDB skipped: {vdb_note}")
        lines += [f"OpenVDB skipped: {vdb_note}.", ""]
        vdb_note = "OpenVDB skipped"
    povray, pov_note = ensure_povray(not args.no_install)
    if not povray:
        log(f"peers: POV-Ray skipped: {pov_note}")
        lines += [f"POV-Ray skipped: {pov_note}.", ""]
        pov_note = "POV-Ray skipped"
    else:
        ctx["povray"] = povray
    machine = machine_label(ctx.get("machine", {}))
    commit = short_commit()
    all_rows, all_ratios, out_json, notes = [], [], {}, []
    for scene_arg in args.peer_scenes:
        scene_path = Path(scene_arg) if Path(scene_arg).is_absolute() else REPO / scene_arg
        view = scene_path.name
        tag = scene_path.stem
        base = load_scene(scene_path)
        base.setdefault("image", {})
        base["image"]["width"], base["image"]["height"] = size, size
        base["image"]["samples"] = 1
        base.setdefault("render", {})["shadows"] = "off"
        width = height = size
        bg = [linear_to_srgb8(c) for c in base["image"].get("background", [0.1, 0.1, 0.14])]
        load_before = os.getloadavg()

        jobs = {}
        for mode in ("exact", "linear"):
            s = {**base, "render": {**base["render"], "intersection": mode}}
            jobs[f"dsr {mode}"] = write_scene(s, work / f"peers_{tag}_{mode}.toml")

        vdb_cmd = None
        if vdb:
            try:
                vol, _ = peer_volume(base)
                raw = work / f"peers_{tag}.f32"
                write_f32_raw(vol, raw)
                vdb_cmd = vdb_args(base, raw, width, height, threads, 1, work / f"peers_{tag}_openvdb.ppm")
            except ValueError as e:
                notes.append(f"`{view}`: OpenVDB skipped: {e}.")

        pov = None
        mg = None
        if povray:
            (vol,) = base["volumes"].values()
            df3_path = work / f"peers_{tag}.df3"
            info = df3.convert(vol["file"], str(df3_path), tuple(vol["dims"]), vol.get("dtype", "u8"), vol.get("endian", "little"), vol.get("header_bytes", 0))
            bound = math.ceil(math.sqrt(3.0) * info["max_neighbour_difference"] / min(vol.get("spacing", [1.0, 1.0, 1.0])))

            def make_pov(name, g):
                p = work / name
                p.write_text(pov_scene(base, df3_path.name, info, width, height, g))
                return p

            if args.max_gradient == "auto":
                log(f"peers: {view}: calibrating POV-Ray's max_gradient at {width}x{height} (safe bound {bound})")
                cal = povray_render(ctx, make_pov(f"peers_{tag}_calibrate.pov", float(bound)), width, height, work / f"peers_{tag}_pov_cal.png")
                found = cal["gradient_found"]
                mg = float(bound) if found is None else float(min(bound, math.ceil(found * GRADIENT_MARGIN)))
                notes.append(f"`{view}`: POV-Ray max_gradient {mg:g} ({GRADIENT_MARGIN} x the largest gradient met, {found}, in one render at the safe bound {bound}).")
            else:
                mg = float(args.max_gradient)
            pov = make_pov(f"peers_{tag}.pov", mg)

        runs_of = {name: [] for name in list(jobs) + (["OpenVDB"] if vdb_cmd else []) + (["POV-Ray"] if pov else [])}
        for r in range(runs):
            log(f"peers: {view} {width}x{height}, round {r + 1}/{runs}")
            for name, path in jobs.items():
                runs_of[name].append(dsr_render(ctx, path, out_png=work / f"peers_{tag}_{name.split()[1]}.png"))
            if vdb_cmd:
                try:
                    runs_of["OpenVDB"].append(vdb_render(vdb, vdb_cmd))
                except (RuntimeError, ValueError) as e:
                    first = (str(e).strip().splitlines() or ["?"])[0]
                    notes.append(f"`{view}`: OpenVDB failed in round {r + 1} and is left out of this view: {first}")
                    log(f"peers: {view}: OpenVDB failed: {e}")
                    vdb_cmd = None
                    del runs_of["OpenVDB"]
            if pov and r < pov_runs:
                runs_of["POV-Ray"].append(povray_render(ctx, pov, width, height, work / f"peers_{tag}_povray.png"))
        load_after = os.getloadavg()

        results = {}
        for name in jobs:
            s = summarise_runs(runs_of[name], False)
            results[name] = {
                "render_s": s["render_s"],
                "rays_per_s": s["rays_per_s"],
                "coverage": s["primary_hits"] / s["primary_rays"],
                "build_s": s["pre_s"],
                "wall_s": s["wall_s"],
                "runs": s["runs"],
                "render_runs_s": [x["render_s"] for x in runs_of[name]],
            }
        if vdb_cmd:
            v = runs_of["OpenVDB"]
            last = v[-1]
            results["OpenVDB"] = {
                "render_s": median([x["render_s"] for x in v]),
                "build_s": median([x["build_s"] for x in v]),
                "rebuild_s": median([x["rebuild_s"] for x in v]),
                "wall_s": median([x["wall_s"] for x in v]),
                "coverage": last["coverage"],
                "hits": last["hits"],
                "runs": len(v),
                "render_runs_s": [x["render_s"] for x in v],
                "openvdb_version": last["openvdb_version"],
                "level_set_active_voxels": last.get("level_set_active_voxels"),
            }
            results["OpenVDB"]["rays_per_s"] = div(width * height, results["OpenVDB"]["render_s"])
            w, h, px = read_ppm(work / f"peers_{tag}_openvdb.ppm")
            (work / f"peers_{tag}_openvdb.png").write_bytes(encode_rgb(w, h, px))
            vdb_note = f"OpenVDB {last['openvdb_version']}"
        if pov:
            p = runs_of["POV-Ray"]
            results["POV-Ray"] = {
                "render_s": median([x["render_s"] for x in p]),
                "build_s": median([x["pre_s"] for x in p]),
                "wall_s": median([x["wall_s"] for x in p]),
                "coverage": image_coverage(work / f"peers_{tag}_povray.png", bg),
                "coverage_from": "image",
                "runs": len(p),
                "render_runs_s": [x["render_s"] for x in p],
                "max_gradient": mg,
                "holes_warning": any(x["holes_warning"] for x in p),
            }
            results["POV-Ray"]["rays_per_s"] = div(width * height, results["POV-Ray"]["render_s"])
            if results["POV-Ray"]["holes_warning"]:
                notes.append(f"**`{view}`: POV-Ray warned that the isosurface may contain holes.**")

        # In-process medians of dsr (render_timing), when the example is built.
        for mode in ("exact", "linear"):
            t = render_timing(jobs[f"dsr {mode}"], size, runs, threads)
            if t:
                results[f"dsr {mode}, in-process (render_timing)"] = {
                    "render_s": t[0], "rays_per_s": div(width * height, t[0]), "coverage": t[1], "build_s": None, "runs": runs
                }

        # Images: each renderer's mask against dsr exact's.
        images = {"dsr exact": f"peers_{tag}_exact.png", "dsr linear": f"peers_{tag}_linear.png"}
        if vdb_cmd:
            images["OpenVDB"] = f"peers_{tag}_openvdb.png"
        if pov:
            images["POV-Ray"] = f"peers_{tag}_povray.png"
        cmp = {}
        if width * height <= args.compare_pixels_max:
            for name, f in images.items():
                if name != "dsr exact":
                    log(f"peers: {view}: comparing {name} with dsr exact")
                    c = compare_images(work / images["dsr exact"], work / f, bg)
                    cmp[name] = {k: c[k] for k in ("fg_a", "fg_b", "mask_mismatch", "iou", "mad", "bbox_a", "bbox_b", "iou_mirrored")}
        if ctx["out_dir"]:
            for name, f in images.items():
                shutil.copy(work / f, ctx["out_dir"] / f)
            if pov:
                shutil.copy(pov, ctx["out_dir"] / pov.name)
            # One small image per view for the repository (git ignores *.png but this can be added with -f):
            # the renderers side by side, halved, or for a small object its central half at full size.
            cmp_exact = cmp.get("OpenVDB") or cmp.get("POV-Ray")
            bb = cmp_exact["bbox_a"] if cmp_exact else None
            crop = None
            if bb and max(bb[2] - bb[0], bb[3] - bb[1]) < min(width, height) // 2:
                side = min(width, height) // 2
                cx, cy = (bb[0] + bb[2]) // 2, (bb[1] + bb[3]) // 2
                crop = (min(max(cx - side // 2, 0), width - side), min(max(cy - side // 2, 0), height - side), side)
            order = []
            tile = min(width, height) // 2
            (ctx["out_dir"] / f"peers_{tag}_montage.png").write_bytes(montage([work / f for f in images.values()], order, tile, crop))
            notes.append(
                f"`{view}`: `peers_{tag}_montage.png`: {', '.join(images)} (row-major, 2 columns), "
                + (f"the {crop[2]}² region at ({crop[0]}, {crop[1]}) at full size." if crop else "every second pixel.")
            )
        all_rows += peer_rows(view, results, width, height, threads, machine, commit)
        all_ratios += ratio_rows(view, results)
        for name, c in cmp.items():
            notes.append(
                f"`{view}`: {name} against dsr exact: foreground {c['fg_b']} / {c['fg_a']} pixels, {c['mask_mismatch']} in one mask only, "
                f"IoU {c['iou']:.4f} (mirrored {c['iou_mirrored']:.4f}), bounding boxes {c['bbox_b']} / {c['bbox_a']}."
            )
        notes.append(f"`{view}`: load average (1, 5, 15 min) {' '.join(f'{x:.2f}' for x in load_before)} before, {' '.join(f'{x:.2f}' for x in load_after)} after.")
        out_json[view] = {"size": [width, height], "results": results, "image_comparison": cmp, "load_before": load_before, "load_after": load_after}

    lines += [
        f"Shadows off, one ray per pixel, {threads} threads, {runs} round(s) (POV-Ray in {pov_runs if povray else 0}); every render a fresh process, "
        f"the renderers in turn in each round; {vdb_note}; {pov_note}. Coverage = primary rays that hit / primary rays "
        "(dsr and OpenVDB count their hits; POV-Ray's is its image's foreground pixels). Build / pre-processing: dsr load + classify; "
        "OpenVDB grid + `levelSetRebuild` + intersector set-up; POV-Ray parse + bounding.",
        "",
        md_table(PEER_HEADER, all_rows),
        "",
        "Ratios of median render times, same run:",
        "",
        md_table(RATIO_HEADER, all_ratios),
        "",
    ]
    lines += ["* " + n for n in notes] + [""]
    if ctx["out_dir"]:
        lines += [f"Images: `{show_path(ctx['out_dir'])}/peers_*.png`.", ""]
    ctx["json"]["peers"] = {"commit": commit, "machine": machine, "threads": threads, "runs": runs, "pov_runs": pov_runs, "views": out_json}
    return "\n".join(lines)
