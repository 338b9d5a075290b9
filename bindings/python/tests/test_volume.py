"""numpy <-> Volume conversions and volume loading."""

from __future__ import annotations

import gzip
import struct

import numpy as np
import pytest

import dsr
from conftest import blob_field


def test_c_order_float32_round_trips(blob):
    v = dsr.Volume(blob)
    assert v.shape == blob.shape == (20, 24, 28)
    assert v.dims == (28, 24, 20)
    assert v.spacing == (1.0, 1.0, 1.0)
    assert v.origin == (0.0, 0.0, 0.0)
    a = v.to_numpy()
    assert a.dtype == np.float32 and a.shape == blob.shape and a.flags.c_contiguous
    np.testing.assert_array_equal(a, blob)
    assert v.value_range == (float(blob.min()), float(blob.max()))


def test_x_is_fastest_and_world_bounds_follow_xyz():
    a = np.zeros((2, 3, 4), np.float32)  # nz=2, ny=3, nx=4
    a[1, 2, 3] = 7.0  # (i, j, k) = (3, 2, 1)
    v = dsr.Volume(a, spacing=(1.0, 2.0, 3.0), origin=(10.0, 20.0, 30.0))
    assert v.dims == (4, 3, 2)
    assert v.world_bounds == ((10.0, 20.0, 30.0), (13.0, 24.0, 33.0))
    assert v.to_numpy()[1, 2, 3] == 7.0


def test_fortran_order_and_views_give_the_same_volume(blob):
    ref = dsr.Volume(blob)
    f = np.asfortranarray(blob)
    assert not f.flags.c_contiguous
    assert dsr.Volume(f) == ref
    big = np.zeros((40, 48, 56), np.float32)
    big[::2, ::2, ::2] = blob
    view = big[::2, ::2, ::2]
    assert not view.flags.c_contiguous
    assert dsr.Volume(view) == ref
    rev = blob[::-1, :, ::-1].copy()[::-1, :, ::-1]  # negative strides back to blob
    assert dsr.Volume(rev) == ref
    t = np.ascontiguousarray(blob.transpose(2, 1, 0)).transpose(2, 1, 0)
    assert dsr.Volume(t) == ref


def test_byte_order_and_integer_dtypes_convert_exactly():
    base = np.arange(2 * 3 * 4).reshape(2, 3, 4)
    for dt in ["u1", "i1", "<u2", ">u2", "<i2", ">i2", "<u4", ">i4", "<i8", ">u8", "<f4", ">f4", ">f8", "f2"]:
        a = base.astype(dt)
        np.testing.assert_array_equal(dsr.Volume(a).to_numpy(), base.astype(np.float32), err_msg=dt)


def test_nested_lists_are_accepted():
    v = dsr.Volume([[[0, 1], [2, 3]], [[4, 5], [6, 7]]])
    assert v.dims == (2, 2, 2)
    assert v.to_numpy()[1, 1, 0] == 6.0


@pytest.mark.parametrize(
    "array, match",
    [
        (np.zeros((2, 2, 2), bool), "boolean"),
        (np.zeros((2, 2, 2), complex), "complex"),
        (np.zeros((2, 2, 2), object), "object"),
        (np.full((2, 2, 2), "a"), "dtype"),
        (np.zeros((2, 2), np.float32), "3-D"),
        (np.zeros((2, 2, 2, 2), np.float32), "3-D"),
        (np.zeros((0, 2, 2), np.float32), "zero"),
    ],
)
def test_bad_arrays_are_refused(array, match):
    with pytest.raises(ValueError, match=match):
        dsr.Volume(array)


def test_nan_means_no_data_and_inf_is_refused_with_the_numpy_index():
    a = np.zeros((3, 4, 5), np.float32)
    a[2, 1, 3] = np.nan
    a[0, 0, 0] = 7.0
    v = dsr.Volume(a)
    assert v.nan_count == 1
    assert v.value_range == (0.0, 7.0)
    assert np.isnan(v.to_numpy()[2, 1, 3])
    a[2, 1, 3] = np.inf
    with pytest.raises(ValueError, match=r"array\[2, 1, 3\] is inf"):
        dsr.Volume(a)
    b = np.zeros((2, 2, 2))
    b[0, 1, 0] = 1e300
    with pytest.raises(ValueError, match=r"array\[0, 1, 0\].*float32 range"):
        dsr.Volume(b)


