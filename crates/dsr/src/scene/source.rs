//! Where a volume's samples come from: a data file, a voxelised mesh
//! (Jones 1996), soft-object blobs (Wyvill, McPheeters & Wyvill 1986), an
//! analytic implicit, or CSG of two other volumes.
//!
//! A `[volumes.NAME]` table ([`VolumeDesc`]) names exactly one source among
//! optional keys; [`VolumeDesc::source`] checks that and the keys that
//! qualify it, and gives a [`VolumeSource`], which [`VolumeSource::make`]
//! turns into a grid. [`make_volume`] does both and then applies the one
//! placement rule for every source: `orientation = "ignore"` makes the
//! grid's affine axis-aligned (same spacing and origin); then `spacing`,
//! when given, replaces the lengths of the affine's axes (their directions
//! are kept) and `origin` its translation (the world position of sample
//! (0, 0, 0)); the grid's own affine comes from the file's header or the
//! voxeliser's layout.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use crate::io::{self, DType, Endian, LoadOptions, RawDesc};
use crate::math::DVec3;
use crate::scene::desc::{CsgOpName, ImplicitDesc, Orientation, VolumeDesc};
use crate::volume::labels::label_field;
use crate::voxelise::{csg, resample_onto, voxelise_implicit, Blob, CsgOp, Implicit, VoxeliseOptions};
use crate::{Error, Grid, Result};

/// Samples along the longest axis of a blob or implicit volume, by default.
const DEFAULT_IMPLICIT_RESOLUTION: usize = 128;

/// Level of the summed blob field that is the surface, by default.
const DEFAULT_BLOB_THRESHOLD: f64 = 0.5;

/// The source of one volume's samples. Paths are as written in the scene
/// file, relative to its folder.
#[derive(Debug)]
pub enum VolumeSource<'a> {
    /// A volume file (`.raw` needs `raw`; other formats carry their header).
    File {
        /// The data file.
        path: &'a Path,
        /// The layout of a headerless raw file and the format's choices.
        options: LoadOptions,
    },
    /// A triangle mesh, voxelised into a signed distance (positive inside).
    Mesh {
        /// The mesh file.
        path: &'a Path,
        /// Resolution, padding and band.
        options: VoxeliseOptions,
    },
    /// An implicit model sampled over a box: `blobs = [...]` (as
    /// [`Implicit::Blobs`]) or `implicit = { ... }`.
    Implicit {
        /// The model.
        model: Implicit,
        /// World box `(lo, hi)`.
        bounds: (DVec3, DVec3),
        /// Samples along the box's longest axis.
        resolution: usize,
    },
    /// The voxels of label map `volume` (another volume of the scene) that
    /// carry one of `labels`, as a 0/1 field on its samples
    /// ([`crate::volume::labels::label_field`]).
    Labels {
        /// The label map.
        volume: &'a str,
        /// The labels (checked to be integers when made).
        labels: Vec<f64>,
    },
    /// CSG of two other (non-CSG) volumes of the scene, `b` resampled onto
    /// `a`'s grid.
    Csg {
        /// The operation.
        op: CsgOp,
        /// First operand: its grid is the result's.
        a: &'a str,
        /// Second operand.
        b: &'a str,
    },
}

