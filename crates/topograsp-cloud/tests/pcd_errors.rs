//! Every PCD error names the file, the place and what was expected.

use topograsp_cloud::pcd::{encode_pcd, parse_pcd, parse_pcd_full, PcdEncoding};
use topograsp_cloud::{Cloud, CloudError, Place};

fn error(bytes: &[u8]) -> CloudError {
    let e = parse_pcd(bytes, "bad.pcd").expect_err("expected an error");
    // The full reader reports the same problem.
    let full = parse_pcd_full(bytes, "bad.pcd").expect_err("expected an error");
    assert_eq!(e.to_string(), full.to_string());
    e
}

fn message(text: &str) -> String {
    error(text.as_bytes()).to_string()
}

const HEAD: &str = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nPOINTS 3\n";

#[test]
fn non_numeric_ascii_token_names_line_value_and_field() {
    let m = message(&format!("{HEAD}DATA ascii\n1 2 3\n4 abc 6\n7 8 9\n"));
    assert_eq!(
        m,
        "bad.pcd: line 8, value 2 (field y): \"abc\" is not a number: expected a number"
    );
    let e = error(format!("{HEAD}DATA ascii\n1 2 3\n4 5 6\n7 8 9,\n").as_bytes());
    assert_eq!(
        e.place(),
        Some(&Place::Field {
            line: 9,
            column: 3,
            name: "z".into()
        })
    );
}

#[test]
fn wrong_number_of_values_on_a_line() {
    assert_eq!(
        message(&format!("{HEAD}DATA ascii\n1 2 3\n4 5\n7 8 9\n")),
        "bad.pcd: line 8: 2 values on a data line: expected 3 (x y z)"
    );
    assert_eq!(
        message(&format!("{HEAD}DATA ascii\n1 2 3 4 5\n")),
        "bad.pcd: line 7: 5 values on a data line: expected 3 (x y z)"
    );
}

#[test]
fn points_larger_than_the_ascii_data() {
    assert_eq!(
        message(&format!("{HEAD}DATA ascii\n1 2 3\n4 5 6\n")),
        "bad.pcd: line 9: truncated data: POINTS is 3 but the data ends after 2 points"
    );
}

#[test]
fn width_times_height_mismatch_with_data_disagreeing_is_an_error() {
    let m = message("FIELDS x y z\nWIDTH 2\nHEIGHT 1\nPOINTS 3\nDATA ascii\n1 2 3\n4 5 6\n");
    assert!(m.contains("truncated data: POINTS is 3"), "{m}");
}

#[test]
fn truncated_binary_data_names_the_byte_offset() {
    let bytes = encode_pcd(
        &Cloud::from_points(vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]),
        PcdEncoding::Binary,
    );
    let cut = bytes.len() - 5;
    let start = bytes.len() - 24;
    let m = error(&bytes[..cut]).to_string();
    assert_eq!(
        m,
        format!(
            "bad.pcd: byte offset {cut}: truncated data: POINTS 2 x 12 bytes per point needs 24 \
             bytes after the header (from byte offset {start}), found 19 (1 whole points)"
        )
    );
}

#[test]
fn points_larger_than_binary_data_without_allocating_for_it() {
    let mut bytes = b"FIELDS x y z\nPOINTS 18446744073709551615\nDATA binary\n".to_vec();
    bytes.extend_from_slice(&[0u8; 24]);
    let m = error(&bytes).to_string();
    assert!(m.contains("byte offset 77: truncated data: POINTS 18446744073709551615 x 12 bytes per point needs more than 2^64 bytes"), "{m}");
    let mut bytes = b"FIELDS x y z\nPOINTS 4000000000\nDATA ascii\n".to_vec();
    bytes.extend_from_slice(b"1 2 3\n");
    assert!(error(&bytes)
        .to_string()
        .contains("POINTS is 4000000000 but the data ends after 1 points"));
}

#[test]
fn unknown_data_kind() {
    assert_eq!(
        message(&format!("{HEAD}DATA binary_zipped\n")),
        "bad.pcd: line 6: unknown DATA kind \"binary_zipped\": expected ascii, binary or binary_compressed"
    );
}

