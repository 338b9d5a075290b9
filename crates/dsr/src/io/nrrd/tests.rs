//! Tests of the NRRD reader and writer.
#![allow(clippy::unwrap_used)]

use std::io::{BufReader, Cursor, Write};
use std::path::{Path, PathBuf};

use super::{parse_header, Encoding, NrrdHeader};
use crate::io::{load_volume, write_volume};
use crate::{Error, Grid, Result};

fn gzip(bytes: &[u8]) -> Vec<u8> {
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    enc.write_all(bytes).unwrap();
    enc.finish().unwrap()
}

fn u16_be(values: &[u16]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_be_bytes()).collect()
}

fn write_file(dir: &Path, name: &str, header: &str, data: &[u8]) -> PathBuf {
    let p = dir.join(name);
    let mut bytes = header.as_bytes().to_vec();
    bytes.extend_from_slice(data);
    std::fs::write(&p, bytes).unwrap();
    p
}

fn parse(header: &str) -> Result<NrrdHeader> {
    parse_header(&mut Cursor::new(header.as_bytes()), Path::new("/d/h.nrrd"))
}

const BASE: &str = "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 2 3 2\nendian: big\n";

#[test]
fn attached_raw_reads_with_spacings() {
    let dir = tempfile::tempdir().unwrap();
    let values: Vec<u16> = (0..12).map(|v| v * 1000).collect();
    let header = format!("{BASE}# a comment\nkey:=value: x\ncontent: a:=b\nencoding: raw\nspacings: 0.5 2 nan\n\n");
    let p = write_file(dir.path(), "a.nrrd", &header, &u16_be(&values));
    let g = load_volume(&p, None).unwrap();
    assert_eq!(g.dims(), [2, 3, 2]);
    assert_eq!(g.get(1, 2, 1), 11000.0);
    assert_eq!(g.spacing().to_array(), [0.5, 2.0, 1.0]);
    assert_eq!(g.origin().to_array(), [0.0; 3]);
}

#[test]
fn attached_gzip_reads_with_space_directions_and_origin() {
    let dir = tempfile::tempdir().unwrap();
    let data: Vec<u8> = (0..12u8).collect();
    let header = "NRRD0005\r\ntype: uchar\r\ndimension: 3\r\nspace: left-posterior-superior\r\nsizes: 3 2 2\r\n\
                  space directions: (0.5,0,0) (0, 0.25, 0) (0,0,-3)\r\nspace origin: (1,-2,3.5)\r\nencoding: gzip\r\n\r\n";
    let p = write_file(dir.path(), "g.nrrd", header, &gzip(&data));
    let g = load_volume(&p, None).unwrap();
    assert_eq!(g.data(), &data.iter().map(|&v| v as f32).collect::<Vec<_>>()[..]);
    // LPS to RAS: x and y of the directions and the origin are negated
    assert_eq!(g.spacing().to_array(), [0.5, 0.25, 3.0]);
    assert_eq!(g.origin().to_array(), [-1.0, 2.0, 3.5]);
    let m = g.physical_from_index().matrix3;
    assert_eq!((m.x_axis.x, m.y_axis.y, m.z_axis.z), (-0.5, -0.25, -3.0));
    assert_eq!(g.orientation(), "LPI");
}