impl VolumeDesc {
    /// The source this table names, with its qualifying keys checked.
    ///
    /// # Errors
    /// [`Error::InvalidInput`] unless exactly one of `file`, `mesh`, `blobs`,
    /// `implicit` and `csg` is given; for a raw file with only one of `dims`
    /// and `dtype`, or an unknown `dtype` or `endian`; for a blob or
    /// implicit volume without `bounds`; for `dims` or `dtype` on anything
    /// but a file.
    pub fn source(&self) -> Result<VolumeSource<'_>> {
        let given = [self.file.is_some(), self.mesh.is_some(), self.blobs.is_some(), self.implicit.is_some()];
        if given.into_iter().chain([self.csg.is_some(), self.labels.is_some()]).filter(|&x| x).count() != 1 {
            return Err(Error::invalid("needs exactly one of file, mesh, blobs, implicit, csg or labels"));
        }
        if let Some(path) = &self.file {
            let options = LoadOptions {
                raw: self.raw_layout()?,
                series: self.series.clone(),
                level: self.level,
                array: self.array.clone(),
                channel: self.channel,
                time: self.time,
            };
            return Ok(VolumeSource::File { path, options });
        }
        let source = if let Some(path) = &self.mesh {
            let d = VoxeliseOptions::default();
            let options = VoxeliseOptions {
                resolution: self.resolution.unwrap_or(d.resolution),
                padding: self.padding.unwrap_or(d.padding),
                band_voxels: self.band.unwrap_or(d.band_voxels),
            };
            VolumeSource::Mesh { path, options }
        } else if let Some(blobs) = &self.blobs {
            let blobs = blobs
                .iter()
                .map(|b| Blob { center: DVec3::from(b.center), radius: b.radius, strength: b.strength })
                .collect();
            self.implicit_source(Implicit::Blobs {
                blobs,
                threshold: self.threshold.unwrap_or(DEFAULT_BLOB_THRESHOLD),
            })?
        } else if let Some(imp) = &self.implicit {
            self.implicit_source(match *imp {
                ImplicitDesc::Sphere { center, radius } => Implicit::Sphere { center: DVec3::from(center), radius },
                ImplicitDesc::Torus { center, major, minor } => {
                    Implicit::Torus { center: DVec3::from(center), major, minor }
                }
                ImplicitDesc::Gyroid { scale, thickness } => Implicit::Gyroid { scale, thickness },
            })?
        } else if let Some(c) = &self.csg {
            let op = match c.op {
                CsgOpName::Union => CsgOp::Union,
                CsgOpName::Intersection => CsgOp::Intersection,
                CsgOpName::Difference => CsgOp::Difference,
            };
            VolumeSource::Csg { op, a: &c.a, b: &c.b }
        } else if let Some(l) = &self.labels {
            let labels = match (l.value, &l.values) {
                (Some(v), None) => vec![v],
                (None, Some(vs)) if !vs.is_empty() => vs.clone(),
                _ => {
                    return Err(Error::invalid(
                        "labels needs exactly one of value = N or values = [N, ...] (not empty)",
                    ))
                }
            };
            VolumeSource::Labels { volume: &l.volume, labels }
        } else {
            unreachable!("exactly one source is given, checked above")
        };
        if self.dims.is_some() || self.dtype.is_some() {
            return Err(Error::invalid("dims and dtype only apply to raw files"));
        }
        if self.series.is_some()
            || self.level.is_some()
            || self.array.is_some()
            || self.channel.is_some()
            || self.time.is_some()
        {
            return Err(Error::invalid("series, level, array, channel and time only apply to volume files"));
        }
        Ok(source)
    }

    fn raw_layout(&self) -> Result<Option<RawDesc>> {
        match (self.dims, &self.dtype) {
            (Some(dims), Some(dt)) => Ok(Some(RawDesc {
                dims,
                dtype: dt.parse::<DType>()?,
                endian: self.endian.as_deref().unwrap_or("little").parse::<Endian>()?,
                header_bytes: self.header_bytes.unwrap_or(0),
            })),
            (None, None) => Ok(None),
            _ => Err(Error::invalid("raw volumes need both dims and dtype")),
        }
    }

    fn implicit_source(&self, model: Implicit) -> Result<VolumeSource<'_>> {
        let [lo, hi] = self.bounds.ok_or_else(|| {
            Error::invalid("blob and implicit volumes need bounds = [[x0, y0, z0], [x1, y1, z1]]".to_string())
        })?;
        let resolution = self.resolution.unwrap_or(DEFAULT_IMPLICIT_RESOLUTION);
        Ok(VolumeSource::Implicit { model, bounds: (DVec3::from(lo), DVec3::from(hi)), resolution })
    }
}