#[test]
fn missing_coordinate_field() {
    assert_eq!(
        message("FIELDS x y rgb\nPOINTS 1\nDATA ascii\n1 2 3\n"),
        "bad.pcd: line 1: FIELDS \"x y rgb\" has no z: expected fields x, y and z"
    );
    assert_eq!(
        message("FIELDS x y z\nCOUNT 1 2 1\nPOINTS 1\nDATA ascii\n1 2 3 4\n"),
        "bad.pcd: line 2: field y has COUNT 2: expected 1"
    );
}

fn compressed() -> Vec<u8> {
    let pts: Vec<[f32; 3]> = (0..200).map(|i| [i as f32, 0.5, -(i as f32)]).collect();
    encode_pcd(&Cloud::from_points(pts), PcdEncoding::BinaryCompressed)
}

fn data_start(bytes: &[u8]) -> usize {
    let key = b"DATA binary_compressed\n";
    bytes.windows(key.len()).position(|w| w == key).unwrap() + key.len()
}

#[test]
fn corrupt_lzf_names_the_byte_offset() {
    let mut bytes = compressed();
    let s = data_start(&bytes);
    // A back reference as the very first control byte points before the output start.
    bytes[s + 8] = 0xE0;
    bytes[s + 9] = 0x10;
    let m = error(&bytes).to_string();
    assert!(
        m.starts_with(&format!(
            "bad.pcd: byte offset {}: corrupt LZF data: back reference",
            s + 8
        )),
        "{m}"
    );
}

#[test]
fn compressed_sizes_are_checked_before_allocating() {
    let good = compressed();
    let s = data_start(&good);
    let mut raw_wrong = good.clone();
    raw_wrong[s + 4..s + 8].copy_from_slice(&u32::MAX.to_le_bytes());
    assert_eq!(
        error(&raw_wrong).to_string(),
        format!(
            "bad.pcd: byte offset {}: raw size 4294967295 differs from POINTS 200 x 12 bytes per \
             point = 2400: expected them equal",
            s + 4
        )
    );
    let mut comp_wrong = good.clone();
    comp_wrong[s..s + 4].copy_from_slice(&1_000_000u32.to_le_bytes());
    let m = error(&comp_wrong).to_string();
    assert!(
        m.contains("truncated data: compressed size 1000000 but only"),
        "{m}"
    );
    let m = error(&good[..s + 5]).to_string();
    assert!(
        m.contains(&format!(
            "byte offset {}: truncated data: expected 8 bytes",
            s + 5
        )),
        "{m}"
    );
    // A huge POINTS with a matching raw size but a 10-byte stream: rejected without allocating.
    let mut bytes = b"FIELDS x y z\nPOINTS 300000000\nDATA binary_compressed\n".to_vec();
    bytes.extend_from_slice(&10u32.to_le_bytes());
    bytes.extend_from_slice(&3_600_000_000u32.to_le_bytes());
    bytes.extend_from_slice(&[0u8; 10]);
    let m = error(&bytes).to_string();
    assert!(
        m.contains("corrupt LZF data: raw size 3600000000 cannot come from 10 compressed bytes"),
        "{m}"
    );
}