#[test]
fn non_diagonal_directions_are_kept_whole() {
    let h = parse(
        "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nendian: little\nencoding: raw\n\
         space dimension: 3\nspace directions: (0,3,4) (1,0,0) (0,0,2)\nspace origin: (1,2,3)\n\n",
    )
    .unwrap();
    let m = h.world_from_index.matrix3;
    assert_eq!(
        [m.x_axis, m.y_axis, m.z_axis].map(|c| c.to_array()),
        [[0.0, 3.0, 4.0], [1.0, 0.0, 0.0], [0.0, 0.0, 2.0]]
    );
    assert_eq!(h.world_from_index.translation.to_array(), [1.0, 2.0, 3.0]);
    // a space without anatomical meaning is taken as given; RAS too; LAS flips x
    for (space, x) in [("scanner-xyz", 1.0), ("RAS", 1.0), ("left-anterior-superior", -1.0)] {
        let text = format!(
            "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nendian: little\nencoding: raw\n\
             space: {space}\nspace directions: (2,0,0) (0,2,0) (0,0,2)\nspace origin: (1,2,3)\n\n"
        );
        let h = parse(&text).unwrap();
        assert_eq!(h.world_from_index.matrix3.x_axis.x, 2.0 * x, "{space}");
        assert_eq!(h.world_from_index.translation.to_array(), [x, 2.0, 3.0], "{space}");
    }
}

#[test]
fn degenerate_directions_are_refused() {
    let e = parse(
        "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nendian: little\nencoding: raw\n\
         space dimension: 3\nspace directions: (1,1,0) (2,2,0) (0,0,2)\n\n",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("space directions") && e.contains("singular"), "{e}");
}

#[test]
fn detached_header_reads_data_file_relative_to_header() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("sub")).unwrap();
    let values: Vec<u16> = (0..12).collect();
    let mut data = b"skip me\nand me\nXY".to_vec();
    data.extend(u16_be(&values));
    std::fs::write(dir.path().join("sub/data.bin"), &data).unwrap();
    let header = format!("{BASE}encoding: raw\ndata file: data.bin\nline skip: 2\nbyte skip: 2\n");
    let p = write_file(&dir.path().join("sub"), "h.nhdr", &header, b"");
    let g = load_volume(&p, None).unwrap();
    assert_eq!(g.data(), &values.iter().map(|&v| v as f32).collect::<Vec<_>>()[..]);

    // byte skip -1: the samples are the last bytes of the data file.
    let header = format!("{BASE}encoding: raw\ndatafile: data.bin\nbyte skip: -1\n");
    let p = write_file(&dir.path().join("sub"), "end.nhdr", &header, b"");
    assert_eq!(load_volume(&p, None).unwrap().get(1, 2, 1), 11.0);

    let header = format!("{BASE}encoding: raw\ndata file: missing.raw\n");
    let p = write_file(dir.path(), "m.nhdr", &header, b"");
    let e = load_volume(&p, None).unwrap_err();
    assert!(matches!(e, Error::Io { .. }) && e.to_string().contains("missing.raw"), "{e}");
}

#[test]
fn detached_gzip_data() {
    let dir = tempfile::tempdir().unwrap();
    let values: Vec<u16> = (100..112).collect();
    std::fs::write(dir.path().join("d.raw.gz"), gzip(&u16_be(&values))).unwrap();
    let header = format!("{BASE}encoding: gz\ndata file: d.raw.gz\n");
    let p = write_file(dir.path(), "h.nhdr", &header, b"");
    assert_eq!(load_volume(&p, None).unwrap().get(0, 0, 0), 100.0);
}

#[test]
fn four_d_with_leading_unit_axis_is_accepted() {
    let h = parse(
        "NRRD0004\ntype: double\ndimension: 4\nsizes: 1 4 5 6\nendian: little\nencoding: raw\n\
         space directions: none (2,0,0) (0,2,0) (0,0,2)\n\n",
    )
    .unwrap();
    assert_eq!(h.dims, [4, 5, 6]);
    assert_eq!(h.world_from_index.matrix3, crate::math::DMat3::from_diagonal(crate::math::DVec3::splat(2.0)));
    let e = parse("NRRD0004\ntype: double\ndimension: 4\nsizes: 3 4 5 6\nendian: little\nencoding: raw\n\n");
    let e = e.unwrap_err().to_string();
    assert!(e.contains("non-space axis (1) has 3 samples"), "{e}");
}

