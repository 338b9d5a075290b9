"""The command line of `bench/run.py`: options, presets (full and --quick), the run and the results files.

A run: parse the options, find (or build) dsr, describe the machine, run the
chosen sections in a temporary work folder (deleted unless --keep), then
print the markdown and, unless --no-write, write it to
bench/results/<date>-<host>[-quick].md with a folder of the same name holding
the images, the POV-Ray scenes and results.json (machine + every section's
numbers).
"""

import argparse
import datetime
import json
import os
import re
import shutil
import sys
import tempfile
import time
from pathlib import Path

from . import BENCH, REPO
from .dsr import find_dsr
from .machine import machine_info, machine_md
from .sections import SECTIONS
from .sections.peers import DEFAULT_SCENES as PEER_SCENES
from .util import log, show_path

HYDROGEN = REPO / "examples" / "hydrogen_paper.toml"

# Sizes and runs of a full run and of --quick (a tooling check); options given
# on the command line override them.
FULL = {
    "table1_sizes": [100, 400, 800, 1500, 2500, 4000],
    "compare_size": 1024,
    "sweep_size": 1024,
    "queen_size": 500,
    "queen_lights": [1, 2, 3, 4],
    "scaling_size": 1024,
    "scaling_resolutions": [128, 256, 512],
    "peer_size": 1024,
    "runs": 3,
}
QUICK = {
    "table1_sizes": [32, 64, 96],
    "compare_size": 96,
    "sweep_size": 64,
    "queen_size": 64,
    "queen_lights": [1, 4],
    "scaling_size": 96,
    "scaling_resolutions": [32, 48, 64],
    "peer_size": 96,
    "runs": 1,
}


def main(argv=None):
    """Parse `argv` (default sys.argv[1:]), run the sections, print the results and write them unless --no-write."""
    p = argparse.ArgumentParser(description="dsr benchmarks: POV-Ray comparison, the paper's Tables 1 and 2, shadow sweep, volume-size scaling and memory.")
    p.add_argument("--quick", action="store_true", help="tiny sizes and one run (checks the tooling, not a measurement)")
    p.add_argument("--runs", "-n", type=int, help="runs per measurement, the median is reported (default 3; --quick 1)")
    p.add_argument("--sizes", help="Table 1 image sides, comma separated (default 100,400,800,1500,2500,4000)")
    p.add_argument("--compare-size", type=int, help="side of the POV-Ray comparison image (default 1024; --quick 96)")
    p.add_argument("--sweep-size", type=int, help="side of the shadow sweep image (default 1024; --quick 64)")
    p.add_argument("--queen-size", type=int, help="side of the queen (Table 2) images (default 500)")
    p.add_argument("--scaling-size", type=int, help="side of the scaling section's images (default 1024; --quick 96)")
    p.add_argument("--scaling-resolutions", help="scaling: samples per axis, comma separated; the last is also the u16 file (default 128,256,512; --quick 32,48,64)")
    p.add_argument("--peer-size", type=int, help="peers: side of the images (default 1024; --quick 96)")
    p.add_argument("--peer-scenes", help="peers: comma-separated scene files (default " + ",".join(PEER_SCENES) + ")")
    p.add_argument("--pov-runs", type=int, help="peers: POV-Ray renders per view, in the first rounds (default: --runs)")
    p.add_argument("--threads", type=int, default=os.cpu_count(), help="threads for both renderers (default: all cores)")
    p.add_argument("--max-gradient", default="auto", help="POV-Ray isosurface max_gradient, or auto (calibrate; default)")
    p.add_argument("--scene", default=str(HYDROGEN), help="the scene (default examples/hydrogen_paper.toml)")
    p.add_argument("--dsr", help="dsr binary (default target/release/dsr, built if missing)")
    p.add_argument("--only", help="comma-separated sections: " + ",".join(SECTIONS))
    p.add_argument("--skip", default="", help="comma-separated sections to leave out")
    p.add_argument("--no-install", action="store_true", help="do not apt-get install povray (or libopenvdb-dev, libboost-dev) when missing")
    p.add_argument("--out", help="results file (default bench/results/<date>-<host>[-quick].md)")
    p.add_argument("--no-write", action="store_true", help="print the results only")
    p.add_argument("--keep", action="store_true", help="keep the work folder (scenes, df3, images, the scaling section's u16 file)")
    p.add_argument(
        "--compare-pixels-max", type=int, default=2048 * 2048, help="largest image compared pixel by pixel (pure Python, 1 to 2 s a comparison at 1024x1024; default 2048x2048)"
    )
    args = p.parse_args(argv)

    preset = QUICK if args.quick else FULL
    args.runs = args.runs or preset["runs"]
    args.sizes = [int(s) for s in args.sizes.split(",")] if args.sizes else preset["table1_sizes"]
    args.compare_size = args.compare_size or preset["compare_size"]
    args.sweep_size = args.sweep_size or preset["sweep_size"]
    args.queen_size = args.queen_size or preset["queen_size"]
    args.queen_lights = preset["queen_lights"]
    args.scaling_size = args.scaling_size or preset["scaling_size"]
    args.peer_size = args.peer_size or preset["peer_size"]
    args.peer_scenes = args.peer_scenes.split(",") if args.peer_scenes else list(PEER_SCENES)
    args.scaling_resolutions = [int(s) for s in args.scaling_resolutions.split(",")] if args.scaling_resolutions else preset["scaling_resolutions"]
    if any(n < 2 for n in args.scaling_resolutions):
        p.error("--scaling-resolutions: at least 2 samples per axis")
    if args.runs < 1:
        p.error("--runs must be at least 1")
    names = args.only.split(",") if args.only else list(SECTIONS)
    names = [n for n in names if n not in args.skip.split(",")]
    for n in names:
        if n not in SECTIONS:
            p.error(f"unknown section {n!r} (one of {', '.join(SECTIONS)})")

    dsr = find_dsr(args.dsr)
    m = machine_info(dsr)
    stamp = datetime.date.today().isoformat()
    host = re.sub(r"[^A-Za-z0-9._-]", "_", m["host"])
    out = Path(args.out) if args.out else BENCH / "results" / f"{stamp}-{host}{'-quick' if args.quick else ''}.md"
    out_dir = None if args.no_write else out.with_suffix("")
    if out_dir:
        out_dir.mkdir(parents=True, exist_ok=True)

    work = Path(tempfile.mkdtemp(prefix="dsr-bench-"))
    ctx = {"args": args, "machine": m, "dsr": dsr, "threads": args.threads, "runs": args.runs, "work": work, "out_dir": out_dir, "json": {}}
    doc = [
        "# dsr benchmarks" + (" (--quick: tooling check, not a measurement)" if args.quick else ""),
        "",
        machine_md(m, args),
        "",
        f"Command: `python3 bench/run.py {' '.join(argv if argv is not None else sys.argv[1:])}`",
        "",
    ]
    t_start = time.perf_counter()
    try:
        for name in names:
            text = SECTIONS[name](ctx)
            doc.append(text)
    finally:
        if args.keep:
            log(f"work folder kept: {work}")
        else:
            shutil.rmtree(work, ignore_errors=True)
    doc.append(f"Benchmark wall time: {time.perf_counter() - t_start:.1f} s.\n")
    text = "\n".join(doc)
    if not args.no_write:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(text)
        (out_dir / "results.json").write_text(json.dumps({"machine": m, **ctx["json"]}, indent=1, default=str))
        log(f"results written to {show_path(out)}")
    print("\n" + text)
