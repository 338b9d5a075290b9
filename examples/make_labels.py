"""Writes examples/data/labels_48x48x48_uint8.raw.gz: a small synthetic
segmentation (label map) for examples/labels.toml, voxelised from implicit
shapes on a 48³ grid (index units, centre 23.5):

* label 1: a ball of radius 16 (the "skin", shown translucent);
* label 2: a ball of radius 7 inside it, off centre (hidden unless label 1 is
  translucent);
* label 3: a torus (ring radius 17, tube radius 4.5) around the z axis,
  cutting into label 1 at its equator (it wins where they overlap);
* 0 elsewhere.

Headerless uint8, x fastest, gzip-compressed.

    python3 examples/make_labels.py
"""
import gzip

import numpy as np

n = 48
c = (n - 1) / 2.0
z, y, x = np.meshgrid(*(np.arange(n, dtype=np.float64) - c,) * 3, indexing="ij")
seg = np.zeros((n, n, n), np.uint8)
seg[x**2 + y**2 + z**2 <= 16.0**2] = 1
seg[(x + 5.0) ** 2 + (y - 2.0) ** 2 + (z - 3.0) ** 2 <= 7.0**2] = 2
seg[(np.sqrt(x**2 + y**2) - 17.0) ** 2 + z**2 <= 4.5**2] = 3
with gzip.GzipFile("examples/data/labels_48x48x48_uint8.raw.gz", "wb", mtime=0) as f:
    f.write(seg.tobytes())
