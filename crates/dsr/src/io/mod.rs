//! Volume file loaders and writers.
//!
//! One file per format, each with a `read` that first parses and validates
//! the header cheaply (sizes, types, the memory limit) and only then reads
//! the samples. The format table [`FORMATS`] maps extensions to those readers
//! and writers; [`load_volume`], [`write_volume`], [`VolumeFormat::from_path`]
//! and the lists of supported extensions in error messages all derive from
//! it, so a new format is its own file plus one row:
//!
//! | extension                      | module    | spacing / origin from the file          |
//! |--------------------------------|-----------|------------------------------------------|
//! | `.raw`, `.dat`, `.bin`, `.vol` | [`raw`]   | none (1 and 0; the caller overrides)     |
//! | `.raw.gz` (also `.dat.gz`, ..) | [`raw`]   | none                                      |
//! | `.nrrd`, `.nhdr`               | [`nrrd`]  | `spacings` / `space directions`, `space origin` |
//! | `.nii`, `.nii.gz`              | [`nifti`] | `pixdim[1..4]`, `qoffset` (or the sform translation) |
//! | `.npy`                         | [`npy`]   | none                                      |
//! | `.mrc`, `.map`, `.ccp4`, `.rec` (and `.gz`) | [`mrc`] | `cella / mx..`, `origin` (else `nxstart..`); `mapc/mapr/maps` axis order |
//! | `.vti`, `.vtk`                 | [`vtk`]   | `Spacing`, `Origin`, `Direction` (`.vti`); `SPACING`, `ORIGIN` (`.vtk`) |
//! | `.tif`, `.tiff`, `folder/*.tif` | [`tiff`] | OME-XML `PhysicalSizeX/Y/Z` (µm), else 1 with a warning |
//! | a folder, `.dcm` (or any file with `DICM` at byte 128) | [`dicom`] | ImageOrientationPatient, PixelSpacing, the slices' ImagePositionPatient (LPS → RAS) |
//! | `.zarr` folders (or one holding `.zarray`, `.zgroup`, `zarr.json`) | [`zarr`] | OME-Zarr `coordinateTransformations` (scale, translation) |
//!
//! `docs/formats.md` says what each of these readers accepts and refuses.
//!
//! A folder is a Zarr array or image if [`zarr::is_zarr`] says so, else a
//! DICOM series. Choices ([`LoadOptions`]): `series` for DICOM, `level`,
//! `channel` and `time` for OME-Zarr, `array` for VTK.
//!
//! # Conventions
//! * Samples of every type (8/16/32-bit signed and unsigned integers, `f32`,
//!   `f64`; 64-bit integers for `.npy` and NIfTI) are read in the file's byte
//!   order. u8, i16 and u16 samples of raw, `.npy`, NRRD, unscaled NIfTI,
//!   binary VTK, MRC (modes 0, 1, 6; signed bytes widened to i16), TIFF and
//!   Zarr files stay in their type ([`crate::volume::Samples`]), and so do
//!   those of a DICOM series whose rescale is the identity; a rescale of
//!   slope 1 and an integer intercept (scaled NIfTI, DICOM) gives i16 when
//!   every value fits. Every other type and reader gives `f32` (integers up
//!   to 24 bits convert exactly), and so does [`Grid::data`]; the values
//!   are the same whatever the stored type.
//! * Grids are x-fastest (see [`crate::volume`]); a file's first axis is x.
//! * Every error names the file ([`Error::Format`] or [`Error::Io`]); sizes are
//!   checked against [`crate::limits`] before anything large is allocated, and
//!   compressed data is read through a size limit so that a small file cannot
//!   expand without bound.
//! * Writers ([`write_volume`], [`write_npy_f32`]) are atomic
//!   ([`crate::output::write_atomic`]) and store `f32`; what they write loads
//!   back into an identical [`Grid`] (for raw files, given the same dims).

