//! Fixtures written by the `vtk` Python package
//! (`testdata/volumes/make_format_fixtures.py`), refusals, and round trips.
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

use crate::io::fixtures::{check_field, fixture};
use crate::io::{load_volume_with, write_volume, LoadOptions};
use crate::math::{DAffine3, DMat3, DVec3};
use crate::{Error, Grid};

fn load(name: &str, array: Option<&str>) -> crate::Result<Grid> {
    let o = LoadOptions { array: array.map(String::from), ..LoadOptions::default() };
    load_volume_with(&fixture(name), &o, &mut Vec::new())
}

fn diag(spacing: [f64; 3], origin: [f64; 3]) -> DAffine3 {
    DAffine3::from_mat3_translation(DMat3::from_diagonal(DVec3::from(spacing)), DVec3::from(origin))
}

#[test]
fn every_xml_encoding_from_vtk_reads() {
    let g = load("vtk_ascii.vti", None).unwrap();
    check_field(&g, -50.0, 1.0);
    assert_eq!(g.physical_from_index(), diag([0.5, 1.0, 2.0], [1.0, 2.0, 3.0]));
    let g = load("vtk_binary_zlib.vti", None).unwrap();
    check_field(&g, 0.0, 0.5);
    // Direction "0 -1 0 1 0 0 0 0 1" (row-major): i runs along +y, j along -x.
    let m = DMat3::from_cols(DVec3::Y, -DVec3::X, DVec3::Z);
    assert_eq!(g.physical_from_index(), DAffine3::from_mat3_translation(m, DVec3::ZERO));
    check_field(&load("vtk_binary_u64.vti", None).unwrap(), 0.0, 1.0);
    let g = load("vtk_appended_raw.vti", None).unwrap();
    check_field(&g, 0.0, 1.0);
    assert_eq!(g.physical_from_index(), diag([2.0, 3.0, 4.0], [0.0; 3]));
    check_field(&load("vtk_appended_raw.vti", Some("second")).unwrap(), 0.0, -2.0);
    check_field(&load("vtk_appended_b64_zlib.vti", None).unwrap(), 7.0, 1.0);
    let g = load("vtk_extent.vti", None).unwrap();
    check_field(&g, 0.0, 1.0);
    assert_eq!(g.physical_from_index(), diag([1.0; 3], [12.0, 1.0, 0.0]));
}

#[test]
fn legacy_structured_points_read() {
    let g = load("vtk_legacy_ascii.vtk", None).unwrap();
    check_field(&g, 0.0, 0.5);
    assert_eq!(g.physical_from_index(), diag([0.5, 0.25, 2.0], [-1.0, 0.0, 1.0]));
    let g = load("vtk_legacy_binary.vtk", Some("density")).unwrap();
    check_field(&g, -100.0, 1.0);
}

fn format_error(r: crate::Result<Grid>, name: &str) -> String {
    let e = r.unwrap_err();
    assert!(matches!(e, Error::Format { .. }), "{e}");
    let e = e.to_string();
    assert!(e.contains(name), "{e}");
    e
}

#[test]
fn unknown_array_lists_the_arrays() {
    let e = format_error(load("vtk_appended_raw.vti", Some("nope")), "vtk_appended_raw.vti");
    assert!(e.contains("\"nope\"") && e.contains("first, second"), "{e}");
    let e = format_error(load("vtk_legacy_ascii.vtk", Some("nope")), "vtk_legacy_ascii.vtk");
    assert!(e.contains("\"nope\""), "{e}");
}

#[test]
fn other_datasets_are_refused() {
    let e = format_error(load("vtk_polydata.vtk", None), "vtk_polydata.vtk");
    assert!(e.contains("STRUCTURED_POINTS") && e.contains("POLYDATA"), "{e}");
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("u.vti");
    std::fs::write(&p, "<?xml version=\"1.0\"?><VTKFile type=\"UnstructuredGrid\"></VTKFile>").unwrap();
    let e = format_error(load_volume_with(&p, &LoadOptions::default(), &mut Vec::new()), "u.vti");
    assert!(e.contains("UnstructuredGrid") && e.contains("ImageData"), "{e}");
}

