//! `dsr info VOLUME`: what is in a volume file, and an isovalue to try.
//! For a DICOM folder it first lists the series, for a Zarr folder the
//! levels.

use crate::args::InfoArgs;
use anyhow::bail;
use dsr::io::RawDesc;
use std::fmt::Write as _;
use std::io::Write as _;
use std::sync::atomic::{AtomicBool, Ordering};

pub fn run(a: &InfoArgs, cancel: &AtomicBool) -> anyhow::Result<()> {
    let raw = a.raw.layout()?;
    if a.bins == 0 {
        bail!("--bins must be at least 1");
    }
    if a.labels {
        return labels(a, raw.as_ref(), cancel);
    }
    let mut out = String::new();
    if !contents(a, &mut out)? {
        return print(&out);
    }
    let options = a.choice.options(raw);
    let mut warnings = Vec::new();
    let grid = dsr::io::load_volume_with(&a.volume, &options, &mut warnings)?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    // loading does not look at the flag: a signal during it stops here
    if cancel.load(Ordering::Relaxed) {
        return Err(dsr::Error::Cancelled.into());
    }
    let [nx, ny, nz] = grid.dims();
    let s = grid.spacing();
    let o = grid.origin();
    let affine = grid.physical_from_index();
    let (wlo, whi) = grid.world_bounds();
    let (lo, hi) = grid.value_range();
    writeln!(out, "file:     {}", a.volume.display())?;
    writeln!(out, "dims:     {nx} x {ny} x {nz} ({} samples)", nx * ny * nz)?;
    writeln!(out, "spacing:  {} x {} x {}", s.x, s.y, s.z)?;
    writeln!(out, "origin:   {} {} {}", o.x, o.y, o.z)?;
    writeln!(out, "orientation: {} (RAS+ world)", grid.orientation())?;
    writeln!(out, "affine (world from index, RAS+):")?;
    for r in 0..3 {
        let m = affine.matrix3;
        writeln!(
            out,
            "  [{:>12.6} {:>12.6} {:>12.6} {:>12.6}]",
            m.x_axis[r], m.y_axis[r], m.z_axis[r], affine.translation[r]
        )?;
    }
    writeln!(out, "world bounds: ({} {} {}) .. ({} {} {})", wlo.x, wlo.y, wlo.z, whi.x, whi.y, whi.z)?;
    writeln!(out, "range:    {lo} .. {hi}")?;
    let st = dsr::volume::stats::stats(&grid, a.bins);
    writeln!(out, "mean:     {:.4}", st.mean)?;
    writeln!(out, "NaN:      {} samples (no data; range, mean and histogram leave them out)", st.nan)?;
    writeln!(out, "histogram:")?;
    let peak = st.histogram.iter().copied().max().unwrap_or(1).max(1);
    for (i, &c) in st.histogram.iter().enumerate() {
        let bar = "#".repeat(((c as f64 / peak as f64) * 40.0).ceil() as usize);
        writeln!(out, "  [{:>12.4}, {:>12.4}) {:>10} {bar}", st.bin_edges[i], st.bin_edges[i + 1], c)?;
    }
    writeln!(out, "suggested iso: {} (Otsu's threshold)", st.suggested_iso)?;
    print(&out)
}

/// What a DICOM folder or Zarr image holds (its series or levels), written
/// to `out` before the volume's own info; false when there is no one volume
/// to describe (several series and no `--series`).
fn contents(a: &InfoArgs, out: &mut String) -> anyhow::Result<bool> {
    let path = &a.volume;
    if dsr::io::zarr::is_zarr(path) {
        let z = dsr::io::zarr::list_levels(path)?;
        let kind = match &z.ome_version {
            Some(v) if v.is_empty() => "OME-Zarr image".to_string(),
            Some(v) => format!("OME-Zarr {v} image"),
            None => "Zarr array".to_string(),
        };
        let name = if z.name.is_empty() { String::new() } else { format!(" \"{}\"", z.name) };
        writeln!(out, "{kind}{name} (Zarr v{}), {} level(s)", z.zarr_format, z.levels.len())?;
        let axes: Vec<String> = z
            .axes
            .iter()
            .map(|x| if x.unit.is_empty() { x.name.clone() } else { format!("{} ({})", x.name, x.unit) })
            .collect();
        writeln!(out, "axes:     {}", axes.join(", "))?;
        for (n, l) in z.levels.iter().enumerate() {
            let [x, y, zz] = l.dims;
            let [sx, sy, sz] = l.voxel_size;
            let path = if l.path.is_empty() { String::new() } else { format!(" `{}`", l.path) };
            writeln!(out, "  level {n}{path}: {x} x {y} x {zz} {}, voxel {sx} x {sy} x {sz}", l.data_type)?;
        }
        return Ok(true);
    }
    if path.is_dir() || dsr::io::dicom::is_dicom_file(path) {
        let series = dsr::io::dicom::list_series(path)?;
        writeln!(out, "DICOM folder, {} series:", series.len())?;
        for s in &series {
            let [c, r] = s.image;
            writeln!(
                out,
                "  {}  \"{}\" {}, {} slices of {c} x {r}",
                s.uid,
                s.description,
                if s.modality.is_empty() { "?" } else { &s.modality },
                s.slices
            )?;
        }
        if series.len() > 1 && a.choice.series.is_none() && path.is_dir() {
            writeln!(out, "choose one with --series UID for its details")?;
            return Ok(false);
        }
    }
    Ok(true)
}

/// Writes `out` to stdout; a closed pipe (`dsr info ... | head`) is not an error.
fn print(out: &str) -> anyhow::Result<()> {
    match std::io::stdout().lock().write_all(out.as_bytes()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => Ok(r?),
    }
}

/// `dsr info --labels`: the labels of a volume file, or of every volume of a
/// scene file (`.toml`), with their sample counts.
fn labels(a: &InfoArgs, raw: Option<&RawDesc>, cancel: &AtomicBool) -> anyhow::Result<()> {
    let is_scene = a.volume.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml"));
    let grids: Vec<(String, std::sync::Arc<dsr::Grid>)> = if is_scene {
        if raw.is_some() {
            bail!("--dims and --dtype apply to raw volume files, not to the scene {}", a.volume.display());
        }
        let (scene, _) = dsr::scene::desc::load_scene_with_warnings(&a.volume, cancel)?;
        scene.volumes.iter().map(|v| (format!("volume {:?}", v.name), v.grid_arc().clone())).collect()
    } else {
        let grid = dsr::io::load_volume(&a.volume, raw)?;
        vec![(a.volume.display().to_string(), std::sync::Arc::new(grid))]
    };
    if cancel.load(Ordering::Relaxed) {
        return Err(dsr::Error::Cancelled.into());
    }
    let mut out = String::new();
    for (what, grid) in &grids {
        let counts = dsr::volume::labels::label_counts(grid).map_err(|e| {
            let at = if is_scene { format!("{}: {what}", a.volume.display()) } else { what.clone() };
            anyhow::anyhow!("{at}: {e} (--labels lists integer labels)")
        })?;
        writeln!(out, "{what}: {} labels", counts.len())?;
        writeln!(out, "  {:>12} {:>12}", "label", "samples")?;
        for (label, n) in counts {
            writeln!(out, "  {label:>12} {n:>12}")?;
        }
    }
    print(&out)
}