#[test]
fn four_d_drops_the_axis_whose_direction_is_none_not_the_leading_one() {
    let h = parse(
        "NRRD0004\ntype: double\ndimension: 4\nsizes: 4 5 6 1\nendian: little\nencoding: raw\n\
         space directions: (2,0,0) (0,3,0) (0,0,4) none\nkinds: space space space list\n\n",
    )
    .unwrap();
    assert_eq!(h.dims, [4, 5, 6]);
    let m = h.world_from_index.matrix3;
    assert_eq!((m.x_axis.x, m.y_axis.y, m.z_axis.z), (2.0, 3.0, 4.0));
    // no directions: the kinds say which axis is not a space axis
    let h = parse(
        "NRRD0004\ntype: double\ndimension: 4\nsizes: 4 1 5 6\nendian: little\nencoding: raw\n\
         spacings: 2 nan 3 4\nkinds: domain time domain domain\n\n",
    )
    .unwrap();
    assert_eq!(h.dims, [4, 5, 6]);
    assert_eq!(h.world_from_index.matrix3.y_axis.y, 3.0);
    // that axis must have size 1
    let e = parse(
        "NRRD0004\ntype: double\ndimension: 4\nsizes: 1 5 6 2\nendian: little\nencoding: raw\n\
         space directions: (2,0,0) (0,3,0) (0,0,4) none\n\n",
    );
    let e = e.unwrap_err().to_string();
    assert!(e.contains("non-space axis (4) has 2 samples"), "{e}");
}

#[test]
fn bad_header_lines_name_the_line() {
    let cases = [
        ("NRRD0004\ntype: ushort\ndimension: 3\nsizes 2 3 2\n\n", "line 4", "field: value"),
        ("NRRD0004\ntype: half\n\n", "line 2", "unknown type"),
        ("NRRD0004\ntype: int64\n\n", "line 2", "64-bit"),
        ("NRRD0004\ndimension: 2\n\n", "line 2", "only 3-D"),
        ("NRRD0004\nsizes: 1 2 3\n\n", "line 2", "after \"dimension\""),
        ("NRRD0004\ndimension: 3\nsizes: 1 2\n\n", "line 3", "expected 3 values"),
        ("NRRD0004\ndimension: 3\nsizes: 1 0 2\n\n", "line 3", "positive integer"),
        ("NRRD0004\ndimension: 3\nsizes: 1 99999999999999999999999 2\n\n", "line 3", "positive integer"),
        ("NRRD0004\nencoding: bzip2\n\n", "line 2", "not supported"),
        ("NRRD0004\nendian: middle\n\n", "line 2", "little, big"),
        ("NRRD0004\ndimension: 3\nspacings: 1 x 1\n\n", "line 3", "not a number"),
        ("NRRD0004\ndimension: 3\nspace directions: (1,0) (0,1,0) (0,0,1)\n\n", "line 3", "2 components"),
        ("NRRD0004\ndimension: 3\nspace directions: (1,0,0) (0,1,0\n\n", "line 3", "unclosed"),
        ("NRRD0004\nspace origin: (1,2,nan)\n\n", "line 2", "not finite"),
        ("NRRD0004\nspace: RAST\n\n", "line 2", "3-D space"),
        ("NRRD0004\nbyte skip: -2\n\n", "line 2", "byte skip"),
        ("NRRD0004\ntype: float\n# c\ntype: float\n\n", "line 4", "twice (first on line 2)"),
        ("NRRD0004\ndata file: LIST\n\n", "line 2", "multi-file"),
        ("NRRD0009\n", "line 1", "not a NRRD file"),
        ("P6\n", "line 1", "not a NRRD file"),
    ];
    for (header, line, what) in cases {
        let e = parse(header).unwrap_err().to_string();
        assert!(e.contains("/d/h.nrrd") && e.contains(line) && e.contains(what), "{header:?} -> {e}");
    }
}