fn edited(name: &str, from: &str, to: &str) -> (tempfile::TempDir, PathBuf) {
    let text = std::fs::read(fixture(name)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let ext = Path::new(name).extension().unwrap().to_str().unwrap();
    let p = dir.path().join(format!("bad.{ext}"));
    // Bytes, not text: raw appended data is not UTF-8.
    let at = text.windows(from.len()).position(|w| w == from.as_bytes()).unwrap_or_else(|| panic!("{from}"));
    let mut edited = text[..at].to_vec();
    edited.extend_from_slice(to.as_bytes());
    edited.extend_from_slice(&text[at + from.len()..]);
    std::fs::write(&p, edited).unwrap();
    (dir, p)
}

#[test]
fn bad_fields_are_refused_naming_them() {
    let cases = [
        ("vtk_ascii.vti", "WholeExtent=\"0 4", "WholeExtent=\"0 x", "WholeExtent"),
        ("vtk_ascii.vti", "Spacing=\"0.5 1 2\"", "Spacing=\"0.5 1\"", "Spacing"),
        ("vtk_ascii.vti", "type=\"Int16\"", "type=\"Bit\"", "type \"Bit\""),
        ("vtk_ascii.vti", "-50 -49", "-50 nan?", "not a number"),
        ("vtk_ascii.vti", "-50 -49", "-49", "59 samples, expected 60"),
        ("vtk_ascii.vti", "Name=\"density\"", "NumberOfComponents=\"3\" Name=\"density\"", "NumberOfComponents"),
        ("vtk_ascii.vti", "<Piece Extent=\"0 4", "<Piece Extent=\"0 3", "Piece Extent"),
        ("vtk_binary_zlib.vti", "vtkZLibDataCompressor", "vtkLZ4DataCompressor", "vtkLZ4DataCompressor"),
        ("vtk_binary_zlib.vti", "eF4dw0kK", "AF4dw0kK", "zlib"),
        ("vtk_binary_u64.vti", "type=\"UInt16\"", "type=\"UInt32\"", "holds 120 bytes of samples"),
        ("vtk_appended_raw.vti", "offset=\"0\"", "offset=\"99999\"", "offset 99999"),
        ("vtk_legacy_ascii.vtk", "DIMENSIONS 5 4 3", "DIMENSIONS 5 4", "DIMENSIONS"),
        ("vtk_legacy_ascii.vtk", "POINT_DATA 60", "POINT_DATA 61", "POINT_DATA 61"),
        ("vtk_legacy_ascii.vtk", "density float", "density long", "type \"long\""),
        ("vtk_legacy_ascii.vtk", "density float", "density float 3", "3 components"),
        ("vtk_legacy_ascii.vtk", "BINARY", "BINARY", ""),
    ];
    for (name, from, to, want) in cases {
        if from == to {
            continue;
        }
        let (_dir, p) = edited(name, from, to);
        let bad = p.file_name().unwrap().to_str().unwrap().to_string();
        let e = format_error(load_volume_with(&p, &LoadOptions::default(), &mut Vec::new()), &bad);
        assert!(e.contains(want), "{name} {from} -> {to}: {e}");
    }
}

#[test]
fn truncated_files_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    // The last array of the appended file ends last: cutting the file cuts it.
    let files = [
        ("vtk_appended_raw.vti", Some("second")),
        ("vtk_binary_zlib.vti", None),
        ("vtk_legacy_binary.vtk", None),
        ("vtk_legacy_ascii.vtk", None),
    ];
    for (name, array) in files {
        let bytes = std::fs::read(fixture(name)).unwrap();
        let p = dir.path().join(name);
        let o = LoadOptions { array: array.map(String::from), ..LoadOptions::default() };
        for n in [0, 10, bytes.len() / 2, bytes.len() - 40] {
            std::fs::write(&p, &bytes[..n]).unwrap();
            let r = load_volume_with(&p, &o, &mut Vec::new());
            format_error(r, name);
        }
    }
}

#[test]
fn vti_round_trip_keeps_samples_and_affine() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("out.vti");
    let mut g =
        Grid::from_fn([70, 40, 30], [1.0; 3], [0.0; 3], |i, j, k| (i * 7 + j * 3 + k) as f32 * 0.25 - 9.0).unwrap(); // 336000 bytes: several zlib blocks
    let m = DMat3::from_cols(DVec3::new(0.0, 0.5, 0.0), DVec3::new(-2.0, 0.0, 0.0), DVec3::new(0.0, 0.0, -1.5));
    g.set_physical_from_index(DAffine3::from_mat3_translation(m, DVec3::new(1.5, -2.0, 30.0))).unwrap();
    write_volume(&p, &g).unwrap();
    let back = load_volume_with(&p, &LoadOptions::default(), &mut Vec::new()).unwrap();
    assert_eq!(back, g);
    assert_eq!(back.physical_from_index(), g.physical_from_index());
    let named = LoadOptions { array: Some("values".into()), ..LoadOptions::default() };
    assert_eq!(load_volume_with(&p, &named, &mut Vec::new()).unwrap(), g);
}
