"""Section compare: dsr against POV-Ray 3.7 on the scene (hydrogen), shadows off and fast.

The volume becomes a df3 density file and the scene an equivalent POV-Ray
isosurface scene (`povscene`); the same view is rendered `runs` times by each
renderer in each mode of `COMPARE_MODES`, and the table gives medians of
pre-processing, render, total and wall time, primary rays/s and the ratio
dsr / POV-Ray, with a verdict on the target POV-Ray / dsr >= `SPEEDUP_TARGET`.
POV-Ray's `max_gradient` is calibrated once on the shadowed scene (`auto`).
The images are compared (framing, handedness, holes; `images`).
Skipped with a message when POV-Ray is missing and cannot be installed.
"""

import json
import math
import shutil

from .. import df3
from ..dsr import dsr_median
from ..images import compare_images, linear_to_srgb8
from ..povray import ensure_povray, povray_median, povray_render
from ..povscene import pov_scene
from ..report import comparison_rows, image_comparison_rows, md_table, verdict
from ..scenefile import load_scene, write_scene
from ..util import div, log, show_path

# Safety factor on the largest gradient POV-Ray reports having met.
GRADIENT_MARGIN = 1.25

# compare: the dsr shadow modes rendered against POV-Ray (off: POV-Ray's
# lights shadowless; otherwise casting shadows), and the target speed-up:
# POV-Ray time / dsr time at least this, in each mode.
COMPARE_MODES = ("off", "fast")
SPEEDUP_TARGET = 50.0


def run(ctx):
    """The compare section's markdown; its numbers go to ctx["json"]["compare"]."""
    args = ctx["args"]
    lines = ["## dsr against POV-Ray 3.7 (hydrogen, `examples/hydrogen_paper.toml`), shadows off and on", ""]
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
