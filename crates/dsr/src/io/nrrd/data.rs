//! The NRRD samples: line and byte skips, then raw or gzip-encoded data
//! read through a limit of exactly the bytes the header implies.

use std::io::{BufRead, Read, Seek};
use std::path::Path;

use flate2::read::MultiGzDecoder;

use super::header::{ByteSkip, Encoding, NrrdHeader, MAX_LINE_BYTES};
use crate::io::{read_error, read_samples, skip_bytes, Scalar};
use crate::{Error, Result};

/// Reads the samples described by `h` from `r` (the data file, or the attached
/// data just after the header); `path` names it in errors.
pub(super) fn read_data(h: &NrrdHeader, r: &mut (impl BufRead + Seek), path: &Path) -> Result<Vec<f32>> {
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
    match h.encoding {
        Encoding::Raw => {
            match h.byte_skip {
                ByteSkip::Bytes(n) => skip_bytes(r, n, path, "byte skip")?,
                ByteSkip::AtEnd => {
                    let pos = r.stream_position().map_err(|e| Error::io(path, e))?;
                    let end = r.seek(std::io::SeekFrom::End(0)).map_err(|e| Error::io(path, e))?;
                    let available = end.saturating_sub(pos);
                    if available < data_bytes {
                        return Err(Error::format(
                            path,
                            format!("expected {data_bytes} bytes of sample data, found {available}"),
                        ));
                    }
                    r.seek(std::io::SeekFrom::End(-(data_bytes as i64))).map_err(|e| Error::io(path, e))?;
                }
            }
            read_samples(r, count, scalar, h.endian, path)
        }
        Encoding::Gzip => {
            let skip = match h.byte_skip {
                ByteSkip::Bytes(n) => n,
                ByteSkip::AtEnd => 0, // refused by `validate`
            };
            let mut gz = MultiGzDecoder::new(r).take(skip.saturating_add(data_bytes));
            skip_bytes(&mut gz, skip, path, "byte skip")?;
            read_samples(&mut gz, count, scalar, h.endian, path)
        }
    }
}
