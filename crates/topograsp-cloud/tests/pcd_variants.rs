//! Every PCD header variant the reader accepts, in every encoding where it matters.

use topograsp_cloud::pcd::{
    parse_pcd, parse_pcd_full, FieldKind, PcdCloud, PcdEncoding, PcdField, PcdHeader,
};
use topograsp_cloud::Cloud;

fn parse(text: &str) -> topograsp_cloud::LoadedCloud {
    parse_pcd(text.as_bytes(), "t.pcd").unwrap_or_else(|e| panic!("{e}"))
}

const TWO: &str = "1 2 3\n4 5 6\n";

#[test]
fn version_is_optional_and_lines_come_in_any_order() {
    let a = parse(&format!(
        "POINTS 2\nTYPE F F F\nFIELDS x y z\nHEIGHT 1\nCOUNT 1 1 1\nWIDTH 2\nSIZE 4 4 4\nDATA ascii\n{TWO}"
    ));
    assert_eq!(a.cloud.points, vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]);
    assert!(a.warnings.is_empty());
    let (full, _) = parse_pcd_full(
        format!("VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nDATA ascii\n{TWO}")
            .as_bytes(),
        "t.pcd",
    )
    .unwrap();
    assert_eq!(full.header.version.as_deref(), Some(".7"));
    assert_eq!(full.header.width, 2);
    assert_eq!(full.header.height, 1);
}

#[test]
fn spaces_tabs_crlf_comments_and_case() {
    let text = "# .PCD v.7 - Point Cloud Data file format\r\n\r\n  VERSION   0.7 \r\n\
                FIELDS\tx  y\t z\r\n# a comment between lines\r\nSIZE 4  4 4\r\nTYPE F F F\r\n\
                COUNT 1 1 1\r\nWIDTH   2\r\nHEIGHT 1\r\nviewpoint 0 0 0 1 0 0 0\r\nPOINTS 2\r\n\
                DATA Ascii\r\n  1\t 2   3 \r\n\r\n# comment in the data\r\n4 5 6\r\n";
    let a = parse(text);
    assert_eq!(a.cloud.points, vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]);
}

#[test]
fn columns_is_accepted_for_fields_and_defaults_apply() {
    // No SIZE, TYPE or COUNT: PCL's defaults (4-byte floats, one element).
    let a = parse(&format!("COLUMNS x y z\nPOINTS 2\nDATA ascii\n{TWO}"));
    assert_eq!(a.cloud.len(), 2);
}

#[test]
fn width_and_height_without_points_and_the_viewpoint() {
    let text = "FIELDS x y z\nWIDTH 2\nHEIGHT 2\nVIEWPOINT 1 2 3 0 1 0 0\nDATA ascii\n\
                1 2 3\n4 5 6\n7 8 9\n10 11 12\n";
    let (full, warnings) = parse_pcd_full(text.as_bytes(), "t.pcd").unwrap();
    assert!(warnings.is_empty());
    assert_eq!(
        (full.header.width, full.header.height, full.header.points),
        (2, 2, 4)
    );
    assert_eq!(full.header.viewpoint, [1.0, 2.0, 3.0, 0.0, 1.0, 0.0, 0.0]);
    // Organized clouds keep WIDTH, HEIGHT and VIEWPOINT when written back.
    for enc in PcdEncoding::ALL {
        let (back, _) = parse_pcd_full(&full.encode(enc).unwrap(), "b.pcd").unwrap();
        assert_eq!(back.header.viewpoint, full.header.viewpoint);
        assert_eq!((back.header.width, back.header.height), (2, 2));
        assert_eq!(back.records, full.records);
    }
}

#[test]
fn width_times_height_differing_from_points_is_a_warning_when_the_data_agrees() {
    let a = parse(&format!(
        "FIELDS x y z\nWIDTH 3\nHEIGHT 1\nPOINTS 2\nDATA ascii\n{TWO}"
    ));
    assert_eq!(a.cloud.len(), 2);
    assert_eq!(
        a.warnings,
        vec!["t.pcd: WIDTH 3 x HEIGHT 1 = 3 differs from POINTS 2; using POINTS".to_string()]
    );
}

