"""A minimal PNG encoder for the tests: 8-bit RGB/RGBA, a chosen filter type per row, IDAT split in pieces.

Written independently of `dsrbench.png` (the forward filters of the PNG
specification), so that decoding what it writes checks the decoder.
"""

import struct
import zlib


def paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    return a if pa <= pb and pa <= pc else (b if pb <= pc else c)


def filter_row(f, row, prev, bpp):
    """The filtered bytes of one row (filter type f) given the unfiltered row above."""
    out = bytearray()
    for x, v in enumerate(row):
        a = row[x - bpp] if x >= bpp else 0
        b = prev[x]
        c = prev[x - bpp] if x >= bpp else 0
        pred = [0, a, b, (a + b) // 2, paeth(a, b, c)][f]
        out.append((v - pred) % 256)
    return bytes(out)


def chunk(kind, body):
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))


def encode_png(width, height, channels, pixels, filters=(0,), idat_pieces=1):
    """PNG bytes of interleaved 8-bit `pixels`; row y uses filter filters[y % len(filters)]."""
    stride = width * channels
    prev, raw = bytes(stride), bytearray()
    for y in range(height):
        row = pixels[y * stride:(y + 1) * stride]
        f = filters[y % len(filters)]
        raw += bytes([f]) + filter_row(f, row, prev, channels)
        prev = row
    z = zlib.compress(bytes(raw))
    step = max(1, -(-len(z) // idat_pieces))
    color = {3: 2, 4: 6}[channels]
    out = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, color, 0, 0, 0))
    out += b"".join(chunk(b"IDAT", z[i:i + step]) for i in range(0, len(z), step))
    return out + chunk(b"IEND", b"")
