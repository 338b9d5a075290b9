//! Other libraries' own test files (issue 14): every file in
//! `testdata/thirdparty/{nibabel,pynrrd}` loads with the samples and the
//! RAS+ world affine that nibabel and pynrrd read from it
//! (`testdata/thirdparty/expected.json`, written by
//! `scripts/thirdparty_expected.py`), or is refused with a one-line error
//! naming the file and the reason, where dsr refuses on purpose (see
//! `testdata/thirdparty/README.md`).

use std::path::{Path, PathBuf};

use serde_json::Value;
use sha2::{Digest, Sha256};

fn folder() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata/thirdparty")
}

fn expected() -> serde_json::Map<String, Value> {
    let text = std::fs::read_to_string(folder().join("expected.json")).unwrap();
    serde_json::from_str::<Value>(&text).unwrap().as_object().unwrap().clone()
}

fn f64s(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

/// Compares one loaded file with what the reference library read; `Err`
/// says what differs.
fn compare(name: &str, grid: &dsr::Grid, want: &Value) -> Result<(), String> {
    let shape: Vec<usize> = want["shape"].as_array().unwrap().iter().map(|x| x.as_u64().unwrap() as usize).collect();
    if shape != grid.dims() {
        return Err(format!("{name}: dims {:?}, reference {shape:?}", grid.dims()));
    }
    let a = grid.physical_from_index();
    let m = a.matrix3;
    for (r, row) in want["affine"].as_array().unwrap().iter().take(3).enumerate() {
        let got = [m.x_axis[r], m.y_axis[r], m.z_axis[r], a.translation[r]];
        for (g, w) in got.iter().zip(f64s(row)) {
            // the files store the affine as f32
            if (g - w).abs() > 1e-5 * w.abs().max(1.0) {
                return Err(format!("{name}: affine row {r} is {got:?}, reference {:?}", f64s(row)));
            }
        }
    }
    let data = grid.data();
    let nan = data.iter().filter(|v| v.is_nan()).count();
    if nan as u64 != want["nan"].as_u64().unwrap() {
        return Err(format!("{name}: {nan} NaN samples, reference {}", want["nan"]));
    }
    let bytes: Vec<u8> = data.iter().flat_map(|v| v.to_le_bytes()).collect();
    let hash = format!("{:x}", Sha256::digest(&bytes));
    if hash != want["sha256"].as_str().unwrap() {
        let (lo, hi) = grid.value_range();
        let sum: f64 = data.iter().filter(|v| !v.is_nan()).map(|&v| v as f64).sum();
        return Err(format!(
            "{name}: samples differ: range {lo} .. {hi}, sum {sum}; reference {} .. {}, sum {}",
            want["min"], want["max"], want["sum"]
        ));
    }
    Ok(())
}

#[test]
fn nibabel_and_pynrrd_test_files_load_as_the_reference_libraries_read_them() {
    let expected = expected();
    assert!(expected.len() >= 20, "expected.json lists {} files", expected.len());
    let mut failures = Vec::new();
    let (mut same, mut refused) = (0, 0);
    for (name, want) in &expected {
        let path = folder().join(name);
        let got = dsr::io::load_volume(&path, None);
        match (&want["dsr"]["refuse"], got) {
            (Value::Array(words), Err(e)) => {
                let msg = e.to_string();
                let file = path.file_name().unwrap().to_string_lossy();
                let missing: Vec<&str> =
                    words.iter().map(|w| w.as_str().unwrap()).filter(|w| !msg.contains(w)).collect();
                if !msg.contains(&*file) || !missing.is_empty() || msg.lines().count() != 1 {
                    failures.push(format!("{name}: refusal {msg:?} lacks the file name or {missing:?}"));
                }
                refused += 1;
            }
            (Value::Array(_), Ok(_)) => failures.push(format!("{name}: loaded, but dsr should refuse it")),
            (_, Err(e)) => failures.push(format!("{name}: refused ({e}), the reference read it")),
            (_, Ok(grid)) => match compare(name, &grid, want) {
                Ok(()) => same += 1,
                Err(e) => failures.push(e),
            },
        }
    }
    assert!(failures.is_empty(), "{} of {} files differ:\n{}", failures.len(), expected.len(), failures.join("\n"));
    assert!(same >= 10 && refused >= 5, "{same} read, {refused} refused");
}
