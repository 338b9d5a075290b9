//! Scene values back into the scene file's TOML, for tools that edit a
//! scene and hand it on (the viewer's "copy scene", Python's
//! `Scene.to_toml`): what they write parses back into the same value.

use crate::scene::{Camera, Projection};

/// The `[camera]` table of `camera`: `eye`, `look_at`, `up` (the hint it
/// was made with) and `fov` in degrees, or `projection = "orthographic"`
/// and `ortho_height`. Parsed back ([`super::CameraDesc`]) it builds the
/// same camera.
pub fn camera_table(camera: &Camera) -> toml::Table {
    let mut t = toml::Table::new();
    t.insert("eye".into(), array(camera.eye().to_array()));
    t.insert("look_at".into(), array(camera.look_at().to_array()));
    t.insert("up".into(), array(camera.up_hint().to_array()));
    match camera.projection() {
        Projection::Perspective { fov_y_radians } => {
            t.insert("fov".into(), fov_y_radians.to_degrees().into());
        }
        Projection::Orthographic { ortho_height: height } => {
            t.insert("projection".into(), "orthographic".into());
            t.insert("ortho_height".into(), height.into());
        }
    }
    t
}

/// A 3-vector as a TOML array.
pub fn array(v: [f64; 3]) -> toml::Value {
    toml::Value::Array(v.iter().map(|&x| x.into()).collect())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::math::DVec3;

    #[test]
    fn camera_table_builds_the_same_camera() {
        let p = [Projection::Perspective { fov_y_radians: 0.61 }, Projection::Orthographic { ortho_height: 12.5 }];
        for projection in p {
            let cam = Camera::new(
                DVec3::new(1.0, -7.0, 2.5),
                DVec3::new(0.5, 0.25, 0.0),
                DVec3::new(0.1, 0.0, 1.0),
                projection,
            )
            .unwrap();
            let text = toml::to_string(&camera_table(&cam)).unwrap();
            let desc: super::super::CameraDesc = toml::from_str(&text).unwrap();
            let back = desc.build().unwrap();
            assert_eq!(back.eye(), cam.eye(), "{text}");
            assert_eq!((back.look_at(), back.up_hint()), (cam.look_at(), cam.up_hint()), "{text}");
            match (back.projection(), cam.projection()) {
                (Projection::Perspective { fov_y_radians: a }, Projection::Perspective { fov_y_radians: b }) => {
                    assert!((a - b).abs() < 1e-12, "{a} {b}")
                }
                (a, b) => assert_eq!(a, b),
            }
        }
    }
}
