"""Section sweep: the cost of shadows, 0..4 point lights, each rendered with shadows off, fast and naive.

The headline is render time with shadows `fast` over the same k lights with
shadows `off`, against `SHADOW_COST_TARGETS`; a second table gives every
render with its ratio to the k = 0 render (dsr's headlight) and the shadow
counters from `--stats`. The three modes of a k are interleaved in every round.
"""

import json
from pathlib import Path

from ..dsr import dsr_medians_interleaved
from ..report import fmt_s, md_table, verdict
from ..scenefile import load_scene, write_scene
from ..util import div, log

# Shadow sweep lights (world coordinates of the hydrogen box [0, 127]^3),
# colour 0.5 each; light k is added for k lights. The fourth sits below.
SWEEP_LIGHTS = [
    [400.0, -300.0, 500.0],
    [-350.0, -150.0, 400.0],
    [250.0, 400.0, 300.0],
    [63.5, 63.5, -400.0],
]

# sweep: the largest allowed render time with shadows `fast` over the same
# lights with shadows off, by number of lights (the paper's queen: 3.4 for
# one light and 6.2 for four, against its plain render).
SHADOW_COST_TARGETS = {1: 1.3, 4: 2.0}


def run(ctx):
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
