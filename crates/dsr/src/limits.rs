//! Resource limits checked *before* large allocations.
//!
//! A 4-byte header may claim 10^12 voxels; every loader, the voxeliser and the
//! image allocation call [`check_allocation`] first, so such files are refused
//! at once instead of exhausting memory. The limit defaults to the machine's
//! available memory (`MemAvailable` on Linux, 8 GiB elsewhere) and can be
//! changed process-wide with [`set_max_memory`].
//!
//! The [`Error::TooLarge`] message names what was refused, its size and the
//! limit, but no way to raise it: that is each front end's business (the CLI
//! adds its `--max-memory` flag, the Python package `dsr.set_max_memory`).

use crate::{Error, Result};
use std::sync::atomic::{AtomicU64, Ordering};

/// 0 means "not set: use the available memory".
static MAX_MEMORY: AtomicU64 = AtomicU64::new(0);

/// Sets the process-wide allocation limit in bytes (0 restores the default).
pub fn set_max_memory(bytes: u64) {
    MAX_MEMORY.store(bytes, Ordering::Relaxed);
}

/// The current allocation limit in bytes.
pub fn max_memory() -> u64 {
    match MAX_MEMORY.load(Ordering::Relaxed) {
        0 => available_memory(),
        n => n,
    }
}

fn available_memory() -> u64 {
    const FALLBACK: u64 = 8 << 30;
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("MemAvailable:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<u64>().ok())
        })
        .map(|kb| kb * 1024)
        .unwrap_or(FALLBACK)
}

/// Multiplies `count` elements of `elem_bytes` each, refusing overflow.
pub fn checked_bytes(dims: &[usize], elem_bytes: usize, what: &str) -> Result<u128> {
    let mut n: u128 = elem_bytes as u128;
    for &d in dims {
        n = n.checked_mul(d as u128).ok_or_else(|| Error::invalid(format!("{what}: size {dims:?} overflows")))?;
    }
    Ok(n)
}

/// Refuses an allocation of `bytes` for `what` if it exceeds [`max_memory`].
pub fn check_allocation(bytes: u128, what: &str) -> Result<()> {
    let limit = max_memory() as u128;
    if bytes > limit {
        return Err(Error::TooLarge { what: what.to_string(), bytes, limit });
    }
    Ok(())
}

/// Formats a byte count for messages ("1.5 GiB").
pub fn human_bytes(bytes: u128) -> String {
    const UNITS: [&str; 6] = ["B", "KiB", "MiB", "GiB", "TiB", "PiB"];
    let mut v = bytes as f64;
    let mut u = 0;
    while v >= 1024.0 && u + 1 < UNITS.len() {
        v /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{bytes} B")
    } else {
        format!("{v:.1} {}", UNITS[u])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overflow_is_refused() {
        assert!(checked_bytes(&[usize::MAX, usize::MAX, 4], 8, "volume").is_err());
    }

    #[test]
    fn huge_allocation_is_refused() {
        let b = checked_bytes(&[100_000, 100_000, 100_000], 4, "volume").unwrap();
        assert!(matches!(check_allocation(b, "volume"), Err(Error::TooLarge { .. })));
    }

    #[test]
    fn too_large_message_names_sizes_but_no_front_end() {
        let e = Error::TooLarge { what: "volume".into(), bytes: 3 << 30, limit: 1 << 30 };
        let msg = e.to_string();
        assert_eq!(msg, "volume needs 3.0 GiB but the limit is 1.0 GiB");
        assert!(!msg.contains("--") && !msg.contains("max_memory") && !msg.contains("max-memory"), "{msg}");
    }

    #[test]
    fn human_bytes_reads_well() {
        assert_eq!(human_bytes(512), "512 B");
        assert_eq!(human_bytes(3 << 30), "3.0 GiB");
    }
}
