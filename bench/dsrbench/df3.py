"""Convert a raw volume to POV-Ray's df3 density file (standard library only).

df3 layout: a big-endian header of three unsigned 16-bit sizes (nx, ny, nz),
then the voxels, x fastest, then y, then z, big-endian. POV-Ray infers the
voxel width from the file size (1, 2 or 4 bytes); this writes 16-bit voxels,
which POV-Ray reads as ``value / 65535`` in [0, 1].

Values are mapped linearly from ``[lo, hi]`` to ``[0, 65535]`` (clamped and
rounded). For ``u8`` input the default range is [0, 255], so each voxel is
``v * 257`` and the mapping is exact: an isovalue ``iso`` becomes the density
``(iso - lo) / (hi - lo)``. Other types default to the data's min and max.

Usage (the command line is `bench/df3.py`):
    bench/df3.py IN.raw OUT.df3 --dims NX,NY,NZ [--dtype u8] [--endian little]
                 [--header-bytes 0] [--range LO,HI]

Prints one JSON line: dims, lo, hi and the largest absolute difference
between neighbouring samples along an axis (in input units), from which a
safe isosurface max_gradient follows.
"""

import argparse
import array
import gzip
import json
import sys

# dtype name -> (array typecode, bytes per sample)
DTYPES = {
    "u8": ("B", 1),
    "i8": ("b", 1),
    "u16": ("H", 2),
    "i16": ("h", 2),
    "u32": ("I", 4),
    "i32": ("i", 4),
    "f32": ("f", 4),
    "f64": ("d", 8),
}


def read_raw(path, dims, dtype, endian="little", header_bytes=0):
    """The samples of a raw (optionally gzipped) volume as a flat list-like array, x fastest."""
    code, size = DTYPES[dtype]
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rb") as f:
        data = f.read()
    n = dims[0] * dims[1] * dims[2]
    body = data[header_bytes:header_bytes + n * size]
    if len(body) != n * size:
        raise ValueError(f"{path}: expected {n * size} bytes after the header, found {len(body)}")
    a = array.array(code)
    if a.itemsize != size:
        raise ValueError(f"platform array item size for {dtype} is {a.itemsize}, not {size}")
    a.frombytes(body)
    if size > 1 and (endian == "big") != (sys.byteorder == "big"):
        a.byteswap()
    return a


def max_neighbour_difference(a, dims):
    """Largest |a[i+1] - a[i]| between axis neighbours (bounds the interpolant's gradient per axis)."""
    nx, ny, nz = dims
    best = 0.0
    strides = (1, nx, nx * ny)
    for axis, stride in enumerate(strides):
        extent = dims[axis]
        # Compare each sample with its successor along the axis, slice by slice.
        for k in range(nz):
            for j in range(ny):
                row0 = (k * ny + j) * nx
                if axis == 0:
                    row = a[row0:row0 + nx]
                    for i in range(nx - 1):
                        d = abs(row[i + 1] - row[i])
                        if d > best:
                            best = d
                else:
                    idx_j = j if axis == 1 else k
                    if idx_j + 1 >= extent:
                        continue
                    row = a[row0:row0 + nx]
                    nxt = a[row0 + stride:row0 + stride + nx]
                    for i in range(nx):
                        d = abs(nxt[i] - row[i])
                        if d > best:
                            best = d
    return float(best)


def write_df3(path, a, dims, lo, hi):
    """Write `a` (x fastest) to a 16-bit df3, mapping [lo, hi] linearly onto [0, 65535]."""
    if not hi > lo:
        raise ValueError(f"empty value range [{lo}, {hi}]")
    scale = 65535.0 / (hi - lo)
    out = array.array("H", bytes(2 * len(a)))
    for i, v in enumerate(a):
        q = round((v - lo) * scale)
        out[i] = 0 if q < 0 else (65535 if q > 65535 else q)
    if sys.byteorder == "little":
        out.byteswap()
    header = array.array("H", dims)
    if sys.byteorder == "little":
        header.byteswap()
    with open(path, "wb") as f:
        f.write(header.tobytes())
        f.write(out.tobytes())


def convert(src, dst, dims, dtype="u8", endian="little", header_bytes=0, value_range=None):
    """Convert `src` to `dst`; returns a dict with dims, lo, hi and max_neighbour_difference."""
    if any(not 1 <= d <= 65535 for d in dims):
        raise ValueError(f"df3 sizes must be in 1..65535, got {dims}")
    a = read_raw(src, dims, dtype, endian, header_bytes)
    if value_range is not None:
        lo, hi = value_range
    elif dtype == "u8":
        lo, hi = 0.0, 255.0
    else:
        lo, hi = float(min(a)), float(max(a))
    write_df3(dst, a, dims, lo, hi)
    return {
        "dims": list(dims),
        "lo": lo,
        "hi": hi,
        "max_neighbour_difference": max_neighbour_difference(a, dims),
    }


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("src")
    p.add_argument("dst")
    p.add_argument("--dims", required=True, help="NX,NY,NZ")
    p.add_argument("--dtype", default="u8", choices=sorted(DTYPES))
    p.add_argument("--endian", default="little", choices=["little", "big"])
    p.add_argument("--header-bytes", type=int, default=0)
    p.add_argument("--range", help="LO,HI mapped onto 0..65535 (default: 0,255 for u8, else min,max)")
    args = p.parse_args(argv)
    dims = tuple(int(s) for s in args.dims.split(","))
    if len(dims) != 3:
        p.error("--dims takes NX,NY,NZ")
    rng = tuple(float(s) for s in args.range.split(",")) if args.range else None
    info = convert(args.src, args.dst, dims, args.dtype, args.endian, args.header_bytes, rng)
    print(json.dumps(info))


if __name__ == "__main__":
    main()
