"""The scaling section's 16-bit torus file against the formula evaluated at every sample."""

import math
import tempfile
import unittest
from array import array
from pathlib import Path

from dsrbench.torus import SCALING_BOUNDS, SCALING_TORUS, U16_ISO, U16_PER_VOXEL, write_torus_u16


def brute_force(n):
    lo, hi = SCALING_BOUNDS[0][0], SCALING_BOUNDS[1][0]
    h = (hi - lo) / (n - 1)
    major, minor = SCALING_TORUS["major"], SCALING_TORUS["minor"]
    out = []
    for k in range(n):
        for j in range(n):
            for i in range(n):
                x, y, z = lo + i * h, lo + j * h, lo + k * h
                d = math.hypot(math.hypot(x, y) - major, z)
                v = U16_ISO + (minor - d) * U16_PER_VOXEL / h
                out.append(0 if v <= 0 else 65535 if v >= 65535 else int(v + 0.5))
    return h, out


class TorusFile(unittest.TestCase):
    def test_matches_the_formula_at_every_sample_odd_and_even(self):
        # from about n = 70 on the clamped band is narrower than the box, so
        # 81 exercises the zero rows and slabs and the bisection for the run
        for n in (9, 12, 81):
            with self.subTest(n=n), tempfile.TemporaryDirectory() as d:
                p = Path(d) / "t.raw"
                h = write_torus_u16(p, n)
                expected_h, expected = brute_force(n)
                got = array("H")
                got.frombytes(p.read_bytes())  # little-endian hosts; the file is little-endian
                self.assertAlmostEqual(h, expected_h)
                self.assertEqual(len(got), n**3)
                # the symmetric shortcuts agree with the direct evaluation up to rounding at .5
                diffs = [abs(a - b) for a, b in zip(got, expected)]
                self.assertLessEqual(max(diffs), 1)
                self.assertLess(sum(1 for x in diffs if x), n**3 // 100 + 1)
                self.assertGreater(max(got), U16_ISO)
                if n == 81:
                    self.assertEqual(min(got), 0)
                    self.assertEqual(got[:n], array("H", bytes(2 * n)))  # the first row is all 0

    def test_refuses_bounds_that_are_not_a_centred_cube(self):
        with tempfile.TemporaryDirectory() as d:
            with self.assertRaises(ValueError):
                write_torus_u16(Path(d) / "t.raw", 8, bounds=[[-1.0, -1.0, -2.0], [1.0, 1.0, 1.0]])


if __name__ == "__main__":
    unittest.main()
