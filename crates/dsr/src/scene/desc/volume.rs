//! The `[volumes.NAME]` tables of the scene file: where a volume's samples
//! come from (a file, a mesh to voxelise, blobs, an implicit model, the
//! CSG of two other volumes, or labels of a label map) and how it is placed.

use std::path::PathBuf;

use serde::Deserialize;

/// `transform = { ... }` of a volume.
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct TransformDesc {
    /// World-space translation.
    pub translate: [f64; 3],
    /// Degrees about x, then y, then z.
    pub rotate: [f64; 3],
    /// Uniform scale (default 1).
    pub scale: Option<f64>,
}

/// `[volumes.NAME]`: exactly one of `file`, `mesh`, `blobs`, `implicit` and
/// `csg` says where the samples come from; the other keys qualify it (see
/// [`crate::scene::source::VolumeSource`], which checks which apply).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VolumeDesc {
    /// Data file, relative to the scene file.
    pub file: Option<PathBuf>,
    /// Raw files: samples along x, y, z.
    pub dims: Option<[usize; 3]>,
    /// Raw files: sample type.
    pub dtype: Option<String>,
    /// Raw files: byte order.
    pub endian: Option<String>,
    /// Raw files: bytes to skip.
    pub header_bytes: Option<u64>,
    /// Files holding several series (a DICOM folder): the one to read.
    pub series: Option<String>,
    /// Multiscale images (OME-Zarr): the level to read, 0 the finest.
    pub level: Option<usize>,
    /// Files holding several arrays (VTK point data): the one to read.
    pub array: Option<String>,
    /// Images with a channel axis (OME-Zarr): the channel to read, from 0.
    pub channel: Option<usize>,
    /// Images with a time axis (OME-Zarr): the time point to read, from 0.
    pub time: Option<usize>,
    /// Voxel spacing (overrides the file's axis lengths; the orientation is kept).
    pub spacing: Option<[f64; 3]>,
    /// World position of sample (0, 0, 0) (overrides the file's translation).
    pub origin: Option<[f64; 3]>,
    /// Whether the file's orientation (rotation, flips, shear) places the
    /// volume (`"file"`, the default) or is dropped (`"ignore"`).
    #[serde(default)]
    pub orientation: Orientation,
    /// Placement on top of spacing and origin.
    pub transform: Option<TransformDesc>,
    /// A triangle mesh to voxelise.
    pub mesh: Option<PathBuf>,
    /// Samples along the longest axis (mesh and implicit volumes).
    pub resolution: Option<usize>,
    /// Voxels of margin (mesh volumes).
    pub padding: Option<usize>,
    /// Band of exact distances, voxels (mesh volumes).
    pub band: Option<f64>,
    /// Soft-object blobs.
    pub blobs: Option<Vec<BlobDesc>>,
    /// Level of the summed blob field that becomes the surface.
    pub threshold: Option<f64>,
    /// An analytic implicit model.
    pub implicit: Option<ImplicitDesc>,
    /// World box of a blob or implicit volume: `[[lo], [hi]]`.
    pub bounds: Option<[[f64; 3]; 2]>,
    /// CSG of two other volumes.
    pub csg: Option<CsgDesc>,
    /// The voxels of a label map carrying some labels, as a field (1 inside,
    /// 0 outside; its surface at `iso = 0.5`).
    pub labels: Option<LabelsDesc>,
    /// Let the surface follow the cubic B-spline of the samples (the
    /// [1 4 1]/6 prefilter, [`crate::volume::smooth`]): stair-stepped masks
    /// render smooth. Default false.
    #[serde(default)]
    pub smooth: bool,
}

/// `labels = { volume = "seg", value = 17 }` or `values = [17, 53]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LabelsDesc {
    /// The label map (another volume of the scene).
    pub volume: String,
    /// One label (an integer).
    pub value: Option<f64>,
    /// Several labels (integers).
    pub values: Option<Vec<f64>>,
}

/// `orientation = "file" | "ignore"` of a volume.
#[derive(Debug, Deserialize, Clone, Copy, Default, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Orientation {
    /// Place the samples by the file's whole affine (RAS+ world).
    #[default]
    File,
    /// Drop the rotation, flips and shear: index axes along world +x, +y,
    /// +z with the file's spacing (axis lengths) and origin (the world
    /// position of sample (0, 0, 0)), as dsr placed every file before.
    Ignore,
}

/// One blob of a soft-object volume.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlobDesc {
    /// Centre.
    pub center: [f64; 3],
    /// Radius of influence.
    pub radius: f64,
    /// Strength (default 1).
    #[serde(default = "unit_strength")]
    pub strength: f64,
}

/// `implicit = { type = ..., ... }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, tag = "type", rename_all = "lowercase")]
pub enum ImplicitDesc {
    /// A ball.
    Sphere {
        /// Centre.
        center: [f64; 3],
        /// Radius.
        radius: f64,
    },
    /// A torus about the z axis.
    Torus {
        /// Centre.
        center: [f64; 3],
        /// Ring radius.
        major: f64,
        /// Tube radius.
        minor: f64,
    },
    /// A gyroid sheet.
    Gyroid {
        /// Period, world units.
        scale: f64,
        /// Sheet thickness, world units.
        thickness: f64,
    },
}

/// CSG operation names.
#[derive(Debug, Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
pub enum CsgOpName {
    /// max(a, b).
    Union,
    /// min(a, b).
    Intersection,
    /// min(a, -b).
    Difference,
}

/// `csg = { op, a, b }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CsgDesc {
    /// The operation.
    pub op: CsgOpName,
    /// First operand (its grid is the result's grid).
    pub a: String,
    /// Second operand, resampled onto `a`'s grid.
    pub b: String,
}

fn unit_strength() -> f64 {
    1.0
}