#[test]
fn non_finite_points_are_dropped_and_counted() {
    let text =
        "FIELDS x y z\nPOINTS 5\nDATA ascii\n1 2 3\nnan nan nan\n4 inf 6\n7 8 -inf\n9 10 11\n";
    let a = parse(text);
    assert_eq!(a.cloud.points, vec![[1.0, 2.0, 3.0], [9.0, 10.0, 11.0]]);
    assert_eq!(a.dropped_non_finite, 3);
    // The same through the binary encodings (NaN and inf bits in the records).
    let (full, _) = parse_pcd_full(text.as_bytes(), "t.pcd").unwrap();
    for enc in [PcdEncoding::Binary, PcdEncoding::BinaryCompressed] {
        let b = parse_pcd(&full.encode(enc).unwrap(), "b.pcd").unwrap();
        assert_eq!(b.cloud, a.cloud);
        assert_eq!(b.dropped_non_finite, 3);
    }
}

/// A header with every kind of extra field: packed rgb float, rgba U4, intensity, normals
/// with COUNT 3, padding, 1/2/8-byte integers, an 8-byte float, x/y/z not first.
fn rich_header(points: usize) -> PcdHeader {
    let f = |name: &str, size, kind, count| PcdField {
        name: name.to_string(),
        size,
        kind,
        count,
    };
    PcdHeader::unorganized(
        vec![
            f("rgb", 4, FieldKind::Float, 1),
            f("x", 4, FieldKind::Float, 1),
            f("_", 1, FieldKind::Unsigned, 3),
            f("y", 4, FieldKind::Float, 1),
            f("intensity", 8, FieldKind::Float, 1),
            f("z", 4, FieldKind::Float, 1),
            f("normal", 4, FieldKind::Float, 3),
            f("rgba", 4, FieldKind::Unsigned, 1),
            f("label", 2, FieldKind::Signed, 1),
            f("ring", 1, FieldKind::Signed, 1),
            f("stamp", 8, FieldKind::Unsigned, 1),
            f("id", 8, FieldKind::Signed, 1),
        ],
        points,
        PcdEncoding::Binary,
    )
}

fn rich_cloud(n: usize) -> PcdCloud {
    let header = rich_header(n);
    let mut records = Vec::new();
    for i in 0..n {
        let t = i as f32;
        // A packed colour whose float value is a NaN: must survive every encoding bit for bit.
        records.extend_from_slice(&(0xFF80_0001u32 + i as u32).to_le_bytes());
        records.extend_from_slice(&(0.1 * t - 1.0).to_le_bytes());
        records.extend_from_slice(&[i as u8, 255, 0]);
        records.extend_from_slice(&(t.sin()).to_le_bytes());
        records.extend_from_slice(&(1.0 / 3.0 + i as f64).to_le_bytes());
        records.extend_from_slice(&(1e-7 * t).to_le_bytes());
        for k in 0..3 {
            records.extend_from_slice(&((k as f32 - t) / 7.0).to_le_bytes());
        }
        records.extend_from_slice(&(0xDEAD_BEEFu32 ^ i as u32).to_le_bytes());
        records.extend_from_slice(&(-300i16 + i as i16).to_le_bytes());
        records.extend_from_slice(&(-(i as i8)).to_le_bytes());
        records.extend_from_slice(&(u64::MAX - i as u64).to_le_bytes());
        records.extend_from_slice(&(i64::MIN + i as i64).to_le_bytes());
    }
    PcdCloud { header, records }
}

#[test]
fn extra_fields_round_trip_exactly_in_every_encoding() {
    let pcd = rich_cloud(50);
    let (cloud, dropped) = pcd.cloud();
    assert_eq!(dropped, 0);
    assert_eq!(cloud.points[3], [0.1 * 3.0 - 1.0, 3f32.sin(), 3e-7]);
    for enc in PcdEncoding::ALL {
        let bytes = pcd.encode(enc).unwrap();
        let (back, warnings) = parse_pcd_full(&bytes, "rich.pcd").unwrap();
        assert!(warnings.is_empty(), "{enc:?} {warnings:?}");
        assert_eq!(back.header.fields, pcd.header.fields, "{enc:?}");
        assert_eq!(back.header.encoding, enc);
        assert_eq!(back.records, pcd.records, "{enc:?}");
        let fast = parse_pcd(&bytes, "rich.pcd").unwrap();
        assert_eq!(fast.cloud, cloud, "{enc:?}");
    }
}

