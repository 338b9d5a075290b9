//! The raw reader never panics, whatever the declared layout; the first
//! bytes choose dims, dtype and byte order.
#![no_main]
use dsr::io::{DType, Endian, RawDesc};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if data.len() < 5 {
        return;
    }
    let dims = [data[0] as usize % 9, data[1] as usize % 9, data[2] as usize % 9];
    let dtype = DType::ALL[data[3] as usize % DType::ALL.len()];
    let endian = if data[4] & 1 == 0 { Endian::Little } else { Endian::Big };
    let desc = RawDesc { dims, dtype, endian, header_bytes: 0 };
    let _ = dsr::io::raw::read(std::io::Cursor::new(&data[5..]), &desc, "fuzz.raw".as_ref());
});
