//! Setting names: every setting enum (shadow mode, shadow bound, normal
//! method, intersection method, light type, camera projection, ...) is
//! spelled in one place, its serde names. The scene file reads them through
//! serde; the CLI's `--shadows`-style options and the Python keywords read
//! them through [`parse_setting`], which asks the same serde derive, so the
//! three cannot drift apart, and a bad value is answered with the list of
//! accepted names.

use std::fmt;

use serde::de::value::StrDeserializer;
use serde::de::{DeserializeOwned, IntoDeserializer as _};

use crate::{Error, Result};

/// Parses `name` as a setting of type `T` by its serde name; `what` names
/// the setting in the message ("shadow mode").
///
/// # Errors
/// [`Error::InvalidInput`]: `unknown {what} "{name}"; expected one of: a, b, c`.
///
/// ```
/// use dsr::scene::ShadowMode;
/// assert_eq!(dsr::setting::parse_setting::<ShadowMode>("naive", "shadow mode").unwrap(), ShadowMode::Naive);
/// let e = dsr::setting::parse_setting::<ShadowMode>("soft", "shadow mode").unwrap_err();
/// assert_eq!(e.to_string(), "unknown shadow mode \"soft\"; expected one of: fast, naive, off");
/// ```
pub fn parse_setting<T: DeserializeOwned>(name: &str, what: &str) -> Result<T> {
    let de: StrDeserializer<'_, NameError> = name.into_deserializer();
    T::deserialize(de).map_err(|e| match e.expected {
        Some(names) => Error::invalid(format!("unknown {what} {name:?}; expected one of: {}", names.join(", "))),
        None => Error::invalid(format!("bad {what} {name:?}: {}", e.message)),
    })
}

/// The accepted names of the setting `T`, in declaration order.
///
/// ```
/// assert_eq!(dsr::setting::setting_names::<dsr::scene::ShadowBound>(), ["auto", "on", "off"]);
/// ```
pub fn setting_names<T: DeserializeOwned>() -> &'static [&'static str] {
    // no serde name is empty, so "" always lands in `unknown_variant`
    let de: StrDeserializer<'_, NameError> = "".into_deserializer();
    T::deserialize(de).err().and_then(|e| e.expected).unwrap_or(&[])
}

/// The error of a setting-name deserialisation: the accepted names when the
/// name is unknown.
#[derive(Debug)]
struct NameError {
    expected: Option<&'static [&'static str]>,
    message: String,
}

impl fmt::Display for NameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for NameError {}

impl serde::de::Error for NameError {
    fn custom<M: fmt::Display>(msg: M) -> Self {
        Self { expected: None, message: msg.to_string() }
    }

    fn unknown_variant(variant: &str, expected: &'static [&'static str]) -> Self {
        Self { expected: Some(expected), message: format!("unknown variant {variant:?}") }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::intersect::Method;
    use crate::scene::{NormalMethod, ShadowBound, ShadowMode};

    #[test]
    fn every_setting_parses_each_of_its_names_back() {
        for n in setting_names::<ShadowMode>() {
            let m: ShadowMode = parse_setting(n, "shadow mode").unwrap();
            assert_eq!(serde_json::to_value(m).unwrap(), *n);
        }
        assert_eq!(setting_names::<ShadowMode>(), ["fast", "naive", "off"]);
        assert_eq!(setting_names::<NormalMethod>(), ["central", "trilinear", "smooth"]);
        assert_eq!(setting_names::<Method>(), ["linear", "exact"]);
        assert_eq!(parse_setting::<Method>("linear", "intersection method").unwrap(), Method::Linear);
    }

    #[test]
    fn a_bad_name_is_answered_with_the_accepted_names() {
        let e = parse_setting::<ShadowBound>("always", "shadow bound").unwrap_err().to_string();
        assert_eq!(e, "unknown shadow bound \"always\"; expected one of: auto, on, off");
        let e = parse_setting::<NormalMethod>("Central", "normal method").unwrap_err().to_string();
        assert_eq!(e, "unknown normal method \"Central\"; expected one of: central, trilinear, smooth");
        // a setting is a name, not a prefix or a padded name
        assert!(parse_setting::<ShadowMode>("fas", "shadow mode").is_err());
        assert!(parse_setting::<ShadowMode>(" fast", "shadow mode").is_err());
    }
}
