//! The OFF mesh parser never panics on any bytes.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = dsr::mesh::off::parse("fuzz.off".as_ref(), data);
});
