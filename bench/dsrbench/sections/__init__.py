"""The sections of a benchmark run, one module each, in the order they run.

Each module has `run(ctx) -> str`: it measures, returns its markdown (a
`## ` heading first) and stores its numbers under `ctx["json"][name]`.
`ctx` is built by `cli.main`: args, dsr, threads, runs, work, out_dir, json, machine
(and povray, once a section has found it).
"""

from . import compare, peers, queen, scaling, sweep, table1

SECTIONS = {"compare": compare.run, "peers": peers.run, "table1": table1.run, "sweep": sweep.run, "queen": queen.run, "scaling": scaling.run}
