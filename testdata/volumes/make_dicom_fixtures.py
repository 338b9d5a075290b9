#!/usr/bin/env python3
"""Writes the small DICOM series under testdata/volumes/dicom/ that dsr's
DICOM reader is tested on, with pydicom (an independent writer).

Provenance: written by this script with pydicom 3.0 and numpy 2; rerun with
    python3 -m venv /tmp/venv && /tmp/venv/bin/pip install pydicom numpy nibabel pylibjpeg pylibjpeg-openjpeg
    /tmp/venv/bin/python testdata/volumes/make_dicom_fixtures.py
The output is deterministic (fixed UIDs, dates and shuffles).

Geometry of every series (the numbers the tests check by hand):
  ImageOrientationPatient = row direction r, column direction c (below);
  PixelSpacing = [row spacing 0.8 (along c), column spacing 0.5 (along r)];
  slice k sits at origin + k * 1.5 * (r x c); pixel (column i, row j) of
  slice k is at origin + i*0.5*r + j*0.8*c + k*1.5*n in LPS millimetres.
  Stored value 1000 + i + 10*j + 100*k (uint16), RescaleSlope 2,
  RescaleIntercept -1024, so the modality value is 2*stored - 1024.
"""

import math
import random
import shutil
from pathlib import Path

import numpy as np
import pydicom
from pydicom.dataset import Dataset, FileMetaDataset
from pydicom.uid import ExplicitVRLittleEndian, RLELossless, JPEG2000Lossless, JPEGLSLossless, CTImageStorage

OUT = Path(__file__).resolve().parent / "dicom"
ROOT = "1.2.826.0.1.3680043.8.498.19"

# an oblique orientation: rotate 30 degrees about z, then 20 about x
a, b = math.radians(30), math.radians(20)
Rz = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
Rx = np.array([[1, 0, 0], [0, math.cos(b), -math.sin(b)], [0, math.sin(b), math.cos(b)]])
R = Rx @ Rz
ROW = R[:, 0]
COL = R[:, 1]
NORMAL = np.cross(ROW, COL)
ORIGIN = np.array([-12.5, 30.25, 7.0])
SPACING = 1.5


def slice_file(path, series_uid, desc, k, pos, pixels, *, number, orient=(ROW, COL), syntax=ExplicitVRLittleEndian,
               encapsulated=None, spacing=(0.8, 0.5), rescale=(2, -1024)):
    meta = FileMetaDataset()
    meta.MediaStorageSOPClassUID = CTImageStorage
    meta.MediaStorageSOPInstanceUID = f"{series_uid}.{k + 1}"
    meta.TransferSyntaxUID = syntax
    meta.ImplementationClassUID = f"{ROOT}.0"
    ds = Dataset()
    ds.file_meta = meta
    ds.SOPClassUID = CTImageStorage
    ds.SOPInstanceUID = meta.MediaStorageSOPInstanceUID
    ds.StudyInstanceUID = f"{ROOT}.1"
    ds.SeriesInstanceUID = series_uid
    ds.SeriesDescription = desc
    ds.Modality = "CT"
    ds.PatientName = "Test^Fixture"
    ds.PatientID = "dsr-19"
    ds.StudyDate = "20260101"
    ds.InstanceNumber = number
    ds.ImagePositionPatient = [round(float(v), 6) for v in pos]
    ds.ImageOrientationPatient = [round(float(v), 8) for v in list(orient[0]) + list(orient[1])]
    ds.PixelSpacing = list(spacing)
    ds.SliceThickness = SPACING
    ds.Rows, ds.Columns = pixels.shape
    ds.SamplesPerPixel = 1
    ds.PhotometricInterpretation = "MONOCHROME2"
    bits = pixels.dtype.itemsize * 8
    ds.BitsAllocated = bits
    ds.BitsStored = bits
    ds.HighBit = bits - 1
    ds.PixelRepresentation = 1 if pixels.dtype.kind == "i" else 0
    ds.RescaleSlope, ds.RescaleIntercept = rescale
    if encapsulated is not None:
        ds.PixelData = encapsulated
        ds["PixelData"].VR = "OB"
    elif pixels.dtype != np.uint16:
        ds.PixelData = pixels.astype(pixels.dtype.newbyteorder("<")).tobytes()
        ds["PixelData"].VR = "OB" if bits == 8 else "OW"
    else:
        ds.PixelData = pixels.astype("<u2").tobytes()
        if syntax == RLELossless:
            ds.compress(RLELossless, pixels.astype("<u2"), encoding_plugin="pydicom")
        elif syntax == JPEG2000Lossless:
            ds.compress(JPEG2000Lossless, pixels.astype("<u2"), encoding_plugin="pylibjpeg")
    ds.save_as(path, enforce_file_format=True)


