//! Colour maps for texture-mapping a second field onto a surface (Jones 1997,
//! section 3: "a surface representing constant pressure ... displayed with
//! temperature mapped on to it").
//!
//! The maps are the perceptually uniform ones of matplotlib (viridis, magma,
//! inferno, plasma, cividis, by Smith & van der Walt), grey, and the diverging
//! ColorBrewer maps, all taken from the `colorous` crate. Lookups return
//! **linear** RGB.

use crate::math::DVec3;
use crate::{Error, Result};

/// A named colour map.
#[derive(Clone, Copy)]
pub struct Colormap {
    name: &'static str,
    gradient: colorous::Gradient,
}

impl std::fmt::Debug for Colormap {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Colormap({})", self.name)
    }
}

impl PartialEq for Colormap {
    fn eq(&self, o: &Self) -> bool {
        self.name == o.name
    }
}

const MAPS: [(&str, colorous::Gradient); 10] = [
    ("viridis", colorous::VIRIDIS),
    ("magma", colorous::MAGMA),
    ("inferno", colorous::INFERNO),
    ("plasma", colorous::PLASMA),
    ("cividis", colorous::CIVIDIS),
    ("turbo", colorous::TURBO),
    ("gray", colorous::GREYS),
    ("coolwarm", colorous::RED_BLUE),
    ("rdbu", colorous::RED_BLUE),
    ("spectral", colorous::SPECTRAL),
];

impl Colormap {
    /// The map called `name`.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] listing the valid names.
    pub fn from_name(name: &str) -> Result<Self> {
        MAPS.iter().find(|(n, _)| *n == name).map(|&(name, gradient)| Colormap { name, gradient }).ok_or_else(|| {
            Error::invalid(format!("unknown colormap {name:?}; expected one of: {}", Self::names().join(", ")))
        })
    }

    /// All valid names.
    pub fn names() -> Vec<&'static str> {
        MAPS.iter().map(|(n, _)| *n).collect()
    }

    /// The map's name.
    pub fn name(&self) -> &'static str {
        self.name
    }

    /// Linear-RGB colour at `x` in [0, 1] (clamped). "gray" runs black to
    /// white; "coolwarm" runs blue to red.
    pub fn lookup(&self, x: f64) -> DVec3 {
        let x = if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) };
        let x = match self.name {
            "gray" | "coolwarm" => 1.0 - x,
            _ => x,
        };
        let c = self.gradient.eval_continuous(x);
        DVec3::new(srgb_to_linear(c.r), srgb_to_linear(c.g), srgb_to_linear(c.b))
    }
}

fn srgb_to_linear(c: u8) -> f64 {
    let c = c as f64 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_name_lists_valid_ones() {
        let e = Colormap::from_name("jet").unwrap_err().to_string();
        assert!(e.contains("viridis") && e.contains("magma") && e.contains("gray"), "{e}");
    }

    #[test]
    fn gray_runs_black_to_white_and_viridis_ends_yellow() {
        let g = Colormap::from_name("gray").unwrap();
        assert!(g.lookup(0.0).max_element() < 0.01);
        assert!(g.lookup(1.0).min_element() > 0.95);
        let v = Colormap::from_name("viridis").unwrap().lookup(1.0);
        assert!(v.x > 0.8 && v.y > 0.7 && v.z < 0.1, "{v:?}");
    }
}