impl VolumeSource<'_> {
    /// Loads, voxelises or combines the samples; files relative to `base`.
    /// `done` holds the volumes made so far (the operands of a CSG volume);
    /// voxelisation warnings are appended to `warnings`; `cancel` stops a
    /// long voxelisation.
    ///
    /// # Errors
    /// The loaders' and voxelisers' errors, and [`Error::InvalidInput`] for
    /// a CSG operand that is not a volume made before.
    pub fn make(
        &self,
        base: &Path,
        done: &BTreeMap<String, Arc<Grid>>,
        cancel: &AtomicBool,
        warnings: &mut Vec<String>,
    ) -> Result<Grid> {
        match self {
            VolumeSource::File { path, options } => io::load_volume_with(&base.join(path), options, warnings),
            VolumeSource::Mesh { path, options } => {
                let mesh_path = base.join(path);
                let m = crate::mesh::load_mesh(&mesh_path)?;
                let v = crate::voxelise::voxelise(&m, options, cancel, &|_, _| {})?;
                warnings.extend(v.warnings.into_iter().map(|w| format!("{}: {w}", mesh_path.display())));
                Ok(v.grid)
            }
            VolumeSource::Implicit { model, bounds, resolution } => voxelise_implicit(model, *bounds, *resolution),
            VolumeSource::Csg { op, a, b } => {
                let get = |n: &str| {
                    done.get(n).cloned().ok_or_else(|| {
                        Error::invalid(format!("csg operand {n:?} is not a non-CSG volume of this scene"))
                    })
                };
                let (a, b) = (get(a)?, get(b)?);
                csg(*op, &a, &resample_onto(&b, &a))
            }
            VolumeSource::Labels { volume, labels } => {
                let seg = done
                    .get(*volume)
                    .ok_or_else(|| Error::invalid(format!("labels.volume: unknown volume {volume:?}")))?;
                let (field, missing) = label_field(seg, labels)
                    .map_err(|e| Error::invalid(format!("labels (of volume {volume:?}): {e}")))?;
                for l in missing {
                    warnings.push(format!("label {l} does not occur in volume {volume:?}: its surface is empty"));
                }
                Ok(field)
            }
        }
    }
}

/// Makes the volume `d` describes (see [`VolumeSource::make`]) and places it:
/// `orientation = "ignore"` drops the affine's rotation, flips and shear;
/// `spacing` and `origin`, where given, replace its axis lengths and its
/// translation.
///
/// # Errors
/// As [`VolumeDesc::source`] and [`VolumeSource::make`], and
/// [`Error::InvalidInput`] for a bad spacing or origin.
pub fn make_volume(
    d: &VolumeDesc,
    base: &Path,
    done: &BTreeMap<String, Arc<Grid>>,
    cancel: &AtomicBool,
    warnings: &mut Vec<String>,
) -> Result<Grid> {
    place_volume(d, d.source()?.make(base, done, cancel, warnings)?)
}

