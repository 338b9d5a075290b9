//! Issue 16 from the command line: the example scenes that look inside
//! render, `--stats` counts the light that passed through translucent
//! surfaces, and bad `[[clips]]`, `[[slices]]` and `opacity` keys exit 2
//! with one line naming the file, the line and the key, writing nothing.
#![allow(clippy::unwrap_used)]

mod common;

use common::{dsr, repo};

#[test]
fn the_seeing_inside_examples_render_and_count_attenuated_shadows() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["head_inside", "queen_glass", "hydrogen_slice"] {
        let out = dir.path().join(format!("{name}.png"));
        let stats = dir.path().join(format!("{name}.json"));
        let o = dsr()
            .arg("render")
            .arg(repo().join("examples").join(format!("{name}.toml")))
            .args(["--width", "48", "--height", "48", "--quiet", "-o"])
            .arg(&out)
            .arg("--stats")
            .arg(&stats)
            .output()
            .unwrap();
        assert!(o.status.success(), "{name}: {}", String::from_utf8_lossy(&o.stderr));
        let s: serde_json::Value = serde_json::from_slice(&std::fs::read(&stats).unwrap()).unwrap();
        assert!(s["primary_hits"].as_u64().unwrap() > 0, "{name}");
        if name != "hydrogen_slice" {
            assert!(s["shadow_attenuated"].as_u64().unwrap() > 0, "{name}: {s}");
        }
    }
}

#[test]
fn bad_inside_keys_exit_2_with_one_line_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let ball = "[image]\nwidth = 8\nheight = 8\n\n[volumes.ball]\n\
                implicit = { type = \"sphere\", center = [0, 0, 0], radius = 1.0 }\n\
                bounds = [[-1.5, -1.5, -1.5], [1.5, 1.5, 1.5]]\nresolution = 10\n\n\
                [[surfaces]]\nvolume = \"ball\"\niso = 0.0\n";
    let cases = [
        ("opacity = 1.5\n", "line 10, column 1: surfaces[0].opacity 1.5 must be in [0, 1]"),
        ("[[clips]]\nnormal = [0, 0, 1]\n", "line 13, column 1: clips[0]: give either point and normal, or box"),
        (
            "[[clips]]\npoint = [0, 0, 0]\nnormal = [0, 0, 1]\ncap_texture = { volume = \"skin\" }\n",
            "line 13, column 1: clips[0].cap_texture.volume: unknown volume \"skin\"; defined: ball",
        ),
        ("[[slices]]\nvolume = \"ball\"\naxis = \"z\"\nindex = -1\n", "slices[0].index -1 must be in [0, 9]"),
        ("[[slices]]\nvolume = \"ball\"\npoint = [0, 0, 0]\n", "slices[0]: give either axis and index"),
        ("[[slices]]\nvolume = \"ball\"\naxis = \"z\"\nindex = 1\ncolormap = \"jet\"\n", "slices[0].colormap"),
    ];
    for (extra, want) in cases {
        let scene = dir.path().join("s.toml");
        std::fs::write(&scene, format!("{ball}{extra}")).unwrap();
        let out = dir.path().join("out.png");
        let o = dsr().arg("render").arg(&scene).arg("-o").arg(&out).arg("--quiet").output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra}: {err}");
        assert_eq!(err.lines().count(), 1, "{extra}: {err}");
        assert!(err.contains("s.toml: ") && err.contains(want), "{extra}: {err}");
        assert!(!out.exists(), "{extra}");
    }
}