def pixels(k, rows=3, cols=4):
    j, i = np.mgrid[0:rows, 0:cols]
    return (1000 + i + 10 * j + 100 * k).astype(np.uint16)


def series(folder, uid, desc, positions, *, names=None, shuffle_seed=1, size=(3, 4), values=None, **kw):
    folder.mkdir(parents=True, exist_ok=True)
    order = list(range(len(positions)))
    random.Random(shuffle_seed).shuffle(order)
    for n, k in enumerate(order):
        name = names(n) if names else f"IM{n:04d}.dcm"
        # InstanceNumber deliberately disagrees with the position order
        slice_file(folder / name, uid, desc, k, positions[k], (values or pixels)(k, *size),
                   number=len(positions) - k, **kw)


# The phantom: a bigger series that renders, the same volume as a NIfTI
# file (nibabel) and as one enhanced multi-frame file. Its geometry is
# dyadic (multiples of 1/64 mm) so the DICOM decimal strings, the f64 dsr
# computes and the f32 of the NIfTI sform are all the same numbers:
#   r = (55, 30, 11)/64, c = (-32, 52, 19)/64 (the oblique frame above,
#   rounded; unit and orthogonal within 1%), PixelSpacing [0.75, 0.5],
#   slice step s = (0, -33, 90)/64 (about 1.5 mm along r x c), first
#   position (-12.5, 30.25, 7.0), 20 columns x 16 rows x 12 slices.
PH_ROW = np.array([55, 30, 11]) / 64
PH_COL = np.array([-32, 52, 19]) / 64
PH_STEP = np.array([0, -33, 90]) / 64
PH_ORIGIN = np.array([-12.5, 30.25, 7.0])
PH_SPACING = (0.75, 0.5)
PH_DIMS = (20, 16, 12)  # columns (i), rows (j), slices (k)


def phantom_stored():
    """Stored uint16 values [k, j, i]: two blobs of different sizes, off
    centre, so a mirrored or transposed volume looks different."""
    k, j, i = np.mgrid[0:PH_DIMS[2], 0:PH_DIMS[1], 0:PH_DIMS[0]].astype(float)
    big = np.exp(-(((i - 7) / 4.5) ** 2 + ((j - 8) / 4.0) ** 2 + ((k - 5) / 3.5) ** 2))
    small = np.exp(-(((i - 14) / 2.5) ** 2 + ((j - 5) / 2.5) ** 2 + ((k - 8) / 2.0) ** 2))
    return np.round(1000 + 1500 * big + 1200 * small).astype(np.uint16)


def phantom_series(folder, uid):
    stored = phantom_stored()
    folder.mkdir(parents=True, exist_ok=True)
    order = list(range(PH_DIMS[2]))
    random.Random(7).shuffle(order)
    for n, k in enumerate(order):
        slice_file(folder / f"ph{n:02d}", uid, "phantom 20x16x12", k, PH_ORIGIN + k * PH_STEP, stored[k],
                   number=n + 1, orient=(PH_ROW, PH_COL), spacing=PH_SPACING)


def phantom_nifti(path):
    import nibabel as nib
    # RAS affine = diag(-1, -1, 1) x the LPS one; data indexed [i, j, k]
    lps = np.eye(4)
    lps[:3, 0] = PH_ROW * PH_SPACING[1]
    lps[:3, 1] = PH_COL * PH_SPACING[0]
    lps[:3, 2] = PH_STEP
    lps[:3, 3] = PH_ORIGIN
    ras = np.diag([-1.0, -1.0, 1.0, 1.0]) @ lps
    values = (2.0 * phantom_stored().astype(np.float32) - 1024.0).transpose(2, 1, 0)
    img = nib.Nifti1Image(values.astype(np.float32), ras)
    img.set_qform(None, code=0)
    img.set_sform(ras, code=1)
    nib.save(img, str(path))