pub mod dicom;
mod dtype;
#[cfg(test)]
mod fixtures;
pub mod mrc;
pub mod nifti;
pub mod npy;
pub mod nrrd;
pub mod raw;
mod rescale;
mod samples;
mod stream;
pub mod tiff;
pub mod vtk;
pub mod zarr;

use std::path::Path;

pub use dtype::{DType, Endian};
pub use raw::RawDesc;
pub(crate) use samples::{
    check_native_volume_size, check_size, check_volume_size, make_grid, read_native, read_samples, Scalar,
};
pub(crate) use stream::{
    check_gzip_holds, expect_end, is_gzip, open, read_error, skip_bytes, write_f32_le, write_maybe_gzip,
};

use crate::output::StagedOutputs;
use crate::{Error, Grid, Result};

/// Volume file formats, as told by the file name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VolumeFormat {
    /// Headerless samples (`.raw`, `.dat`, `.bin`, `.vol`).
    Raw,
    /// Gzip-compressed headerless samples (`.raw.gz`, `.dat.gz`, `.bin.gz`, `.vol.gz`).
    RawGz,
    /// NRRD with attached data (`.nrrd`).
    Nrrd,
    /// NRRD header with a detached data file (`.nhdr`).
    Nhdr,
    /// NIfTI-1 single file (`.nii`).
    Nifti,
    /// Gzip-compressed NIfTI-1 (`.nii.gz`).
    NiftiGz,
    /// NumPy array (`.npy`).
    Npy,
    /// MRC2014 / CCP4 map (`.mrc`, `.map`, `.ccp4`, `.rec`).
    Mrc,
    /// Gzip-compressed MRC / CCP4 map (`.mrc.gz`, `.map.gz`, ...), as EMDB
    /// distributes its maps.
    MrcGz,
    /// VTK XML image data (`.vti`).
    Vti,
    /// Legacy VTK `STRUCTURED_POINTS` (`.vtk`).
    VtkLegacy,
    /// TIFF stack, one z slice per page (`.tif`, `.tiff`, `.ome.tif`).
    Tiff,
    /// A DICOM series: a folder of slices or one slice file (`.dcm`).
    Dicom,
    /// A Zarr array or OME-Zarr image (a `.zarr` folder).
    Zarr,
}

/// How to read one file beyond what its name says: the layout of a
/// headerless file and the choices some formats offer (which series of a
/// DICOM folder, which level of a multiscale image, which array of a file
/// with several). A format refuses the choices it has no use for
/// ([`Format::options`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LoadOptions {
    /// The layout of a headerless raw file.
    pub raw: Option<RawDesc>,
    /// The series to read from a folder holding several (DICOM
    /// SeriesInstanceUID).
    pub series: Option<String>,
    /// The level of a multiscale image (0 is the finest).
    pub level: Option<usize>,
    /// The named array of a file holding several (VTK point data).
    pub array: Option<String>,
    /// The channel of an image with a channel axis (OME-Zarr), from 0.
    pub channel: Option<usize>,
    /// The time point of an image with a time axis (OME-Zarr), from 0.
    pub time: Option<usize>,
}

impl LoadOptions {
    /// Options with only a raw layout (or none).
    pub fn raw(raw: Option<RawDesc>) -> Self {
        Self { raw, ..Self::default() }
    }

    /// The names of the choices given (`series`, `level`, `array`,
    /// `channel`, `time`), as the scene file spells them.
    fn chosen(&self) -> Vec<&'static str> {
        let given = [
            ("series", self.series.is_some()),
            ("level", self.level.is_some()),
            ("array", self.array.is_some()),
            ("channel", self.channel.is_some()),
            ("time", self.time.is_some()),
        ];
        given.into_iter().filter(|&(_, g)| g).map(|(n, _)| n).collect()
    }
}

/// Reads a file of a format with the caller's options; the flag says
/// whether the name had the `.gz` form. Warnings a user should see (a
/// missing voxel size, say) are appended to the vector.
type ReadFn = fn(&Path, &LoadOptions, bool, &mut Vec<String>) -> Result<Grid>;

