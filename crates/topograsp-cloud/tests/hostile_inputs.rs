//! Issue 16: clouds whose header claims huge counts are refused at once, naming the file and
//! the place, before anything is allocated for the claim (more cases in pcd_errors.rs and
//! ply.rs; the fuzz targets pcd, pcd_header and ply run these readers on mutated files).

use topograsp_cloud::pcd::parse_pcd;
use topograsp_cloud::ply::parse_ply;

#[test]
fn issue_16_pcd_width_height_and_points_are_checked_against_the_data() {
    let e = |text: &str| parse_pcd(text.as_bytes(), "c.pcd").unwrap_err().to_string();
    assert_eq!(
        e("FIELDS x y z\nWIDTH 4294967296\nHEIGHT 4294967296\nDATA ascii\n1 2 3\n"),
        "c.pcd: line 2: WIDTH x HEIGHT overflows: expected a POINTS line"
    );
    assert_eq!(
        e("FIELDS x y z\nWIDTH 4294967295\nHEIGHT 3\nDATA ascii\n1 2 3\n"),
        "c.pcd: line 6: truncated data: POINTS is 12884901885 but the data ends after 1 points"
    );
}

#[test]
fn issue_16_ply_counts_and_list_lengths_are_checked_against_the_data() {
    let head = "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n\
                property float y\nproperty float z\nproperty list uint uchar idx\nend_header\n";
    let mut bytes = head.as_bytes().to_vec();
    for v in [0.0f32, 1.0, 2.0] {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    bytes.extend_from_slice(&u32::MAX.to_le_bytes());
    bytes.extend_from_slice(&[1, 2, 3]);
    let e = parse_ply(&bytes, "c.ply").unwrap_err().to_string();
    assert_eq!(
        e,
        "c.ply: byte offset 160: truncated data: vertex 0 of 2 needs 4294967295 more bytes, \
         found 3"
    );
    let huge = "ply\nformat ascii 1.0\nelement vertex 18446744073709551615\nproperty float x\n\
                property float y\nproperty float z\nend_header\n0 0 0\n";
    let e = parse_ply(huge.as_bytes(), "c.ply").unwrap_err().to_string();
    assert_eq!(
        e,
        "c.ply: line 9: truncated data: the file ends in vertex 1 of 18446744073709551615 \
         (expected property x)"
    );
}
