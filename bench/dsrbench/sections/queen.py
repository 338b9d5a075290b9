"""Section queen: the paper's Table 2, the queen chess piece voxelised, and POV-Ray on the same mesh.

dsr renders `examples/queen_shadows.toml` (the STL voxelised at load) plain,
with reflections and with k lights and fast shadows (cumulative rows),
intersection `linear`, beside the paper's seconds (`PAPER_TABLE2`). POV-Ray
renders the mesh as a mesh2 (`stl`, `povscene.pov_mesh_scene`) with the plain
row's camera, light (shadowless, as in the paper), material and background;
the two plain images are compared for framing.
"""

import json
import shutil
import time
from pathlib import Path

from .. import REPO
from ..dsr import dsr_has_subcommand, dsr_median
from ..images import compare_images, linear_to_srgb8
from ..povray import ensure_povray, povray_median
from ..povscene import pov_mesh_scene
from ..report import comparison_rows, fmt_s, image_comparison_rows, md_table, ratio
from ..scenefile import load_scene, write_scene
from ..stl import read_stl_binary
from ..util import log, show_path

QUEEN = REPO / "examples" / "queen_shadows.toml"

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

# Queen lights 3 and 4 for Table 2's "with k lights" rows (world
# coordinates, mm; the queen stands on z = -1 in x, y in [-10, 10] x [-20, 0],
# up to z = 54); lights 1 and 2 are queen_shadows.toml's own.
QUEEN_EXTRA_LIGHTS = [
    {"type": "point", "position": [70.0, 60.0, 90.0], "color": [0.3, 0.3, 0.3]},
    {"type": "point", "position": [-40.0, -120.0, 35.0], "color": [0.3, 0.3, 0.3]},
]


def run(ctx):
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
