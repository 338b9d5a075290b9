"""Foreground masks and image comparisons (`images`) on small generated PNGs."""

import tempfile
import unittest
from pathlib import Path

from dsrbench.images import compare_images, linear_to_srgb8

from .pngwrite import encode_png

BG = (10, 20, 30)
FG = (200, 150, 100)


def picture(w, h, box, colour=FG):
    """Packed RGB: background with the rectangle box = (x0, y0, x1, y1) inclusive in `colour`."""
    x0, y0, x1, y1 = box
    return b"".join(bytes(colour if x0 <= x <= x1 and y0 <= y <= y1 else BG) for y in range(h) for x in range(w))


class Compare(unittest.TestCase):
    def compare(self, a, b, w, h, hb=None):
        with tempfile.TemporaryDirectory() as d:
            pa, pb = Path(d) / "a.png", Path(d) / "b.png"
            pa.write_bytes(encode_png(w, h, 3, a, (1, 4)))
            pb.write_bytes(encode_png(w, hb or h, 3, b, (2,)))
            return compare_images(pa, pb, BG)

    def test_identical_images(self):
        img = picture(8, 6, (1, 2, 3, 4))
        c = self.compare(img, img, 8, 6)
        self.assertEqual((c["fg_a"], c["fg_b"], c["mask_mismatch"]), (9, 9, 0))
        self.assertEqual(c["iou"], 1.0)
        self.assertEqual(c["mad"], 0.0)
        self.assertEqual(c["bbox_a"], (1, 2, 3, 4))
        # an off-centre box does not match its mirror image
        self.assertEqual(c["iou_mirrored"], 0.0)

    def test_mirrored_images_match_the_mirror(self):
        c = self.compare(picture(8, 6, (0, 1, 2, 3)), picture(8, 6, (5, 1, 7, 3)), 8, 6)
        self.assertEqual(c["iou"], 0.0)
        self.assertEqual(c["mask_mismatch"], 18)
        self.assertEqual(c["iou_mirrored"], 1.0)
        self.assertEqual(c["bbox_b"], (5, 1, 7, 3))

    def test_overlap_and_colour_difference(self):
        c = self.compare(picture(8, 6, (0, 0, 3, 1)), picture(8, 6, (2, 0, 5, 1), colour=(206, 150, 100)), 8, 6)
        self.assertEqual(c["mask_mismatch"], 8)
        self.assertAlmostEqual(c["iou"], 4 / 12)
        self.assertAlmostEqual(c["mad"], 2.0)  # 6 on one channel of three

    def test_sizes_must_agree(self):
        with self.assertRaisesRegex(ValueError, "sizes differ"):
            self.compare(picture(4, 4, (0, 0, 1, 1)), picture(4, 5, (0, 0, 1, 1)), 4, 4, hb=5)

    def test_linear_to_srgb8(self):
        self.assertEqual([linear_to_srgb8(c) for c in (-1.0, 0.0, 0.0031308, 0.5, 1.0, 2.0)], [0, 0, 10, 188, 255, 255])


if __name__ == "__main__":
    unittest.main()
