#!/usr/bin/env python3
"""Writes testdata/thirdparty/expected.json: what nibabel and pynrrd read
from their own test files (testdata/thirdparty/{nibabel,pynrrd}), for the
Rust test `thirdparty` (crates/dsr/tests/thirdparty.rs) to compare dsr with.

For each file: the shape, the world affine in RAS+ (nibabel's `img.affine`;
for NRRD, pynrrd's `space directions` and `space origin`, x and y negated for
an LPS space, the rule of the NRRD spec's `space` field), and the samples as
float32 in x-fastest order (count, NaN count, min, max, sum, SHA-256 of the
bytes). A file the reference library refuses gets `"reference": "refused"`
and its error. `dsr` says what dsr must do where it differs on purpose
(`refuse` with words its error must contain); the reasons are in
testdata/thirdparty/README.md.

Needs nibabel and pynrrd (`pip install nibabel pynrrd`); run from the
repository root: `python3 scripts/thirdparty_expected.py`.
"""

import hashlib
import json
import sys
from pathlib import Path

import nibabel
import nrrd
import numpy as np

ROOT = Path(__file__).resolve().parent.parent / "testdata" / "thirdparty"

# What dsr does on purpose where it cannot (or should not) match the
# reference; each entry: words dsr's one-line error must contain.
DSR_REFUSES = {
    "nibabel/functional.nii": ["dim[4] = 20", "only 3-D volumes"],
    "nibabel/example_nifti2.nii.gz": ["NIfTI-2 is not supported"],
    "nibabel/row_major.dconn.nii": ["NIfTI-2 is not supported"],
    "pynrrd/BallBinary30x30x30_bz2.nrrd": ["bzip2", "not supported"],
    "pynrrd/BallBinary30x30x30_byteskip_minus_five.nhdr": ["byte skip"],
    "pynrrd/BallBinary30x30x30_nifti.nhdr": ["BallBinary30x30x30.nii.gz", "352 more", "byte skip: -1"],
    "pynrrd/test1d_ascii.nrrd": ["dimension: 1", "only 3-D volumes"],
    "pynrrd/test2d_ascii.nrrd": ["dimension: 2", "only 3-D volumes"],
    "pynrrd/test_customFields.nrrd": ["dimension: 1", "only 3-D volumes"],
    "pynrrd/test_simple4d_raw.nrrd": ["1 more than the 8 bytes"],
}

# Files whose samples the reference library reads wrongly or refuses, with
# what they truly hold (the detached header's data file read by NrrdIO's
# rule): the expectation is taken from that file instead.
SAME_SAMPLES_AS = {
    "pynrrd/BallBinary30x30x30_byteskip_minus_one_nifti.nhdr": "pynrrd/BallBinary30x30x30.nrrd",
}


def samples(data):
    a = np.asarray(data, dtype=np.float64).astype(np.float32)
    flat = a.reshape(-1, order="F")  # x fastest, as dsr stores samples
    finite = flat[np.isfinite(flat)]
    return {
        "shape": list(a.shape),
        "count": int(flat.size),
        "nan": int(np.isnan(flat).sum()),
        "min": float(finite.min()) if finite.size else None,
        "max": float(finite.max()) if finite.size else None,
        "sum": float(finite.astype(np.float64).sum()),
        "sha256": hashlib.sha256(flat.tobytes()).hexdigest(),
    }


def read_nifti(path):
    img = nibabel.load(str(path))
    if not isinstance(img, nibabel.Nifti1Image):
        raise TypeError(f"nibabel reads it as a {type(img).__name__}, not a NIfTI-1 volume")
    hdr = img.header
    forms = {"sform_code": int(hdr["sform_code"]), "qform_code": int(hdr["qform_code"])}
    return img.affine.tolist(), np.asanyarray(img.dataobj), forms


def read_nrrd(path):
    data, h = nrrd.read(str(path))
    dirs = h.get("space directions")
    n = data.ndim
    if dirs is not None:
        cols = [np.asarray(d, dtype=np.float64) for d in dirs if d is not None and not np.isnan(d).all()]
        keep = [i for i, d in enumerate(dirs) if d is not None and not np.isnan(d).all()]
    else:
        sp = h.get("spacings", [1.0] * n)
        keep = list(range(n))
        cols = [np.eye(3)[i] * abs(sp[i]) for i in keep]
    m = np.eye(4)
    for c, col in enumerate(cols):
        m[:3, c] = col
    m[:3, 3] = np.asarray(h.get("space origin", [0.0, 0.0, 0.0]), dtype=np.float64)
    space = str(h.get("space", "")).lower()
    if space.startswith("left-posterior-superior") or space == "lps":
        m[:2, :] *= -1
    elif space.startswith("left-anterior-superior") or space == "las":
        m[0, :] *= -1
    m[3, :] = [0, 0, 0, 1]
    m = m + 0.0  # no negative zeros
    data = np.squeeze(data, axis=tuple(i for i in range(n) if i not in keep)) if len(keep) < n else data
    return m.tolist(), data, {"space": space}


def main():
    out = {}
    for path in sorted(ROOT.glob("*/*")):
        rel = path.relative_to(ROOT).as_posix()
        if path.name in ("LICENSE", "COPYING", "README.md", "expected.json") or path.suffix == ".raw":
            continue  # not volumes (a .raw is the data file of a detached header)
        if path.name == "BallBinary30x30x30.nii.gz":
            continue  # the data file of a detached header, also a NIfTI: see below
        entry = {}
        try:
            reader = read_nrrd if rel.startswith("pynrrd/") else read_nifti
            affine, data, extra = reader(path)
            entry.update(reference="read", affine=affine, **samples(data), **extra)
        except Exception as e:  # noqa: BLE001 - a refusal is a result here
            entry.update(reference="refused", error=f"{type(e).__name__}: {e}".splitlines()[0])
        if rel in SAME_SAMPLES_AS:
            affine, data, _ = read_nrrd(ROOT / SAME_SAMPLES_AS[rel])
            entry.update(reference=f"samples of {SAME_SAMPLES_AS[rel]}", affine=affine, **samples(data))
        if rel in DSR_REFUSES:
            entry["dsr"] = {"refuse": DSR_REFUSES[rel]}
        out[rel] = entry
    # the gzipped NIfTI that the .nhdr files point to, read as NIfTI
    nii = ROOT / "pynrrd" / "BallBinary30x30x30.nii.gz"
    affine, data, extra = read_nifti(nii)
    out["pynrrd/BallBinary30x30x30.nii.gz"] = {"reference": "read", "affine": affine, **samples(data), **extra}
    text = json.dumps(out, indent=1, sort_keys=True) + "\n"
    (ROOT / "expected.json").write_text(text)
    print(f"wrote {ROOT / 'expected.json'} ({len(out)} files)", file=sys.stderr)


if __name__ == "__main__":
    main()
