//! Tests on the pydicom-written series of `testdata/volumes/dicom`
//! (`testdata/volumes/make_dicom_fixtures.py` gives their geometry).

#![allow(clippy::unwrap_used)]

use std::path::PathBuf;

use super::*;
use crate::math::DVec3;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../testdata/volumes/dicom").join(name)
}

fn load(name: &str, series: Option<&str>) -> Result<Grid> {
    read(&fixture(name), series, &mut Vec::new())
}

fn err(name: &str, series: Option<&str>) -> String {
    load(name, series).unwrap_err().to_string()
}

/// Voxel (i, j, k) of the fixtures, placed by hand from the tags the script
/// writes: LPS = IPP0 + i*0.5*r + j*0.8*c + k*1.5*n with r, c from
/// ImageOrientationPatient, n = r x c; RAS negates x and y.
fn by_hand(i: f64, j: f64, k: f64) -> DVec3 {
    let r = DVec3::new(0.86602540, 0.46984631, 0.17101007);
    let c = DVec3::new(-0.5, 0.81379768, 0.29619813);
    let n = r.cross(c);
    let lps = DVec3::new(-12.5, 30.25, 7.0) + r * (0.5 * i) + c * (0.8 * j) + n * (1.5 * k);
    DVec3::new(-lps.x, -lps.y, lps.z)
}

#[test]
fn oblique_series_is_sorted_by_position_and_placed_in_ras() {
    let g = load("oblique", None).unwrap();
    assert_eq!(g.dims(), [4, 3, 5]);
    // stored 1000 + i + 10 j + 100 k, slope 2, intercept -1024
    for (i, j, k) in [(0, 0, 0), (3, 2, 4), (1, 2, 3), (2, 0, 1)] {
        let stored = 1000 + i + 10 * j + 100 * k;
        assert_eq!(g.get(i, j, k), (2 * stored) as f32 - 1024.0, "({i}, {j}, {k})");
    }
    let a = g.physical_from_index();
    // voxel (3, 2, 4) computed by hand: LPS (-12.000962, 30.204725, 13.368588)
    let p = a.transform_point3(DVec3::new(3.0, 2.0, 4.0));
    assert!((p - DVec3::new(12.000962, -30.204725, 13.368588)).length() < 1e-5, "{p}");
    for ijk in [(0.0, 0.0, 0.0), (3.0, 0.0, 0.0), (0.0, 2.0, 0.0), (1.0, 1.0, 3.0)] {
        let p = a.transform_point3(DVec3::new(ijk.0, ijk.1, ijk.2));
        assert!((p - by_hand(ijk.0, ijk.1, ijk.2)).length() < 1e-5, "{ijk:?}: {p}");
    }
}

#[test]
fn one_slice_file_loads_its_whole_series() {
    let folder = load("oblique", None).unwrap();
    // a file without an extension, and one with
    for name in ["oblique/IMG002", "oblique/slice3.dcm"] {
        assert_eq!(load(name, None).unwrap(), folder, "{name}");
    }
}

#[test]
fn rle_series_decodes_as_the_uncompressed_one() {
    let a = load("rle", None).unwrap();
    let b = load("oblique", None).unwrap();
    assert_eq!(a.data(), b.data());
    assert_eq!(a.physical_from_index(), b.physical_from_index());
}

#[test]
fn several_series_need_a_choice_and_the_refusal_lists_them() {
    let e = err("two_series", None);
    for want in [
        "two_series",
        "2 DICOM series",
        "series = ",
        "1.2.826.0.1.3680043.8.498.19.4",
        "\"first, 5 slices\" (5 slices)",
        "1.2.826.0.1.3680043.8.498.19.5",
        "(3 slices)",
    ] {
        assert!(e.contains(want), "{want}: {e}");
    }
    let g = load("two_series", Some("1.2.826.0.1.3680043.8.498.19.5")).unwrap();
    assert_eq!(g.dims(), [4, 3, 3]);
    assert_eq!(load("two_series", Some("1.2.826.0.1.3680043.8.498.19.4")).unwrap().dims(), [4, 3, 5]);
    // a slice file picks its own series
    assert_eq!(load("two_series/b1.dcm", None).unwrap().dims(), [4, 3, 3]);
    let e = err("two_series", Some("1.2.3"));
    assert!(e.contains("no DICOM series 1.2.3") && e.contains("19.4"), "{e}");
}

