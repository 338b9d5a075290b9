"""Shared fixtures and helpers: generated volumes, the PNG decoder, the CLI.

The PNG decoder is the bench's (`bench/dsrbench/png.py`, standard library
only): one decoder for the whole project, imported from the checkout.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[3]

sys.path.insert(0, str(REPO / "bench"))
from dsrbench import png  # noqa: E402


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
    """Decodes an 8-bit RGB/RGBA, non-interlaced PNG to an (H, W, C) uint8 array (the bench's decoder)."""
    img = png.decode(data)
    return np.frombuffer(img.pixels, dtype=np.uint8).reshape(img.height, img.width, img.channels)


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