/// Writes a grid's file into a writer (a staged temporary file), `path`
/// naming it in errors; the flag asks for the gzip-compressed form.
type WriteFn = fn(&mut dyn std::io::Write, &Path, &Grid, bool) -> Result<()>;

/// One row of the format table: how files of one format are named, read and
/// written.
#[derive(Clone, Copy, Debug)]
pub struct Format {
    /// Name for docs and messages.
    pub name: &'static str,
    /// Extensions (lower case, with the dot) and the kind each names. The
    /// first is the format's main one: messages list it first, and it (with
    /// any other extension of the same kind) is what the writer writes.
    pub extensions: &'static [(&'static str, VolumeFormat)],
    /// The kind named by `<extension>.gz`, if the format has a gzip form.
    pub gzip: Option<VolumeFormat>,
    /// Said after the format's extensions in the supported list.
    pub note: Option<&'static str>,
    /// The [`LoadOptions`] choices (`series`, `level`, `array`) the format
    /// uses; [`load_volume_with`] refuses the others by name.
    pub options: &'static [&'static str],
    read: ReadFn,
    write: Option<Writer>,
}

/// The writing half of a [`Format`] row.
#[derive(Clone, Copy, Debug)]
struct Writer {
    write: WriteFn,
    /// Place in the list of writable extensions: the messages and the
    /// [`write_volume`] docs list `.npy` first and raw last.
    listed: u8,
}

/// The format table: every volume format [`load_volume`] reads and
/// [`write_volume`] writes, in the order messages list them.
pub const FORMATS: &[Format] = &[
    Format {
        name: "raw",
        extensions: &[
            (".raw", VolumeFormat::Raw),
            (".dat", VolumeFormat::Raw),
            (".bin", VolumeFormat::Raw),
            (".vol", VolumeFormat::Raw),
        ],
        gzip: Some(VolumeFormat::RawGz),
        note: Some("headerless, need dims and dtype"),
        options: &[],
        read: |path, o, gz, _| raw::load(path, o.raw.as_ref(), gz),
        write: Some(Writer { write: raw::encode, listed: 9 }),
    },
    Format {
        name: "NRRD",
        extensions: &[(".nrrd", VolumeFormat::Nrrd), (".nhdr", VolumeFormat::Nhdr)],
        gzip: None,
        note: None,
        options: &[],
        read: |path, _, _, _| nrrd::read_file(path),
        write: Some(Writer { write: |w, path, grid, _| nrrd::encode(w, path, grid), listed: 1 }),
    },
    Format {
        name: "NIfTI-1",
        extensions: &[(".nii", VolumeFormat::Nifti)],
        gzip: Some(VolumeFormat::NiftiGz),
        note: None,
        options: &[],
        read: |path, _, _, _| nifti::read_file(path),
        write: Some(Writer { write: nifti::encode, listed: 2 }),
    },
    Format {
        name: "NumPy",
        extensions: &[(".npy", VolumeFormat::Npy)],
        gzip: None,
        note: None,
        options: &[],
        read: |path, _, _, _| npy::read_file(path),
        write: Some(Writer { write: |w, path, grid, _| npy::encode(w, path, grid), listed: 0 }),
    },
    Format {
        name: "MRC",
        extensions: &[
            (".mrc", VolumeFormat::Mrc),
            (".map", VolumeFormat::Mrc),
            (".ccp4", VolumeFormat::Mrc),
            (".rec", VolumeFormat::Mrc),
        ],
        gzip: Some(VolumeFormat::MrcGz),
        note: None,
        options: &[],
        read: |path, _, _, warnings| mrc::read_file(path, warnings),
        write: Some(Writer { write: mrc::encode, listed: 3 }),
    },
    Format {
        name: "VTK",
        extensions: &[(".vti", VolumeFormat::Vti), (".vtk", VolumeFormat::VtkLegacy)],
        gzip: None,
        note: None,
        options: &["array"],
        read: |path, o, _, _| match VolumeFormat::from_path(path) {
            Some(VolumeFormat::VtkLegacy) => vtk::legacy::read_file(path, o.array.as_deref()),
            _ => vtk::xml::read_file(path, o.array.as_deref()),
        },
        write: Some(Writer { write: vtk::encode, listed: 4 }),
    },
    Format {
        name: "TIFF",
        extensions: &[(".tif", VolumeFormat::Tiff), (".tiff", VolumeFormat::Tiff)],
        gzip: None,
        note: Some("pages are z slices; also \"folder/*.tif\""),
        options: &[],
        read: |path, _, _, warnings| tiff::read_file(path, warnings),
        write: None,
    },
    Format {
        name: "DICOM",
        extensions: &[(".dcm", VolumeFormat::Dicom)],
        gzip: None,
        note: Some("or a folder of slices"),
        options: &["series"],
        read: |path, o, _, w| dicom::read(path, o.series.as_deref(), w),
        write: None,
    },
    Format {
        name: "Zarr",
        extensions: &[(".zarr", VolumeFormat::Zarr)],
        gzip: None,
        note: Some("a folder, v2 or v3, OME-Zarr"),
        options: &["level", "channel", "time"],
        read: |path, o, _, w| zarr::read(path, o.level, [o.channel, o.time], w),
        write: None,
    },
];

