//! The scene-file parser never panics on any text.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = dsr::scene::desc::SceneDesc::parse(text, "fuzz.toml".as_ref());
    }
});
