//! [`Image`]: linear-RGB float pixels, sRGB 8-bit encoding and PNG output.

use crate::{output, Error, Result};
use rayon::prelude::*;
use std::path::Path;
use std::sync::OnceLock;

/// A `width × height` image of linear RGB pixels, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Pixels, row-major from the top-left.
    pub pixels: Vec<[f32; 3]>,
}

impl Image {
    /// The pixel at column `x`, row `y`.
    pub fn get(&self, x: u32, y: u32) -> [f32; 3] {
        self.pixels[(y * self.width + x) as usize]
    }

    /// 8-bit sRGB bytes, RGBRGB..., row-major: [`linear_to_srgb8`] of every
    /// channel, converted in parallel over bands of rows.
    pub fn to_srgb8(&self) -> Vec<u8> {
        /// About this many pixels per task: small enough to balance, large
        /// enough that scheduling costs nothing next to the conversion.
        const PIXELS_PER_TASK: usize = 1 << 15;
        let table = srgb_table();
        let width = (self.width as usize).max(1);
        let chunk = (PIXELS_PER_TASK / width).max(1) * width;
        let mut out = vec![0; self.pixels.len() * 3];
        out.par_chunks_mut(chunk * 3).zip(self.pixels.par_chunks(chunk)).for_each(|(out, px)| {
            for (o, p) in out.chunks_exact_mut(3).zip(px) {
                o[0] = table.encode(p[0]);
                o[1] = table.encode(p[1]);
                o[2] = table.encode(p[2]);
            }
        });
        out
    }

    /// Writes an 8-bit sRGB PNG atomically.
    ///
    /// Compressed for speed ([`png::Compression::Fast`]: adaptive row
    /// filters and the `fdeflate` encoder), which at 1024² encodes some 15×
    /// faster than the default zlib level 6, for files 13–21 % larger on the
    /// examples.
    ///
    /// # Errors
    /// [`Error::Io`] naming `path`; [`Error::Format`] if its name does not
    /// end in `.png` (the only format written).
    pub fn write_png(&self, path: &Path) -> Result<()> {
        let mut out = output::StagedOutputs::new(None);
        self.stage_png(&mut out, path)?;
        out.commit()
    }

    /// As [`write_png`](Self::write_png), into a temporary file of `out` that
    /// its [`commit`](output::StagedOutputs::commit) renames onto `path`.
    ///
    /// # Errors
    /// As [`write_png`](Self::write_png), and [`Error::Cancelled`].
    pub fn stage_png(&self, out: &mut output::StagedOutputs<'_>, path: &Path) -> Result<()> {
        // the renderer writes no NaN or infinity (see `scene::check`)
        debug_assert!(self.pixels.iter().flatten().all(|c| c.is_finite()), "a non-finite pixel reached the PNG writer");
        output::check_output(path, &[".png"], &[])?;
        out.stage(path, |w| self.encode_png(w).map_err(|e| png_error(path, e)))
    }

    /// The image as an 8-bit sRGB PNG in memory, encoded as
    /// [`write_png`](Self::write_png) encodes files (for the viewer and the
    /// Python bindings).
    ///
    /// # Errors
    /// [`Error::InvalidInput`] for an image the PNG format cannot hold (zero
    /// width or height).
    pub fn to_png(&self) -> Result<Vec<u8>> {
        let mut buf = Vec::new();
        self.encode_png(&mut buf).map_err(|e| Error::invalid(format!("PNG encoding: {e}")))?;
        Ok(buf)
    }

    fn encode_png(&self, w: impl std::io::Write) -> std::result::Result<(), png::EncodingError> {
        let bytes = self.to_srgb8();
        let mut enc = png::Encoder::new(w, self.width, self.height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        enc.set_compression(png::Compression::Fast);
        let mut wr = enc.write_header()?;
        wr.write_image_data(&bytes)?;
        wr.finish()
    }
}

fn png_error(path: &Path, e: png::EncodingError) -> Error {
    match e {
        png::EncodingError::IoError(io) => Error::io(path, io),
        other => Error::format(path, other.to_string()),
    }
}

/// Reads an 8-bit RGB or RGBA PNG as sRGB bytes (for tests and tools).
///
/// # Errors
/// [`Error::Io`] or [`Error::Format`] naming `path`.
pub fn read_png_srgb8(path: &Path) -> Result<(u32, u32, Vec<u8>)> {
    let f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut dec = png::Decoder::new(std::io::BufReader::new(f));
    dec.set_transformations(png::Transformations::EXPAND);
    let mut reader = dec.read_info().map_err(|e| Error::format(path, e.to_string()))?;
    let size = reader.output_buffer_size().ok_or_else(|| Error::format(path, "image too large"))?;
    let mut buf = vec![0; size];
    let info = reader.next_frame(&mut buf).map_err(|e| Error::format(path, e.to_string()))?;
    buf.truncate(info.buffer_size());
    let rgb = match info.color_type {
        png::ColorType::Rgb => buf,
        png::ColorType::Rgba => buf.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect(),
        other => return Err(Error::format(path, format!("unsupported PNG colour type {other:?}"))),
    };
    Ok((info.width, info.height, rgb))
}

/// The sRGB transfer function, quantised to 8 bits (values clamped to [0, 1],
/// NaN to 0).
///
/// Bit-identical to evaluating the formula (`12.92 c` below 0.0031308, else
/// `1.055 c^(1/2.4) - 0.055`, then `(s * 255 + 0.5) as u8`) for every `f32`,
/// but without a `powf`: a table of the 255 thresholds where the 8-bit code steps up, built once from the formula.
#[inline]
pub fn linear_to_srgb8(c: f32) -> u8 {
    srgb_table().encode(c)
}

/// The reference formula, which defines [`linear_to_srgb8`]; used to build
/// [`SrgbTable`] and in tests.
fn linear_to_srgb8_reference(c: f32) -> u8 {
    let c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
    let s = if c <= 0.003_130_8 { 12.92 * c } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 };
    (s * 255.0 + 0.5) as u8
}

