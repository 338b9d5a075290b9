//! Command-line arguments (clap derive).

use anyhow::bail;
use clap::{Args, Parser, Subcommand};
use dsr::io::{DType, Endian, LoadOptions, RawDesc};
use std::path::PathBuf;

/// Direct surface rendering of volume isosurfaces (Jones 1997).
#[derive(Parser, Debug)]
#[command(name = "dsr", version, about, long_about = None)]
pub struct Cli {
    /// The memory budget in MiB, for volumes, cell classes and image together (default: 80% of the available memory).
    #[arg(long, global = true, value_name = "MIB")]
    pub max_memory: Option<u64>,
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render a scene file (.toml), or one volume file as a quick look, to a PNG.
    Render(Box<RenderArgs>),
    /// Print a volume's dims, type, spacing, value range, histogram and a suggested isovalue.
    Info(InfoArgs),
    /// Voxelise a triangle mesh into a signed distance volume (positive inside).
    #[command(alias = "voxelize")]
    Voxelise(crate::voxelise::VoxeliseArgs),
    /// Look around a scene in the browser: orbit, zoom, move isovalues, turn the light.
    View(crate::view::ViewArgs),
    /// Animate a scene: a turntable, an isovalue sweep or its keyframes, to PNG frames, a GIF or an MP4.
    Animate(Box<crate::animate::AnimateArgs>),
}

/// `dsr render`.
#[derive(Args, Debug)]
#[command(after_help = "A quick look (a volume file, not .toml): one surface at --iso (default: Otsu's threshold, \
as `dsr info` suggests), the --view camera (default iso) framing that surface, a light from the camera's upper \
left, smooth normals, no shadows, 800x800 pixels, adaptive 3x3 anti-aliasing. Views follow the world frame, RAS+ \
for medical data: front looks from anterior (+y), left from the subject's left (-x), top from superior (+z).")]
pub struct RenderArgs {
    /// A TOML scene file (.toml), or a volume for a quick look (any other extension: .nrrd, .nhdr,
    /// .nii, .nii.gz, .npy, .mrc, .mrc.gz, .vti, .vtk, .tif, a DICOM folder or .dcm slice, a .zarr folder;
    /// .raw and others with --dims and --dtype).
    #[arg(value_name = "SCENE|VOLUME")]
    pub input: PathBuf,
    /// Output PNG.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Quick look: the surface's isovalue and colour.
    #[command(flatten)]
    pub surface: QuickSurfaceArgs,
    /// The camera: a named view framing the surfaces (front, back, left, right, top, bottom, iso;
    /// RAS+ world), replacing a scene's camera [quick look default: iso].
    #[arg(long, value_name = "NAME")]
    pub view: Option<String>,
    /// The camera's eye position (replaces the scene's or the view's).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub eye: Option<String>,
    /// The point the camera looks at (replaces the scene's or the view's).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub look_at: Option<String>,
    /// The camera's up vector (replaces the scene's or the view's).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub up: Option<String>,
    /// The camera's vertical field of view in degrees, (0, 180); makes it a perspective camera
    /// [quick look default: 30].
    #[arg(long, value_name = "DEGREES")]
    pub fov: Option<String>,
    /// Quick look of a raw volume file: its layout.
    #[command(flatten)]
    pub raw: RawArgs,
    /// Quick look of a file holding several volumes: the one to show.
    #[command(flatten)]
    pub choice: ChoiceArgs,
    /// Overrides of [image] width, height and samples.
    #[command(flatten)]
    pub size: ImageSizeArgs,
    /// Override [image] antialias: grid (samples² rays in every pixel) or
    /// adaptive (one ray, then samples² where neighbours differ).
    #[arg(long)]
    pub antialias: Option<String>,
    /// Override [render] intersection: linear or exact.
    #[arg(long)]
    pub intersection: Option<String>,
    /// Override [render] shadows: fast, naive or off (a quick look's default: off).
    #[arg(long)]
    pub shadows: Option<String>,
    /// Override [render] shadow_bound: auto, on or off (the light-space
    /// bound that shortens fast shadow rays; the image is the same).
    #[arg(long)]
    pub shadow_bound: Option<String>,
    /// Worker threads (default: all cores; at most 4 × the cores).
    #[arg(long, value_parser = parse_threads)]
    pub threads: Option<usize>,
    /// Write timings and work counters as JSON.
    #[arg(long, value_name = "FILE.json")]
    pub stats: Option<PathBuf>,
    /// Write float32 (H, W) distances to the first hit (inf on a miss) as .npy.
    #[arg(long, value_name = "FILE.npy")]
    pub depth: Option<PathBuf>,
    /// Write float32 (H, W, 3) world-space normals at the first hit as .npy.
    #[arg(long, value_name = "FILE.npy")]
    pub normals: Option<PathBuf>,
    /// Render on a Dask cluster in tiles: the scheduler's address (tcp://HOST:8786), through the
    /// Python package (pip install './bindings/python[dask]'; DSR_PYTHON names its python).
    #[arg(long, value_name = "URL")]
    pub scheduler: Option<String>,
    /// With --scheduler: the tiles' edge in pixels.
    #[arg(long, value_name = "PIXELS", default_value_t = 1024)]
    pub tile: u32,
    /// No progress bar.
    #[arg(short, long)]
    pub quiet: bool,
}

