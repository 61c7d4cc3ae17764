//! PCD files, all three encodings (the header picks one): a file the full reader accepts, the
//! x, y, z reader accepts with the same points (in ascii data both check every value against
//! its TYPE and SIZE), and it writes back and reads again to the same records in both binary
//! encodings.
#![no_main]
use libfuzzer_sys::fuzz_target;
use topograsp_cloud::pcd::{parse_pcd, parse_pcd_full, PcdEncoding};

fuzz_target!(|data: &[u8]| {
    let xyz = parse_pcd(data, "fuzz.pcd");
    let full = parse_pcd_full(data, "fuzz.pcd");
    let Ok((cloud, _)) = full else { return };
    let xyz =
        xyz.unwrap_or_else(|e| panic!("the full reader accepts what the x, y, z one refuses: {e}"));
    let (points, _) = cloud.cloud();
    assert_eq!(points, xyz.cloud);
    for encoding in [PcdEncoding::Binary, PcdEncoding::BinaryCompressed] {
        let bytes = cloud.encode(encoding).expect("a cloud read back encodes");
        let (back, _) = parse_pcd_full(&bytes, "again.pcd").expect("written bytes read back");
        assert_eq!(back.records, cloud.records);
    }
    let _ = cloud
        .encode(PcdEncoding::Ascii)
        .map(|b| parse_pcd_full(&b, "ascii.pcd"));
});