/// What a file name says: its table row, the kind and whether it had the
/// `.gz` form. A format without a gzip form matches no `.gz` name.
fn lookup(path: &Path) -> Option<(&'static Format, VolumeFormat, bool)> {
    let name = path.file_name()?.to_string_lossy().to_ascii_lowercase();
    let (stem, gz) = match name.strip_suffix(".gz") {
        Some(s) => (s, true),
        None => (name.as_str(), false),
    };
    let (row, kind) = FORMATS
        .iter()
        .find_map(|row| row.extensions.iter().find(|(ext, _)| stem.ends_with(ext)).map(|&(_, kind)| (row, kind)))?;
    if gz {
        row.gzip.map(|kind| (row, kind, true))
    } else {
        Some((row, kind, false))
    }
}

/// What a path's content says, before its name: a Zarr folder, another
/// folder (a DICOM series), or a file of unknown extension with the DICOM
/// preamble.
fn by_content(path: &Path) -> Option<(&'static Format, VolumeFormat, bool)> {
    let kind = if zarr::is_zarr(path) {
        VolumeFormat::Zarr
    } else if path.is_dir() || (lookup(path).is_none() && dicom::is_dicom_file(path)) {
        VolumeFormat::Dicom
    } else {
        return None;
    };
    let row = FORMATS.iter().find(|row| row.extensions.iter().any(|&(_, k)| k == kind))?;
    Some((row, kind, false))
}

impl VolumeFormat {
    /// The format implied by `path`'s extension (case-insensitive), if any.
    pub fn from_path(path: &Path) -> Option<Self> {
        lookup(path).map(|(_, kind, _)| kind)
    }
}

/// The extensions [`load_volume`] recognises, for messages: each format's
/// main extension, its gzip form, its other extensions and its note.
pub fn supported_extensions() -> String {
    let mut items = Vec::new();
    for row in FORMATS {
        let mut names = main_names(row);
        names.extend(row.extensions[1..].iter().map(|(ext, _)| ext.to_string()));
        if let (Some(note), Some(last)) = (row.note, names.last_mut()) {
            *last = format!("{last} ({note})");
        }
        items.extend(names);
    }
    items.join(", ")
}

/// The extensions [`write_volume`] writes, for messages: each writable
/// format's main extension and its gzip form.
pub fn writable_extensions() -> String {
    let mut rows: Vec<(&Format, Writer)> = FORMATS.iter().filter_map(|row| row.write.map(|w| (row, w))).collect();
    rows.sort_by_key(|(_, w)| w.listed);
    rows.into_iter().flat_map(|(row, _)| main_names(row)).collect::<Vec<_>>().join(", ")
}

