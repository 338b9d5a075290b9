//! The .npy reader never panics.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = dsr::io::npy::read(std::io::Cursor::new(data), "fuzz.npy".as_ref());
});