#[test]
fn header_errors_name_the_line_and_value() {
    let cases = [
        ("FIELDS x y z\nSIZE 4 4\nPOINTS 1\nDATA ascii\n", "bad.pcd: line 2: SIZE has 2 values: expected 3, one per field of FIELDS (line 1)"),
        ("FIELDS x y z\nSIZE 4 3 4\nPOINTS 1\nDATA ascii\n", "bad.pcd: line 2, value 2 (field y): SIZE \"3\": expected 1, 2, 4 or 8"),
        ("FIELDS x y z\nTYPE F Q F\nPOINTS 1\nDATA ascii\n", "bad.pcd: line 2, value 2 (field y): TYPE \"Q\": expected I, U or F"),
        ("FIELDS x y z\nSIZE 4 4 2\nTYPE F F F\nPOINTS 1\nDATA ascii\n", "bad.pcd: line 2, value 3 (field z): TYPE F with SIZE 2: expected SIZE 4 or 8 for floats"),
        ("FIELDS x y z\nCOUNT 1 0 1\nPOINTS 1\nDATA ascii\n", "bad.pcd: line 2, value 2 (field y): COUNT \"0\": expected a whole number >= 1"),
        ("FIELDS x y z\nPOINTS -4\nDATA ascii\n", "bad.pcd: line 2: POINTS is \"-4\": expected a whole number >= 0"),
        ("FIELDS x y z\nWIDTH 2 3\nDATA ascii\n", "bad.pcd: line 2: WIDTH has 2 values: expected 1"),
        ("FIELDS x y z\nVIEWPOINT 0 0 0 1 0 0\nPOINTS 1\nDATA ascii\n", "bad.pcd: line 2: VIEWPOINT has 6 values: expected 7 (tx ty tz qw qx qy qz)"),
        ("FIELDS x y z\nPOINTS 1\nPOINTS 1\nDATA ascii\n", "bad.pcd: line 3: a second POINTS line: expected each header line once"),
        ("FIELDS x y z\nPOINTS 1\n", "bad.pcd: line 2: the header ends without a DATA line (expected DATA ascii, binary or binary_compressed)"),
        ("POINTS 1\nDATA ascii\n1 2 3\n", "bad.pcd: line 1: no FIELDS line before DATA: expected e.g. FIELDS x y z"),
        ("FIELDS x y z\nDATA ascii\n", "bad.pcd: line 1: no POINTS and no WIDTH line before DATA: expected POINTS N"),
        ("FIELDS\nPOINTS 1\nDATA ascii\n", "bad.pcd: line 1: FIELDS names no field: expected e.g. FIELDS x y z"),
    ];
    for (text, expected) in cases {
        assert_eq!(message(text), expected, "{text:?}");
    }
}

#[test]
fn unknown_header_lines_are_warnings_then_an_error() {
    let a = parse_pcd(
        b"FIELDS x y z\nFROBNICATE 3\nPOINTS 1\nDATA ascii\n1 2 3\n",
        "odd.pcd",
    )
    .unwrap();
    assert_eq!(
        a.warnings,
        vec!["odd.pcd: line 2: unknown header line \"FROBNICATE\" ignored".to_string()]
    );
    let junk = "hello world\n".repeat(40);
    assert!(message(&junk)
        .contains("line 17: 17 unknown header lines: this does not look like a PCD file"));
    let binary = [0xFFu8, 0xFE, 0x00, b'\n'];
    assert_eq!(
        error(&binary).to_string(),
        "bad.pcd: line 1: bytes that are not text at byte offset 0: expected a PCD header line"
    );
}

#[test]
fn integer_fields_reject_out_of_range_ascii() {
    let text = "FIELDS x y z label\nSIZE 4 4 4 1\nTYPE F F F U\nPOINTS 1\nDATA ascii\n1 2 3 300\n";
    let e = parse_pcd_full(text.as_bytes(), "bad.pcd").unwrap_err();
    let expected = "bad.pcd: line 6, value 4 (field label): \"300\" is out of range: expected an integer of TYPE U SIZE 1";
    assert_eq!(e.to_string(), expected);
    // The fast x, y, z reader checks the same (issue 16: it used to take any number).
    let e = parse_pcd(text.as_bytes(), "bad.pcd").unwrap_err();
    assert_eq!(e.to_string(), expected);
}

