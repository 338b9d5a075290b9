//! Tests on the zarr-python-written arrays of `testdata/volumes/zarr`
//! (`testdata/volumes/make_zarr_fixtures.py` says what each holds).

#![allow(clippy::unwrap_used)]

use std::path::PathBuf;

use super::*;
use crate::math::DVec3;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../testdata/volumes/zarr").join(name)
}

fn load(name: &str, level: Option<usize>) -> Result<Grid> {
    pick(name, level, [None, None])
}

fn pick(name: &str, level: Option<usize>, channel_time: [Option<usize>; 2]) -> Result<Grid> {
    read(&fixture(name), level, channel_time, &mut Vec::new())
}

/// value[z, y, x] = x + 10 y + 100 z
fn check_ramp(g: &Grid, name: &str) {
    let [nx, ny, nz] = g.dims();
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                assert_eq!(g.get(i, j, k), (i + 10 * j + 100 * k) as f32, "{name} ({i}, {j}, {k})");
            }
        }
    }
}

#[test]
fn plain_arrays_of_every_codec_read_x_fastest() {
    for name in ["v2_blosc.zarr", "v2_zstd.zarr", "v2_gzip.zarr", "v3_zstd.zarr"] {
        let g = load(name, None).unwrap();
        assert_eq!(g.dims(), [5, 4, 3], "{name}");
        check_ramp(&g, name);
        assert_eq!(g.spacing(), DVec3::ONE, "{name}");
        assert_eq!(g.origin(), DVec3::ZERO, "{name}");
    }
    let g = load("v3_sharded.zarr", None).unwrap();
    assert_eq!(g.dims(), [6, 4, 2]);
    check_ramp(&g, "v3_sharded.zarr");
}

#[test]
fn integer_arrays_keep_their_type_with_the_same_values() {
    use crate::io::DType;
    for (name, dtype) in [
        ("v2_blosc.zarr", DType::I16),
        ("v2_zstd.zarr", DType::F32),
        ("v2_gzip.zarr", DType::U16),
        ("v2_u8.zarr", DType::U8),
        ("v3_zstd.zarr", DType::U16),
        ("v3_sharded.zarr", DType::F32),
        ("ome04.zarr", DType::U16),
        ("ome05.zarr", DType::U16),
    ] {
        let g = load(name, None).unwrap();
        assert_eq!(g.dtype(), dtype, "{name}");
        check_ramp(&g, name);
    }
    let g = pick("ome05_2ch.zarr", None, [Some(1), None]).unwrap();
    assert_eq!((g.dtype(), g.get(7, 5, 3)), (DType::U16, 1357.0));
    assert_eq!(load("v3_gzip.zarr", None).unwrap().dtype(), DType::F32);
}

#[test]
fn a_chunk_not_written_is_the_fill_value() {
    let g = load("v3_gzip.zarr", None).unwrap();
    assert_eq!(g.dims(), [5, 4, 3]);
    assert_eq!(g.get(3, 2, 0), 0.0);
    assert_eq!(g.get(4, 3, 1), 0.0);
    assert_eq!(g.get(2, 3, 1), 132.0);
    assert_eq!(g.get(4, 3, 2), 234.0);
}

#[test]
fn ome_04_levels_are_placed_by_composed_transformations() {
    // level 0: dataset scale (z, y, x) (2, 0.5, 0.25), image translation (10, 20, 30)
    let g = load("ome04.zarr", Some(0)).unwrap();
    assert_eq!(g.dims(), [8, 6, 4]);
    check_ramp(&g, "ome04 level 0");
    let p = g.physical_from_index().transform_point3(DVec3::new(7.0, 5.0, 3.0));
    assert!((p - DVec3::new(30.0 + 7.0 * 0.25, 20.0 + 5.0 * 0.5, 10.0 + 3.0 * 2.0)).length() < 1e-12, "{p}");
    // level 1: scale (4, 1, 0.5), translation (1, 0.25, 0.125), then the image's
    let g = load("ome04.zarr", Some(1)).unwrap();
    assert_eq!(g.dims(), [4, 3, 2]);
    assert_eq!(g.get(3, 2, 1), (6 + 40 + 200) as f32);
    let p = g.physical_from_index().transform_point3(DVec3::new(3.0, 2.0, 1.0));
    assert!((p - DVec3::new(30.125 + 1.5, 20.25 + 2.0, 11.0 + 4.0)).length() < 1e-12, "{p}");
    // the default is the finest level
    assert_eq!(load("ome04.zarr", None).unwrap().dims(), [8, 6, 4]);
    let e = load("ome04.zarr", Some(2)).unwrap_err().to_string();
    assert!(e.contains("ome04.zarr") && e.contains("`level = 2`") && e.contains("2 level(s)"), "{e}");
}

#[test]
fn the_finest_level_that_fits_is_the_default() {
    let too_large = |n: usize| Error::TooLarge { what: format!("level {n}"), bytes: 2, limit: 1 };
    let p = Path::new("x.zarr");
    // levels 0 and 1 too large: level 2
    let fits = |n: usize| if n < 2 { Err(too_large(n)) } else { Ok(n * 10) };
    assert_eq!(choose(p, 3, None, fits).unwrap(), (2, 20));
    // none fits: the finest level's refusal
    let e = choose(p, 2, None, |n| Err::<(), _>(too_large(n))).unwrap_err().to_string();
    assert!(e.contains("level 0"), "{e}");
    // a chosen level is read or refused as it is
    assert!(matches!(choose(p, 3, Some(1), fits), Err(Error::TooLarge { .. })));
    assert_eq!(choose(p, 3, Some(2), fits).unwrap(), (2, 20));
    // other errors are not skipped over
    let e = choose(p, 2, None, |_| Err::<(), _>(Error::format(p, "bad codec"))).unwrap_err().to_string();
    assert!(e.contains("bad codec"), "{e}");
}

