"""Render a NIfTI volume read with nibabel (notebook-style; run cell by cell).

    pip install ./bindings/python nibabel
    python examples/python/nibabel_example.py [scan.nii.gz] [-o scan.png] [--iso VALUE]

Without a file it writes a small synthetic NIfTI first. Without nibabel it
says so and exits cleanly: dsr itself does not need nibabel, since
``dsr.load_volume("scan.nii.gz")`` reads NIfTI-1 directly.
"""

# %% Imports
from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

import dsr

try:
    import nibabel as nib
except ImportError:
    nib = None


def synthetic_nifti(path: Path) -> Path:
    """A 64 x 56 x 48 'head' (an ellipsoid shell with a blob inside), 1.5 x 1.5 x 2 mm voxels."""
    x, y, z = np.meshgrid(np.linspace(-1, 1, 64), np.linspace(-1, 1, 56), np.linspace(-1, 1, 48), indexing="ij")
    r = np.sqrt((x / 0.9) ** 2 + (y / 0.8) ** 2 + (z / 0.85) ** 2)
    data = 1000 * np.exp(-((r - 0.8) ** 2) / 0.005) + 600 * np.exp(-((x - 0.2) ** 2 + y**2 + z**2) / 0.04)
    affine = np.diag([1.5, 1.5, 2.0, 1.0])
    affine[:3, 3] = (-48.0, -42.0, -48.0)
    nib.save(nib.Nifti1Image(data.astype(np.int16), affine), path)
    return path


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("nifti", nargs="?", help=".nii or .nii.gz file (default: a synthetic one)")
    ap.add_argument("-o", "--output", default="nifti.png")
    ap.add_argument("--iso", type=float, help="isovalue (default: the 90th percentile of the nonzero voxels)")
    ap.add_argument("--size", type=int, default=384)
    args = ap.parse_args()

    if nib is None:
        print("nibabel is not installed (pip install nibabel); skipping this example.")
        return 0

    # %% Load with nibabel: its arrays are indexed [x, y, z]
    tmp = tempfile.TemporaryDirectory()
    path = Path(args.nifti) if args.nifti else synthetic_nifti(Path(tmp.name) / "synthetic.nii.gz")
    img = nib.load(path)
    data = np.asanyarray(img.dataobj)  # shape (nx, ny, nz), scaling applied
    if data.ndim == 4:
        data = data[..., 0]
    zooms = img.header.get_zooms()[:3]  # (x, y, z) voxel size
    origin = img.affine[:3, 3]  # rotation, if any, is ignored here

    # %% dsr wants (nz, ny, nx): the transpose is a view, which dsr copies correctly
    vol = dsr.Volume(data.transpose(2, 1, 0), spacing=zooms, origin=origin)
    print(vol)

    # the same volume straight from the file (spacing and qoffset origin from the header)
    direct = dsr.load_volume(path)
    print("dsr.load_volume:", direct)

    # %% Pick an isovalue and render
    nonzero = data[data > 0]
    iso = args.iso if args.iso is not None else float(np.percentile(nonzero, 90)) if nonzero.size else 0.5
    result = dsr.render(vol, iso=iso, width=args.size, height=args.size, color=(0.95, 0.85, 0.75), return_result=True)
    result.save(args.output)
    print(f"iso {iso:.4g}: {result.stats['primary_hits']} of {result.stats['primary_rays']} rays hit; wrote {args.output}")
    tmp.cleanup()
    return 0


if __name__ == "__main__":
    sys.exit(main())
