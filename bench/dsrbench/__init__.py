"""dsr's wall-clock benchmarks as a package (Python 3.11+, standard library only).

`bench/run.py` is the command line (`cli`); the modules, one concept each:

  util       numbers and processes: medians, least-squares fits, running a command, logging
  report     markdown: tables, number formats, verdicts, the dsr / POV-Ray comparison rows
  png        the 8-bit PNG decoder (shared with the Python tests, bindings/python/tests)
  images     foreground masks and pixel comparisons of two renders
  scenefile  dsr scene files: read (paths made absolute) and write (TOML)
  machine    the description of the machine and build that heads the results
  dsr        the dsr driver: one render with --stats, medians over runs, peak RSS
  povray     finding (installing) and running POV-Ray, reading its statistics
  povscene   translating a dsr scene into a POV-Ray scene (isosurface or mesh2)
  df3        raw volume to POV-Ray df3 density file (also `bench/df3.py`)
  stl        binary STL reader (vertices welded) for POV-Ray's mesh2
  torus      the scaling section's torus written as a 16-bit raw file
  sections/  one module per section of the results: compare, table1, sweep, queen, scaling

Paths: `BENCH` is the `bench/` folder, `REPO` the repository root.
"""

from pathlib import Path

BENCH = Path(__file__).resolve().parent.parent
REPO = BENCH.parent
