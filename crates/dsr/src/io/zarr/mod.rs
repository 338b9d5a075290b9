//! Zarr arrays and OME-Zarr multiscale images (local folders, Zarr v2 and
//! v3), read with the [`zarrs`] crate.
//!
//! * **What is read.** A folder that is a Zarr array (`.zarray` or a
//!   `zarr.json` of `node_type` `array`) holding a 3-D array, its axes in
//!   C order `(z, y, x)` (x fastest, as the grid), with leading axes of
//!   length 1 allowed; or a Zarr group with OME-NGFF `multiscales` metadata
//!   (0.4 and earlier in `.zattrs`, 0.5 in `zarr.json` under `ome`; see
//!   [`ome`]), of which one level is read: [`LoadOptions::level`](super::LoadOptions::level),
//!   else the finest that fits the memory limit ([`crate::limits`]).
//! * **Placement.** A plain array: spacing 1, origin 0. OME: per axis,
//!   the scale and translation of the level's and the image's
//!   `coordinateTransformations`, composed as the spec says; the OME axes
//!   x, y, z are taken as the world's x, y, z (OME has no anatomical frame).
//! * **Values**: every integer and float type up to 64 bits; u8, i16 and
//!   u16 arrays are kept in their type, the others as `f32`. Missing chunks
//!   are the fill value. The memory limit that picks the default level
//!   counts the stored type's bytes.
//! * **Codecs**: those of `zarrs`' features enabled here: blosc (blosclz,
//!   lz4, lz4hc, zlib, zstd, snappy), zstd, gzip, bytes/endianness, transpose (v2 `order: F`), sharding with crc32c.
//!   Other codecs are refused with `zarrs`' message naming them.
//! * **Refused**, naming the folder and field: a group without multiscales,
//!   axes that are not `(..., z, y, x)`, a time or channel axis longer than
//!   1 without a choice ([`LoadOptions::channel`](super::LoadOptions::channel),
//!   [`LoadOptions::time`](super::LoadOptions::time)), 2-D images, coordinate transformations
//!   other than scale and translation, a level past the last.

pub mod ome;

use std::path::Path;
use std::sync::Arc;

use zarrs::array::data_type::{
    Float32DataType, Float64DataType, Int16DataType, Int32DataType, Int64DataType, Int8DataType, UInt16DataType,
    UInt32DataType, UInt64DataType, UInt8DataType,
};
use zarrs::array::{Array, ArraySubset, DataType};
use zarrs::filesystem::FilesystemStore;

use super::{check_native_volume_size, Scalar};
use crate::math::{DAffine3, DVec3};
use crate::volume::Samples;
use crate::{Error, Grid, Result};

pub use ome::Axis;

/// One level of a Zarr image, as [`list_levels`] gives it.
#[derive(Clone, Debug, PartialEq)]
pub struct LevelInfo {
    /// The array's path in the group (empty for a plain array).
    pub path: String,
    /// Samples along x, y, z.
    pub dims: [usize; 3],
    /// Voxel size along x, y, z (the scale; 1 for a plain array).
    pub voxel_size: [f64; 3],
    /// World position of voxel (0, 0, 0).
    pub origin: [f64; 3],
    /// The array's data type (`uint16`, ...).
    pub data_type: String,
    /// The full array shape, in the array's axis order.
    pub shape: Vec<u64>,
}

/// What a Zarr folder holds, as [`list_levels`] gives it.
#[derive(Clone, Debug, PartialEq)]
pub struct ZarrInfo {
    /// 2 or 3.
    pub zarr_format: u8,
    /// The OME-NGFF version (`0.4`, `0.5`; empty for a plain array or when
    /// the metadata does not say).
    pub ome_version: Option<String>,
    /// The image's name in the metadata (empty if none).
    pub name: String,
    /// The axes (for a plain array: z, y, x after any leading ones).
    pub axes: Vec<Axis>,
    /// The levels, finest first (one for a plain array).
    pub levels: Vec<LevelInfo>,
}

/// Whether `path` is a Zarr folder: a name ending `.zarr` or one holding
/// `.zarray`, `.zgroup` or `zarr.json`.
pub fn is_zarr(path: &Path) -> bool {
    path.is_dir()
        && (path.extension().is_some_and(|e| e.eq_ignore_ascii_case("zarr"))
            || [".zarray", ".zgroup", "zarr.json"].iter().any(|f| path.join(f).is_file()))
}

