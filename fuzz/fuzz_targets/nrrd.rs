//! The NRRD reader (header and attached data) never panics; what it reads
//! round-trips through the writer.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = std::path::Path::new("fuzz.nrrd");
    if let Ok(grid) = dsr::io::nrrd::read(std::io::Cursor::new(data), path) {
        let dir = std::env::temp_dir().join(format!("dsr-fuzz-nrrd-{}", std::process::id()));
        let _ = std::fs::create_dir_all(&dir);
        let p = dir.join("rt.nrrd");
        if dsr::io::nrrd::write(&p, &grid).is_ok() {
            let back = dsr::io::nrrd::read_file(&p).expect("written NRRD must read back");
            assert_eq!(back.dims(), grid.dims());
            assert_eq!(back.data(), grid.data());
        }
    }
});