#[test]
fn ome_05_with_a_singleton_channel_reads_and_two_channels_are_refused() {
    let g = load("ome05.zarr", None).unwrap();
    assert_eq!(g.dims(), [8, 6, 4]);
    check_ramp(&g, "ome05");
    assert_eq!(g.spacing(), DVec3::new(0.25, 0.5, 2.0));
    assert_eq!(g.origin(), DVec3::new(-3.0, -2.0, -1.0));
    let e = load("ome05_2ch.zarr", None).unwrap_err().to_string();
    assert!(e.contains("ome05_2ch.zarr") && e.contains("2 samples along its channel axis `c`"), "{e}");
    assert!(e.contains("choose it with `channel = N` (0 to 1)"), "{e}");
}

#[test]
fn a_channel_choice_reads_that_channel_and_wrong_choices_are_refused() {
    for c in 0..2 {
        let g = pick("ome05_2ch.zarr", None, [Some(c), None]).unwrap();
        assert_eq!(g.dims(), [8, 6, 4]);
        assert_eq!(g.spacing(), DVec3::new(0.25, 0.5, 2.0));
        let [nx, ny, nz] = g.dims();
        for (i, j, k) in (0..nz).flat_map(|k| (0..ny).flat_map(move |j| (0..nx).map(move |i| (i, j, k)))) {
            assert_eq!(g.get(i, j, k), (i + 10 * j + 100 * k + 1000 * c) as f32, "channel {c} ({i}, {j}, {k})");
        }
    }
    // channel 0 of a one-channel image is that image
    let g = pick("ome05.zarr", None, [Some(0), None]).unwrap();
    check_ramp(&g, "ome05 channel 0");
    let e = pick("ome05_2ch.zarr", None, [Some(2), None]).unwrap_err().to_string();
    assert!(e.contains("ome05_2ch.zarr") && e.contains("`channel = 2`") && e.contains("(0 to 1)"), "{e}");
    let e = pick("ome05_2ch.zarr", None, [Some(0), Some(0)]).unwrap_err().to_string();
    assert!(e.contains("`time` is given but the image has no time axis"), "{e}");
    let e = pick("v3_gzip.zarr", None, [Some(0), None]).unwrap_err().to_string();
    assert!(e.contains("`channel` is given"), "{e}");
}

#[test]
fn list_levels_gives_sizes_and_voxel_sizes() {
    let z = list_levels(&fixture("ome04.zarr")).unwrap();
    assert_eq!((z.zarr_format, z.ome_version.as_deref(), z.name.as_str()), (2, Some("0.4"), "ramp"));
    assert_eq!(z.levels.len(), 2);
    assert_eq!((z.levels[1].path.as_str(), z.levels[1].dims), ("1", [4, 3, 2]));
    assert_eq!(z.levels[1].voxel_size, [0.5, 1.0, 4.0]);
    assert_eq!(z.levels[1].origin, [30.125, 20.25, 11.0]);
    assert_eq!(z.levels[0].data_type, "uint16");
    assert_eq!(z.axes[0].unit, "micrometer");
    let z = list_levels(&fixture("v3_zstd.zarr")).unwrap();
    assert_eq!((z.zarr_format, z.ome_version.clone(), z.levels.len()), (3, None, 1));
}

#[test]
fn bad_metadata_is_refused_naming_the_file_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let g = dir.path().join("g.zarr");
    std::fs::create_dir(&g).unwrap();
    std::fs::write(g.join(".zgroup"), r#"{"zarr_format": 2}"#).unwrap();
    let e = read(&g, None, [None, None], &mut Vec::new()).unwrap_err().to_string();
    assert!(e.contains("g.zarr") && e.contains("without OME-Zarr `multiscales`"), "{e}");
    let attrs = |ms: &str| std::fs::write(g.join(".zattrs"), format!(r#"{{"multiscales": [{ms}]}}"#)).unwrap();
    attrs(r#"{"axes": ["y", "x"], "datasets": [{"path": "0"}]}"#);
    let e = read(&g, None, [None, None], &mut Vec::new()).unwrap_err().to_string();
    assert!(e.contains(".zattrs") && e.contains("`axes`"), "{e}");
    attrs(
        r#"{"axes": ["z", "y", "x"], "datasets": [{"path": "0", "coordinateTransformations": [{"type": "scale", "scale": [1, 2]}]}]}"#,
    );
    let e = read(&g, None, [None, None], &mut Vec::new()).unwrap_err().to_string();
    assert!(e.contains("datasets[0].coordinateTransformations") && e.contains("3 finite numbers"), "{e}");
    attrs(
        r#"{"axes": ["z", "y", "x"], "datasets": [{"path": "0", "coordinateTransformations": [{"type": "affine"}]}]}"#,
    );
    let e = read(&g, None, [None, None], &mut Vec::new()).unwrap_err().to_string();
    assert!(e.contains("type `affine`"), "{e}");
    attrs(r#"{"axes": ["z", "y", "x"], "datasets": [{"path": "0"}]}"#);
    let e = read(&g, None, [None, None], &mut Vec::new()).unwrap_err().to_string();
    assert!(e.contains("g.zarr") && e.contains("Zarr array `0`"), "{e}");
    std::fs::write(g.join(".zattrs"), "{not json").unwrap();
    let e = read(&g, None, [None, None], &mut Vec::new()).unwrap_err().to_string();
    assert!(e.contains(".zattrs") && e.contains("not valid JSON"), "{e}");
}
