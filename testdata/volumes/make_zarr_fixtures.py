#!/usr/bin/env python3
"""Writes the small Zarr arrays and OME-Zarr images under
testdata/volumes/zarr/ that dsr's Zarr reader is tested on, with the
zarr-python package (an independent writer).

Provenance: written by this script with zarr 3.1 (numcodecs 0.16) and
numpy 2; rerun with
    python3 -m venv /tmp/venv && /tmp/venv/bin/pip install zarr numpy
    /tmp/venv/bin/python testdata/volumes/make_zarr_fixtures.py

Contents (every plain array holds value[z, y, x] = x + 10*y + 100*z):
  v2_blosc.zarr    Zarr v2, int16 (z, y, x) = (3, 4, 5), chunks (2, 2, 3), blosc lz4 + shuffle
  v2_zstd.zarr     Zarr v2, float32, chunks (2, 3, 2), zstd
  v2_gzip.zarr     Zarr v2, uint16, chunks (3, 4, 5), gzip
  v2_u8.zarr       Zarr v2, uint8, chunks (2, 2, 3), zstd (added for issue 20 with zarr 3.1.6)
  v3_zstd.zarr     Zarr v3, uint16, chunks (2, 2, 2), zstd
  v3_gzip.zarr     Zarr v3, float64, chunks (2, 2, 3), gzip; one chunk all fill value (not written)
  v3_sharded.zarr  Zarr v3, int32, shards (2, 4, 6) of chunks (1, 2, 3), blosc zstd
  ome04.zarr       OME-NGFF 0.4 (Zarr v2): levels "0" (4, 6, 8) and "1" (2, 3, 4), uint16,
                   level 0 value x + 10 y + 100 z, level 1 = level 0 [::2, ::2, ::2];
                   dataset scale (z, y, x) (2, 0.5, 0.25) and (4, 1, 0.5) + translation (1, 0.25, 0.125);
                   multiscale-level translation (10, 20, 30)
  ome05.zarr       OME-NGFF 0.5 (Zarr v3): axes c, z, y, x, one channel, one level (1, 4, 6, 8),
                   scale (1, 2, 0.5, 0.25), translation (0, -1, -2, -3)
  ome05_2ch.zarr   as ome05.zarr with two channels, channel c = ramp + 1000 c (refused without a channel choice)
"""

import shutil
from pathlib import Path

import numcodecs
import numpy as np
import zarr
from zarr.codecs import BloscCodec, GzipCodec, ZstdCodec

OUT = Path(__file__).resolve().parent / "zarr"


def ramp(shape, dtype):
    z, y, x = np.mgrid[0 : shape[0], 0 : shape[1], 0 : shape[2]]
    return (x + 10 * y + 100 * z).astype(dtype)


def plain(name, fmt, dtype, chunks, compressor, shape=(3, 4, 5), data=None, **kw):
    a = zarr.create_array(store=str(OUT / name), shape=shape, chunks=chunks, dtype=dtype, zarr_format=fmt,
                          compressors=compressor, fill_value=0, **kw)
    a[:] = ramp(shape, dtype) if data is None else data
    return a


def ome04():
    g = zarr.open_group(str(OUT / "ome04.zarr"), mode="w", zarr_format=2)
    full = ramp((4, 6, 8), "uint16")
    for path, data in (("0", full), ("1", full[::2, ::2, ::2])):
        a = g.create_array(path, shape=data.shape, chunks=(2, 3, 4), dtype="uint16",
                           compressors=numcodecs.Blosc(cname="zstd", clevel=3), fill_value=0)
        a[:] = data
    axes = [{"name": n, "type": "space", "unit": "micrometer"} for n in "zyx"]
    g.attrs["multiscales"] = [{
        "version": "0.4",
        "name": "ramp",
        "axes": axes,
        "datasets": [
            {"path": "0", "coordinateTransformations": [{"type": "scale", "scale": [2.0, 0.5, 0.25]}]},
            {"path": "1", "coordinateTransformations": [{"type": "scale", "scale": [4.0, 1.0, 0.5]},
                                                        {"type": "translation", "translation": [1.0, 0.25, 0.125]}]},
        ],
        "coordinateTransformations": [{"type": "scale", "scale": [1.0, 1.0, 1.0]},
                                      {"type": "translation", "translation": [10.0, 20.0, 30.0]}],
    }]


def ome05(name, channels):
    g = zarr.open_group(str(OUT / name), mode="w", zarr_format=3)
    data = np.stack([ramp((4, 6, 8), "uint16") + 1000 * c for c in range(channels)])
    a = g.create_array("0", shape=data.shape, chunks=(1, 2, 3, 4), dtype="uint16", compressors=ZstdCodec(level=3),
                       fill_value=0)
    a[:] = data
    axes = [{"name": "c", "type": "channel"}] + [{"name": n, "type": "space", "unit": "millimeter"} for n in "zyx"]
    g.attrs["ome"] = {"version": "0.5", "multiscales": [{
        "name": name,
        "axes": axes,
        "datasets": [{"path": "0", "coordinateTransformations": [
            {"type": "scale", "scale": [1.0, 2.0, 0.5, 0.25]},
            {"type": "translation", "translation": [0.0, -1.0, -2.0, -3.0]}]}],
    }]}


def main():
    if OUT.exists():
        shutil.rmtree(OUT)
    OUT.mkdir(parents=True)
    plain("v2_blosc.zarr", 2, "int16", (2, 2, 3), numcodecs.Blosc(cname="lz4", clevel=5, shuffle=numcodecs.Blosc.SHUFFLE))
    plain("v2_zstd.zarr", 2, "float32", (2, 3, 2), numcodecs.Zstd(level=3))
    plain("v2_gzip.zarr", 2, "uint16", (3, 4, 5), numcodecs.GZip(level=5))
    plain("v2_u8.zarr", 2, "uint8", (2, 2, 3), numcodecs.Zstd(level=3))
    plain("v3_zstd.zarr", 3, "uint16", (2, 2, 2), ZstdCodec(level=3))
    data = ramp((3, 4, 5), "float64")
    data[0:2, 2:4, 3:5] = 0  # exactly one chunk of fill values, which zarr does not write
    plain("v3_gzip.zarr", 3, "float64", (2, 2, 3), GzipCodec(level=5), data=data)
    plain("v3_sharded.zarr", 3, "int32", (1, 2, 3), BloscCodec(cname="zstd", clevel=3), shape=(2, 4, 6),
          shards=(2, 4, 6))
    ome04()
    ome05("ome05.zarr", 1)
    ome05("ome05_2ch.zarr", 2)
    total = sum(p.stat().st_size for p in OUT.rglob("*") if p.is_file())
    print(f"wrote {OUT} ({total} bytes)")


if __name__ == "__main__":
    main()