#[test]
fn field_values_reads_any_type() {
    let pcd = rich_cloud(4);
    assert_eq!(
        pcd.field_values("label", 0).unwrap(),
        vec![-300.0, -299.0, -298.0, -297.0]
    );
    assert_eq!(
        pcd.field_values("normal", 2).unwrap()[1],
        ((2.0f32 - 1.0) / 7.0) as f64
    );
    assert_eq!(pcd.field_values("_", 1).unwrap(), vec![255.0; 4]);
    assert!(pcd.field_values("normal", 3).is_none());
    assert!(pcd.field_values("nope", 0).is_none());
}

#[test]
fn ascii_packed_rgb_is_the_integer_of_its_bits_like_pcl() {
    // PCL writes rgb as the unsigned integer of the float's bits.
    let text = "FIELDS x y z rgb\nSIZE 4 4 4 4\nTYPE F F F F\nPOINTS 2\nDATA ascii\n\
                1 2 3 4278190335\n4 5 6 1.5\n";
    let (full, _) = parse_pcd_full(text.as_bytes(), "t.pcd").unwrap();
    let rgb = &full.records[12..16];
    assert_eq!(u32::from_le_bytes(rgb.try_into().unwrap()), 4_278_190_335);
    assert_eq!(full.field_values("rgb", 0).unwrap()[1], 1.5);
    let ascii = String::from_utf8(full.encode(PcdEncoding::Ascii).unwrap()).unwrap();
    assert!(
        ascii.ends_with("DATA ascii\n1 2 3 4278190335\n4 5 6 1069547520\n"),
        "{ascii}"
    );
}

#[test]
fn coordinates_of_other_types_are_converted() {
    let text =
        "FIELDS x y z\nSIZE 8 2 1\nTYPE F I U\nPOINTS 2\nDATA ascii\n0.5 -3 200\n-1e-3 7 0\n";
    let a = parse(text);
    assert_eq!(a.cloud.points, vec![[0.5, -3.0, 200.0], [-1e-3, 7.0, 0.0]]);
    let (full, _) = parse_pcd_full(text.as_bytes(), "t.pcd").unwrap();
    for enc in PcdEncoding::ALL {
        let back = parse_pcd(&full.encode(enc).unwrap(), "b.pcd").unwrap();
        assert_eq!(back.cloud, a.cloud, "{enc:?}");
    }
}

#[test]
fn generated_cloud_reads_back_bit_for_bit_in_every_encoding() {
    // Awkward values: tiny, huge, negative zero, subnormal, many digits.
    let mut points = vec![
        [0.0, -0.0, 1e-38],
        [f32::MAX, f32::MIN, f32::MIN_POSITIVE],
        [1.0e-45, -3.4e38, 0.1],
        [1.0 / 3.0, -2.0 / 3.0, 123_456.79],
    ];
    let mut s = 0x2545_F491u32;
    for _ in 0..2000 {
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 17;
            s ^= s << 5;
            f32::from_bits(s)
        };
        let p = [next(), next(), next()];
        if p.iter().all(|v| v.is_finite()) {
            points.push(p);
        }
    }
    let cloud = Cloud::from_points(points);
    let dir = tempfile::tempdir().unwrap();
    for enc in PcdEncoding::ALL {
        let path = dir.path().join(format!("c_{}.PCD", enc.keyword()));
        topograsp_cloud::pcd::write_pcd(&path, &cloud, enc).unwrap();
        let back = topograsp_cloud::read_cloud(&path).unwrap();
        assert_eq!(back.dropped_non_finite, 0);
        assert!(back.warnings.is_empty());
        let same = back
            .cloud
            .points
            .iter()
            .zip(&cloud.points)
            .all(|(a, b)| (0..3).all(|k| a[k].to_bits() == b[k].to_bits()));
        assert!(same && back.cloud.len() == cloud.len(), "{enc:?}");
    }
}

