//! The intersection methods: how the surface point is found inside a
//! transverse cell (the paper's linear interpolation, or exact roots).

/// How the surface point is found inside a transverse cell.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
// the hidden variant is a method the tests use, not a marker of more to come
#[allow(clippy::manual_non_exhaustive)]
pub enum Method {
    /// The paper's method (Jones 1997, section 3, equation (2)): the values at
    /// the ray's entry and exit points (bilinear on the cell facets), and a
    /// linear interpolation between them when they straddle `iso`.
    ///
    /// # Accuracy
    /// Misses a crossing when the ray enters and leaves the cell on the same
    /// side of `iso` but dips through the surface inside it (holes at
    /// silhouettes and in thin sheets), and places the hit off the
    /// interpolant's surface by O(h² |f''| / |f'|).
    Linear,
    /// The trilinear interpolant along the ray is a cubic in `t`; its roots
    /// are isolated between the extrema (Marmitt et al. 2004) and the first
    /// one refined to 1e-7 of a cell. Finds every sign change. The default:
    /// on the hydrogen atom at 256² it costs 0.5% more instructions than
    /// `Linear` (callgrind, whole process), see `docs/accuracy.md`.
    #[default]
    Exact,
    /// [`Method::Exact`] without its cheap reject before the root search
    /// (`Cubic::keeps_side` in [`crate::intersect::cell`]): the same
    /// images with more work, for the tests that show it. Not a scene
    /// setting.
    #[doc(hidden)]
    #[serde(skip)]
    ExactWithoutReject,
}

impl std::str::FromStr for Method {
    type Err = crate::Error;
    fn from_str(s: &str) -> crate::Result<Self> {
        crate::setting::parse_setting(s, "intersection method")
    }
}