#[test]
fn list_series_gives_uid_description_modality_and_counts() {
    let s = list_series(&fixture("two_series")).unwrap();
    assert_eq!(s.len(), 2);
    assert_eq!(s[0].uid, "1.2.826.0.1.3680043.8.498.19.4");
    assert_eq!(
        (s[0].description.as_str(), s[0].modality.as_str(), s[0].slices, s[0].image),
        ("first, 5 slices", "CT", 5, [4, 3])
    );
    assert_eq!((s[1].slices, s[1].files.len()), (3, 3));
}

#[test]
fn uneven_spacing_is_refused_naming_the_files() {
    let e = err("uneven", None);
    assert!(e.contains("uneven slice spacing") && e.contains("1.8000 mm") && e.contains("1.5000 mm"), "{e}");
    assert!(e.contains(".dcm and IM") && e.contains("uneven"), "{e}");
}

#[test]
fn a_missing_slice_is_refused_naming_its_neighbours() {
    let e = err("missing", None);
    assert!(e.contains("missing slices") && e.contains("1 slice(s) between IM") && e.contains("3.0000 mm"), "{e}");
}

#[test]
fn mixed_orientations_and_sizes_are_refused() {
    let e = err("mixed_orientation", None);
    assert!(
        e.contains("mixed orientations") && e.contains("turned.dcm") && e.contains("ImageOrientationPatient"),
        "{e}"
    );
    let e = err("mixed_size", None);
    assert!(e.contains("different sizes") && e.contains("bigger.dcm is 4x4") && e.contains("4x3"), "{e}");
}

#[test]
fn an_unsupported_transfer_syntax_is_named() {
    let e = err("jpegls", None);
    assert!(e.contains("jls.dcm") && e.contains("1.2.840.10008.1.2.4.80") && e.contains("JPEG-LS"), "{e}");
    assert!(e.contains("RLE Lossless") && e.contains("JPEG 2000 Image Compression"), "{e}");
}

#[test]
fn a_jpeg_2000_series_decodes_to_its_stored_values() {
    // written by pydicom with OpenJPEG (pylibjpeg-openjpeg), lossless
    let g = load("jpeg2000", None).unwrap();
    assert_eq!(g.dims(), [32, 32, 4]);
    for k in 0..4 {
        for j in 0..32 {
            for i in 0..32 {
                let stored = 1000 + i + 10 * j + 100 * k;
                assert_eq!(g.get(i, j, k), (2 * stored) as f32 - 1024.0, "({i}, {j}, {k})");
            }
        }
    }
    let p = g.physical_from_index().transform_point3(DVec3::new(3.0, 2.0, 3.0));
    assert!((p - by_hand(3.0, 2.0, 3.0)).length() < 1e-5, "{p}");
    // a frame that is not JPEG 2000 data is refused naming the file
    let e = err("jpeg2000_corrupt", None);
    assert!(e.contains("j2k.dcm") && e.contains("cannot decode"), "{e}");
}

#[test]
fn non_dicom_inputs_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let e = read(dir.path(), None, &mut Vec::new()).unwrap_err().to_string();
    assert!(e.contains("no DICOM image slices"), "{e}");
    // a missing slice file is not read as its folder
    let gone = fixture("oblique/gone.dcm");
    assert!(matches!(read(&gone, None, &mut Vec::new()), Err(Error::Io { .. })));
    let p = dir.path().join("x.dcm");
    std::fs::write(&p, b"not dicom").unwrap();
    let e = read(&p, None, &mut Vec::new()).unwrap_err().to_string();
    assert!(e.contains("x.dcm") && e.contains("DICM"), "{e}");
    // a file with the magic but no data set: the refusal says why it was skipped
    let mut bytes = vec![0u8; 128];
    bytes.extend(b"DICM");
    std::fs::write(&p, &bytes).unwrap();
    let e = read(dir.path(), None, &mut Vec::new()).unwrap_err().to_string();
    assert!(e.contains("no DICOM image slices") && e.contains("x.dcm") && e.contains("refused"), "{e}");
    // next to a good series it is skipped with a warning
    let good = tempfile::tempdir().unwrap();
    for f in std::fs::read_dir(fixture("oblique")).unwrap() {
        let f = f.unwrap().path();
        std::fs::copy(&f, good.path().join(f.file_name().unwrap())).unwrap();
    }
    std::fs::write(good.path().join("x.dcm"), &bytes).unwrap();
    let mut w = Vec::new();
    assert_eq!(read(good.path(), None, &mut w).unwrap().dims(), [4, 3, 5]);
    assert!(w.len() == 1 && w[0].contains("x.dcm"), "{w:?}");
}