#[test]
fn binary_trailing_bytes_are_a_warning_and_compressed_trailing_bytes_are_fine() {
    let cloud = Cloud::from_points(vec![[1.0, 2.0, 3.0]]);
    let mut bin = topograsp_cloud::pcd::encode_pcd(&cloud, PcdEncoding::Binary);
    let header_len = bin.len() - 12;
    bin.extend_from_slice(b"\n\n");
    let a = parse_pcd(&bin, "t.pcd").unwrap();
    assert_eq!(a.cloud, cloud);
    assert_eq!(
        a.warnings,
        vec![format!(
            "t.pcd: byte offset {}: 2 bytes after the last of POINTS 1 points ignored",
            header_len + 12
        )]
    );
    let mut comp = topograsp_cloud::pcd::encode_pcd(&cloud, PcdEncoding::BinaryCompressed);
    comp.extend_from_slice(&[0u8; 100]);
    let b = parse_pcd(&comp, "t.pcd").unwrap();
    assert_eq!(b.cloud, cloud);
    assert!(b.warnings.is_empty());
}

#[test]
fn empty_clouds_in_every_encoding() {
    for enc in PcdEncoding::ALL {
        let bytes = topograsp_cloud::pcd::encode_pcd(&Cloud::default(), enc);
        assert!(
            parse_pcd(&bytes, "e.pcd").unwrap().cloud.is_empty(),
            "{enc:?}"
        );
    }
}

#[test]
fn the_written_header_is_pcl_s() {
    let bytes = topograsp_cloud::pcd::encode_pcd(
        &Cloud::from_points(vec![[0.25, -1.5, 2.0]]),
        PcdEncoding::Ascii,
    );
    assert_eq!(
        String::from_utf8(bytes).unwrap(),
        "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\n\
         TYPE F F F\nCOUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\n\
         DATA ascii\n0.25 -1.5 2\n"
    );
}

#[test]
fn ascii_number_spellings() {
    let text = "FIELDS x y z\nPOINTS 3\nDATA ascii\n+1.5 .5 5.\n1e-3 -2E+2 1.0e+38\n0 -0 00012\n";
    let a = parse(text);
    assert_eq!(
        a.cloud.points,
        vec![[1.5, 0.5, 5.0], [1e-3, -200.0, 1e38], [0.0, -0.0, 12.0]]
    );
    let text = "FIELDS x y z\nPOINTS 3\nDATA ascii\nNaN 1 2\n-inf 1 2\n1 Infinity 2\n";
    let b = parse(text);
    assert_eq!((b.cloud.len(), b.dropped_non_finite), (0, 3));
    for bad in ["1.5.2", "--1", "0x1A", "1e", "1,5", "e5", "-"] {
        let text = format!("FIELDS x y z\nPOINTS 1\nDATA ascii\n1 {bad} 2\n");
        let e = parse_pcd(text.as_bytes(), "t.pcd").unwrap_err().to_string();
        assert_eq!(
            e,
            format!("t.pcd: line 4, value 2 (field y): {bad:?} is not a number: expected a number")
        );
    }
}

#[test]
fn full_files_are_written_atomically_and_read_back() {
    use topograsp_cloud::pcd::{read_pcd_full, write_pcd_full};
    let dir = tempfile::tempdir().unwrap();
    let pcd = rich_cloud(7);
    let path = dir.path().join("new/sub/rich.pcd");
    write_pcd_full(&path, &pcd, PcdEncoding::BinaryCompressed).unwrap();
    let (back, warnings) = read_pcd_full(&path).unwrap();
    assert!(warnings.is_empty());
    assert_eq!(back.records, pcd.records);
    assert_eq!(back.header.encoding, PcdEncoding::BinaryCompressed);
    // Writing over a folder fails with the path named, and leaves no temporary file behind.
    let e = write_pcd_full(dir.path(), &pcd, PcdEncoding::Binary).unwrap_err();
    assert!(
        e.to_string()
            .starts_with(&format!("{}: cannot write: ", dir.path().display())),
        "{e}"
    );
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("new")]);
    // A PcdCloud whose records do not match its header is refused, not written short.
    let mut short = pcd.clone();
    short.records.pop();
    let e = short.encode(PcdEncoding::Ascii).unwrap_err();
    assert!(
        e.to_string()
            .contains("the records hold 433 bytes: expected POINTS 7 x 62 bytes per point"),
        "{e}"
    );
}