def enhanced_file(path, uid, *, per_frame_groups=True):
    """The phantom as one Enhanced CT Image file: frames in a shuffled
    order, each placed by its PlanePositionSequence; orientation, pixel
    measures and rescale in the shared functional groups."""
    from pydicom.sequence import Sequence
    stored = phantom_stored()
    order = list(range(PH_DIMS[2]))
    random.Random(11).shuffle(order)
    enhanced_ct = "1.2.840.10008.5.1.4.1.1.2.1"
    meta = FileMetaDataset()
    meta.MediaStorageSOPClassUID = enhanced_ct
    meta.MediaStorageSOPInstanceUID = f"{uid}.1"
    meta.TransferSyntaxUID = ExplicitVRLittleEndian
    meta.ImplementationClassUID = f"{ROOT}.0"
    ds = Dataset()
    ds.file_meta = meta
    ds.SOPClassUID = enhanced_ct
    ds.SOPInstanceUID = meta.MediaStorageSOPInstanceUID
    ds.StudyInstanceUID = f"{ROOT}.1"
    ds.SeriesInstanceUID = uid
    ds.SeriesDescription = "phantom, enhanced multi-frame"
    ds.Modality = "CT"
    ds.PatientName = "Test^Fixture"
    ds.PatientID = "dsr-19"
    ds.StudyDate = "20260101"
    ds.InstanceNumber = 1
    ds.NumberOfFrames = len(order)
    ds.Rows, ds.Columns = PH_DIMS[1], PH_DIMS[0]
    ds.SamplesPerPixel = 1
    ds.PhotometricInterpretation = "MONOCHROME2"
    ds.BitsAllocated = 16
    ds.BitsStored = 16
    ds.HighBit = 15
    ds.PixelRepresentation = 0

    def item(**tags):
        d = Dataset()
        for k, v in tags.items():
            setattr(d, k, v)
        return d

    shared = item(
        PixelMeasuresSequence=Sequence([item(PixelSpacing=list(PH_SPACING), SliceThickness=1.5)]),
        PlaneOrientationSequence=Sequence([item(ImageOrientationPatient=list(PH_ROW) + list(PH_COL))]),
        PixelValueTransformationSequence=Sequence([item(RescaleSlope=2, RescaleIntercept=-1024,
                                                        RescaleType="HU")]),
    )
    ds.SharedFunctionalGroupsSequence = Sequence([shared])
    if per_frame_groups:
        ds.PerFrameFunctionalGroupsSequence = Sequence([
            item(PlanePositionSequence=Sequence([item(ImagePositionPatient=list(PH_ORIGIN + k * PH_STEP))]))
            for k in order
        ])
    ds.PixelData = b"".join(stored[k].astype("<u2").tobytes() for k in order)
    ds.save_as(path, enforce_file_format=True)


