"""Section table1: the paper's Table 1 for dsr, render time against image size, with least-squares fits.

The scene (hydrogen) at N x N for each of `--sizes`, the sizes interleaved in
every round; per size pre-processing, render and total time, rays/s and
cells visited per ray beside the paper's seconds (`PAPER_TABLE1`), then fits
t = a + b P of render and total time against the pixel count P, with R², and
the same fit of the paper's numbers.
"""

from pathlib import Path

from ..dsr import dsr_medians_interleaved
from ..report import fit_text, fmt_rate, fmt_s, md_table
from ..scenefile import load_scene, write_scene
from ..util import linear_fit, log

# Jones 1997, Table 1 (275 MHz Alpha): image side, seconds.
PAPER_TABLE1 = {100: 0.65, 400: 10.25, 800: 40.582, 1500: 143.244, 2500: 398.534, 4000: 1017.926}


def run(ctx):
    """The table1 section's markdown; its rows go to ctx["json"]["table1"]."""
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