/// The placement rule of [`make_volume`] applied to a grid made (or given)
/// for `d`: `orientation`, `spacing`, `origin`, then `smooth`.
///
/// # Errors
/// [`Error::InvalidInput`] for a bad spacing or origin.
pub fn place_volume(d: &VolumeDesc, mut grid: Grid) -> Result<Grid> {
    if d.orientation == Orientation::Ignore {
        grid.axis_aligned();
    }
    if let Some(s) = d.spacing {
        grid.set_spacing(s)?;
    }
    if let Some(o) = d.origin {
        grid.set_origin(o)?;
    }
    if d.smooth {
        grid = crate::volume::smooth::bspline_prefilter(&grid)?;
    }
    Ok(grid)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn desc(text: &str) -> VolumeDesc {
        toml::from_str(text).unwrap()
    }

    fn source_error(text: &str) -> String {
        desc(text).source().unwrap_err().to_string()
    }

    #[test]
    fn each_source_key_gives_its_source() {
        let d = desc("file = \"v.raw\"\ndims = [2, 3, 4]\ndtype = \"u16\"\nendian = \"big\"\n");
        let VolumeSource::File { path, options: LoadOptions { raw: Some(raw), .. } } = d.source().unwrap() else {
            panic!("not a raw file")
        };
        assert_eq!((path, raw.dims, raw.dtype, raw.endian), (Path::new("v.raw"), [2, 3, 4], DType::U16, Endian::Big));
        assert!(matches!(
            desc("file = \"v.nrrd\"\n").source().unwrap(),
            VolumeSource::File { options: LoadOptions { raw: None, .. }, .. }
        ));
        let d = desc("mesh = \"m.obj\"\nresolution = 64\n");
        let VolumeSource::Mesh { options, .. } = d.source().unwrap() else { panic!("not a mesh") };
        assert_eq!((options.resolution, options.padding), (64, VoxeliseOptions::default().padding));
        let d = desc("blobs = [{ center = [0, 0, 0], radius = 1.0 }]\nbounds = [[-1, -1, -1], [1, 1, 1]]\n");
        let VolumeSource::Implicit { model: Implicit::Blobs { threshold, .. }, resolution, .. } = d.source().unwrap()
        else {
            panic!("not blobs")
        };
        assert_eq!((threshold, resolution), (0.5, 128));
        let d = desc("csg = { op = \"union\", a = \"x\", b = \"y\" }\n");
        assert!(matches!(d.source().unwrap(), VolumeSource::Csg { op: CsgOp::Union, a: "x", b: "y" }));
    }

    #[test]
    fn sources_and_their_keys_are_checked_with_the_scene_file_wording() {
        let exactly_one = "needs exactly one of file, mesh, blobs, implicit, csg or labels";
        assert_eq!(source_error("spacing = [1, 1, 1]\n"), exactly_one);
        assert_eq!(source_error("file = \"v.raw\"\nmesh = \"m.obj\"\n"), exactly_one);
        assert_eq!(source_error("file = \"v.raw\"\ndims = [2, 2, 2]\n"), "raw volumes need both dims and dtype");
        assert_eq!(source_error("mesh = \"m.obj\"\ndtype = \"u8\"\n"), "dims and dtype only apply to raw files");
        assert!(source_error("implicit = { type = \"gyroid\", scale = 1.0, thickness = 0.1 }\n").contains("bounds"));
    }

    #[test]
    fn spacing_and_origin_override_every_source() {
        let d = desc(
            "implicit = { type = \"sphere\", center = [0, 0, 0], radius = 1.0 }\nbounds = [[-1.5, -1.5, -1.5], \
             [1.5, 1.5, 1.5]]\nresolution = 8\nspacing = [0.5, 0.25, 2.0]\norigin = [1, 2, 3]\n",
        );
        let g = make_volume(&d, Path::new("."), &BTreeMap::new(), &AtomicBool::new(false), &mut Vec::new()).unwrap();
        assert_eq!((g.spacing(), g.origin()), (DVec3::new(0.5, 0.25, 2.0), DVec3::new(1.0, 2.0, 3.0)));
    }

    /// An LPS-like file (x and y flipped, rotated 90° about z): the override
    /// keeps the orientation, `orientation = "ignore"` drops it.
    #[test]
    fn spacing_and_origin_keep_the_orientation_unless_it_is_ignored() {
        let dir = tempfile::tempdir().unwrap();
        let mut g = Grid::from_fn([2, 3, 4], [1.0; 3], [0.0; 3], |i, _, _| i as f32).unwrap();
        let m = crate::math::DMat3::from_cols_array(&[0.0, -2.0, 0.0, -3.0, 0.0, 0.0, 0.0, 0.0, 4.0]);
        g.set_physical_from_index(crate::math::DAffine3::from_mat3_translation(m, DVec3::new(5.0, 6.0, 7.0))).unwrap();
        io::write_volume(&dir.path().join("v.nrrd"), &g).unwrap();
        let make = |extra: &str| {
            let d = desc(&format!("file = \"v.nrrd\"\n{extra}"));
            make_volume(&d, dir.path(), &BTreeMap::new(), &AtomicBool::new(false), &mut Vec::new()).unwrap()
        };
        let g = make("");
        assert_eq!(
            (g.orientation().as_str(), g.spacing(), g.origin()),
            ("PLS", DVec3::new(2.0, 3.0, 4.0), DVec3::new(5.0, 6.0, 7.0))
        );
        let g = make("spacing = [1, 1, 0.5]\norigin = [0, 0, 1]\n");
        let m = g.physical_from_index().matrix3;
        assert_eq!(
            [m.x_axis, m.y_axis, m.z_axis],
            [DVec3::new(0.0, -1.0, 0.0), DVec3::new(-1.0, 0.0, 0.0), DVec3::new(0.0, 0.0, 0.5)]
        );
        assert_eq!(g.origin(), DVec3::new(0.0, 0.0, 1.0));
        let g = make("orientation = \"ignore\"\n");
        assert_eq!(
            g.physical_from_index(),
            crate::math::DAffine3::from_mat3_translation(
                crate::math::DMat3::from_diagonal(DVec3::new(2.0, 3.0, 4.0)),
                DVec3::new(5.0, 6.0, 7.0)
            )
        );
        let e = toml::from_str::<VolumeDesc>("file = \"v.nrrd\"\norientation = \"flip\"\n").unwrap_err().to_string();
        assert!(e.contains("file") && e.contains("ignore"), "{e}");
    }
}
