//! Test helpers shared by the format readers' tests: the path of a file
//! under `testdata/volumes`, and the check of the field `i + 10 j + 100 k`
//! that `testdata/volumes/make_format_fixtures.py` writes into its 5×4×3
//! MRC, VTK and TIFF files.

use std::path::{Path, PathBuf};

use crate::Grid;

/// `testdata/volumes/<name>` of the repository.
pub(crate) fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../testdata/volumes").join(name)
}

/// Asserts that `g` is 5×4×3 and holds `(i + 10 j + 100 k) * scale + offset`.
pub(crate) fn check_field(g: &Grid, offset: f32, scale: f32) {
    assert_eq!(g.dims(), [5, 4, 3]);
    for k in 0..3 {
        for j in 0..4 {
            for i in 0..5 {
                assert_eq!(g.get(i, j, k), (i + 10 * j + 100 * k) as f32 * scale + offset, "({i}, {j}, {k})");
            }
        }
    }
}
