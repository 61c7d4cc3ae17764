//! PLY: every format, other properties and elements skipped, errors that name the place.

use topograsp_cloud::ply::parse_ply;

const HEADER_TAIL: &str = "end_header\n";

fn header(format: &str, body: &str) -> String {
    format!(
        "ply\nformat {format} 1.0\ncomment made by a test\nobj_info nothing\n{body}{HEADER_TAIL}"
    )
}

/// A face element before the vertices, a list property inside the vertex, colours, doubles.
const BODY: &str = "element face 2\nproperty list uchar int vertex_indices\n\
                    element vertex 3\nproperty uchar red\nproperty double x\n\
                    property list uchar float extra\nproperty float y\nproperty double z\n\
                    property short intensity\nelement edge 1\nproperty int a\n";

const POINTS: [[f64; 3]; 3] = [[0.5, -0.25, 1.0], [0.1, 0.2, 0.3], [-1.5, 2.5, 1e-3]];

fn binary(big: bool) -> Vec<u8> {
    let fmt = if big {
        "binary_big_endian"
    } else {
        "binary_little_endian"
    };
    let mut b = header(fmt, BODY).into_bytes();
    macro_rules! put {
        ($v:expr) => {
            if big {
                b.extend_from_slice(&$v.to_be_bytes())
            } else {
                b.extend_from_slice(&$v.to_le_bytes())
            }
        };
    }
    for face in [[0i32, 1, 2], [2, 1, 0]] {
        b.push(3);
        for i in face {
            put!(i);
        }
    }
    for (k, p) in POINTS.iter().enumerate() {
        b.push(200);
        put!(p[0]);
        b.push(k as u8);
        for j in 0..k {
            put!(j as f32);
        }
        put!(p[1] as f32);
        put!(p[2]);
        put!(-7i16);
    }
    put!(42i32);
    b
}

fn ascii() -> String {
    let mut s = header("ascii", BODY);
    s.push_str("3 0 1 2\n3 2 1 0\n");
    for (k, p) in POINTS.iter().enumerate() {
        let extra: Vec<String> = (0..k).map(|j| j.to_string()).collect();
        s.push_str(&format!(
            "200 {} {k} {} {} {} -7\n",
            p[0],
            extra.join(" "),
            p[1],
            p[2]
        ));
    }
    s.push_str("42\n");
    s
}

fn expected() -> Vec<[f32; 3]> {
    POINTS
        .iter()
        .map(|p| [p[0] as f32, p[1] as f32, p[2] as f32])
        .collect()
}

#[test]
fn every_format_reads_the_vertices_and_skips_the_rest() {
    let a = parse_ply(ascii().as_bytes(), "a.ply").unwrap();
    assert_eq!(a.cloud.points, expected());
    for big in [false, true] {
        let b = parse_ply(&binary(big), "b.ply").unwrap();
        assert_eq!(b.cloud.points, expected(), "big endian: {big}");
        assert_eq!(b.dropped_non_finite, 0);
    }
}

#[test]
fn fixed_size_binary_vertices_and_non_finite_points() {
    let mut b = header(
        "binary_little_endian",
        "element vertex 3\nproperty float x\nproperty float y\nproperty float z\nproperty uchar alpha\n",
    )
    .into_bytes();
    for p in [
        [1.0f32, 2.0, 3.0],
        [f32::NAN, 0.0, 0.0],
        [4.0, 5.0, f32::INFINITY],
    ] {
        for v in p {
            b.extend_from_slice(&v.to_le_bytes());
        }
        b.push(9);
    }
    let r = parse_ply(&b, "f.ply").unwrap();
    assert_eq!(r.cloud.points, vec![[1.0, 2.0, 3.0]]);
    assert_eq!(r.dropped_non_finite, 2);
    // read_cloud picks PLY by extension, in any case.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("f.PLY");
    std::fs::write(&path, &b).unwrap();
    assert_eq!(topograsp_cloud::read_cloud(&path).unwrap().cloud.len(), 1);
}

fn error(bytes: &[u8]) -> String {
    parse_ply(bytes, "bad.ply").unwrap_err().to_string()
}

#[test]
fn truncated_binary_names_the_byte_offset() {
    let full = binary(false);
    let cut = full.len() - 4 - 2 - 8 - 4; // in the last vertex, just before its y
    let m = error(&full[..cut]);
    assert_eq!(
        m,
        format!(
            "bad.ply: byte offset {cut}: truncated data: vertex 2 of 3 needs 4 more bytes, found 0"
        )
    );
    let mut fixed = header(
        "binary_big_endian",
        "element vertex 2\nproperty float x\nproperty float y\nproperty float z\n",
    )
    .into_bytes();
    let start = fixed.len();
    fixed.extend_from_slice(&[0u8; 20]);
    assert_eq!(
        error(&fixed),
        format!(
            "bad.ply: byte offset {}: truncated data: vertex 1 of 2 needs 12 more bytes, found 8",
            start + 12
        )
    );
}

#[test]
fn ascii_errors_name_the_line() {
    let text = ascii().replace("200 0.1", "200 zero.1");
    let line = 1 + text.lines().position(|l| l.contains("zero.1")).unwrap();
    assert_eq!(
        error(text.as_bytes()),
        format!(
            "bad.ply: line {line}: \"zero.1\" is not a number: expected property x of vertex 1"
        )
    );
    let text = ascii();
    let cut = text.find("0.2 0.3").unwrap();
    let line = text[..cut].lines().count();
    assert_eq!(
        error(&text.as_bytes()[..cut]),
        format!("bad.ply: line {line}: truncated data: the file ends in vertex 1 of 3 (expected property y)")
    );
}

