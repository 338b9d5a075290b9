"""The scaling section's object, a torus, and its 16-bit raw file (written in pure Python).

dsr voxelises the implicit torus itself at load (`implicit = SCALING_TORUS`,
`bounds = SCALING_BOUNDS`, `resolution` N: an N^3 grid, cubic bounds). It cannot
export that volume, so `write_torus_u16` writes the same samples as a
little-endian u16 raw file, x fastest, with the surface at iso `U16_ISO`.
"""

import bisect
import math
import sys
from array import array

# A torus about z in the cube [-1.5, 1.5]^3 (cubic bounds, so `resolution` N
# gives an N^3 grid). The implicit field is dsr's: minor - (distance to the
# ring circle), world units, iso 0.
SCALING_TORUS = {"type": "torus", "center": [0.0, 0.0, 0.0], "major": 1.0, "minor": 0.35}
SCALING_BOUNDS = [[-1.5, -1.5, -1.5], [1.5, 1.5, 1.5]]
# The 16-bit file of the same torus: U16_ISO + U16_PER_VOXEL x (the field in
# voxels), rounded and clamped to 0..65535 (a band of about +-32 voxels round
# the surface keeps its exact values; the surface is U16_ISO).
U16_ISO = 32768
U16_PER_VOXEL = 1000.0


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
