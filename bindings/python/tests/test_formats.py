"""``dsr.load_volume`` on the formats of the instruments (DICOM, MRC, VTK,
TIFF, Zarr), ``dsr.list_series`` and ``dsr.list_levels``, on the fixtures
of ``testdata/volumes`` (written by pydicom, nibabel, mrcfile, vtk,
tifffile and zarr-python; see the scripts there)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import dsr
from conftest import REPO

DATA = REPO / "testdata" / "volumes"
FIRST = "1.2.826.0.1.3680043.8.498.19.4"
SECOND = "1.2.826.0.1.3680043.8.498.19.5"


def test_a_dicom_series_equals_its_nifti_copy_and_its_enhanced_copy():
    nifti = dsr.load_volume(DATA / "dicom" / "phantom_ras.nii")
    series = dsr.load_volume(DATA / "dicom" / "phantom")
    enhanced = dsr.load_volume(DATA / "dicom" / "enhanced" / "phantom_enhanced.dcm")
    for v in (series, enhanced):
        assert v.dims == (20, 16, 12)
        np.testing.assert_array_equal(v.to_numpy(), nifti.to_numpy())
        np.testing.assert_array_equal(v.world_from_index, nifti.world_from_index)
    # stored 1000 + ... with slope 2, intercept -1024: the background is 976
    assert series.value_range[0] == 976.0


def test_list_series_and_the_series_choice():
    s = dsr.list_series(DATA / "dicom" / "two_series")
    assert [x["uid"] for x in s] == [FIRST, SECOND]
    assert s[0]["description"] == "first, 5 slices" and s[0]["modality"] == "CT"
    assert (s[0]["slices"], s[0]["image"], len(s[0]["files"])) == (5, (4, 3), 5)
    assert dsr.load_volume(DATA / "dicom" / "two_series", series=SECOND).dims == (4, 3, 3)
    with pytest.raises(dsr.FormatError, match="2 DICOM series") as e:
        dsr.load_volume(DATA / "dicom" / "two_series")
    assert FIRST in str(e.value) and SECOND in str(e.value)
    enhanced = dsr.list_series(DATA / "dicom" / "enhanced")
    assert (len(enhanced), enhanced[0]["slices"], len(enhanced[0]["files"])) == (1, 12, 1)


def test_list_levels_and_the_level_choice():
    levels = dsr.list_levels(DATA / "zarr" / "ome04.zarr")
    assert [x["level"] for x in levels] == list(range(len(levels)))
    assert len(levels) >= 2
    finest, coarser = levels[0], levels[1]
    v = dsr.load_volume(DATA / "zarr" / "ome04.zarr", level=1)
    assert v.dims == coarser["dims"]
    assert v.spacing == pytest.approx(coarser["voxel_size"])
    assert v.origin == pytest.approx(coarser["origin"])
    assert dsr.load_volume(DATA / "zarr" / "ome04.zarr", level=0).dims == finest["dims"]
    with pytest.raises(ValueError, match="must not be negative"):
        dsr.load_volume(DATA / "zarr" / "ome04.zarr", level=-1)


def test_the_channel_choice_of_an_ome_zarr_image():
    path = DATA / "zarr" / "ome05_2ch.zarr"
    with pytest.raises(dsr.FormatError, match="channel = N"):
        dsr.load_volume(path)
    c0 = dsr.load_volume(path, channel=0).to_numpy()
    c1 = dsr.load_volume(path, channel=1).to_numpy()
    np.testing.assert_array_equal(c1, c0 + 1000)
    with pytest.raises(dsr.FormatError, match="channel = 2"):
        dsr.load_volume(path, channel=2)
    with pytest.raises(ValueError, match="must not be negative"):
        dsr.load_volume(path, channel=-1)


def test_a_choice_the_format_has_no_use_for_is_refused_by_name():
    with pytest.raises(ValueError, match="series"):
        dsr.load_volume(DATA / "dicom" / "phantom_ras.nii", series="1.2.3")


def test_mrc_vtk_and_tiff_read_the_fixture_field():
    k, j, i = np.mgrid[0:3, 0:4, 0:5]
    field = (i + 10 * j + 100 * k).astype(np.float32)
    np.testing.assert_array_equal(dsr.load_volume(DATA / "mrc_mode2_big.map").to_numpy(), field * 0.5)
    with pytest.warns(UserWarning, match="no voxel size"):
        np.testing.assert_array_equal(dsr.load_volume(DATA / "tiff_u8.tif").to_numpy(), field)
    np.testing.assert_array_equal(dsr.load_volume(DATA / "vtk_ascii.vti").to_numpy(), field - 50.0)


def test_reader_warnings_are_python_warnings():
    # a TIFF without a voxel size: spacing 1, and the reader says so
    with pytest.warns(UserWarning, match="spacing"):
        v = dsr.load_volume(DATA / "tiff_u8.tif")
    assert v.spacing == (1.0, 1.0, 1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        dsr.load_volume(DATA / "dicom" / "phantom")


def test_refusals_name_the_file():
    with pytest.raises(dsr.FormatError, match="frames.dcm.*PerFrameFunctionalGroupsSequence"):
        dsr.load_volume(DATA / "dicom" / "legacy_multiframe")
    with pytest.raises(dsr.FormatError, match="uneven slice spacing"):
        dsr.load_volume(DATA / "dicom" / "uneven")