def test_spacing_and_origin_validation():
    a = np.zeros((2, 2, 2), np.float32)
    assert dsr.Volume(a, spacing=0.5).spacing == (0.5, 0.5, 0.5)
    assert dsr.Volume(a, spacing=np.array([1, 2, 3])).spacing == (1.0, 2.0, 3.0)
    for bad in [(1, 2), (1, 2, 3, 4), (1, 0, 1), (1, -1, 1), (1, float("nan"), 1), 0.0, "abc"]:
        with pytest.raises(ValueError):
            dsr.Volume(a, spacing=bad)
    with pytest.raises(ValueError):
        dsr.Volume(a, origin=(0, 0, float("inf")))
    with pytest.raises(TypeError):
        dsr.Volume(a, (1, 1, 1))  # options are keyword-only


def test_numpy_protocol_equality_and_repr(blob):
    v = dsr.Volume(blob)
    np.testing.assert_array_equal(np.asarray(v), blob)
    assert np.asarray(v, dtype=np.float64).dtype == np.float64
    assert v == dsr.Volume(blob.copy())
    assert v != dsr.Volume(blob, spacing=2.0)
    with pytest.raises(TypeError):
        hash(v)
    assert "dims=(28, 24, 20)" in repr(v)


@pytest.mark.parametrize("ext", [".npy", ".nrrd", ".nii", ".nii.gz", ".raw", ".raw.gz"])
def test_save_and_load_round_trip(tmp_path, ext):
    v = dsr.Volume(blob_field((5, 6, 7)), spacing=(0.5, 1.5, 2.0), origin=(1.0, -2.0, 3.0))
    p = tmp_path / f"v{ext}"
    v.save(p)
    if ext.startswith(".raw"):
        back = dsr.load_volume(p, dims=v.dims, dtype="f32", spacing=v.spacing, origin=v.origin)
    elif ext == ".npy":
        back = dsr.load_volume(p, spacing=v.spacing, origin=v.origin)
    else:
        back = dsr.load_volume(p)
    assert back == v


def test_load_npy_written_by_numpy(tmp_path, blob):
    np.save(tmp_path / "a.npy", (blob * 1000).astype(np.int16))
    v = dsr.load_volume(str(tmp_path / "a.npy"))
    np.testing.assert_array_equal(v.to_numpy(), (blob * 1000).astype(np.int16).astype(np.float32))
    np.save(tmp_path / "f.npy", np.asfortranarray(blob))
    assert dsr.load_volume(tmp_path / "f.npy") == dsr.Volume(blob)


def test_load_raw_with_dtype_endian_and_header(tmp_path):
    a = (np.arange(4 * 3 * 2) * 37).reshape(2, 3, 4).astype(">u2")
    p = tmp_path / "a.raw"
    p.write_bytes(b"HEADER" + a.tobytes())
    v = dsr.load_volume(p, dims=(4, 3, 2), dtype=np.uint16, endian="big", header_bytes=6, spacing=2)
    np.testing.assert_array_equal(v.to_numpy(), a.astype(np.float32))
    assert v.spacing == (2.0, 2.0, 2.0)
    g = tmp_path / "a.raw.gz"
    g.write_bytes(gzip.compress(a.astype("<u2").tobytes()))
    assert dsr.load_volume(g, dims=(4, 3, 2), dtype="uint16") == dsr.Volume(a)
    odd = tmp_path / "a.weird"
    odd.write_bytes(a.astype("u1").tobytes())
    assert dsr.load_volume(odd, dims=(4, 3, 2), dtype="u1") == dsr.Volume(a.astype("u1"))


def test_load_nrrd_and_nhdr_written_by_hand(tmp_path, blob):
    nz, ny, nx = blob.shape
    header = (
        "NRRD0004\ntype: float\ndimension: 3\n"
        f"sizes: {nx} {ny} {nz}\nspacings: 0.5 1 2\nencoding: raw\nendian: little\n"
    )
    (tmp_path / "a.nrrd").write_bytes(header.encode() + b"\n" + blob.astype("<f4").tobytes())
    v = dsr.load_volume(tmp_path / "a.nrrd")
    assert v == dsr.Volume(blob, spacing=(0.5, 1, 2))
    (tmp_path / "a.bin").write_bytes(blob.astype("<f4").tobytes())
    (tmp_path / "a.nhdr").write_text(header + "data file: a.bin\n")
    assert dsr.load_volume(tmp_path / "a.nhdr") == v


