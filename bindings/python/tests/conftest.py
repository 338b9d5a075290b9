"""Shared fixtures and helpers: generated volumes, a tiny PNG decoder, the CLI."""

from __future__ import annotations

import os
import struct
import zlib
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[3]


def sphere_field(n: int = 32, radius: float = 0.6) -> np.ndarray:
    """``radius - |p|`` on ``[-1, 1]^3`` as float32 of shape (n, n, n): positive inside."""
    z, y, x = np.mgrid[-1 : 1 : n * 1j, -1 : 1 : n * 1j, -1 : 1 : n * 1j]
    return (radius - np.sqrt(x * x + y * y + z * z)).astype(np.float32)


def blob_field(shape=(20, 24, 28)) -> np.ndarray:
    """An asymmetric smooth field (so axis mix-ups change the picture)."""
    nz, ny, nx = shape
    z, y, x = np.meshgrid(
        np.linspace(-1, 1, nz), np.linspace(-1, 1, ny), np.linspace(-1, 1, nx), indexing="ij"
    )
    f = np.exp(-((x - 0.3) ** 2 * 4 + y**2 * 6 + (z + 0.2) ** 2 * 3)) + 0.6 * np.exp(
        -((x + 0.4) ** 2 * 10 + (y - 0.3) ** 2 * 8 + z**2 * 12)
    )
    return f.astype(np.float32)


def srgb8(c: float) -> int:
    """The core's linear -> 8-bit sRGB encoding."""
    c = min(max(c, 0.0), 1.0)
    s = 12.92 * c if c <= 0.0031308 else 1.055 * c ** (1 / 2.4) - 0.055
    return int(s * 255.0 + 0.5)


def decode_png(data: bytes) -> np.ndarray:
    """Decodes an 8-bit RGB/RGBA, non-interlaced PNG to an (H, W, C) uint8 array."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, width = 8, b"", None
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos : pos + 4])
        kind, body = data[pos + 4 : pos + 8], data[pos + 8 : pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            width, height, depth, color, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and color in (2, 6) and interlace == 0, (depth, color, interlace)
            bpp = 3 if color == 2 else 4
        elif kind == b"IDAT":
            idat += body
        elif kind == b"IEND":
            break
    assert width is not None
    raw = zlib.decompress(idat)
    stride = width * bpp
    out = bytearray(height * stride)
    prev = bytearray(stride)
    for r in range(height):
        f = raw[r * (stride + 1)]
        line = bytearray(raw[r * (stride + 1) + 1 : (r + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 0xFF
            elif f == 2:
                line[i] = (line[i] + b) & 0xFF
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 0xFF
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pred) & 0xFF
            else:
                assert f == 0, f"bad filter {f}"
        out[r * stride : (r + 1) * stride] = line
        prev = line
    return np.frombuffer(bytes(out), dtype=np.uint8).reshape(height, width, bpp)


@pytest.fixture(scope="session")
def cli() -> Path:
    """The `dsr` CLI binary: $DSR_CLI, else target/{debug,release}/dsr (built by run_tests.sh)."""
    env = os.environ.get("DSR_CLI")
    candidates = [Path(env)] if env else [REPO / "target" / "debug" / "dsr", REPO / "target" / "release" / "dsr"]
    for c in candidates:
        if c.is_file() and os.access(c, os.X_OK):
            return c
    pytest.skip("the dsr CLI is not built (cargo build -p dsr-cli, or set DSR_CLI)")


@pytest.fixture
def sphere() -> np.ndarray:
    return sphere_field()


@pytest.fixture
def blob() -> np.ndarray:
    return blob_field()
