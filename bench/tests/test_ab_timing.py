"""bench/ab_timing.py: the per-round ratios it reports."""

import importlib.util
import unittest
from pathlib import Path

spec = importlib.util.spec_from_file_location("ab_timing", Path(__file__).resolve().parents[1] / "ab_timing.py")
ab = importlib.util.module_from_spec(spec)
spec.loader.exec_module(ab)


class RatioLine(unittest.TestCase):
    def test_median_of_per_round_ratios_and_their_range(self):
        # rounds 2/1, 3/2, 8/4: per-round 2.0, 1.5, 2.0; medians 3 / 2
        line = ab.ratio_line("B / A", [2.0, 3.0, 8.0], [1.0, 2.0, 4.0])
        self.assertIn("ratio of medians 1.500", line)
        self.assertIn("per-round median 2.000 (1.500-2.000, 3 rounds)", line)


if __name__ == "__main__":
    unittest.main()
