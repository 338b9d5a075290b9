//! Resource limits checked *before* large allocations, against one budget
//! for the whole process.
//!
//! A 4-byte header may claim 10^12 voxels; every loader, the voxeliser, the
//! cell classification and the image allocation call [`check_allocation`]
//! first, so such files are refused at once instead of exhausting memory.
//! The check is against what is **left** of the budget: the big buffers
//! that stay alive (grids, cell classes) hold a [`Charge`] for their bytes
//! while they live, so a render's volumes, classes per surface and image
//! are counted together, not one at a time. The budget defaults to 80% of
//! the machine's available memory when it is first asked for
//! (`MemAvailable` on Linux, 8 GiB elsewhere), leaving head-room for the
//! system and for small allocations that are not counted, and can be
//! changed process-wide with [`set_max_memory`].
//!
//! The [`Error::TooLarge`] message names what was refused, its size and the
//! limit, but no way to raise it: that is each front end's business (the CLI
//! adds its `--max-memory` flag, the Python package `dsr.set_max_memory`).

use crate::{Error, Result};
use std::sync::atomic::{AtomicU64, Ordering};

/// The process's budget: its limit (0: the default) and the bytes held.
static BUDGET: Budget = Budget::new();

/// The default limit, fixed the first time it is asked for (the available
/// memory changes as this process allocates).
static DEFAULT_MEMORY: std::sync::OnceLock<u64> = std::sync::OnceLock::new();

/// A memory budget: a limit and the bytes held by live [`Charge`]s against
/// it. The process has one ([`max_memory`], [`held`], [`check_allocation`]).
#[derive(Debug)]
struct Budget {
    /// 0 means "not set: 80% of the available memory".
    limit: AtomicU64,
    held: AtomicU64,
}

impl Budget {
    const fn new() -> Self {
        Self { limit: AtomicU64::new(0), held: AtomicU64::new(0) }
    }

    fn limit(&self) -> u64 {
        match self.limit.load(Ordering::Relaxed) {
            0 => *DEFAULT_MEMORY.get_or_init(|| available_memory() / 5 * 4),
            n => n,
        }
    }

    fn held(&self) -> u64 {
        self.held.load(Ordering::Relaxed)
    }

    fn check(&self, bytes: u128, what: &str) -> Result<()> {
        let limit = self.limit() as u128;
        let held = self.held() as u128;
        if bytes.saturating_add(held) > limit {
            let what = if held > 0 {
                format!("{what} (with {} already held by loaded volumes and classes)", human_bytes(held))
            } else {
                what.to_string()
            };
            return Err(Error::TooLarge { what, bytes, limit });
        }
        Ok(())
    }

    fn charge(&'static self, bytes: usize) -> Charge {
        let bytes = bytes as u64;
        self.held.fetch_add(bytes, Ordering::Relaxed);
        Charge { budget: self, bytes }
    }
}

/// Sets the process-wide allocation limit in bytes (0 restores the default).
pub fn set_max_memory(bytes: u64) {
    BUDGET.limit.store(bytes, Ordering::Relaxed);
}

/// The current allocation limit in bytes: as set, else 80% of the memory
/// available when it was first asked for.
pub fn max_memory() -> u64 {
    BUDGET.limit()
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

/// Bytes held by the live [`Charge`]s of this process (grids, cell classes).
pub fn held() -> u64 {
    BUDGET.held()
}

/// Refuses an allocation of `bytes` for `what` if it does not fit in what is
/// left of [`max_memory`] after the bytes already [`held`].
pub fn check_allocation(bytes: u128, what: &str) -> Result<()> {
    BUDGET.check(bytes, what)
}

/// The bytes of one big buffer that has been checked and allocated, counted
/// against the budget while the charge lives (released on drop; a clone
/// charges again, as the clone of its buffer allocates again). Charges
/// compare equal, so holding one does not change a value's equality.
#[derive(Debug)]
pub struct Charge {
    budget: &'static Budget,
    bytes: u64,
}

impl Charge {
    /// Counts `bytes` (already allocated) against the process's budget
    /// until the charge is dropped.
    pub fn new(bytes: usize) -> Self {
        BUDGET.charge(bytes)
    }
}

impl Drop for Charge {
    fn drop(&mut self) {
        self.budget.held.fetch_sub(self.bytes, Ordering::Relaxed);
    }
}

impl Clone for Charge {
    fn clone(&self) -> Self {
        self.budget.charge(self.bytes as usize)
    }
}

impl PartialEq for Charge {
    fn eq(&self, _: &Self) -> bool {
        true
    }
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
    fn charges_count_until_dropped_and_clones_count_again() {
        // a budget of its own: the process's is shared with other tests
        static B: Budget = Budget::new();
        B.limit.store(1000, Ordering::Relaxed);
        let a = B.charge(400);
        assert_eq!(B.held(), 400);
        assert!(B.check(600, "x").is_ok());
        let b = a.clone();
        assert_eq!(B.held(), 800);
        let e = B.check(300, "a 10x10x3 grid").unwrap_err().to_string();
        assert_eq!(e, "a 10x10x3 grid (with 800 B already held by loaded volumes and classes) needs 300 B but the limit is 1000 B");
        assert_eq!(a, b);
        drop(a);
        drop(b);
        assert_eq!(B.held(), 0);
        assert!(B.check(1000, "x").is_ok() && B.check(1001, "x").is_err());
    }

    #[test]
    fn human_bytes_reads_well() {
        assert_eq!(human_bytes(512), "512 B");
        assert_eq!(human_bytes(3 << 30), "3.0 GiB");
    }
}