/// Issue 16: the fast x, y, z reader refused nothing its TYPE forbids in ascii data; now it
/// refuses what the full reader refuses, with the same message, and takes what it takes.
#[test]
fn issue16_fast_ascii_reader_checks_every_value_against_its_type() {
    let cases = [
        // a coordinate of an integer type with a fraction, or out of its range
        ("FIELDS x y z\nSIZE 4 4 2\nTYPE F F I\nPOINTS 1\nDATA ascii\n1 2 3.5\n",
         "bad.pcd: line 6, value 3 (field z): \"3.5\" is not an integer: expected an integer of TYPE I SIZE 2"),
        ("FIELDS x y z\nSIZE 4 4 2\nTYPE F F I\nPOINTS 1\nDATA ascii\n1 2 40000\n",
         "bad.pcd: line 6, value 3 (field z): \"40000\" is out of range: expected an integer of TYPE I SIZE 2"),
        ("FIELDS x y z\nSIZE 1 4 4\nTYPE U F F\nPOINTS 1\nDATA ascii\n-1 2 3\n",
         "bad.pcd: line 6, value 1 (field x): \"-1\" is out of range: expected an integer of TYPE U SIZE 1"),
        // another field of an integer type
        ("FIELDS x y z ring\nSIZE 4 4 4 2\nTYPE F F F U\nPOINTS 1\nDATA ascii\n1 2 3 nan\n",
         "bad.pcd: line 6, value 4 (field ring): \"nan\" is not an integer: expected an integer of TYPE U SIZE 2"),
        ("FIELDS x y z ring\nSIZE 4 4 4 2\nTYPE F F F U\nPOINTS 1\nDATA ascii\n1 2 3 x7\n",
         "bad.pcd: line 6, value 4 (field ring): \"x7\" is not a number: expected an integer of TYPE U SIZE 2"),
        // a packed colour's bits beyond 32
        ("FIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nPOINTS 1\nDATA ascii\n1 2 3 4294967296\n",
         "bad.pcd: line 6, value 4 (field rgb): \"4294967296\" is out of range: expected the 32 bits of a packed colour"),
    ];
    for (text, expected) in cases {
        let full = parse_pcd_full(text.as_bytes(), "bad.pcd").unwrap_err();
        assert_eq!(full.to_string(), expected, "{text}");
        let fast = parse_pcd(text.as_bytes(), "bad.pcd").unwrap_err();
        assert_eq!(fast.to_string(), expected, "{text}");
    }
    // what the types allow, both read, to the same points (integral floats such as 1e3 too)
    let text = "FIELDS x y z ring\nSIZE 2 1 8 2\nTYPE I U I U\nPOINTS 2\nDATA ascii\n\
                -32768 255 -9007199254740993 65535\n1e3 0 3.0 0\n";
    let fast = parse_pcd(text.as_bytes(), "ok.pcd").unwrap();
    assert_eq!(
        fast.cloud.points,
        vec![
            [-32768.0, 255.0, -9007199254740993i64 as f32],
            [1000.0, 0.0, 3.0]
        ]
    );
    let (full, _) = parse_pcd_full(text.as_bytes(), "ok.pcd").unwrap();
    assert_eq!(full.cloud().0, fast.cloud);
}

#[test]
fn file_level_errors() {
    let dir = tempfile::tempdir().unwrap();
    let e = topograsp_cloud::read_cloud(&dir.path().join("cloud.xyz")).unwrap_err();
    assert!(
        e.to_string()
            .ends_with("cloud.xyz: unknown point cloud extension \"xyz\": expected .pcd or .ply"),
        "{e}"
    );
    let missing = dir.path().join("missing.pcd");
    let e = topograsp_cloud::read_cloud(&missing).unwrap_err();
    assert!(
        e.to_string()
            .starts_with(&format!("{}: cannot read: ", missing.display())),
        "{e}"
    );
}

#[test]
fn absurd_counts_fail_without_allocating_per_value() {
    let text = "FIELDS x y z pad\nCOUNT 1 1 1 1000000000000\nSIZE 4 4 4 1\nTYPE F F F U\nPOINTS 1\nDATA ascii\n1 2 3 4\n";
    assert_eq!(
        message(text),
        "bad.pcd: line 7: truncated data: a point has 1000000000003 values but only 8 bytes follow the header"
    );
    // With no points there is nothing to read, whatever the counts.
    let empty = "FIELDS x y z pad\nCOUNT 1 1 1 1000000000000\nSIZE 4 4 4 1\nTYPE F F F U\nPOINTS 0\nDATA ascii\n";
    assert!(parse_pcd(empty.as_bytes(), "e.pcd")
        .unwrap()
        .cloud
        .is_empty());
    let binary = empty.replace("ascii", "binary");
    assert!(parse_pcd(binary.as_bytes(), "e.pcd")
        .unwrap()
        .cloud
        .is_empty());
}