/// A row's main extension and, if it has one, its gzip form.
fn main_names(row: &Format) -> Vec<String> {
    let main = row.extensions[0].0;
    let mut names = vec![main.to_string()];
    if row.gzip.is_some() {
        names.push(format!("{main}.gz"));
    }
    names
}

/// Loads a volume, choosing the format by extension (see the [module docs](self)).
///
/// `raw` describes headerless files (`.raw`, `.raw.gz`, ...); it is ignored for
/// self-describing formats. A file with an unknown extension is read as raw
/// (gzip-compressed if it starts with the gzip magic) when `raw` is given.
///
/// The grid carries the file's spacing and origin where the format has them,
/// else spacing 1 and origin 0. [`load_volume_with`] takes the other
/// choices and gives the loaders' warnings.
///
/// # Errors
/// [`Error::Format`] naming the file for a missing raw description, an unknown
/// extension, a malformed header, a size mismatch or a bad sample;
/// [`Error::Io`] if it cannot be read; [`Error::TooLarge`] if the volume
/// exceeds the memory limit.
pub fn load_volume(path: &Path, raw: Option<&RawDesc>) -> Result<Grid> {
    load_volume_with(path, &LoadOptions::raw(raw.cloned()), &mut Vec::new())
}

/// As [`load_volume`], with all of [`LoadOptions`]; warnings the loader
/// has for the user are appended to `warnings`. A path whose file name
/// holds `*` is a pattern of single-page TIFF files, read as z slices in
/// natural order ([`tiff::read_pattern`]).
///
/// # Errors
/// As [`load_volume`], and [`Error::Format`] for a choice (`series`,
/// `level`, `array`) the file's format does not use.
pub fn load_volume_with(path: &Path, options: &LoadOptions, warnings: &mut Vec<String>) -> Result<Grid> {
    if path.file_name().is_some_and(|n| n.to_string_lossy().contains('*')) {
        if let Some(bad) = options.chosen().first() {
            return Err(Error::format(path, format!("`{bad}` does not apply to a pattern of TIFF files")));
        }
        return tiff::read_pattern(path, warnings);
    }
    match by_content(path).or_else(|| lookup(path)) {
        Some((row, _, gz)) => {
            if let Some(bad) = options.chosen().into_iter().find(|c| !row.options.contains(c)) {
                return Err(Error::format(path, format!("`{bad}` does not apply to {} files", row.name)));
            }
            (row.read)(path, options, gz, warnings)
        }
        None => match &options.raw {
            Some(desc) => raw::read_file(path, desc, is_gzip(path)?),
            None => Err(Error::format(
                path,
                format!("unknown volume file extension; supported: {}", supported_extensions()),
            )),
        },
    }
}

/// Writes `grid` as `f32`, choosing the format by extension:
/// `.npy` (shape `(nz, ny, nx)`, C order), `.nrrd` (gzip encoding, with the
/// spacing and origin), `.nii` / `.nii.gz` (with pixdim and qoffset),
/// `.mrc` (mode 2; a rotated grid is refused), `.vti` (zlib appended, the
/// whole affine),
/// `.raw` / `.raw.gz` (little endian, no header; also `.dat`, `.bin`, `.vol`).
///
/// # Errors
/// [`Error::Format`] for an unsupported extension, [`Error::Io`] if the file
/// cannot be written (an existing file is then left untouched).
pub fn write_volume(path: &Path, grid: &Grid) -> Result<()> {
    let mut out = StagedOutputs::new(None);
    stage_volume(&mut out, path, grid)?;
    out.commit()
}