#[test]
fn missing_fields_are_named() {
    let cases = [
        ("NRRD0004\ndimension: 3\nsizes: 1 1 1\nencoding: raw\n\n", "\"type\""),
        ("NRRD0004\ntype: float\ndimension: 3\nencoding: raw\n\n", "\"sizes\""),
        ("NRRD0004\ntype: float\ndimension: 3\nsizes: 1 1 1\nencoding: raw\n\n", "\"endian\""),
        ("NRRD0004\ntype: float\ndimension: 3\nsizes: 1 1 1\nendian: big\n\n", "\"encoding\""),
        ("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 1 1 1\nencoding: raw\n", "blank line"),
        ("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 1 1 1\nencoding: raw\nspacings: 1 0 1\n\n", "along y"),
        ("", "empty file"),
    ];
    for (header, what) in cases {
        let e = parse(header).unwrap_err().to_string();
        assert!(e.contains(what), "{header:?} -> {e}");
    }
}

#[test]
fn huge_sizes_are_refused_before_allocating() {
    let dir = tempfile::tempdir().unwrap();
    let header = "NRRD0004\ntype: float\ndimension: 3\nsizes: 10000 10000 10000\nendian: little\nencoding: raw\n\n";
    let p = write_file(dir.path(), "huge.nrrd", header, &[0u8; 16]);
    let e = load_volume(&p, None).unwrap_err();
    assert!(matches!(e, Error::TooLarge { .. }), "{e:?}");
    assert!(e.to_string().contains("huge.nrrd"), "{e}");
    let header = format!(
        "NRRD0004\ntype: double\ndimension: 3\nsizes: {m} {m} {m}\nendian: little\nencoding: gzip\n\n",
        m = usize::MAX
    );
    let p = write_file(dir.path(), "overflow.nrrd", &header, &[0u8; 16]);
    let e = load_volume(&p, None).unwrap_err().to_string();
    assert!(e.contains("overflow.nrrd") && e.contains("overflow"), "{e}");
}

#[test]
fn truncated_data_says_expected_and_found() {
    let dir = tempfile::tempdir().unwrap();
    let p = write_file(dir.path(), "t.nrrd", &format!("{BASE}encoding: raw\n\n"), &[0u8; 20]);
    let e = load_volume(&p, None).unwrap_err().to_string();
    assert!(e.contains("t.nrrd") && e.contains("expected 24 bytes") && e.contains("found 20"), "{e}");
    let p = write_file(dir.path(), "t2.nrrd", &format!("{BASE}encoding: gzip\n\n"), &gzip(&[0u8; 20]));
    let e = load_volume(&p, None).unwrap_err().to_string();
    assert!(e.contains("expected 24 bytes") && e.contains("found 20"), "{e}");
}

#[test]
fn binary_garbage_is_refused_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let junk: Vec<u8> = (0..200_000u32).map(|i| (i * 7 % 251) as u8).collect();
    let p = write_file(dir.path(), "junk.nrrd", "", &junk);
    let e = load_volume(&p, None).unwrap_err().to_string();
    assert!(e.contains("junk.nrrd") && e.contains("line 1"), "{e}");
    let mut long = b"NRRD0004\n".to_vec();
    long.extend(std::iter::repeat_n(b'a', 100_000));
    let p = write_file(dir.path(), "long.nrrd", "", &long);
    let e = load_volume(&p, None).unwrap_err().to_string();
    assert!(e.contains("line 2") && e.contains("longer than"), "{e}");
}

#[test]
fn write_then_load_round_trips() {
    let dir = tempfile::tempdir().unwrap();
    let g = Grid::from_fn([4, 3, 5], [0.1, 2.5, 1e-7], [-1.25, 0.0, 1e10], |i, j, k| {
        (i as f32).sin() * 100.0 + j as f32 - 0.3 * k as f32
    })
    .unwrap();
    let p = dir.path().join("out.nrrd");
    write_volume(&p, &g).unwrap();
    let back = load_volume(&p, None).unwrap();
    assert_eq!(back, g);
    let h = parse_header(&mut BufReader::new(std::fs::File::open(&p).unwrap()), &p).unwrap();
    assert_eq!(h.encoding, Encoding::Gzip);
}

