//! Byte streams shared by the format readers and writers: opening a file
//! and sniffing gzip, reading fully, skipping and checking the end, mapping
//! read errors to format or I/O errors, and writing `f32` samples.

use std::io::Read;
use std::path::Path;

use crate::{Error, Result};

/// Opens `path` for reading if it is a regular file ([`crate::input::open`]).
pub(crate) fn open(path: &Path) -> Result<std::fs::File> {
    crate::input::open(path)
}

/// More than deflate can expand one byte to (its limit is 1032:1), so a
/// gzip file of `n` bytes decompresses to fewer than `n * MAX_GZIP_RATIO`.
pub(crate) const MAX_GZIP_RATIO: u64 = 1100;

/// Refuses, before decompressing anything, a gzip-compressed file of
/// `file_len` bytes said to hold `needed` bytes (a skip and the samples):
/// more than deflate can produce from it. Bounds every skip by the file's
/// length, so a huge skip is refused at once instead of read.
pub(crate) fn check_gzip_holds(path: &Path, file_len: u64, needed: u128, what: &str) -> Result<()> {
    let most = file_len as u128 * MAX_GZIP_RATIO as u128;
    if needed > most {
        return Err(Error::format(
            path,
            format!(
                "{needed} bytes of decompressed data needed for {what}, more than the {file_len}-byte \
                 gzip data can hold (at most {most})"
            ),
        ));
    }
    Ok(())
}

/// Whether the file starts with the gzip magic bytes.
pub(crate) fn is_gzip(path: &Path) -> Result<bool> {
    let mut f = open(path)?;
    let mut magic = [0u8; 2];
    Ok(read_full(&mut f, &mut magic, path)? == 2 && magic == [0x1f, 0x8b])
}

/// Maps an error from reading sample data: malformed compressed data and
/// short reads are format errors, everything else is I/O.
pub(crate) fn read_error(path: &Path, e: std::io::Error) -> Error {
    use std::io::ErrorKind;
    match e.kind() {
        ErrorKind::InvalidData | ErrorKind::InvalidInput | ErrorKind::UnexpectedEof => {
            Error::format(path, format!("corrupt data: {e}"))
        }
        _ => Error::io(path, e),
    }
}

/// Reads up to `buf.len()` bytes, stopping early only at end of input.
pub(crate) fn read_full(r: &mut impl Read, buf: &mut [u8], path: &Path) -> Result<usize> {
    let mut filled = 0;
    while filled < buf.len() {
        match r.read(&mut buf[filled..]) {
            Ok(0) => break,
            Ok(n) => filled += n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(read_error(path, e)),
        }
    }
    Ok(filled)
}

/// Discards exactly `n` bytes (a header or byte skip).
pub(crate) fn skip_bytes(r: &mut impl Read, n: u64, path: &Path, what: &str) -> Result<()> {
    let skipped = std::io::copy(&mut r.by_ref().take(n), &mut std::io::sink()).map_err(|e| read_error(path, e))?;
    if skipped < n {
        return Err(Error::format(path, format!("file ends after {skipped} bytes, inside the {n}-byte {what}")));
    }
    Ok(())
}

/// Refuses data after the expected `expected` bytes.
pub(crate) fn expect_end(r: &mut impl Read, expected: u64, path: &Path) -> Result<()> {
    let mut one = [0u8; 1];
    if read_full(r, &mut one, path)? > 0 {
        return Err(Error::format(
            path,
            format!("expected {expected} bytes of sample data, found more (trailing data)"),
        ));
    }
    Ok(())
}

/// Runs `body` on `w`, through a gzip encoder (default level) if `gzip`;
/// `path` names the file in errors.
pub(crate) fn write_maybe_gzip(
    w: &mut dyn std::io::Write,
    gzip: bool,
    path: &Path,
    body: impl FnOnce(&mut dyn std::io::Write) -> Result<()>,
) -> Result<()> {
    if !gzip {
        return body(w);
    }
    let mut enc = flate2::write::GzEncoder::new(w, flate2::Compression::default());
    body(&mut enc)?;
    enc.finish().map_err(|e| Error::io(path, e))?;
    Ok(())
}

/// Samples of `grid` as little-endian `f32` bytes, written in chunks.
pub(crate) fn write_f32_le(w: &mut dyn std::io::Write, data: &[f32], path: &Path) -> Result<()> {
    let mut buf = Vec::with_capacity(4 << 16);
    for chunk in data.chunks(1 << 16) {
        buf.clear();
        for v in chunk {
            buf.extend_from_slice(&v.to_le_bytes());
        }
        w.write_all(&buf).map_err(|e| Error::io(path, e))?;
    }
    Ok(())
}