/// Buckets of [`SrgbTable::base`]: the bit pattern of a clamped channel
/// shifted right by this many bits, i.e. its exponent and 7 top mantissa
/// bits. A bucket spans at most 1/128 of its values' magnitude, narrower
/// than the gap between two thresholds anywhere in [0, 1] (at least 0.9 %
/// of the magnitude, near 1), so it holds at most one threshold.
const BUCKET_SHIFT: u32 = 16;
/// The first bucket: everything below 2^-13 (the first threshold is about
/// 1.5e-4 > 2^-13 ≈ 1.2e-4) shares bucket 0.
const BUCKET_OFFSET: usize = (127 - 13) << (23 - BUCKET_SHIFT);
/// Buckets up to and including that of 1.0.
const BUCKETS: usize = (0x3F80_0000 >> BUCKET_SHIFT) - BUCKET_OFFSET + 1;

/// The reference formula, tabulated exactly.
///
/// On [0, 1] the reference is monotonic, so it is fully described by the
/// 255 thresholds where its output steps up. Comparing bit patterns orders
/// non-negative floats, so a channel is encoded by clamping it, looking up
/// the code at the start of its bucket and adding one if it reaches the
/// next threshold.
struct SrgbTable {
    /// `thresholds[k]`: the bit pattern of the smallest `f32` in [0, 1]
    /// that the reference encodes as `k` or more (`thresholds[0] = 0`);
    /// `thresholds[256] = u32::MAX`, never reached.
    thresholds: [u32; 257],
    /// The code of the smallest value in each bucket.
    base: [u8; BUCKETS],
}

impl SrgbTable {
    fn new() -> Self {
        let mut thresholds = [u32::MAX; 257];
        thresholds[0] = 0;
        for (k, t) in (1..=255u8).zip(&mut thresholds[1..256]) {
            // smallest bit pattern in [0, 1.0] whose code is >= k; the
            // reference encodes 1.0 as 255, so one exists
            let (mut lo, mut hi) = (0u32, 1.0f32.to_bits());
            while lo < hi {
                let mid = lo + (hi - lo) / 2;
                if linear_to_srgb8_reference(f32::from_bits(mid)) >= k {
                    hi = mid;
                } else {
                    lo = mid + 1;
                }
            }
            *t = lo;
        }
        let mut base = [0; BUCKETS];
        let mut code = 0;
        for (i, b) in base.iter_mut().enumerate() {
            let lo = if i == 0 { 0 } else { ((i + BUCKET_OFFSET) << BUCKET_SHIFT) as u32 };
            while lo >= thresholds[usize::from(code) + 1] {
                code += 1;
            }
            *b = code;
        }
        Self { thresholds, base }
    }

    /// [`linear_to_srgb8_reference`] of `c`, by lookup.
    #[inline]
    fn encode(&self, c: f32) -> u8 {
        // the reference's clamp, with NaN (which fails `>`) and -0.0 to +0.0
        let c = if c > 0.0 { c.min(1.0) } else { 0.0 };
        let bits = c.to_bits();
        let i = ((bits >> BUCKET_SHIFT) as usize).saturating_sub(BUCKET_OFFSET).min(BUCKETS - 1);
        let base = self.base[i];
        base + u8::from(bits >= self.thresholds[usize::from(base) + 1])
    }
}

