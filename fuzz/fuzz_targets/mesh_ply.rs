//! The PLY mesh parser never panics on any bytes.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = dsr::mesh::ply::parse("fuzz.ply".as_ref(), data);
});
