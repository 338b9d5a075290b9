//! Isosurfaces: a [`Surface`] is the isovalue tau of one volume (Jones
//! 1997, section 3: values above tau are inside) with its material and an
//! optional [`Texture`], a second field mapped onto it (section 5).

use crate::colormap::Colormap;
use crate::shade::Material;

/// A second field mapped through a colour map as the diffuse colour.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// Index into [`Scene::volumes`](crate::scene::Scene::volumes) of the field sampled at the hit.
    pub volume: usize,
    /// The colour map.
    pub colormap: Colormap,
    /// Field values mapped to the ends of the colour map.
    pub range: (f64, f64),
}

/// An isosurface of one volume.
#[derive(Clone, Debug, PartialEq)]
pub struct Surface {
    /// Index into [`Scene::volumes`](crate::scene::Scene::volumes).
    pub volume: usize,
    /// The isovalue tau: values above it are inside.
    pub iso: f64,
    /// Appearance.
    pub material: Material,
    /// Optional second field mapped onto the surface.
    pub texture: Option<Texture>,
    /// In [0, 1]: 1 is opaque; below 1, camera rays see through it, each
    /// crossing composited front to back, and shadow rays lose that
    /// fraction of their light at each crossing.
    pub opacity: f64,
}

/// Checks a material's ranges: `reflectivity` in [0, 1]; `ambient`,
/// `diffuse`, `specular`, `shininess` and each colour component finite,
/// non-negative and at most [`MAX_COEFFICIENT`](crate::scene::check::MAX_COEFFICIENT).
///
/// # Errors
/// A message naming the offending field.
pub fn validate_material(m: &Material) -> std::result::Result<(), String> {
    if !(0.0..=1.0).contains(&m.reflectivity) {
        return Err(format!("reflectivity {} must be in [0, 1]", m.reflectivity));
    }
    for (name, v) in
        [("ambient", m.ambient), ("diffuse", m.diffuse), ("specular", m.specular), ("shininess", m.shininess)]
    {
        crate::scene::check::coefficient(name, v)?;
    }
    crate::scene::check::color("color", m.color)?;
    Ok(())
}
