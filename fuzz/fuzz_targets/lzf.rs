//! The LZF decoder behind PCD's binary_compressed: any stream into a buffer of the size the
//! first two bytes give; compressing then decompressing the input gives it back.
#![no_main]
use libfuzzer_sys::fuzz_target;
use topograsp_cloud::lzf::{compress, decompress, decompress_into};

fuzz_target!(|data: &[u8]| {
    if data.len() < 2 {
        return;
    }
    let raw_len = u16::from_le_bytes([data[0], data[1]]) as usize;
    let mut out = vec![0u8; raw_len];
    let _ = decompress_into(&data[2..], &mut out);
    let packed = compress(data);
    assert_eq!(decompress(&packed, data.len()).expect("own stream"), data);
});
