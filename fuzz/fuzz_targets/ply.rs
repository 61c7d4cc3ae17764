//! PLY files: ascii, binary_little_endian and binary_big_endian (the header picks one).
#![no_main]
use libfuzzer_sys::fuzz_target;
use topograsp_cloud::ply::{encode_ply, parse_ply, PlyFormat};

fuzz_target!(|data: &[u8]| {
    let Ok(loaded) = parse_ply(data, "fuzz.ply") else {
        return;
    };
    for format in [PlyFormat::BinaryLittleEndian, PlyFormat::BinaryBigEndian] {
        let back = parse_ply(&encode_ply(&loaded.cloud, format), "again.ply")
            .expect("written bytes read back");
        assert_eq!(back.cloud, loaded.cloud);
    }
});