def _nifti1(a: np.ndarray, pixdim=(1.0, 1.0, 1.0), offset=(0.0, 0.0, 0.0)) -> bytes:
    """A minimal single-file NIfTI-1 image of an (nz, ny, nx) int16 array."""
    nz, ny, nx = a.shape
    h = bytearray(348)
    struct.pack_into("<i", h, 0, 348)
    struct.pack_into("<8h", h, 40, 3, nx, ny, nz, 1, 1, 1, 1)
    struct.pack_into("<hh", h, 70, 4, 16)  # datatype int16, bitpix
    struct.pack_into("<8f", h, 76, 1.0, *pixdim, 0, 0, 0, 0)
    struct.pack_into("<f", h, 108, 352.0)  # vox_offset
    struct.pack_into("<hh", h, 252, 1, 0)  # qform_code, sform_code
    struct.pack_into("<3f", h, 268, *offset)
    h[344:348] = b"n+1\0"
    return bytes(h) + b"\0" * 4 + a.astype("<i2").tobytes()


def test_load_nifti_written_by_hand(tmp_path):
    a = (np.arange(3 * 4 * 5) - 20).reshape(3, 4, 5).astype(np.int16)
    (tmp_path / "a.nii").write_bytes(_nifti1(a, (0.5, 1.0, 2.0), (1.0, 2.0, 3.0)))
    v = dsr.load_volume(tmp_path / "a.nii")
    assert v == dsr.Volume(a, spacing=(0.5, 1.0, 2.0), origin=(1.0, 2.0, 3.0))
    (tmp_path / "a.nii.gz").write_bytes(gzip.compress(_nifti1(a)))
    assert dsr.load_volume(tmp_path / "a.nii.gz") == dsr.Volume(a)


def test_load_volume_argument_errors(tmp_path):
    p = tmp_path / "a.raw"
    p.write_bytes(bytes(8))
    with pytest.raises(dsr.FormatError, match="dims and dtype"):
        dsr.load_volume(p)
    with pytest.raises(ValueError, match="dtype"):
        dsr.load_volume(p, dims=(2, 2, 2))
    with pytest.raises(ValueError, match="dims"):
        dsr.load_volume(p, dtype="u8")
    with pytest.raises(ValueError, match="unknown sample type"):
        dsr.load_volume(p, dims=(2, 2, 2), dtype="q7")
    with pytest.raises(ValueError, match="byte order"):
        dsr.load_volume(p, dims=(2, 2, 2), dtype="u8", endian="middle")
    with pytest.raises(ValueError, match="dims"):
        dsr.load_volume(p, dims=(2, 0, 2), dtype="u8")
    with pytest.raises(ValueError, match="header_bytes"):
        dsr.load_volume(p, dims=(2, 2, 2), dtype="u8", header_bytes=-1)
    with pytest.raises(dsr.FormatError):
        dsr.load_volume(p, dims=(4, 4, 4), dtype="u8")  # too short


def test_an_lps_file_is_placed_by_its_affine_in_ras(tmp_path):
    header = (
        "NRRD0004\ntype: float\ndimension: 3\nspace: left-posterior-superior\nsizes: 4 3 2\n"
        "space directions: (0,2,0) (0.5,0,0) (0,0,3)\nspace origin: (10,20,30)\n"
        "endian: little\nencoding: raw\n\n"
    )
    p = tmp_path / "lps.nrrd"
    p.write_bytes(header.encode() + np.arange(24, dtype="<f4").tobytes())
    v = dsr.load_volume(p)
    want = np.array([[0, -0.5, 0, -10], [-2, 0, 0, -20], [0, 0, 3, 30], [0, 0, 0, 1]], np.float64)
    assert v.world_from_index.dtype == np.float64
    np.testing.assert_array_equal(v.world_from_index, want)
    assert v.orientation == "PLS"
    assert v.spacing == (2.0, 0.5, 3.0)
    assert v.origin == (-10.0, -20.0, 30.0)
    assert v.world_bounds == ((-11.0, -26.0, 30.0), (-10.0, -20.0, 33.0))
    plain = dsr.load_volume(p, orientation="ignore")
    assert plain.orientation == "RAS"
    np.testing.assert_array_equal(plain.world_from_index[:3, :3], np.diag([2.0, 0.5, 3.0]))
    # spacing overrides keep the orientation
    assert dsr.load_volume(p, spacing=1.0).orientation == "PLS"
    # written and read back, the placement is the same
    v.save(tmp_path / "back.nii")
    np.testing.assert_allclose(dsr.load_volume(tmp_path / "back.nii").world_from_index, want, atol=1e-6)
    with pytest.raises(ValueError, match="orientation"):
        dsr.load_volume(p, orientation="flip")
    assert dsr.Volume(np.zeros((2, 2, 2), np.float32)).orientation == "RAS"
