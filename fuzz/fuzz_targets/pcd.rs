//! PCD files, all three encodings (the header picks one): the x, y, z reader and the full
//! reader must agree, and a cloud the full reader accepts must write back and read again to the
//! same records in both binary encodings.
#![no_main]
use libfuzzer_sys::fuzz_target;
use topograsp_cloud::pcd::{parse_pcd, parse_pcd_full, PcdEncoding};

fuzz_target!(|data: &[u8]| {
    let xyz = parse_pcd(data, "fuzz.pcd");
    let full = parse_pcd_full(data, "fuzz.pcd");
    assert_eq!(
        xyz.is_ok(),
        full.is_ok(),
        "{:?} vs {:?}",
        xyz.err(),
        full.err()
    );
    let Ok((cloud, _)) = full else { return };
    let (points, _) = cloud.cloud();
    assert_eq!(points, xyz.unwrap().cloud);
    for encoding in [PcdEncoding::Binary, PcdEncoding::BinaryCompressed] {
        let bytes = cloud.encode(encoding).expect("a cloud read back encodes");
        let (back, _) = parse_pcd_full(&bytes, "again.pcd").expect("written bytes read back");
        assert_eq!(back.records, cloud.records);
    }
    let _ = cloud
        .encode(PcdEncoding::Ascii)
        .map(|b| parse_pcd_full(&b, "ascii.pcd"));
});
