//! `dsr info` on a DICOM folder and an OME-Zarr image, and a render of a
//! DICOM series chosen with `series` in a scene (fixtures of
//! `testdata/volumes/dicom` and `testdata/volumes/zarr`).
#![allow(clippy::unwrap_used)]

mod common;

use common::{dsr, repo};

fn fixture(path: &str) -> String {
    repo().join("testdata/volumes").join(path).to_str().unwrap().to_string()
}

const FIRST: &str = "1.2.826.0.1.3680043.8.498.19.4";
const SECOND: &str = "1.2.826.0.1.3680043.8.498.19.5";

#[test]
fn info_on_a_dicom_folder_lists_its_series() {
    let o = dsr().args(["info", &fixture("dicom/two_series")]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("DICOM folder, 2 series"), "{out}");
    assert!(out.contains(&format!("{FIRST}  \"first, 5 slices\" CT, 5 slices of 4 x 3")), "{out}");
    assert!(out.contains(&format!("{SECOND}  \"second, 3 slices\" CT, 3 slices of 4 x 3")), "{out}");
    assert!(out.contains("--series UID") && !out.contains("dims:"), "{out}");
    // with --series: the list, then that series as a volume
    let o = dsr().args(["info", &fixture("dicom/two_series"), "--series", SECOND]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("DICOM folder, 2 series") && out.contains("dims:     4 x 3 x 3"), "{out}");
    // values 2 * (1000 + i + 10 j + 100 k) - 1024
    assert!(out.contains("range:    976 .. 1422"), "{out}");
}

#[test]
fn info_on_a_refused_series_names_the_files() {
    let o = dsr().args(["info", &fixture("dicom/missing")]).output().unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("missing") && err.contains("slice(s) between IM"), "{err}");
}

#[test]
fn info_on_an_ome_zarr_lists_its_levels() {
    let o = dsr().args(["info", &fixture("zarr/ome04.zarr")]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("OME-Zarr 0.4 image \"ramp\" (Zarr v2), 2 level(s)"), "{out}");
    assert!(out.contains("axes:     z (micrometer), y (micrometer), x (micrometer)"), "{out}");
    assert!(out.contains("level 0 `0`: 8 x 6 x 4 uint16, voxel 0.25 x 0.5 x 2"), "{out}");
    assert!(out.contains("level 1 `1`: 4 x 3 x 2 uint16, voxel 0.5 x 1 x 4"), "{out}");
    // the finest level is described
    assert!(out.contains("dims:     8 x 6 x 4") && out.contains("origin:   30 20 10"), "{out}");
    let o = dsr().args(["info", &fixture("zarr/ome04.zarr"), "--level", "1"]).output().unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("dims:     4 x 3 x 2") && out.contains("origin:   30.125 20.25 11"), "{out}");
}

#[test]
fn a_scene_renders_the_dicom_series_it_chooses() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("scene.toml");
    let write = |series: &str| {
        std::fs::write(
            &scene,
            format!(
                "[image]\nwidth = 32\nheight = 24\n\n[volumes.ct]\nfile = {:?}\n{series}\n[[surfaces]]\nvolume = \"ct\"\niso = 1400.0\n",
                fixture("dicom/two_series")
            ),
        )
        .unwrap();
    };
    write(&format!("series = \"{FIRST}\"\n"));
    let out = dir.path().join("out.png");
    let o = dsr().args(["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap(), "--quiet"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (w, h, rgb) = dsr::image::read_png_srgb8(&out).unwrap();
    assert_eq!((w, h), (32, 24));
    let centre = &rgb[3 * (12 * 32 + 16)..3 * (12 * 32 + 16) + 3];
    assert_ne!(centre, &rgb[0..3], "the iso plane should cover the centre");
    // without a series the folder's two are listed in the error
    write("");
    let o = dsr().args(["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap(), "--quiet"]).output().unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(FIRST) && err.contains(SECOND) && err.contains("series = "), "{err}");
}

/// The check: a phantom written slice by slice (shuffled names, an
/// oblique orientation) renders exactly like the same phantom stored as
/// NIfTI with the equivalent RAS affine, and so does its enhanced
/// multi-frame copy, in a framed view and from the subject's left.
#[test]
fn the_dicom_phantom_renders_exactly_like_its_nifti_copy() {
    let dir = tempfile::tempdir().unwrap();
    for view in ["iso", "left"] {
        let render = |input: &str, name: &str| {
            let out = dir.path().join(format!("{name}-{view}.png"));
            let o = dsr()
                .args(["render", &fixture(input), "--iso", "1500", "--view", view, "--shadows", "fast"])
                .args(["--width", "96", "--height", "80", "--quiet", "-o", out.to_str().unwrap()])
                .output()
                .unwrap();
            assert!(o.status.success(), "{input}: {}", String::from_utf8_lossy(&o.stderr));
            dsr::image::read_png_srgb8(&out).unwrap()
        };
        let nifti = render("dicom/phantom_ras.nii", "nifti");
        let series = render("dicom/phantom", "series");
        let enhanced = render("dicom/enhanced/phantom_enhanced.dcm", "enhanced");
        let background = &nifti.2[0..3];
        let hit = nifti.2.chunks(3).filter(|p| p != &background).count();
        assert!(hit > 96 * 80 / 20, "{view}: the phantom covers only {hit} pixels");
        assert!(series == nifti, "{view}: the DICOM series renders differently from the NIfTI copy");
        assert!(enhanced == nifti, "{view}: the enhanced file renders differently from the NIfTI copy");
    }
}

#[test]
fn quick_looks_and_info_take_the_channel_flag() {
    let image = fixture("zarr/ome05_2ch.zarr");
    // two channels: refused without a choice, naming the axis
    let o = dsr().args(["info", &image]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("2 samples along its channel axis `c`") && err.contains("`channel = N`"), "{err}");
    // channel 1 holds the ramp + 1000
    let o = dsr().args(["info", &image, "--channel", "1"]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("range:    1000 .. 1357"), "{out}");
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("c1.png");
    let o = dsr()
        .args(["render", &image, "--channel", "1", "--iso", "1200", "-o", png.to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(png.is_file());
    let o = dsr().args(["render", &image, "--channel", "2", "-o", png.to_str().unwrap()]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("`channel = 2`"), "{err}");
    // a scene sets its choices in the scene file
    let scene = repo().join("examples/hydrogen.toml");
    let o =
        dsr().args(["render", scene.to_str().unwrap(), "--level", "1", "-o", png.to_str().unwrap()]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("apply to a quick look of a volume file"), "{err}");
}
