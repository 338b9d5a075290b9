//! `dsr info VOLUME`: what is in a volume file, and an isovalue to try.

use crate::args::InfoArgs;
use anyhow::bail;
use dsr::io::{DType, Endian, RawDesc};

pub fn run(a: &InfoArgs) -> anyhow::Result<()> {
    let raw = match (&a.dims, &a.dtype) {
        (Some(d), Some(_)) if d.len() != 3 => bail!("--dims needs three numbers NX,NY,NZ, got {}", d.len()),
        (Some(d), Some(t)) => Some(RawDesc { dims: [d[0], d[1], d[2]], dtype: t.parse::<DType>()?, endian: a.endian.parse::<Endian>()?, header_bytes: 0 }),
        (None, None) => None,
        _ => bail!("raw volumes need both --dims and --dtype"),
    };
    if a.bins == 0 {
        bail!("--bins must be at least 1");
    }
    let grid = dsr::io::load_volume(&a.volume, raw.as_ref())?;
    let [nx, ny, nz] = grid.dims();
    let s = grid.spacing();
    let o = grid.origin();
    let (lo, hi) = grid.value_range();
    println!("file:     {}", a.volume.display());
    println!("dims:     {nx} x {ny} x {nz} ({} samples)", nx * ny * nz);
    println!("spacing:  {} x {} x {}", s.x, s.y, s.z);
    println!("origin:   {} {} {}", o.x, o.y, o.z);
    println!("range:    {lo} .. {hi}");
    let st = dsr::volume::stats::stats(&grid, a.bins);
    println!("mean:     {:.4}", st.mean);
    println!("histogram:");
    let peak = st.histogram.iter().copied().max().unwrap_or(1).max(1);
    for (i, &c) in st.histogram.iter().enumerate() {
        let bar = "#".repeat(((c as f64 / peak as f64) * 40.0).ceil() as usize);
        println!("  [{:>12.4}, {:>12.4}) {:>10} {bar}", st.bin_edges[i], st.bin_edges[i + 1], c);
    }
    println!("suggested iso: {} (Otsu's threshold)", st.suggested_iso);
    Ok(())
}