#[test]
fn write_then_load_round_trips_an_oblique_affine() {
    let dir = tempfile::tempdir().unwrap();
    let mut g = Grid::from_fn([3, 4, 2], [1.0; 3], [0.0; 3], |i, j, k| (i + 2 * j + 3 * k) as f32).unwrap();
    let m = crate::math::DMat3::from_cols_array(&[0.0, -0.5, 0.1, 1.2, 0.0, 0.3, 0.2, 0.0, -2.0]);
    g.set_physical_from_index(crate::math::DAffine3::from_mat3_translation(
        m,
        crate::math::DVec3::new(-7.0, 1e-3, 5.5),
    ))
    .unwrap();
    let p = dir.path().join("oblique.nrrd");
    write_volume(&p, &g).unwrap();
    assert_eq!(load_volume(&p, None).unwrap(), g);
}

/// A minimal NIfTI-1 single-file header (348 bytes) and its 4-byte extension
/// flag, for `dims` u8 samples: what a `.nii` holds before its samples.
fn nifti1_header(dims: [u16; 3]) -> Vec<u8> {
    let mut h = vec![0u8; 352];
    h[0..4].copy_from_slice(&348i32.to_le_bytes());
    for (i, d) in [3u16, dims[0], dims[1], dims[2], 1, 1, 1, 1].iter().enumerate() {
        h[40 + 2 * i..42 + 2 * i].copy_from_slice(&d.to_le_bytes());
    }
    h[70..72].copy_from_slice(&2i16.to_le_bytes()); // datatype: uint8
    h[72..74].copy_from_slice(&8i16.to_le_bytes()); // bitpix
    h[108..112].copy_from_slice(&352f32.to_le_bytes()); // vox_offset
    h[344..348].copy_from_slice(b"n+1\0");
    h
}

#[test]
fn r14_detached_gzip_nifti_reads_with_byte_skip_minus_one() {
    // pynrrd's BallBinary30x30x30_nifti.nhdr: the data file is a gzipped NIfTI.
    let dir = tempfile::tempdir().unwrap();
    let samples: Vec<u8> = (0..2 * 3 * 4).map(|v| (v * 7) as u8).collect();
    let mut nii = nifti1_header([2, 3, 4]);
    nii.extend(&samples);
    std::fs::write(dir.path().join("ball.nii.gz"), gzip(&nii)).unwrap();
    let fields = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 3 4\nencoding: gzip\ndata file: ball.nii.gz\n";
    let p = write_file(dir.path(), "ball.nhdr", &format!("{fields}byte skip: -1\n"), b"");
    let g = load_volume(&p, None).unwrap();
    assert_eq!(g.data(), &samples.iter().map(|&v| v as f32).collect::<Vec<_>>()[..]);

    // Without the skip, the NIfTI header is not read as samples.
    let p = write_file(dir.path(), "noskip.nhdr", fields, b"");
    let e = load_volume(&p, None).unwrap_err().to_string();
    assert!(e.contains("ball.nii.gz") && e.contains("376 bytes, 352 more than the 24 bytes"), "{e}");
    assert!(e.contains("byte skip: -1"), "{e}");

    // Too little decompressed data for the samples.
    std::fs::write(dir.path().join("ball.nii.gz"), gzip(&samples[..20])).unwrap();
    let p = write_file(dir.path(), "short.nhdr", &format!("{fields}byte skip: -1\n"), b"");
    let e = load_volume(&p, None).unwrap_err().to_string();
    assert!(e.contains("expected 24 bytes") && e.contains("found 20"), "{e}");
}