/// As [`write_volume`], into a temporary file of `out` that its
/// [`commit`](StagedOutputs::commit) renames onto `path` (with the other
/// outputs staged there, all or nothing); `out`'s cancel flag stops the write.
///
/// # Errors
/// As [`write_volume`], and [`Error::Cancelled`].
pub fn stage_volume(out: &mut StagedOutputs<'_>, path: &Path, grid: &Grid) -> Result<()> {
    let (write, gz) = writer(path)?;
    out.stage(path, |w| write(w, path, grid, gz))
}

/// Checks before any work that [`write_volume`] can write `path`: a writable
/// extension, and the rules of [`crate::output::check_output`] (an existing
/// folder, no folder, device, FIFO or read-only file in its place, none of
/// `inputs`).
///
/// # Errors
/// As [`write_volume`] and [`crate::output::check_output`].
pub fn check_volume_output(path: &Path, inputs: &[&Path]) -> Result<()> {
    writer(path)?;
    crate::output::check_output(path, &[], inputs)
}

/// The writer for `path`'s extension and whether it asks for gzip.
fn writer(path: &Path) -> Result<(WriteFn, bool)> {
    match lookup(path) {
        Some((row, kind, gz)) if gz || kind == row.extensions[0].1 => match row.write {
            Some(w) => Ok((w.write, gz)),
            None => Err(cannot_write(path)),
        },
        _ => Err(cannot_write(path)),
    }
}

fn cannot_write(path: &Path) -> Error {
    Error::format(path, format!("cannot write volumes with this extension; supported: {}", writable_extensions()))
}

/// Writes a C-order `float32` `.npy` of any `shape` (e.g. a depth buffer
/// `(H, W)` or a normal buffer `(H, W, 3)`), atomically.
///
/// # Errors
/// [`Error::InvalidInput`] if the product of `shape` differs from
/// `data.len()`; [`Error::Io`] if the file cannot be written.
pub fn write_npy_f32(path: &Path, shape: &[u64], data: &[f32]) -> Result<()> {
    npy::write_f32(path, shape, data)
}

