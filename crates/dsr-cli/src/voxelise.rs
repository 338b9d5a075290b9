//! `dsr voxelise`: turn a triangle mesh into a signed distance volume.
//!
//! Loads the mesh (`.obj`, `.stl`, `.ply`, `.off`), prints its size, bounds
//! and closedness to stderr, voxelises it with [`dsr::voxelise::voxelise`]
//! (positive inside, world units, surface at iso 0) under a progress bar, prints
//! the library's warnings as `warning: ...`, and writes the grid.

use std::io::IsTerminal as _;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use anyhow::Context as _;
use indicatif::{ProgressBar, ProgressStyle};

use dsr::mesh::load_mesh;
use dsr::output::StagedOutputs;
use dsr::voxelise::{voxelise, VoxeliseOptions};

/// Voxelise a triangle mesh into a signed distance volume (positive inside,
/// world units, surface at iso 0).
#[derive(Debug, clap::Args)]
pub struct VoxeliseArgs {
    /// The mesh to voxelise (.obj, .stl, .ply or .off).
    pub mesh: PathBuf,
    /// Output volume (.nrrd, .nii, .nii.gz, .npy, .mrc, .vti, .raw or .raw.gz).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Samples along the longest axis of the mesh bounds, padding included.
    #[arg(long, default_value_t = 128)]
    pub resolution: usize,
    /// Samples of margin beyond the mesh bounds on every side.
    #[arg(long, default_value_t = 2)]
    pub padding: usize,
    /// Half-width of the band of exact distances, in voxels [default: 3].
    #[arg(long)]
    pub band: Option<f64>,
    /// No progress bar and no mesh summary (warnings and errors still print).
    #[arg(long)]
    pub quiet: bool,
}

/// Runs `dsr voxelise`.
///
/// # Errors
/// Loading, voxelising or writing failed, or `cancel` was set (Ctrl-C).
pub fn run(args: &VoxeliseArgs, cancel: &AtomicBool) -> anyhow::Result<()> {
    // Before any work: a volume extension, an existing folder, a regular
    // writable file if any, not the mesh itself.
    dsr::io::check_volume_output(&args.output, &[&args.mesh])?;
    // Library errors name the file already.
    let mesh = load_mesh(&args.mesh).context("loading mesh")?;
    if !args.quiet {
        let info = mesh.info();
        let (lo, hi) = info.bounds;
        eprintln!(
            "{}: {} triangles, {} vertices, bounds [{:.4}, {:.4}, {:.4}] to [{:.4}, {:.4}, {:.4}], {}",
            args.mesh.display(),
            info.triangles,
            info.vertices,
            lo.x,
            lo.y,
            lo.z,
            hi.x,
            hi.y,
            hi.z,
            if info.closed { "closed" } else { "not closed" }
        );
    }

    let defaults = VoxeliseOptions::default();
    let opts = VoxeliseOptions {
        resolution: args.resolution,
        padding: args.padding,
        band_voxels: args.band.unwrap_or(defaults.band_voxels),
    };
    let bar = if args.quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::new(0);
        if let Ok(style) = ProgressStyle::with_template("voxelising {bar:40} {percent:>3}% {elapsed_precise}") {
            bar.set_style(style);
        }
        bar
    };
    let progress = |done: u64, total: u64| {
        bar.set_length(total);
        bar.set_position(done.max(bar.position()));
    };
    let result = voxelise(&mesh, &opts, cancel, &progress);
    bar.finish_and_clear();
    let voxelised = result.with_context(|| format!("voxelising {}", args.mesh.display()))?;
    for w in &voxelised.warnings {
        eprintln!("warning: {w}");
    }

    let grid = &voxelised.grid;
    if !args.quiet {
        let [nx, ny, nz] = grid.dims();
        eprintln!("grid {nx}x{ny}x{nz}, spacing {:.6}, origin {:.4}", grid.spacing().x, grid.origin());
    }
    let mut staged = StagedOutputs::new(Some(cancel));
    dsr::io::stage_volume(&mut staged, &args.output, grid).context("writing volume")?;
    staged.commit().context("writing volume")?;
    Ok(())
}
