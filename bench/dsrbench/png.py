"""The project's one PNG decoder: 8-bit RGB or RGBA, non-interlaced (standard library only: zlib, struct); and `encode_rgb`, a minimal RGB encoder.

dsr writes exactly these (`image.rs`); the bench reads them to compare renders
(`images`), and the Python tests (`bindings/python/tests/conftest.py`) to check
saved and `_repr_png_` images against the arrays. Anything else (palette,
grey, 16-bit, Adam7, a bad filter byte, a missing IHDR) raises `ValueError`.

Pixels come back row-major, top row first, channels interleaved: `Png.pixels`
holds `height * width * channels` bytes, the layout of a C-order
`(height, width, channels)` uint8 array.
"""

import struct
import zlib
from pathlib import Path
from typing import NamedTuple

SIGNATURE = b"\x89PNG\r\n\x1a\n"
# PNG colour type -> channels (2: truecolour, 6: truecolour with alpha)
CHANNELS = {2: 3, 6: 4}


class Png(NamedTuple):
    """A decoded image: size, channels (3 or 4) and the interleaved 8-bit samples."""

    width: int
    height: int
    channels: int
    pixels: bytes


def decode(data):
    """Decode PNG file contents (bytes) to a `Png`; `ValueError` when not an 8-bit RGB/RGBA non-interlaced PNG."""
    if data[:8] != SIGNATURE:
        raise ValueError("not a PNG")
    width, height, channels, idat = read_chunks(data)
    raw = zlib.decompress(idat)
    stride = width * channels
    if len(raw) != height * (stride + 1):
        raise ValueError(f"image data is {len(raw)} bytes, expected {height * (stride + 1)} for {width}x{height}x{channels}")
    out = bytearray()
    prev = bytearray(stride)
    for y in range(height):
        start = y * (stride + 1)
        line = unfilter(raw[start], bytearray(raw[start + 1:start + 1 + stride]), prev, channels)
        out += line
        prev = line
    return Png(width, height, channels, bytes(out))


def read_chunks(data):
    """(width, height, channels, concatenated IDAT) from the chunks after the signature; checks IHDR."""
    pos, idat, header = 8, [], None
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        pos += 12 + n
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
    if header is None:
        raise ValueError("no IHDR chunk")
    width, height, depth, color, _, _, interlace = header
    if depth != 8 or interlace != 0 or color not in CHANNELS:
        raise ValueError(f"only 8-bit non-interlaced RGB/RGBA PNGs are read (depth {depth}, type {color}, interlace {interlace})")
    return width, height, CHANNELS[color], b"".join(idat)


def unfilter(f, line, prev, bpp):
    """Undo filter type `f` on one scanline in place (`prev`: the row above, decoded); returns it."""
    stride = len(line)
    if f == 0:
        pass
    elif f == 1:  # Sub
        for x in range(bpp, stride):
            line[x] = (line[x] + line[x - bpp]) & 255
    elif f == 2:  # Up
        for x in range(stride):
            line[x] = (line[x] + prev[x]) & 255
    elif f == 3:  # Average
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            line[x] = (line[x] + ((a + prev[x]) >> 1)) & 255
    elif f == 4:  # Paeth
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            p = a + b - c
            pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            pred = a if (pa <= pb and pa <= pc) else (b if pb <= pc else c)
            line[x] = (line[x] + pred) & 255
    else:
        raise ValueError(f"bad filter type {f}")
    return line


def read_rgb(path):
    """(width, height, RGB bytes) of a PNG file, alpha dropped; `ValueError` naming the file on a bad one."""
    try:
        img = decode(Path(path).read_bytes())
    except ValueError as e:
        raise ValueError(f"{path}: {e}") from None
    if img.channels == 3:
        return img.width, img.height, img.pixels
    n = img.width * img.height
    rgb = bytearray(3 * n)
    for c in range(3):
        rgb[c::3] = img.pixels[c::4]
    return img.width, img.height, bytes(rgb)


def encode_rgb(width, height, pixels):
    """PNG bytes of packed 8-bit RGB `pixels` (rows top first, filter type 0): the OpenVDB peer's PPM saved as PNG."""
    stride = 3 * width
    if len(pixels) != stride * height:
        raise ValueError(f"{len(pixels)} bytes of pixels, expected {stride * height} for {width}x{height} RGB")

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))

    raw = b"".join(b"\x00" + pixels[y * stride:(y + 1) * stride] for y in range(height))
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return SIGNATURE + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
