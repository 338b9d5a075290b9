//! Volume file loaders and writers (temporary minimal version: headerless raw only).
use crate::{Error, Grid, Result};
use std::path::Path;

/// Sample type of a raw file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DType { U8, I8, U16, I16, U32, I32, F32, F64 }
impl std::str::FromStr for DType {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Ok(match s { "u8" => DType::U8, "i8" => DType::I8, "u16" => DType::U16, "i16" => DType::I16, "u32" => DType::U32, "i32" => DType::I32, "f32" => DType::F32, "f64" => DType::F64,
            _ => return Err(Error::invalid(format!("unknown dtype {s:?}"))) })
    }
}
/// Byte order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Endian { Little, Big }
impl std::str::FromStr for Endian {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s { "little" => Ok(Endian::Little), "big" => Ok(Endian::Big), _ => Err(Error::invalid(format!("unknown endian {s:?}"))) }
    }
}
/// Raw layout.
#[derive(Clone, Debug, PartialEq)]
pub struct RawDesc { pub dims: [usize; 3], pub dtype: DType, pub endian: Endian, pub header_bytes: u64 }
/// Loads a volume.
pub fn load_volume(path: &Path, raw: Option<&RawDesc>) -> Result<Grid> {
    let raw = raw.ok_or_else(|| Error::format(path, "raw volumes need dims and dtype"))?;
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let n: usize = raw.dims.iter().product();
    if raw.dtype != DType::U8 || bytes.len() != n { return Err(Error::format(path, "stub loader: u8 only")); }
    Grid::new(raw.dims, bytes.iter().map(|&b| b as f32).collect(), [1.0; 3], [0.0; 3]).map_err(|e| Error::format(path, e.to_string()))
}
/// Writes a volume.
pub fn write_volume(_path: &Path, _grid: &Grid) -> Result<()> { Err(Error::invalid("stub")) }
/// Writes float32 npy.
pub fn write_npy_f32(_path: &Path, _shape: &[u64], _data: &[f32]) -> Result<()> { Err(Error::invalid("stub")) }
