"""Pixel comparisons of two renders (dsr against POV-Ray, or two dsr renders): foreground masks, IoU, colour difference.

Images are packed 8-bit sRGB (`png.read_rgb`). A pixel is foreground when a
channel is more than `tol` from the background colour (sRGB 0..255, from
`linear_to_srgb8` of the scene's linear background). The comparison against
the second image mirrored left-right is the handedness check: a camera
translated with the wrong handedness matches the mirror better.
"""

import re

from .png import read_rgb


def linear_to_srgb8(c):
    """Linear [0, 1] -> 8-bit sRGB, rounded (as dsr encodes its PNGs)."""
    c = min(max(c, 0.0), 1.0)
    s = 12.92 * c if c <= 0.0031308 else 1.055 * c ** (1 / 2.4) - 0.055
    return int(round(s * 255))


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
    wa, ha, a = read_rgb(path_a)
    wb, hb, b = read_rgb(path_b)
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

