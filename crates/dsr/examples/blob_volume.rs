//! Writes a large test volume, a bumpy blob, as a headerless raw file of
//! `u8` or `u16` samples (little-endian, x fastest), slab by slab, with the
//! scene that renders it beside it (`OUT.toml`), for the memory benchmarks
//! of `docs/benchmarks.md`.
//!
//! `cargo run --release -p dsr --example blob_volume -- N u8|u16 OUT.raw`
//!
//! The value falls from the type's maximum at the centre to 0 at radius
//! `0.45 N`, with bumps of a tenth of that; the scene's iso is the middle
//! of the range.

use std::io::Write;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: blob_volume N u8|u16 OUT.raw";
    let n: usize = args.first().ok_or(usage)?.parse()?;
    let dtype = args.get(1).ok_or(usage)?.as_str();
    let out = args.get(2).ok_or(usage)?;
    let max = match dtype {
        "u8" => 255.0,
        "u16" => 65535.0,
        _ => return Err(usage.into()),
    };
    let mut w = std::io::BufWriter::new(std::fs::File::create(out)?);
    let c = (n as f64 - 1.0) / 2.0;
    let radius = 0.45 * n as f64;
    let mut slab = Vec::with_capacity(n * n * 2);
    for k in 0..n {
        slab.clear();
        for j in 0..n {
            for i in 0..n {
                let (x, y, z) = (i as f64 - c, j as f64 - c, k as f64 - c);
                let r = (x * x + y * y + z * z).sqrt();
                let bumps =
                    0.1 * (x * 12.0 / n as f64).sin() * (y * 10.0 / n as f64).sin() * (z * 14.0 / n as f64).sin();
                let v = ((1.0 - r / radius + bumps) * max).clamp(0.0, max).round();
                match dtype {
                    "u8" => slab.push(v as u8),
                    _ => slab.extend_from_slice(&(v as u16).to_le_bytes()),
                }
            }
        }
        w.write_all(&slab)?;
    }
    w.flush()?;
    let raw = std::path::Path::new(out);
    let name = raw.file_name().and_then(|f| f.to_str()).ok_or("OUT.raw must name a file")?;
    let look = c;
    let scene = format!(
        "# A {n}^3 {dtype} blob written by examples/blob_volume.rs\n\
         [image]\nwidth = 512\nheight = 512\nsamples = 1\n\n\
         [camera]\neye = [{e0}, {e1}, {e2}]\nlook_at = [{look}, {look}, {look}]\nup = [0.0, 0.0, 1.0]\nfov = 40.0\n\n\
         [render]\nshadows = \"off\"\n\n\
         [[lights]]\ntype = \"point\"\nposition = [{e0}, {e1}, {l2}]\ncolor = [1.0, 1.0, 1.0]\n\n\
         [volumes.blob]\nfile = \"{name}\"\ndims = [{n}, {n}, {n}]\ndtype = \"{dtype}\"\n\n\
         [[surfaces]]\nvolume = \"blob\"\niso = {iso}\n",
        e0 = look + 2.2 * n as f64,
        e1 = look - 1.6 * n as f64,
        e2 = look + 1.2 * n as f64,
        l2 = look + 3.0 * n as f64,
        iso = max / 2.0,
    );
    std::fs::write(raw.with_extension("toml"), scene)?;
    Ok(())
}
