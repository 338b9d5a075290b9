"""Numbers and processes shared by the sections: logging, medians, least-squares fits, running a command.

Times are seconds (float). `div` and `median` return nan rather than raising,
so that one failed measurement leaves a dash in the table, not a traceback.
"""

import statistics
import subprocess
import sys
import time
from pathlib import Path

from . import REPO


def log(msg):
    """Progress on stderr (the results go to stdout)."""
    print(msg, file=sys.stderr, flush=True)


def median(xs):
    """The median of `xs`, nan when empty."""
    return statistics.median(xs) if xs else float("nan")


def div(a, b):
    """a / b as a float, nan when b is not positive (a time ratio: POV-Ray / dsr, fast / off)."""
    return a / b if b > 0 else float("nan")


def linear_fit(xs, ys):
    """Least squares y = a + b x; returns (a, b, r2)."""
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    sxy = sum((x - mx) * (y - my) for x, y in zip(xs, ys))
    b = sxy / sxx
    a = my - b * mx
    ss_res = sum((y - (a + b * x)) ** 2 for x, y in zip(xs, ys))
    ss_tot = sum((y - my) ** 2 for y in ys)
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else 1.0
    return a, b, r2


def show_path(path):
    """A path relative to the repository when it is inside it (--out may point elsewhere)."""
    path = Path(path).resolve()
    return path.relative_to(REPO) if path.is_relative_to(REPO) else path


def run_cmd(cmd, cwd=None, env=None):
    """Run, returning (CompletedProcess, wall seconds); raises with the output on failure."""
    t0 = time.perf_counter()
    r = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise RuntimeError(f"command failed ({r.returncode}): {' '.join(map(str, cmd))}\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}")
    return r, wall
