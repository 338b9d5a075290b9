//! The sample types and byte orders a volume file may declare ([`DType`],
//! [`Endian`]), with the names they parse from and print as.

use std::fmt;
use std::str::FromStr;

use crate::{Error, Result};

/// Sample type of a headerless raw file (and the types the other formats may hold).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DType {
    /// Unsigned 8-bit integer.
    U8,
    /// Signed 8-bit integer.
    I8,
    /// Unsigned 16-bit integer.
    U16,
    /// Signed 16-bit integer.
    I16,
    /// Unsigned 32-bit integer.
    U32,
    /// Signed 32-bit integer.
    I32,
    /// IEEE 754 single precision.
    F32,
    /// IEEE 754 double precision.
    F64,
}

impl DType {
    /// Every sample type, in the order of the short names below.
    pub const ALL: [DType; 8] =
        [DType::U8, DType::I8, DType::U16, DType::I16, DType::U32, DType::I32, DType::F32, DType::F64];

    /// Bytes per sample.
    pub fn size_bytes(&self) -> usize {
        match self {
            DType::U8 | DType::I8 => 1,
            DType::U16 | DType::I16 => 2,
            DType::U32 | DType::I32 | DType::F32 => 4,
            DType::F64 => 8,
        }
    }

    /// The short name (`"u8"`, ..., `"f64"`), as printed by `Display`.
    pub fn name(&self) -> &'static str {
        match self {
            DType::U8 => "u8",
            DType::I8 => "i8",
            DType::U16 => "u16",
            DType::I16 => "i16",
            DType::U32 => "u32",
            DType::I32 => "i32",
            DType::F32 => "f32",
            DType::F64 => "f64",
        }
    }

    /// The numpy-style long name (`"uint8"`, ..., `"float64"`).
    fn long_name(&self) -> &'static str {
        match self {
            DType::U8 => "uint8",
            DType::I8 => "int8",
            DType::U16 => "uint16",
            DType::I16 => "int16",
            DType::U32 => "uint32",
            DType::I32 => "int32",
            DType::F32 => "float32",
            DType::F64 => "float64",
        }
    }
}

impl fmt::Display for DType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for DType {
    type Err = Error;

    /// Parses `u8, i8, u16, i16, u32, i32, f32, f64` or the numpy names
    /// `uint8, ..., float32, float64` (case-insensitive).
    fn from_str(s: &str) -> Result<Self> {
        let t = s.trim().to_ascii_lowercase();
        DType::ALL.into_iter().find(|d| d.name() == t || d.long_name() == t).ok_or_else(|| {
            let short: Vec<_> = DType::ALL.iter().map(|d| d.name()).collect();
            let long: Vec<_> = DType::ALL.iter().map(|d| d.long_name()).collect();
            Error::invalid(format!(
                "unknown sample type {s:?}; expected one of: {} (or {})",
                short.join(", "),
                long.join(", ")
            ))
        })
    }
}

/// Byte order of multi-byte samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Endian {
    /// Least significant byte first (x86, ARM; the default).
    #[default]
    Little,
    /// Most significant byte first.
    Big,
}

impl fmt::Display for Endian {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Endian::Little => "little",
            Endian::Big => "big",
        })
    }
}

impl FromStr for Endian {
    type Err = Error;

    /// Parses `little` or `big` (case-insensitive).
    fn from_str(s: &str) -> Result<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "little" => Ok(Endian::Little),
            "big" => Ok(Endian::Big),
            _ => Err(Error::invalid(format!("unknown byte order {s:?}; expected one of: little, big"))),
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn dtype_parses_short_and_long_names() {
        for d in DType::ALL {
            assert_eq!(d.name().parse::<DType>().unwrap(), d);
            assert_eq!(d.long_name().parse::<DType>().unwrap(), d);
            assert_eq!(d.to_string().parse::<DType>().unwrap(), d);
        }
        assert_eq!("UINT16".parse::<DType>().unwrap(), DType::U16);
        assert_eq!(DType::F64.size_bytes(), 8);
        assert_eq!(DType::I16.size_bytes(), 2);
    }

    #[test]
    fn unknown_dtype_lists_valid_names() {
        let e = "u24".parse::<DType>().unwrap_err().to_string();
        assert!(e.contains("u24") && e.contains("u8, i8, u16") && e.contains("float64"), "{e}");
    }

    #[test]
    fn endian_parses() {
        assert_eq!("little".parse::<Endian>().unwrap(), Endian::Little);
        assert_eq!("Big".parse::<Endian>().unwrap(), Endian::Big);
        assert!("middle".parse::<Endian>().unwrap_err().to_string().contains("little, big"));
    }
}