def main():
    if OUT.exists():
        shutil.rmtree(OUT)
    even = [ORIGIN + k * SPACING * NORMAL for k in range(5)]
    # oblique: 4x3 pixels x 5 slices, shuffled names, some without an extension
    series(OUT / "oblique", f"{ROOT}.2", "oblique 4x3x5", even,
           names=lambda n: f"slice{n}.dcm" if n % 2 else f"IMG{n:03d}")
    # the same series RLE-compressed
    series(OUT / "rle", f"{ROOT}.3", "oblique RLE", even, syntax=RLELossless)
    # two series in one folder
    series(OUT / "two_series", f"{ROOT}.4", "first, 5 slices", even, names=lambda n: f"a{n}.dcm")
    series(OUT / "two_series", f"{ROOT}.5", "second, 3 slices", even[:3], names=lambda n: f"b{n}.dcm")
    # uneven spacing: the last gap is 1.2x the others
    uneven = even[:3] + [ORIGIN + 3.2 * SPACING * NORMAL]
    series(OUT / "uneven", f"{ROOT}.6", "uneven", uneven)
    # a missing slice: positions 0, 1, 3, 4 (slice 2 left out)
    series(OUT / "missing", f"{ROOT}.7", "missing", [even[k] for k in (0, 1, 3, 4)])
    # mixed orientation: one slice turned
    folder = OUT / "mixed_orientation"
    series(folder, f"{ROOT}.8", "mixed", even[:3])
    slice_file(folder / "turned.dcm", f"{ROOT}.8", "mixed", 3, even[3], pixels(3), number=9, orient=(COL, -ROW))
    # mixed sizes: one slice of 4x4
    folder = OUT / "mixed_size"
    series(folder, f"{ROOT}.9", "sizes", even[:3])
    slice_file(folder / "bigger.dcm", f"{ROOT}.9", "sizes", 3, even[3], pixels(3, rows=4), number=9)
    # a transfer syntax dsr does not decode: JPEG-LS (the frame is not real JPEG-LS data)
    from pydicom.encaps import encapsulate
    folder = OUT / "jpegls"
    folder.mkdir(parents=True)
    frame = encapsulate([b"\xff\xd8\xff\xf7" + bytes(20)])
    slice_file(folder / "jls.dcm", f"{ROOT}.10", "jls", 0, even[0], pixels(0), number=1, syntax=JPEGLSLossless,
               encapsulated=frame)
    # a JPEG 2000 file whose frame is not JPEG 2000 data
    folder = OUT / "jpeg2000_corrupt"
    folder.mkdir(parents=True)
    frame = encapsulate([b"\xff\x4f\xff\x51" + bytes(20)])
    slice_file(folder / "j2k.dcm", f"{ROOT}.14", "j2k", 0, even[0], pixels(0), number=1, syntax=JPEG2000Lossless,
               encapsulated=frame)
    # the phantom, three ways
    phantom_series(OUT / "phantom", f"{ROOT}.11")
    phantom_nifti(OUT / "phantom_ras.nii")
    # JPEG 2000 lossless (OpenJPEG through pylibjpeg-openjpeg, which needs 32x32 or more):
    # 32x32 pixels x 4 slices of the oblique geometry, value 1000 + i + 10 j + 100 k
    series(OUT / "jpeg2000", f"{ROOT}.15", "oblique JPEG 2000", even[:4], syntax=JPEG2000Lossless, size=(32, 32))
    # stored types kept as they are (issue 20), the oblique geometry, 4x3 x 3 slices:
    # uint16 with the identity rescale; uint16 with slope 1, intercept -1024 (read as
    # int16); int16 (PixelRepresentation 1) stored 1000 + i + 10 j + 100 k - 1500, identity;
    # uint8 stored i + 10 j + 50 k, identity; uint16 with intercept -1024 whose last
    # slice holds 65535 (the shift does not fit int16: read as float32)
    series(OUT / "identity_u16", f"{ROOT}.16", "uint16, identity", even[:3], rescale=(1, 0))
    series(OUT / "shift_u16", f"{ROOT}.17", "uint16, intercept -1024", even[:3], rescale=(1, -1024))
    series(OUT / "identity_i16", f"{ROOT}.18", "int16, identity", even[:3], rescale=(1, 0),
           values=lambda k, rows, cols: (pixels(k, rows, cols).astype(np.int16) - 1500))
    series(OUT / "identity_u8", f"{ROOT}.19", "uint8, identity", even[:3], rescale=(1, 0),
           values=lambda k, rows, cols: (pixels(k, rows, cols) - 1000 - 50 * k).astype(np.uint8))
    series(OUT / "shift_overflow", f"{ROOT}.20", "uint16, intercept -1024, 65535", even[:3], rescale=(1, -1024),
           values=lambda k, rows, cols: pixels(k, rows, cols) if k < 2 else np.full((rows, cols), 65535, np.uint16))
    (OUT / "enhanced").mkdir(parents=True)
    enhanced_file(OUT / "enhanced" / "phantom_enhanced.dcm", f"{ROOT}.12")
    # a legacy multi-frame file (no per-frame positions): refused
    (OUT / "legacy_multiframe").mkdir(parents=True)
    enhanced_file(OUT / "legacy_multiframe" / "frames.dcm", f"{ROOT}.13", per_frame_groups=False)
    total = sum(p.stat().st_size for p in OUT.rglob("*") if p.is_file())
    print(f"wrote {OUT} ({total} bytes)")
    print("row", ROW.tolist(), "col", COL.tolist(), "normal", NORMAL.tolist(), "origin", ORIGIN.tolist())


if __name__ == "__main__":
    main()