/// `dsr info`.
#[derive(Args, Debug)]
pub struct InfoArgs {
    /// The volume file (with --labels also a scene file, .toml: every volume of it).
    pub volume: PathBuf,
    /// List the distinct integer values (labels of a segmentation) and their
    /// sample counts instead; non-integer data is refused.
    #[arg(long)]
    pub labels: bool,
    /// Raw files: the layout.
    #[command(flatten)]
    pub raw: RawArgs,
    /// Histogram bins.
    #[arg(long, default_value_t = 16)]
    pub bins: usize,
    /// Files holding several volumes: the one to describe.
    #[command(flatten)]
    pub choice: ChoiceArgs,
}

/// Which volume of a file holding several to read (`--series`, `--level`,
/// `--channel`, `--time`, `--array`): the scene file's keys of the same
/// names.
#[derive(Args, Debug)]
pub struct ChoiceArgs {
    /// DICOM folders: the series (SeriesInstanceUID; `dsr info FOLDER` lists them).
    #[arg(long, value_name = "UID")]
    pub series: Option<String>,
    /// OME-Zarr images: the multiscale level, 0 the finest [default: the finest that fits the
    /// memory limit].
    #[arg(long, value_name = "N")]
    pub level: Option<usize>,
    /// OME-Zarr images with a channel axis: the channel, from 0.
    #[arg(long, value_name = "N")]
    pub channel: Option<usize>,
    /// OME-Zarr images with a time axis: the time point, from 0.
    #[arg(long, value_name = "N")]
    pub time: Option<usize>,
    /// VTK files: the point-data array [default: the first].
    #[arg(long, value_name = "NAME")]
    pub array: Option<String>,
}

impl ChoiceArgs {
    /// Whether any of the flags is given.
    pub fn given(&self) -> bool {
        self.series.is_some()
            || self.level.is_some()
            || self.channel.is_some()
            || self.time.is_some()
            || self.array.is_some()
    }

    /// The loader's options: these choices and the raw layout `raw`.
    pub fn options(&self, raw: Option<RawDesc>) -> LoadOptions {
        LoadOptions {
            raw,
            series: self.series.clone(),
            level: self.level,
            array: self.array.clone(),
            channel: self.channel,
            time: self.time,
        }
    }
}

/// `--width`, `--height`, `--samples`: overrides of the scene's `[image]`
/// (`dsr render`, `dsr animate`).
#[derive(Args, Debug)]
pub struct ImageSizeArgs {
    /// Override [image] width.
    #[arg(long)]
    pub width: Option<u32>,
    /// Override [image] height.
    #[arg(long)]
    pub height: Option<u32>,
    /// Override [image] samples (N×N rays per pixel).
    #[arg(long)]
    pub samples: Option<u32>,
}

