//! The NRRD samples: line and byte skips, then raw or gzip-encoded data.
//!
//! # Where the samples are
//! * `byte skip: N` (N ≥ 0) skips N bytes (of the decompressed stream for
//!   gzip); `byte skip: -1` takes the *last* bytes of the data (for gzip: of
//!   the decompressed stream, as NrrdIO does), e.g. samples after another
//!   format's header.
//! * Without a line or byte skip the data must be exactly the samples: more
//!   bytes are refused with their count ("352 bytes more than ..."), since
//!   they almost always mean a header the samples follow (a gzipped NIfTI
//!   behind a detached header) or wrong sizes. With a skip, data after the
//!   samples is ignored (a header may describe part of a larger file). An
//!   explicit `byte skip: 0` reads as no skip (the header keeps no difference).
//! * Gzip data is decompressed to its end unless a skip is given, so a
//!   corrupt checksum or junk after the gzip stream is refused.
//! * Gzip data is never read past [`MAX_EXTRA_BYTES`] beyond the samples, so
//!   a small file that expands without bound is refused without exhausting
//!   memory or time.

use std::io::{BufRead, Read, Seek, SeekFrom};
use std::path::Path;

use flate2::read::MultiGzDecoder;

use super::header::{ByteSkip, Encoding, NrrdHeader, MAX_LINE_BYTES};
use crate::io::{check_gzip_holds, read_error, read_native, skip_bytes, Scalar};
use crate::volume::Samples;
use crate::{Error, Result};

/// Most decompressed bytes read beyond the samples: to count the extra
/// bytes of an unskipped file, or to find the end for `byte skip: -1`.
pub(super) const MAX_EXTRA_BYTES: u64 = 256 << 20;

/// Reads the samples described by `h` from `r` (the data file, or the attached
/// data just after the header); `path` names it in errors.
pub(super) fn read_data(h: &NrrdHeader, r: &mut (impl BufRead + Seek), path: &Path) -> Result<Samples> {
    let count: usize = h.dims.iter().product();
    let scalar = Scalar::from(h.dtype);
    let data_bytes = count as u64 * scalar.size_bytes() as u64;
    for line in 0..h.line_skip {
        let mut sink = Vec::new();
        let n = r.by_ref().take(MAX_LINE_BYTES).read_until(b'\n', &mut sink).map_err(|e| read_error(path, e))?;
        if n == 0 {
            return Err(Error::format(path, format!("data ends after {line} of the {} lines to skip", h.line_skip)));
        }
    }
    // Whether the header says where the samples start (else they must be all there is).
    let located = h.line_skip > 0 || h.byte_skip != ByteSkip::Bytes(0);
    let start = r.stream_position().map_err(|e| Error::io(path, e))?;
    match h.encoding {
        Encoding::Raw => {
            let end = r.seek(SeekFrom::End(0)).map_err(|e| Error::io(path, e))?;
            let available = end.saturating_sub(start);
            let skip = match h.byte_skip {
                ByteSkip::Bytes(n) => n,
                ByteSkip::AtEnd => available.saturating_sub(data_bytes),
            };
            check_length(available, skip, data_bytes, located, false, path)?;
            r.seek(SeekFrom::Start(start + skip)).map_err(|e| Error::io(path, e))?;
            read_native(r, count, scalar, h.endian, path)
        }
        Encoding::Gzip => {
            // Bound the skip by the file's length before decompressing anything.
            let end = r.seek(SeekFrom::End(0)).map_err(|e| Error::io(path, e))?;
            r.seek(SeekFrom::Start(start)).map_err(|e| Error::io(path, e))?;
            if let ByteSkip::Bytes(n) = h.byte_skip {
                let what = if n > 0 { "the byte skip and the samples" } else { "the samples" };
                check_gzip_holds(path, end.saturating_sub(start), n as u128 + data_bytes as u128, what)?;
            }
            let skip = match h.byte_skip {
                ByteSkip::Bytes(n) => n,
                ByteSkip::AtEnd => {
                    // First pass: the decompressed length; then read again from the start.
                    let limit = data_bytes.saturating_add(MAX_EXTRA_BYTES).saturating_add(1);
                    let total = count_bytes(MultiGzDecoder::new(&mut *r), limit, path)?;
                    r.seek(SeekFrom::Start(start)).map_err(|e| Error::io(path, e))?;
                    check_length(total, total.saturating_sub(data_bytes), data_bytes, true, total == limit, path)?;
                    total - data_bytes
                }
            };
            let mut gz = MultiGzDecoder::new(r);
            skip_bytes(&mut gz, skip, path, "byte skip")?;
            let samples = read_native(&mut gz, count, scalar, h.endian, path)?;
            if !located {
                let extra = count_bytes(&mut gz, MAX_EXTRA_BYTES + 1, path)?;
                check_length(data_bytes + extra, 0, data_bytes, false, extra > MAX_EXTRA_BYTES, path)?;
            }
            Ok(samples)
        }
    }
}

/// Checks that `available` bytes hold `skip` bytes and then `data_bytes` of
/// samples, and, unless `located`, nothing more; `capped` says the count
/// stopped at the read limit (so `available` is a lower bound).
fn check_length(available: u64, skip: u64, data_bytes: u64, located: bool, capped: bool, path: &Path) -> Result<()> {
    let after_skip = available.saturating_sub(skip);
    if after_skip < data_bytes {
        let skipped = if skip > 0 { format!(" after the {skip}-byte skip") } else { String::new() };
        return Err(Error::format(
            path,
            format!("expected {data_bytes} bytes of sample data{skipped}, found {after_skip}"),
        ));
    }
    if capped {
        return Err(Error::format(
            path,
            format!("data holds more than {MAX_EXTRA_BYTES} bytes beyond the {data_bytes} bytes of samples"),
        ));
    }
    if !located && after_skip > data_bytes {
        let extra = after_skip - data_bytes;
        return Err(Error::format(
            path,
            format!(
                "data holds {available} bytes, {extra} more than the {data_bytes} bytes of samples \
                 (wrong sizes or type, or a header before the samples: \"byte skip: -1\" reads the last \
                 {data_bytes} bytes)"
            ),
        ));
    }
    Ok(())
}

/// Bytes left in `r`, read to its end or to `limit`.
fn count_bytes(r: impl Read, limit: u64, path: &Path) -> Result<u64> {
    std::io::copy(&mut r.take(limit), &mut std::io::sink()).map_err(|e| read_error(path, e))
}
