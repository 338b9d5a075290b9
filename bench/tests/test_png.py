"""The PNG decoder: round trips through every filter type, dsr's own PNGs, and refusals."""

import random
import struct
import tempfile
import unittest
import zlib
from pathlib import Path

from dsrbench import REPO, png
from dsrbench.images import linear_to_srgb8

from .pngwrite import chunk, encode_png

GOLDEN = REPO / "testdata" / "golden"


def random_pixels(n, seed):
    rng = random.Random(seed)
    return bytes(rng.randrange(256) for _ in range(n))


class RoundTrip(unittest.TestCase):
    def test_every_filter_type_rgb_and_rgba(self):
        for channels in (3, 4):
            for filters in ((0,), (1,), (2,), (3,), (4,), (0, 1, 2, 3, 4)):
                with self.subTest(channels=channels, filters=filters):
                    w, h = 7, 6
                    px = random_pixels(w * h * channels, seed=channels * 10 + len(filters) + filters[0])
                    img = png.decode(encode_png(w, h, channels, px, filters, idat_pieces=3))
                    self.assertEqual((img.width, img.height, img.channels), (w, h, channels))
                    self.assertEqual(img.pixels, px)

    def test_read_rgb_drops_alpha(self):
        w, h = 3, 2
        rgba = bytes(range(w * h * 4))
        with tempfile.TemporaryDirectory() as d:
            p = Path(d) / "a.png"
            p.write_bytes(encode_png(w, h, 4, rgba, (4,)))
            rw, rh, rgb = png.read_rgb(p)
        self.assertEqual((rw, rh), (w, h))
        self.assertEqual(rgb, bytes(v for i, v in enumerate(rgba) if i % 4 != 3))


class DsrPngs(unittest.TestCase):
    """The committed goldens were written by dsr (`Image::write_png`), with filters 1 to 4 mixed."""

    def test_hydrogen_golden_decodes_to_its_size_and_background(self):
        img = png.decode((GOLDEN / "hydrogen.png").read_bytes())
        self.assertEqual((img.width, img.height, img.channels), (96, 96, 3))
        self.assertEqual(len(img.pixels), 96 * 96 * 3)
        # examples/hydrogen_paper.toml's background [0.1, 0.1, 0.14] fills the corner,
        # the molecule the middle
        bg = bytes(linear_to_srgb8(c) for c in (0.1, 0.1, 0.14))
        self.assertEqual(img.pixels[:3], bg)
        self.assertEqual(img.pixels[-3:], bg)
        self.assertNotEqual(img.pixels.count(bg), 96 * 96)

    def test_goldens_survive_a_re_encode_with_other_filters(self):
        for name in ("blobs", "queen_shadows"):
            with self.subTest(name=name):
                img = png.decode((GOLDEN / f"{name}.png").read_bytes())
                again = png.decode(encode_png(img.width, img.height, img.channels, img.pixels, (0, 3)))
                self.assertEqual(again, img)


class Refusals(unittest.TestCase):
    def header(self, depth=8, color=2, interlace=0):
        return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 1, 1, depth, color, 0, 0, interlace))

    def test_not_a_png(self):
        with self.assertRaisesRegex(ValueError, "not a PNG"):
            png.decode(b"GIF89a" + bytes(20))

    def test_unsupported_formats(self):
        for kw in ({"depth": 16}, {"color": 3}, {"color": 0}, {"interlace": 1}):
            with self.subTest(**kw), self.assertRaisesRegex(ValueError, "only 8-bit"):
                png.decode(self.header(**kw) + chunk(b"IDAT", zlib.compress(bytes(8))) + chunk(b"IEND", b""))

    def test_bad_filter_byte(self):
        data = self.header() + chunk(b"IDAT", zlib.compress(bytes([5, 1, 2, 3]))) + chunk(b"IEND", b"")
        with self.assertRaisesRegex(ValueError, "bad filter type 5"):
            png.decode(data)

    def test_read_rgb_names_the_file(self):
        with tempfile.TemporaryDirectory() as d:
            p = Path(d) / "x.png"
            p.write_bytes(b"nope")
            with self.assertRaisesRegex(ValueError, "x.png: not a PNG"):
                png.read_rgb(p)


if __name__ == "__main__":
    unittest.main()
