"""Medians, ratios, least-squares fits and their markdown (`util`, `report`)."""

import math
import unittest

from dsrbench.report import fit_text, fmt_rate, fmt_s, md_table, ratio
from dsrbench.util import div, linear_fit, median


class Median(unittest.TestCase):
    def test_odd_even_and_empty(self):
        self.assertEqual(median([3.0, 1.0, 2.0]), 2.0)
        self.assertEqual(median([4.0, 1.0, 3.0, 2.0]), 2.5)
        self.assertTrue(math.isnan(median([])))

    def test_div_is_nan_for_a_zero_time(self):
        self.assertEqual(div(3.0, 2.0), 1.5)
        self.assertTrue(math.isnan(div(1.0, 0.0)))


class LinearFit(unittest.TestCase):
    def test_exact_line(self):
        a, b, r2 = linear_fit([1.0, 2.0, 4.0, 8.0], [2.5 + 0.5 * x for x in (1.0, 2.0, 4.0, 8.0)])
        self.assertAlmostEqual(a, 2.5)
        self.assertAlmostEqual(b, 0.5)
        self.assertAlmostEqual(r2, 1.0)

    def test_noisy_points(self):
        # y = x with residuals +1, -1, -1, +1 (orthogonal to 1 and x): the fit is y = x,
        # R² = 1 - 4 / 24 (sum of squares about the mean 3: 4 + 4 + 0 + 16)
        a, b, r2 = linear_fit([0.0, 2.0, 4.0, 6.0], [1.0, 1.0, 3.0, 7.0])
        self.assertAlmostEqual(b, 1.0)
        self.assertAlmostEqual(a, 0.0)
        self.assertAlmostEqual(r2, 1.0 - 4.0 / 24.0)

    def test_constant_ys_fit_perfectly(self):
        self.assertEqual(linear_fit([1.0, 2.0, 3.0], [5.0, 5.0, 5.0]), (5.0, 0.0, 1.0))

    def test_the_paper_table1_fit_text(self):
        # the paper's Table 1 is close to linear in the pixel count
        from dsrbench.sections.table1 import PAPER_TABLE1

        a, b, r2 = linear_fit([n * n for n in PAPER_TABLE1], list(PAPER_TABLE1.values()))
        self.assertGreater(r2, 0.999)
        self.assertRegex(fit_text(a, b, r2), r"^t = -?[\d.e+-]+ s [+-] [\d.]+ µs x P, R² = 0\.99\d{4}$")
        self.assertIn(" - 2 µs", fit_text(1.0, -2e-6, 0.5))


class Formats(unittest.TestCase):
    def test_seconds_rates_and_ratios(self):
        self.assertEqual(fmt_s(1.23456), "1.235")
        self.assertEqual(fmt_s(123.456), "123.5")
        self.assertEqual(fmt_s(float("nan")), "–")
        self.assertEqual(fmt_rate(2.5e6), "2.50 M")
        self.assertEqual(fmt_rate(1500.0), "1.5 k")
        self.assertEqual(fmt_rate(0), "–")
        self.assertEqual(ratio(1.0, 4.0), "0.250")
        self.assertEqual(ratio(1.0, 0), "–")

    def test_md_table(self):
        self.assertEqual(md_table(["a", "b"], [[1, "x"]]), "| a | b |\n|---|---|\n| 1 | x |")


if __name__ == "__main__":
    unittest.main()