fn is_array(folder: &Path) -> bool {
    if folder.join(".zarray").is_file() {
        return true;
    }
    std::fs::read_to_string(folder.join("zarr.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .is_some_and(|v| v.get("node_type").and_then(|n| n.as_str()) == Some("array"))
}

/// One level, located: what it is and how to open it.
struct Level {
    info: LevelInfo,
    array: Array<FilesystemStore>,
}

/// Opens the array at `sub` ("" for the folder itself) of `folder`.
fn open_array(folder: &Path, sub: &str) -> Result<Array<FilesystemStore>> {
    let store = FilesystemStore::new(folder)
        .map_err(|e| Error::format(folder, format!("cannot open as a Zarr store: {}", crate::error::first_line(&e))))?;
    let key = format!("/{}", sub.trim_matches('/'));
    let key = if key == "/" { key } else { key.trim_end_matches('/').to_string() };
    Array::open(Arc::new(store), &key).map_err(|e| {
        let what = if sub.is_empty() { "the Zarr array".to_string() } else { format!("Zarr array `{sub}`") };
        Error::format(folder, format!("cannot open {what}: {}", crate::error::first_line(&e)))
    })
}

fn shape_dims(shape: &[u64]) -> [usize; 3] {
    let n = shape.len();
    let d = |i: usize| usize::try_from(shape[i]).unwrap_or(usize::MAX);
    [d(n - 1), d(n - 2), d(n - 3)]
}

/// Everything [`list_levels`] and [`read`] need: the info and the levels.
fn locate(path: &Path, warnings: &mut Vec<String>) -> Result<(ZarrInfo, Vec<Level>)> {
    let zarr_format = if path.join("zarr.json").is_file() { 3 } else { 2 };
    if is_array(path) {
        let array = open_array(path, "")?;
        let shape = array.shape().to_vec();
        if shape.len() < 3 || shape[..shape.len() - 3].iter().any(|&s| s != 1) {
            return Err(Error::format(
                path,
                format!(
                    "the Zarr array has shape {shape:?}; dsr reads 3-D arrays (z, y, x), with leading axes of length 1"
                ),
            ));
        }
        let axes = ["z", "y", "x"]
            .iter()
            .map(|n| Axis { name: n.to_string(), kind: "space".into(), unit: String::new() })
            .collect();
        let info = LevelInfo {
            path: String::new(),
            dims: shape_dims(&shape),
            voxel_size: [1.0; 3],
            origin: [0.0; 3],
            data_type: type_name(array.data_type()),
            shape,
        };
        let z = ZarrInfo { zarr_format, ome_version: None, name: String::new(), axes, levels: vec![info.clone()] };
        return Ok((z, vec![Level { info, array }]));
    }
    let meta_file = if zarr_format == 3 { path.join("zarr.json") } else { path.join(".zattrs") };
    let attrs = ome::group_attributes(path)?;
    let Some(attrs) = attrs else {
        return Err(Error::format(path, "not a Zarr array or group (no .zarray, .zgroup or zarr.json)"));
    };
    let Some(ms) = ome::parse(&attrs, &meta_file, warnings)? else {
        return Err(Error::format(
            &meta_file,
            "a Zarr group without OME-Zarr `multiscales` metadata; point `file` at one of its arrays",
        ));
    };
    let n = ms.axes.len();
    let space: Vec<&str> = ms.axes.iter().filter(|a| a.kind == "space").map(|a| a.name.as_str()).collect();
    let last3: Vec<&str> = ms.axes.iter().skip(n.saturating_sub(3)).map(|a| a.name.as_str()).collect();
    if space.len() != 3 || last3 != ["z", "y", "x"] {
        let names: Vec<&str> = ms.axes.iter().map(|a| a.name.as_str()).collect();
        return Err(Error::format(
            &meta_file,
            format!("OME-Zarr `axes` are {names:?}; dsr reads 3-D images whose last axes are z, y, x"),
        ));
    }
    let mut levels = Vec::new();
    for d in &ms.datasets {
        let array = open_array(path, &d.path)?;
        let shape = array.shape().to_vec();
        if shape.len() != n {
            return Err(Error::format(
                path,
                format!("Zarr array `{}` has {} axes but the OME-Zarr `axes` list {n}", d.path, shape.len()),
            ));
        }
        let info = LevelInfo {
            path: d.path.clone(),
            dims: shape_dims(&shape),
            voxel_size: [d.scale[n - 1], d.scale[n - 2], d.scale[n - 3]],
            origin: [d.translation[n - 1], d.translation[n - 2], d.translation[n - 3]],
            data_type: type_name(array.data_type()),
            shape,
        };
        levels.push(Level { info, array });
    }
    let z = ZarrInfo {
        zarr_format,
        ome_version: Some(ms.version.clone()),
        name: ms.name.clone(),
        axes: ms.axes.clone(),
        levels: levels.iter().map(|l| l.info.clone()).collect(),
    };
    Ok((z, levels))
}

/// The levels of the Zarr array or OME-Zarr image at `path`.
///
/// # Errors
/// [`Error::Format`] naming the folder or metadata file for what [`read`]
/// refuses (other than the memory limit).
pub fn list_levels(path: &Path) -> Result<ZarrInfo> {
    Ok(locate(path, &mut Vec::new())?.0)
}

/// A data type's v3 name (`uint16`; its Display adds the v2 one, `<u2`).
fn type_name(t: &DataType) -> String {
    t.to_string().split(" / ").next().unwrap_or_default().to_string()
}

/// The sample type of a Zarr data type, if dsr reads it.
fn scalar(t: &DataType) -> Option<Scalar> {
    Some(if t.is::<UInt8DataType>() {
        Scalar::U8
    } else if t.is::<Int8DataType>() {
        Scalar::I8
    } else if t.is::<UInt16DataType>() {
        Scalar::U16
    } else if t.is::<Int16DataType>() {
        Scalar::I16
    } else if t.is::<UInt32DataType>() {
        Scalar::U32
    } else if t.is::<Int32DataType>() {
        Scalar::I32
    } else if t.is::<UInt64DataType>() {
        Scalar::U64
    } else if t.is::<Int64DataType>() {
        Scalar::I64
    } else if t.is::<Float32DataType>() {
        Scalar::F32
    } else if t.is::<Float64DataType>() {
        Scalar::F64
    } else {
        return None;
    })
}

/// Reads one level of the Zarr image at `path` (see the [module docs](self)).
///
/// # Errors
/// [`Error::Format`] naming the folder or metadata file and the field for
/// the refusals in the module docs, an unsupported data type or codec, a
/// level past the last; [`Error::TooLarge`] past the memory limit.
pub fn read(path: &Path, level: Option<usize>, pick: [Option<usize>; 2], warnings: &mut Vec<String>) -> Result<Grid> {
    let (z, levels) = locate(path, warnings)?;
    let fits = |l: &Level| -> Result<Scalar> {
        let t = l.array.data_type();
        let s = scalar(t).ok_or_else(|| {
            Error::format(path, format!("Zarr data type {t} is not read; dsr reads 8 to 64-bit integers and floats"))
        })?;
        check_native_volume_size(path, l.info.dims, s, 2).map(|_| s)
    };
    let (index, s) = choose(path, levels.len(), level, |n| fits(&levels[n]))?;
    if level.is_none() && index > 0 {
        let d = levels[index].info.dims;
        warnings.push(format!(
            "{}: finer levels exceed the memory limit; read level {index} ({}x{}x{})",
            path.display(),
            d[0],
            d[1],
            d[2]
        ));
    }
    let l = &levels[index];
    let subset = subset(path, &z.axes, l, pick)?;
    let data = retrieve(&l.array, &subset, s).map_err(|e| {
        let what =
            if l.info.path.is_empty() { "the Zarr array".to_string() } else { format!("Zarr array `{}`", l.info.path) };
        Error::format(path, format!("cannot read {what}: {}", crate::error::first_line(&e)))
    })?;
    let mut grid = super::make_grid(path, l.info.dims, data, [1.0; 3], [0.0; 3])?;
    let affine = DAffine3::from_scale(DVec3::from(l.info.voxel_size));
    let affine = DAffine3 { translation: DVec3::from(l.info.origin), ..affine };
    grid.set_physical_from_index(affine)
        .map_err(|e| Error::format(path, format!("OME-Zarr coordinateTransformations of level {index}: {e}")))?;
    Ok(grid)
}

/// The level to read: `level` if given (and it fits), else the first
/// (finest) that `fits` does not refuse for its size.
fn choose<T>(path: &Path, count: usize, level: Option<usize>, fits: impl Fn(usize) -> Result<T>) -> Result<(usize, T)> {
    match level {
        Some(n) if n >= count => Err(Error::format(
            path,
            format!("`level = {n}` but the image has {count} level(s) (0 to {})", count.saturating_sub(1)),
        )),
        Some(n) => Ok((n, fits(n)?)),
        None => {
            let mut refused = None;
            for n in 0..count {
                match fits(n) {
                    Ok(t) => return Ok((n, t)),
                    Err(e @ Error::TooLarge { .. }) => refused = refused.or(Some(e)),
                    Err(e) => return Err(e),
                }
            }
            Err(refused.unwrap_or_else(|| Error::format(path, "the image has no levels")))
        }
    }
}

/// The part of a level to read: every z, y, x sample, at the chosen
/// channel and time point (`pick`); any other leading axis must have one
/// sample. A plain array has no axes listed: its leading axes must have
/// one sample.
///
/// # Errors
/// [`Error::Format`] naming the folder for a channel or time axis longer
/// than 1 without a choice, a choice past its axis or for an axis the
/// image does not have.
fn subset(path: &Path, axes: &[Axis], l: &Level, pick: [Option<usize>; 2]) -> Result<ArraySubset> {
    let shape = &l.info.shape;
    let lead = shape.len() - 3;
    // A plain array lists only its z, y, x axes: its leading ones are unnamed.
    let axes = if axes.len() == shape.len() { axes } else { &[] };
    let names = ["channel", "time"];
    for (which, chosen) in names.iter().zip(pick) {
        if chosen.is_some() && !axes.iter().take(lead).any(|a| a.kind == *which) {
            return Err(Error::format(path, format!("`{which}` is given but the image has no {which} axis")));
        }
    }
    let array =
        if l.info.path.is_empty() { "the Zarr array".to_string() } else { format!("Zarr array `{}`", l.info.path) };
    let mut ranges = Vec::with_capacity(shape.len());
    for (a, &len) in shape.iter().enumerate().take(lead) {
        let axis = axes.get(a);
        let kind = axis.map_or("", |x| x.kind.as_str());
        let name = axis.map_or(String::new(), |x| format!(" `{}`", x.name));
        let chosen = names.iter().position(|w| *w == kind).and_then(|w| pick[w]);
        let at = match chosen {
            Some(c) if c as u64 >= len => {
                return Err(Error::format(
                    path,
                    format!("`{kind} = {c}` but {array} has {len} along its {kind} axis{name} (0 to {})", len - 1),
                ))
            }
            Some(c) => c as u64,
            None if len == 1 => 0,
            None if kind == "channel" || kind == "time" => {
                return Err(Error::format(
                    path,
                    format!(
                        "{array} has {len} samples along its {kind} axis{name}; dsr reads one: choose it with \
                         `{kind} = N` (0 to {})",
                        len - 1
                    ),
                ))
            }
            None => {
                let what = if kind.is_empty() { "non-spatial" } else { kind };
                return Err(Error::format(
                    path,
                    format!("{array} has {len} samples along its {what} axis{name}; dsr reads 3-D images"),
                ));
            }
        };
        ranges.push(at..at + 1);
    }
    ranges.extend(shape[lead..].iter().map(|&n| 0..n));
    Ok(ArraySubset::new_with_ranges(&ranges))
}

/// The samples of `subset` of an array, C order (x fastest): the array's
/// own vector for u8, i16 and u16 (moved, not copied), `f32` for the others.
fn retrieve(
    array: &Array<FilesystemStore>,
    subset: &ArraySubset,
    s: Scalar,
) -> std::result::Result<Samples, zarrs::array::ArrayError> {
    macro_rules! get {
        ($t:ty) => {
            array.retrieve_array_subset::<Vec<$t>>(subset)?
        };
        ($t:ty as f32) => {
            Samples::F32(get!($t).into_iter().map(|v| v as f32).collect())
        };
    }
    Ok(match s {
        Scalar::U8 => Samples::U8(get!(u8)),
        Scalar::I16 => Samples::I16(get!(i16)),
        Scalar::U16 => Samples::U16(get!(u16)),
        Scalar::F32 => Samples::F32(get!(f32)),
        Scalar::I8 => get!(i8 as f32),
        Scalar::U32 => get!(u32 as f32),
        Scalar::I32 => get!(i32 as f32),
        Scalar::U64 => get!(u64 as f32),
        Scalar::I64 => get!(i64 as f32),
        Scalar::F64 => get!(f64 as f32),
    })
}

#[cfg(test)]
mod tests;