impl ImageSizeArgs {
    /// Sets the sizes given on `scene` (validated with the scene).
    pub fn apply(&self, scene: &mut dsr::scene::Scene) {
        if let Some(w) = self.width {
            scene.width = w;
        }
        if let Some(h) = self.height {
            scene.height = h;
        }
        if let Some(s) = self.samples {
            scene.samples = s;
        }
    }
}

/// A quick look's surface (`--iso`, `--color`), for `dsr render` and `dsr view`.
#[derive(Args, Debug)]
pub struct QuickSurfaceArgs {
    /// Quick look: the isovalue (inside is above it) [default: Otsu's threshold].
    #[arg(long, value_name = "V", allow_hyphen_values = true)]
    pub iso: Option<String>,
    /// Quick look: the surface colour, linear RGB components in [0, 1].
    #[arg(long, value_name = "R,G,B")]
    pub color: Option<String>,
}

impl QuickSurfaceArgs {
    /// Whether either flag is given.
    pub fn given(&self) -> bool {
        self.iso.is_some() || self.color.is_some()
    }
}

/// The layout of a headerless raw volume file (`--dims`, `--dtype`, `--endian`).
#[derive(Args, Debug)]
pub struct RawArgs {
    /// Raw files: dims as NX,NY,NZ.
    #[arg(long, value_delimiter = ',')]
    pub dims: Option<Vec<usize>>,
    /// Raw files: sample type (u8 i8 u16 i16 u32 i32 f32 f64).
    #[arg(long)]
    pub dtype: Option<String>,
    /// Raw files: byte order (little or big) [default: little].
    #[arg(long)]
    pub endian: Option<String>,
}

impl RawArgs {
    /// Whether any of the flags is given.
    pub fn given(&self) -> bool {
        self.dims.is_some() || self.dtype.is_some() || self.endian.is_some()
    }

    /// The layout the flags give: `None` without `--dims` and `--dtype`.
    pub fn layout(&self) -> anyhow::Result<Option<RawDesc>> {
        match (&self.dims, &self.dtype) {
            (Some(d), Some(_)) if d.len() != 3 => bail!("--dims needs three numbers NX,NY,NZ, got {}", d.len()),
            (Some(d), Some(t)) => Ok(Some(RawDesc {
                dims: [d[0], d[1], d[2]],
                dtype: t.parse::<DType>()?,
                endian: self.endian.as_deref().unwrap_or("little").parse::<Endian>()?,
                header_bytes: 0,
            })),
            (None, None) => Ok(None),
            _ => bail!("raw volumes need both --dims and --dtype"),
        }
    }
}

/// The most worker threads `--threads` accepts, per core the process may
/// use: more only adds scheduling (and 100000 threads take a minute to spawn).
pub const THREADS_PER_CORE: usize = 4;

/// `--threads N`: 1 ..= [`THREADS_PER_CORE`] × the cores available.
pub(crate) fn parse_threads(s: &str) -> Result<usize, String> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    threads_in_range(s, cores)
}

/// `--threads` against a machine of `cores` cores.
fn threads_in_range(s: &str, cores: usize) -> Result<usize, String> {
    let max = THREADS_PER_CORE * cores;
    match s.parse::<usize>() {
        Ok(n) if (1..=max).contains(&n) => Ok(n),
        Ok(n) if n > max => {
            Err(format!("{n} is more than {THREADS_PER_CORE} threads per core ({cores} cores here: at most {max})"))
        }
        _ => Err(format!("must be a whole number from 1 to {max} ({THREADS_PER_CORE} per core)")),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn threads_are_between_one_and_four_per_core() {
        assert_eq!(threads_in_range("1", 2), Ok(1));
        assert_eq!(threads_in_range("8", 2), Ok(8));
        assert_eq!(
            threads_in_range("9", 2).unwrap_err(),
            "9 is more than 4 threads per core (2 cores here: at most 8)"
        );
        assert!(threads_in_range("100000", 16).is_err());
        assert!(threads_in_range("0", 2).is_err());
        assert!(threads_in_range("-3", 2).is_err());
        assert!(threads_in_range("lots", 2).is_err());
    }
}
