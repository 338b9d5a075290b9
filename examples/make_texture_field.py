"""Writes examples/data/waves_33x33x33_float32.npy: a smooth synthetic field over
the hydrogen atom's box (0..127 in x, y, z), used as the "second field" that
examples/hydrogen_textured.toml maps onto the isosurface (the paper's CFD
example: temperature on a pressure isosurface). Shape (nz, ny, nx), C order.

    python3 examples/make_texture_field.py
"""
import numpy as np

n = 33
x = np.linspace(0.0, 127.0, n)
z, y, xx = np.meshgrid(x, x, x, indexing="ij")
field = np.sin(xx / 9.0) * np.cos(y / 13.0) + (z - 63.5) / 90.0
np.save("examples/data/waves_33x33x33_float32.npy", field.astype(np.float32))
