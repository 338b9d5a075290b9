//! The NIfTI-1 reader never panics.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = dsr::io::nifti::read(std::io::Cursor::new(data), "fuzz.nii".as_ref());
});
