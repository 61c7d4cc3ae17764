//! Bad input is an error, never a panic: random bytes, random bytes after a valid header,
//! every truncation and random corruptions of valid files in each encoding.

use proptest::prelude::*;
use topograsp_cloud::pcd::{parse_pcd, parse_pcd_full, PcdEncoding};
use topograsp_cloud::ply::parse_ply;

fn all_readers(bytes: &[u8]) {
    let _ = parse_pcd(bytes, "fuzz.pcd");
    let _ = parse_pcd_full(bytes, "fuzz.pcd");
    let _ = parse_ply(bytes, "fuzz.ply");
}

/// A small cloud with extra fields (rgb, normals with COUNT 3, padding, integers).
fn valid(encoding: PcdEncoding) -> Vec<u8> {
    let mut text = String::from(
        "# test\nFIELDS x y z rgb normal _ label\nSIZE 4 4 8 4 4 1 2\nTYPE F F F F F U I\n\
         COUNT 1 1 1 1 3 2 1\nWIDTH 12\nHEIGHT 1\nPOINTS 12\nDATA ascii\n",
    );
    for i in 0..12 {
        text.push_str(&format!(
            "{} {} {} {} 0.{i} -0.{i} 1 {i} 0 -{i}\n",
            i as f32 * 0.37,
            1.0 / (i as f32 + 1.0),
            -(i as f64) * 1e-3,
            4278190080u32 + i
        ));
    }
    let (pcd, _) = parse_pcd_full(text.as_bytes(), "valid.pcd").unwrap();
    pcd.encode(encoding).unwrap()
}

fn ply_valid(format: &str) -> Vec<u8> {
    let mut b = format!(
        "ply\nformat {format} 1.0\nelement vertex 5\nproperty float x\nproperty list uchar short l\n\
         property double y\nproperty float z\nelement face 1\nproperty list uchar int v\nend_header\n"
    )
    .into_bytes();
    for i in 0..5u8 {
        if format == "ascii" {
            b.extend_from_slice(format!("{i} 2 7 8 0.5 -{i}\n").as_bytes());
        } else {
            b.extend_from_slice(&(i as f32).to_le_bytes());
            b.push(2);
            b.extend_from_slice(&[7, 0, 8, 0]);
            b.extend_from_slice(&0.5f64.to_le_bytes());
            b.extend_from_slice(&(-(i as f32)).to_le_bytes());
        }
    }
    b
}

#[test]
fn every_truncation_of_a_valid_pcd_is_handled() {
    for enc in PcdEncoding::ALL {
        let bytes = valid(enc);
        assert_eq!(parse_pcd(&bytes, "v.pcd").unwrap().cloud.len(), 12);
        for cut in 0..bytes.len() {
            let part = &bytes[..cut];
            let fast = parse_pcd(part, "cut.pcd");
            let all = parse_pcd_full(part, "cut.pcd");
            if enc != PcdEncoding::Ascii {
                // Binary data must be whole; an ascii cut may end on a shorter last number.
                assert!(fast.is_err() && all.is_err(), "{enc:?} cut at {cut}");
            }
        }
    }
}

#[test]
fn every_truncation_of_a_valid_ply_is_handled() {
    for format in ["ascii", "binary_little_endian"] {
        let bytes = ply_valid(format);
        assert_eq!(parse_ply(&bytes, "v.ply").unwrap().cloud.len(), 5);
        for cut in 0..bytes.len() {
            let r = parse_ply(&bytes[..cut], "cut.ply");
            if format != "ascii" {
                assert!(r.is_err(), "cut at {cut}");
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        all_readers(&bytes);
    }

    #[test]
    fn random_data_after_a_valid_header_never_panics(
        kind in 0usize..3,
        points in 0usize..50,
        data in proptest::collection::vec(any::<u8>(), 0..400),
    ) {
        let enc = PcdEncoding::ALL[kind];
        let mut bytes = format!(
            "FIELDS x y z rgb\nSIZE 4 8 2 4\nTYPE F F I U\nPOINTS {points}\nDATA {}\n",
            enc.keyword()
        )
        .into_bytes();
        bytes.extend_from_slice(&data);
        all_readers(&bytes);
    }

    #[test]
    fn corrupted_valid_files_never_panic(
        kind in 0usize..5,
        edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..6),
    ) {
        let mut bytes = match kind {
            0..=2 => valid(PcdEncoding::ALL[kind]),
            3 => ply_valid("ascii"),
            _ => ply_valid("binary_big_endian"),
        };
        for (at, value) in edits {
            let i = at.index(bytes.len());
            bytes[i] = value;
        }
        all_readers(&bytes);
    }

    #[test]
    fn random_ascii_tokens_never_panic(
        tokens in proptest::collection::vec("[-+0-9.eEnaif#\\s]{0,8}", 0..40),
    ) {
        let mut text = String::from("FIELDS x y z\nPOINTS 4\nDATA ascii\n");
        text.push_str(&tokens.join(" "));
        all_readers(text.as_bytes());
        let mut ply = String::from("ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nend_header\n");
        ply.push_str(&tokens.join(" "));
        all_readers(ply.as_bytes());
    }
}