/// The phantom of the fixtures: written as a shuffled oblique series, as
/// one enhanced multi-frame file and (by nibabel) as a RAS NIfTI file.
#[test]
fn the_phantom_series_equals_its_nifti_copy_value_for_value_and_affine_for_affine() {
    let series = load("phantom", None).unwrap();
    assert_eq!(series.dims(), [20, 16, 12]);
    let nifti = crate::io::load_volume(&fixture("phantom_ras.nii"), None).unwrap();
    assert_eq!(series.dims(), nifti.dims());
    assert_eq!(series.data(), nifti.data());
    // the geometry is dyadic, so the two affines are the same numbers
    assert_eq!(series.physical_from_index(), nifti.physical_from_index());
}

#[test]
fn an_enhanced_multi_frame_file_is_placed_by_its_per_frame_positions() {
    let series = load("phantom", None).unwrap();
    let enhanced = load("enhanced/phantom_enhanced.dcm", None).unwrap();
    // the frames are stored in a shuffled order and sorted along the normal
    assert_eq!(enhanced.dims(), series.dims());
    assert_eq!(enhanced.data(), series.data());
    assert_eq!(enhanced.physical_from_index(), series.physical_from_index());
    // the folder reads the same, and lists one series of 12 frames in one file
    assert_eq!(load("enhanced", None).unwrap(), enhanced);
    let s = list_series(&fixture("enhanced")).unwrap();
    assert_eq!((s.len(), s[0].slices, s[0].files.len()), (1, 12, 1));
    assert_eq!(s[0].description, "phantom, enhanced multi-frame");
}

#[test]
fn a_legacy_multi_frame_file_is_refused_by_name() {
    let e = err("legacy_multiframe", None);
    assert!(
        e.contains("frames.dcm") && e.contains("12 frames") && e.contains("PerFrameFunctionalGroupsSequence"),
        "{e}"
    );
}

/// The 4x3x3 series of the oblique geometry written for issue 20, each
/// with its stored type and rescale (`make_dicom_fixtures.py`).
#[test]
fn stored_types_are_kept_where_the_rescale_allows_with_the_f32_values() {
    use crate::io::DType;
    let stored = |i: usize, j: usize, k: usize| (1000 + i + 10 * j + 100 * k) as f64;
    // (series, the grid's type, stored value, slope, intercept)
    type Stored = Box<dyn Fn(usize, usize, usize) -> f64>;
    let cases: [(&str, DType, Stored, f64, f64); 6] = [
        ("identity_u16", DType::U16, Box::new(stored), 1.0, 0.0),
        ("shift_u16", DType::I16, Box::new(stored), 1.0, -1024.0),
        ("identity_i16", DType::I16, Box::new(move |i, j, k| stored(i, j, k) - 1500.0), 1.0, 0.0),
        ("identity_u8", DType::U8, Box::new(|i, j, k| (i + 10 * j + 50 * k) as f64), 1.0, 0.0),
        (
            "shift_overflow",
            DType::F32,
            Box::new(move |i, j, k| if k < 2 { stored(i, j, k) } else { 65535.0 }),
            1.0,
            -1024.0,
        ),
        ("oblique", DType::F32, Box::new(stored), 2.0, -1024.0),
    ];
    for (name, dtype, value, slope, intercept) in cases {
        let g = load(name, None).unwrap();
        assert_eq!(g.dtype(), dtype, "{name}");
        let [nx, ny, _] = g.dims();
        let data = g.data();
        for k in 0..3 {
            for j in 0..ny {
                for i in 0..nx {
                    // what the f32 reader gave: stored * slope + intercept in f64, as f32
                    let want = (value(i, j, k) * slope + intercept) as f32;
                    assert_eq!(data[i + nx * (j + ny * k)], want, "{name} ({i}, {j}, {k})");
                }
            }
        }
        let p = g.physical_from_index().transform_point3(DVec3::new(3.0, 2.0, 2.0));
        assert!((p - by_hand(3.0, 2.0, 2.0)).length() < 1e-5, "{name}: {p}");
    }
}