/// The table behind [`linear_to_srgb8`], built on first use (some 7 000
/// evaluations of the reference).
fn srgb_table() -> &'static SrgbTable {
    static TABLE: OnceLock<SrgbTable> = OnceLock::new();
    TABLE.get_or_init(SrgbTable::new)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_endpoints_and_midtone() {
        assert_eq!(linear_to_srgb8(0.0), 0);
        assert_eq!(linear_to_srgb8(1.0), 255);
        assert_eq!(linear_to_srgb8(2.0), 255);
        assert_eq!(linear_to_srgb8(0.2159), 128);
    }

    /// Every code's threshold and its neighbours, a stride through [0, 1],
    /// and the values the clamp handles.
    #[test]
    fn srgb_matches_reference() {
        let check = |c: f32| {
            assert_eq!(linear_to_srgb8(c), linear_to_srgb8_reference(c), "{c:e} ({:#010x})", c.to_bits());
        };
        let t = srgb_table();
        for &th in &t.thresholds[1..256] {
            for d in 0..=4 {
                check(f32::from_bits(th + d));
                check(f32::from_bits(th.saturating_sub(d)));
            }
        }
        for bits in (0..=1.0f32.to_bits()).step_by(997) {
            check(f32::from_bits(bits));
        }
        // bucket edges
        for i in BUCKET_OFFSET..BUCKET_OFFSET + BUCKETS {
            let lo = (i << BUCKET_SHIFT) as u32;
            check(f32::from_bits(lo));
            check(f32::from_bits(lo - 1));
        }
        let specials = [
            0.0,
            -0.0,
            f32::MIN_POSITIVE,
            f32::from_bits(1),
            f32::from_bits(0x007F_FFFF),
            -f32::from_bits(1),
            -f32::MIN_POSITIVE,
            0.003_130_8,
            1.0,
            1.0 + f32::EPSILON,
            1.0 - f32::EPSILON / 2.0,
            2.0,
            f32::MAX,
            -1.0,
            f32::MIN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            -f32::NAN,
            f32::from_bits(0x7F80_0001),
            f32::from_bits(0x7FFF_FFFF),
            f32::from_bits(0xFFFF_FFFF),
        ];
        for c in specials {
            check(c);
        }
        assert_eq!(linear_to_srgb8(f32::NAN), 0);
        assert_eq!(linear_to_srgb8(f32::INFINITY), 255);
    }

    /// The table's premise: the reference steps up by one at each threshold,
    /// and no bucket holds two thresholds.
    #[test]
    fn srgb_table_is_consistent() {
        let t = srgb_table();
        for k in 1..256 {
            assert!(t.thresholds[k - 1] < t.thresholds[k], "threshold {k}");
            let at = linear_to_srgb8_reference(f32::from_bits(t.thresholds[k]));
            let below = linear_to_srgb8_reference(f32::from_bits(t.thresholds[k] - 1));
            assert_eq!((usize::from(below), usize::from(at)), (k - 1, k));
        }
        for (i, &base) in t.base.iter().enumerate() {
            let hi =
                if i + 1 == BUCKETS { 1.0f32.to_bits() } else { ((i + 1 + BUCKET_OFFSET) << BUCKET_SHIFT) as u32 - 1 };
            let next2 = t.thresholds.get(usize::from(base) + 2).copied().unwrap_or(u32::MAX);
            assert!(next2 > hi, "bucket {i} holds two thresholds");
        }
    }

    /// Every `f32` bit pattern, in parallel (about a minute on two cores):
    /// `cargo test --release -p dsr --lib -- --ignored srgb_exhaustive`.
    #[test]
    #[ignore = "slow: all 2^32 floats"]
    fn srgb_exhaustive() {
        let bad: u64 = (0..=u32::MAX >> 16)
            .into_par_iter()
            .map(|hi| {
                let mut bad = 0;
                for lo in 0..=0xFFFF {
                    let c = f32::from_bits(hi << 16 | lo);
                    if linear_to_srgb8(c) != linear_to_srgb8_reference(c) {
                        bad += 1;
                    }
                }
                bad
            })
            .sum();
        assert_eq!(bad, 0);
    }

    /// Parallel conversion gives the serial, reference bytes whatever the
    /// thread count, for a size that splits into uneven bands.
    #[test]
    fn to_srgb8_matches_serial_reference() {
        let (width, height) = (1000, 71);
        let pixels = (0..width * height)
            .map(|i| {
                let x = i as f32 / (width * height) as f32;
                [x * 1.2 - 0.1, (x * 37.0).fract(), f32::from_bits(0x3F00_0000 ^ i)]
            })
            .collect();
        let img = Image { width, height, pixels };
        let want: Vec<u8> = img.pixels.iter().flat_map(|p| p.map(linear_to_srgb8_reference)).collect();
        for threads in [1, 3] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            assert_eq!(pool.install(|| img.to_srgb8()), want, "{threads} threads");
        }
        let empty = Image { width: 0, height: 0, pixels: vec![] };
        assert!(empty.to_srgb8().is_empty());
    }

    #[test]
    fn png_round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.png");
        let img = Image { width: 2, height: 1, pixels: vec![[1.0, 0.0, 0.0], [0.0, 0.2159, 1.0]] };
        img.write_png(&p).unwrap();
        let (w, h, rgb) = read_png_srgb8(&p).unwrap();
        assert_eq!((w, h), (2, 1));
        assert_eq!(rgb, vec![255, 0, 0, 0, 128, 255]);
    }
}