#[test]
fn header_errors() {
    let xyz = "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n";
    let cases = [
        ("PLY\n".to_string(), "bad.ply: line 1: expected the magic line \"ply\" at the start of a PLY file"),
        (header("binary_middle_endian", xyz), "bad.ply: line 2: unknown format \"binary_middle_endian\": expected ascii, binary_little_endian or binary_big_endian"),
        (header("ascii", "element vertex 1\nproperty float x\nproperty float y\n"), "bad.ply: line 5: element vertex has no scalar property z: expected x, y and z"),
        (header("ascii", "element face 1\nproperty list uchar int v\n"), "bad.ply: line 1: no \"element vertex\" line in the header"),
        (header("ascii", "element vertex 1\nproperty float128 x\n"), "bad.ply: line 6: property type \"float128\": expected char, uchar, short, ushort, int, uint, float or double"),
        (header("ascii", "element vertex many\n"), "bad.ply: line 5: element count \"many\": expected a whole number >= 0"),
        (header("ascii", "property float x\n"), "bad.ply: line 5: property before any element line"),
        (header("ascii", "element vertex 1\nproperty list float int v\n"), "bad.ply: line 6: list count type \"float\": expected an integer type"),
        (format!("ply\nformat ascii 1.0\n{xyz}"), "bad.ply: line 6: the header ends without an end_header line"),
        (format!("ply\n{xyz}end_header\n"), "bad.ply: line 6: no format line before end_header"),
        (header("ascii", "element vertex 1\nbogus line\n"), "bad.ply: line 6: unknown header line \"bogus line\": expected format, element, property, comment or end_header"),
    ];
    for (text, expected) in cases {
        assert_eq!(error(text.as_bytes()), expected, "{text:?}");
    }
}

#[test]
fn huge_counts_do_not_allocate_and_fail_cleanly() {
    let text = header(
        "binary_little_endian",
        "element vertex 4000000000000\nproperty float x\nproperty float y\nproperty float z\n",
    );
    let m = error(text.as_bytes());
    assert!(
        m.contains("truncated data: vertex 0 of 4000000000000 needs 12 more bytes, found 0"),
        "{m}"
    );
    let mut b = header("binary_little_endian", "element vertex 1\nproperty list uint float l\nproperty float x\nproperty float y\nproperty float z\n").into_bytes();
    b.extend_from_slice(&u32::MAX.to_le_bytes());
    let m = error(&b);
    assert!(m.contains("needs 17179869180 more bytes"), "{m}");
}

#[test]
fn ascii_floats_are_rounded_once_to_f32() {
    // Just above the midpoint between 1 and the next f32: rounding through f64 would land on
    // the midpoint and then (ties to even) on 1.0; correct rounding gives 1 + 2^-23.
    let v = "1.00000005960464477539062501";
    let up = 1.0 + f32::EPSILON;
    let ply = header(
        "ascii",
        "element vertex 1\nproperty float x\nproperty float y\nproperty double z\n",
    ) + &format!("{v} {v} {v}\n");
    let r = parse_ply(ply.as_bytes(), "r.ply").unwrap();
    // z is a double in the file: f64 first, then to f32 for the cloud.
    assert_eq!(r.cloud.points, vec![[up, up, 1.0]]);
    let pcd = format!("FIELDS x y z\nPOINTS 1\nDATA ascii\n{v} {v} {v}\n");
    let p = topograsp_cloud::pcd::parse_pcd(pcd.as_bytes(), "r.pcd").unwrap();
    assert_eq!(p.cloud.points, vec![[up, up, up]]);
}

#[test]
fn written_ply_reads_back_bit_for_bit_in_every_format() {
    use topograsp_cloud::ply::{encode_ply, write_ply, PlyFormat};
    use topograsp_cloud::Cloud;
    let mut points = vec![
        [0.0, -0.0, 1e-38],
        [f32::MAX, f32::MIN, 1.0e-45],
        [0.1, 1.0 / 3.0, -2.5],
    ];
    points.extend((0..500).map(|i| [i as f32 * 0.001_7, (i as f32).sin(), -(i as f32) / 7.0]));
    let cloud = Cloud::from_points(points);
    let dir = tempfile::tempdir().unwrap();
    for format in PlyFormat::ALL {
        let bytes = encode_ply(&cloud, format);
        let back = parse_ply(&bytes, "w.ply").unwrap();
        let same = back.cloud.len() == cloud.len()
            && back
                .cloud
                .points
                .iter()
                .zip(&cloud.points)
                .all(|(a, b)| (0..3).all(|k| a[k].to_bits() == b[k].to_bits()));
        assert!(same, "{format:?}");
        let path = dir.path().join(format!("w_{}.ply", format.keyword()));
        write_ply(&path, &cloud, format).unwrap();
        assert_eq!(topograsp_cloud::read_cloud(&path).unwrap().cloud, cloud);
    }
    assert!(String::from_utf8(encode_ply(&Cloud::from_points(vec![[0.5, 1.0, -2.0]]), PlyFormat::Ascii))
        .unwrap()
        .ends_with("element vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0.5 1 -2\n"));
}
