//! The MRC, VTK and TIFF fixtures through the binary: `dsr info` reads
//! them (with the loader's warnings on stderr), `dsr voxelise` writes
//! `.vti` and `.mrc` that load back, and a scene renders from a `.vti`.
#![allow(clippy::unwrap_used)]

mod common;

use common::{dsr, repo};

fn info(path: &std::path::Path) -> (String, String) {
    let o = dsr().args(["info", path.to_str().unwrap()]).output().unwrap();
    let (out, err) = (String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned());
    assert!(o.status.success(), "{}: {err}", path.display());
    (out, err)
}

#[test]
fn info_reads_mrc_vtk_and_tiff_fixtures() {
    let v = repo().join("testdata/volumes");
    for name in ["mrc_mode1.mrc", "vtk_ascii.vti", "vtk_legacy_binary.vtk", "tiff_ome_u16.ome.tif"] {
        let (out, _) = info(&v.join(name));
        assert!(out.contains("5 x 4 x 3"), "{name}: {out}");
    }
    let (_, err) = info(&v.join("tiff_u8.tif"));
    assert!(err.contains("warning") && err.contains("set `spacing`"), "{err}");
    let (out, _) = info(&v.join("tiff_slices/slice_*.tif"));
    assert!(out.contains("5 x 4 x 3"), "{out}");
    let o = dsr().args(["info", v.join("vtk_polydata.vtk").to_str().unwrap()]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("vtk_polydata.vtk") && err.contains("STRUCTURED_POINTS"), "{err}");
}

#[test]
fn voxelise_writes_vti_and_mrc_that_render() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = repo().join("testdata/meshes/cube.obj");
    for ext in ["vti", "mrc"] {
        let out = dir.path().join(format!("cube.{ext}"));
        let o = dsr()
            .args(["voxelise", mesh.to_str().unwrap(), "-o", out.to_str().unwrap(), "--resolution", "16", "--quiet"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{ext}: {}", String::from_utf8_lossy(&o.stderr));
        let (text, _) = info(&out);
        assert!(text.contains("16 x 16 x 16"), "{ext}: {text}");
    }
    let png = dir.path().join("cube.png");
    let o = dsr()
        .args(["render", dir.path().join("cube.vti").to_str().unwrap(), "-o", png.to_str().unwrap()])
        .args(["--width", "32", "--height", "24"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(png.exists());
}