/// As [`write_npy_f32`], staged in `out` (see [`stage_volume`]).
///
/// # Errors
/// As [`write_npy_f32`], and [`Error::Cancelled`].
pub fn stage_npy_f32(out: &mut StagedOutputs<'_>, path: &Path, shape: &[u64], data: &[f32]) -> Result<()> {
    npy::check_shape(path, shape, data)?;
    out.stage(path, |w| npy::encode_f32(w, path, shape, data))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn format_from_extension() {
        use VolumeFormat::*;
        let cases = [
            ("a.raw", Some(Raw)),
            ("a.RAW.GZ", Some(RawGz)),
            ("dir.x/a.dat", Some(Raw)),
            ("a.vol.gz", Some(RawGz)),
            ("a.bin", Some(Raw)),
            ("a.nrrd", Some(Nrrd)),
            ("a.nhdr", Some(Nhdr)),
            ("a.nii", Some(Nifti)),
            ("a.nii.gz", Some(NiftiGz)),
            ("a.npy", Some(Npy)),
            ("a.npy.gz", None),
            ("a.DCM", Some(Dicom)),
            ("a.zarr", Some(Zarr)),
            ("a.txt", None),
            ("raw", None),
        ];
        for (p, f) in cases {
            assert_eq!(VolumeFormat::from_path(Path::new(p)), f, "{p}");
        }
    }

    #[test]
    fn raw_without_description_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("v.raw");
        std::fs::write(&p, [0u8; 8]).unwrap();
        let e = load_volume(&p, None).unwrap_err().to_string();
        assert!(e.contains("v.raw") && e.contains("raw volumes need dims and dtype"), "{e}");
    }

    #[test]
    fn unknown_extension_lists_supported_or_reads_raw() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("v.xyz");
        std::fs::write(&p, [1u8, 2, 3, 4, 5, 6, 7, 8]).unwrap();
        let e = load_volume(&p, None).unwrap_err().to_string();
        assert!(e.contains("v.xyz") && e.contains(".nrrd") && e.contains(".npy"), "{e}");
        let g = load_volume(&p, Some(&RawDesc::new([2, 2, 2], DType::U8))).unwrap();
        assert_eq!(g.get(1, 1, 1), 8.0);
    }

    #[test]
    fn unknown_extension_with_gzip_magic_reads_gzip_raw() {
        use std::io::Write;
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("v.xyz");
        let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
        enc.write_all(&[9u8; 8]).unwrap();
        std::fs::write(&p, enc.finish().unwrap()).unwrap();
        let g = load_volume(&p, Some(&RawDesc::new([2, 2, 2], DType::U8))).unwrap();
        assert_eq!(&g.data()[..], &[9.0; 8]);
    }

    #[test]
    fn a_choice_the_format_does_not_use_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("v.npy");
        write_volume(&p, &Grid::new([1, 1, 1], vec![1.0], [1.0; 3], [0.0; 3]).unwrap()).unwrap();
        let o = LoadOptions { level: Some(1), ..LoadOptions::default() };
        let e = load_volume_with(&p, &o, &mut Vec::new()).unwrap_err().to_string();
        assert!(e.contains("v.npy") && e.contains("`level` does not apply to NumPy files"), "{e}");
        assert_eq!(&load_volume_with(&p, &LoadOptions::default(), &mut Vec::new()).unwrap().data()[..], &[1.0]);
    }

    #[test]
    fn write_volume_refuses_unknown_extension() {
        let dir = tempfile::tempdir().unwrap();
        let g = Grid::new([1, 1, 1], vec![1.0], [1.0; 3], [0.0; 3]).unwrap();
        let e = write_volume(&dir.path().join("v.png"), &g).unwrap_err().to_string();
        assert!(e.contains("v.png") && e.contains(".nrrd"), "{e}");
    }

    #[test]
    fn write_npy_f32_checks_shape() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("d.npy");
        assert!(write_npy_f32(&p, &[2, 3], &[0.0; 5]).is_err());
        write_npy_f32(&p, &[2, 3], &[0.0, 1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        let npy = npyz::NpyFile::new(&bytes[..]).unwrap();
        assert_eq!(npy.shape(), &[2, 3]);
        assert_eq!(npy.into_vec::<f32>().unwrap(), vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
    }

    #[test]
    fn extension_lists_derive_from_the_table() {
        assert_eq!(
            supported_extensions(),
            ".raw, .raw.gz, .dat, .bin, .vol (headerless, need dims and dtype), .nrrd, .nhdr, .nii, .nii.gz, .npy, \
             .mrc, .mrc.gz, .map, .ccp4, .rec, .vti, .vtk, .tif, .tiff (pages are z slices; also \"folder/*.tif\"), \
             .dcm (or a folder of slices), .zarr (a folder, v2 or v3, OME-Zarr)"
        );
        assert_eq!(writable_extensions(), ".npy, .nrrd, .nii, .nii.gz, .mrc, .mrc.gz, .vti, .raw, .raw.gz");
        for row in FORMATS {
            assert!(!row.extensions.is_empty(), "{}", row.name);
            for (ext, _) in row.extensions {
                assert!(ext.starts_with('.') && *ext == ext.to_ascii_lowercase(), "{ext}");
                assert!(supported_extensions().contains(ext), "{ext}");
            }
        }
    }

    #[test]
    fn nhdr_is_read_but_not_written() {
        let dir = tempfile::tempdir().unwrap();
        let g = Grid::new([1, 1, 1], vec![1.0], [1.0; 3], [0.0; 3]).unwrap();
        let e = write_volume(&dir.path().join("v.nhdr"), &g).unwrap_err().to_string();
        assert!(e.contains("cannot write volumes with this extension"), "{e}");
        for name in ["v.dat", "v.vol.gz"] {
            let p = dir.path().join(name);
            write_volume(&p, &g).unwrap();
            assert_eq!(load_volume(&p, Some(&RawDesc::new([1, 1, 1], DType::F32))).unwrap(), g, "{name}");
        }
    }
}