#[test]
fn r14_extra_data_is_refused_with_its_count_unless_a_skip_locates_the_samples() {
    let dir = tempfile::tempdir().unwrap();
    let values: Vec<u16> = (0..12).collect();
    let mut data = u16_be(&values);
    data.extend(b"tail");
    // attached raw and gzip: 4 bytes too many
    let p = write_file(dir.path(), "r.nrrd", &format!("{BASE}encoding: raw\n\n"), &data);
    let e = load_volume(&p, None).unwrap_err().to_string();
    assert!(e.contains("r.nrrd") && e.contains("4 more than the 24 bytes of samples"), "{e}");
    let p = write_file(dir.path(), "g.nrrd", &format!("{BASE}encoding: gzip\n\n"), &gzip(&data));
    let e = load_volume(&p, None).unwrap_err().to_string();
    assert!(e.contains("g.nrrd") && e.contains("4 more than the 24 bytes of samples"), "{e}");
    // an explicit skip says where the samples are: the tail is ignored
    let p = write_file(dir.path(), "s.nrrd", &format!("{BASE}encoding: raw\nbyte skip: 2\n\n"), &data[..]);
    assert_eq!(load_volume(&p, None).unwrap().get(0, 0, 0), 1.0);
    let mut front = b"HEAD".to_vec();
    front.extend(u16_be(&values));
    for enc in ["raw", "gzip"] {
        let body = if enc == "raw" { front.clone() } else { gzip(&front) };
        let p = write_file(dir.path(), "e.nrrd", &format!("{BASE}encoding: {enc}\nbyte skip: -1\n\n"), &body);
        let g = load_volume(&p, None).unwrap();
        assert_eq!(g.data(), &values.iter().map(|&v| v as f32).collect::<Vec<_>>()[..], "{enc}");
    }
}

#[test]
fn gzip_bomb_with_byte_skip_minus_one_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    let zeros = vec![0u8; 1 << 20];
    for _ in 0..(super::data::MAX_EXTRA_BYTES >> 20) + 1 {
        enc.write_all(&zeros).unwrap();
    }
    let body = enc.finish().unwrap();
    let p = write_file(dir.path(), "b.nrrd", &format!("{BASE}encoding: gzip\nbyte skip: -1\n\n"), &body);
    let e = load_volume(&p, None).unwrap_err().to_string();
    assert!(e.contains("b.nrrd") && e.contains("more than"), "{e}");
}

#[test]
fn r15_gzip_byte_skip_is_bounded_by_the_file_length() {
    let dir = tempfile::tempdir().unwrap();
    let header = format!("{BASE}encoding: gzip\nbyte skip: 1000000000000000\n\n");
    let p = write_file(dir.path(), "a.nrrd", &header, &gzip(&[0u8; 24]));
    let e = load_volume(&p, None).unwrap_err().to_string();
    assert!(
        e.contains("a.nrrd")
            && e.contains("1000000000000024 bytes of decompressed data needed for the byte skip and the samples"),
        "{e}"
    );
    assert!(e.contains("gzip data can hold"), "{e}");
    // a skip the data can hold is read as before
    let header = format!("{BASE}encoding: gzip\nbyte skip: 4\n\n");
    let mut data = vec![9u8; 4];
    data.extend(u16_be(&[7; 12]));
    let p = write_file(dir.path(), "b.nrrd", &header, &gzip(&data));
    assert_eq!(load_volume(&p, None).unwrap().get(1, 2, 1), 7.0);
}

#[test]
fn r15_header_is_read_through_a_size_limit() {
    let mut header = String::from("NRRD0004\n");
    let comment = format!("#{}\n", "x".repeat(60 << 10));
    while header.len() <= 4 << 20 {
        header.push_str(&comment);
    }
    let e = parse(&header).unwrap_err().to_string();
    assert!(e.contains("header longer than 4194304 bytes"), "{e}");
}
