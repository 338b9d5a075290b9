"""Markdown for the results: tables, number formats, verdicts and the rows shared by several sections.

Missing or undefined numbers (None, nan) print as an en dash; seconds keep
three decimals below 100 s; rates use k / M suffixes.
"""

import math


def md_table(header, rows):
    """A markdown table: a header row, the separator, one line per row (cells str()-ed)."""
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def fmt_s(x):
    """Seconds: 3 decimals below 100, 1 above; a dash for None or nan."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    return f"{x:.3f}" if x < 100 else f"{x:.1f}"


def fmt_rate(x):
    """A rate (per second) with a k or M suffix; a dash for None, 0 or nan."""
    if x is None or not x or math.isnan(x):
        return "–"
    if x >= 1e6:
        return f"{x / 1e6:.2f} M"
    if x >= 1e3:
        return f"{x / 1e3:.1f} k"
    return f"{x:.0f}"


def fmt_mib(x):
    """MiB: no decimals from 10 up, 2 below."""
    return f"{x:.0f}" if x >= 10 else f"{x:.2f}"


def fit_text(a, b, r2):
    """'t = a s + b µs x P, R² = r2' with the signs written out."""
    return f"t = {a:.4g} s {'+' if b >= 0 else '-'} {abs(b) * 1e6:.4g} µs x P, R² = {r2:.6f}"


def ratio(a, b):
    """a / b to three decimals, or a dash when b is zero."""
    return f"{a / b:.3f}" if b else "–"


def verdict(ok):
    """Bold met / not met."""
    return "**met**" if ok else "**not met**"


def comparison_rows(dr, pr, dsr_label, pov_label, ratio_label):
    """Table rows of a dsr and a POV-Ray timing and their ratios."""

    def row(label, r):
        return [label, fmt_s(r["pre_s"]), fmt_s(r["render_s"]), fmt_s(r["total_s"]), fmt_s(r["wall_s"]), fmt_rate(r["rays_per_s"])]

    keys = ["pre_s", "render_s", "total_s", "wall_s", "rays_per_s"]
    return [row(dsr_label, dr), row(pov_label, pr), [ratio_label] + [ratio(dr[k], pr[k]) for k in keys]]


def image_comparison_rows(cs, npix):
    """Rows of the image comparison table, one value column per `images.compare_images` result in `cs`."""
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
