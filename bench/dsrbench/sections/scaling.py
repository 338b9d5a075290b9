"""Section scaling: cost against volume size (one torus at N^3 for several N), and peak memory.

The implicit torus (`torus.SCALING_TORUS`) is voxelised by dsr at each
resolution and rendered from the same view; per resolution voxelisation,
classification and render time, cells visited, blocks skipped and the dsr
process's peak RSS. The largest N is rendered again from a 16-bit raw file
(`torus.write_torus_u16`), compared with the f32 image and checked against
the 4 GiB limit; the scene (hydrogen) at the same size gives a reference RSS.
"""

import math
import shutil
import time
from pathlib import Path

from ..dsr import dsr_median, rss_method
from ..images import compare_images, linear_to_srgb8
from ..report import fmt_mib, fmt_s, md_table, verdict
from ..scenefile import load_scene, toml_value, write_scene
from ..torus import SCALING_BOUNDS, SCALING_TORUS, U16_ISO, U16_PER_VOXEL, write_torus_u16
from ..util import div, log, show_path

# The view: the torus from above at an angle, one point light, shadows off.
SCALING_CAMERA = {"eye": [3.2, -2.6, 2.4], "look_at": [0.0, 0.0, -0.1], "up": [0.0, 0.0, 1.0], "fov": 40.0}
SCALING_LIGHT = {"type": "point", "position": [4.0, -3.0, 6.0], "color": [1.0, 1.0, 1.0]}
# The memory limit for a 512^3 16-bit volume ("within 4 GB"), MiB:
# 4 GiB; 4 GB = 4e9 bytes = 3815 MiB is reported too.
MEMORY_LIMIT_MIB = 4096
MEMORY_LIMIT_GB_MIB = 4e9 / 2**20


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


def run(ctx):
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
