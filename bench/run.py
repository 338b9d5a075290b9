#!/usr/bin/env python3
"""dsr benchmark driver (Python 3.11+, standard library only).

One run does, in order (each section can be picked with --only / --skip):

  compare  dsr against POV-Ray 3.7 on examples/hydrogen_paper.toml at 1024^2: the
           volume is converted to a df3 density file, the scene to an
           equivalent POV-Ray isosurface scene (same camera, light, material,
           size, no anti-aliasing, all cores), and the same view is rendered
           N times by each with shadows off (POV-Ray lights shadowless) and
           with shadows fast (POV-Ray lights casting shadows); per mode,
           medians of pre-processing, render, total, rays per second, ratio
           dsr/POV-Ray, and whether dsr is at least 50x faster (POV-Ray / dsr,
           render and total); max_gradient is calibrated once (on the shadowed
           scene) for both; plus image comparisons (framing and holes).
  peers    dsr (exact and linear) beside OpenVDB's level-set ray tracer
           (bench/openvdb/vdb_bench.cpp: levelSetRebuild at the isovalue,
           LevelSetRayIntersector, TBB) and POV-Ray's isosurface on the framed
           hydrogen (examples/hydrogen_framed.toml, ~28% coverage) and the
           small-object view (hydrogen_paper.toml, ~4%) at 1024^2, shadows off,
           in rounds; rows with render s, Mrays/s, coverage, size, threads,
           machine, dsr commit, and the ratios; OpenVDB or POV-Ray skipped
           with a message when missing.
  table1   the paper's Table 1 for dsr: hydrogen at 100^2 .. 4000^2, time and
           rays/s, least-squares fit of time against pixel count with R^2.
  sweep    shadow cost: hydrogen at 1024^2 with 0..4 point lights, each k
           rendered with shadows off, fast and naive (generated scene files);
           the headline is fast / off per k (targets: at most 1.3 for one
           light, 2 for four).
  queen    the paper's Table 2: the queen mesh voxelised (examples/
           queen_shadows.toml) at 500^2, plain, with reflections, with 1..4
           lights (fast shadows), and POV-Ray on the mesh as mesh2 (no
           shadows), beside the paper's times.
  scaling  cost against volume size: one object (an implicit torus, voxelised
           at load) sampled at 128^3, 256^3 and 512^3, the same view at
           1024^2, shadows off: voxelisation, classification and render time,
           cells visited, blocks skipped and the dsr process's peak RSS per
           resolution, render growth against voxel growth; then the same torus
           as a 512^3 16-bit raw file (written by this script) rendered against
           the 4 GiB memory limit, and hydrogen's peak RSS for reference.

Results (markdown, with the machine's description) go to
bench/results/<date>-<host>.md and are printed. See bench/README.md; the code
is the package bench/dsrbench/ (this file is only its entry point).
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from dsrbench.cli import main  # noqa: E402

if __name__ == "__main__":
    main()
