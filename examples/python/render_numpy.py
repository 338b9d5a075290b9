"""Render an isosurface of a numpy field with dsr and save it as a PNG.

    pip install ./bindings/python
    python examples/python/render_numpy.py -o blobs.png --size 512

The field is a sum of Gaussian "metaballs" sampled on a (nz, ny, nx) grid;
values above ``iso`` are inside the surface.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import dsr


def metaballs(n: int = 96) -> np.ndarray:
    """Three blobs on [-1, 1]^3 as float32 of shape (n, n, n), indexed [z, y, x]."""
    z, y, x = np.mgrid[-1 : 1 : n * 1j, -1 : 1 : n * 1j, -1 : 1 : n * 1j]
    centres = [(-0.35, 0.0, -0.1, 0.30), (0.35, 0.1, 0.05, 0.25), (0.0, -0.25, 0.35, 0.20)]
    f = np.zeros_like(x)
    for cx, cy, cz, r in centres:
        f += np.exp(-((x - cx) ** 2 + (y - cy) ** 2 + (z - cz) ** 2) / (r * r))
    return f.astype(np.float32)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-o", "--output", default="blobs.png", help="PNG to write")
    ap.add_argument("--size", type=int, default=512, help="image width and height")
    ap.add_argument("--grid", type=int, default=96, help="samples per axis")
    ap.add_argument("--iso", type=float, default=0.5)
    args = ap.parse_args()

    # spacing maps the grid onto [-1, 1]^3 in world units (x, y, z)
    n = args.grid
    vol = dsr.Volume(metaballs(n), spacing=2.0 / (n - 1), origin=(-1.0, -1.0, -1.0))
    print(vol)

    t0 = time.perf_counter()
    result = dsr.render(
        vol,
        iso=args.iso,
        width=args.size,
        height=args.size,
        camera=dsr.Camera(eye=(1.6, -2.1, 1.4), look_at=(0, 0, 0), fov=35),
        lights=[
            {"type": "point", "position": (3.0, -2.0, 4.0), "color": (1.0, 0.95, 0.9)},
            {"type": "directional", "direction": (1.0, 1.0, -0.3), "intensity": 0.25},
        ],
        shadows="fast",
        color=(0.35, 0.6, 0.9),
        return_result=True,
    )
    print(f"rendered {args.size}x{args.size} in {time.perf_counter() - t0:.2f} s: {result.stats['primary_hits']} hits")
    result.save(args.output)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
