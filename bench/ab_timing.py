#!/usr/bin/env python3
"""Two builds of dsr side by side, and OpenVDB beside them, in interleaved rounds.

On a shared machine whose speed drifts by tens of percent over minutes, two
renderers timed minutes apart cannot be compared; timed in turn within each
round, they can. Each round runs OpenVDB's level-set ray tracer once (the
peer of `bench/run.py --only peers`, `bench/openvdb/vdb_bench.cpp`) and the
`render_timing` example of build A and of build B (each the median of three
renders in one process; A first in odd rounds, B first in even ones), and
the script prints every round, the medians, and
the median of the per-round ratios with their range.

    cargo build --release -p dsr --example render_timing
    cp target/release/examples/render_timing /tmp/rt_new
    # ... check out and build the older commit the same way, to /tmp/rt_old
    python3 bench/ab_timing.py /tmp/rt_old /tmp/rt_new --rounds 9

Options: `--scene` (default `examples/hydrogen_framed.toml`), `--size`
(1024), `--shadows` (off, fast or naive), `--threads` (2), `--no-openvdb`.
OpenVDB is compiled as `bench/run.py` does it (cached in
`target/bench-openvdb/`); it is skipped, with a message, when that is not
possible. Standard library only.
"""

import argparse
import re
import statistics
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

BENCH = Path(__file__).resolve().parent
sys.path.insert(0, str(BENCH))

from dsrbench import openvdb as ov  # noqa: E402


def timing(binary, scene, size, shadows, threads):
    """The median render time (s) that `render_timing` prints for three renders."""
    env = {"RAYON_NUM_THREADS": str(threads), "PATH": "/usr/bin:/bin"}
    r = subprocess.run([binary, str(scene), str(size), "3", shadows], capture_output=True, text=True, env=env)
    m = re.search(r"median ([0-9.]+) s", r.stdout)
    if r.returncode != 0 or not m:
        sys.exit(f"{binary}: render_timing failed (exit {r.returncode}): {r.stderr.strip() or r.stdout.strip()}")
    return float(m.group(1))


def ratio_line(name, num, den):
    """`name`: the ratio of the medians and the median (min-max) of the per-round ratios."""
    rr = sorted(n / d for n, d in zip(num, den))
    return (
        f"{name}: ratio of medians {statistics.median(num) / statistics.median(den):.3f}, "
        f"per-round median {statistics.median(rr):.3f} ({rr[0]:.3f}-{rr[-1]:.3f}, {len(rr)} rounds)"
    )


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("a", help="render_timing binary A (the baseline)")
    ap.add_argument("b", help="render_timing binary B")
    ap.add_argument("--scene", default=str(BENCH.parent / "examples" / "hydrogen_framed.toml"))
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--shadows", default="off", choices=["off", "fast", "naive"])
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--no-openvdb", action="store_true")
    args = ap.parse_args()
    scene_path = Path(args.scene).resolve()
    for b in (args.a, args.b):
        if not Path(b).is_file():
            sys.exit(f"{b}: no such render_timing binary")
    vdb = None
    if not args.no_openvdb:
        try:
            scene = tomllib.loads(scene_path.read_text())
            vol = next(iter(scene["volumes"].values()))
            vol["file"] = str((scene_path.parent / vol["file"]).resolve())
            binary, note = ov.ensure_vdb_bench(False)
            if binary is None:
                print(f"OpenVDB skipped: {note}")
            else:
                raw = Path(tempfile.mkdtemp()) / "volume.f32"
                ov.write_f32_raw(vol, raw)
                vdb = [str(binary)] + ov.vdb_args(scene, raw, args.size, args.size, args.threads, 1)
        except (ValueError, KeyError, StopIteration, OSError) as e:
            print(f"OpenVDB skipped: {e}")
    res = {"A": [], "B": []} | ({"OpenVDB": []} if vdb else {})
    for r in range(args.rounds):
        if vdb:
            out = subprocess.run(vdb, capture_output=True, text=True).stdout
            res["OpenVDB"].append(ov.parse_vdb_output(out)["render_s"])
        # A first in odd rounds, B first in even ones: the second of two
        # runs in a row tends to be a few percent faster (a null run, A = B,
        # gave 0.96 without the swap)
        order = [("A", args.a), ("B", args.b)]
        for key, binary in order if r % 2 == 0 else order[::-1]:
            res[key].append(timing(binary, scene_path, args.size, args.shadows, args.threads))
        print(f"round {r + 1}: " + ", ".join(f"{k} {v[-1]:.4f} s" for k, v in res.items()), flush=True)
    print("medians: " + ", ".join(f"{k} {statistics.median(v):.4f} s" for k, v in res.items()))
    print(ratio_line("B / A", res["B"], res["A"]))
    if vdb:
        print(ratio_line("OpenVDB / A", res["OpenVDB"], res["A"]))
        print(ratio_line("OpenVDB / B", res["OpenVDB"], res["B"]))


if __name__ == "__main__":
    main()
