//! Hand-built clouds with exact expected points, and every way a cloud can be malformed.

use super::*;

fn field(name: &str, offset: u32, datatype: u8) -> PointField {
    PointField {
        name: name.into(),
        offset,
        datatype,
        count: 1,
    }
}

fn xyz12() -> PointCloud2 {
    encode_xyz(
        &[[0.5, -0.25, 0.125], [1.0, 2.0, 3.0]],
        Header {
            frame_id: "base_link".into(),
            ..Header::default()
        },
    )
}

#[test]
fn float32_xyz_round_trips() {
    let msg = xyz12();
    assert_eq!(msg.data.len(), 24);
    assert_eq!(msg.data[..4], 0.5f32.to_le_bytes());
    let got = decode_xyz(&msg).unwrap();
    assert_eq!(got.points, vec![[0.5, -0.25, 0.125], [1.0, 2.0, 3.0]]);
    assert_eq!(got.dropped_non_finite, 0);
}

/// Big-endian float64 fields in the order z, y, x after an rgb channel, 32-byte points, an
/// organised 2 x 2 cloud whose rows carry 8 bytes of padding, one NaN point.
#[test]
fn any_layout_endianness_organised_with_nan() {
    let pts: [[f64; 3]; 4] = [
        [0.1, 0.2, 0.3],
        [f64::NAN, 1.0, 1.0],
        [-1.5, 2.5, -3.5],
        [4.0, 5.0, 6.0],
    ];
    let mut data = Vec::new();
    for row in pts.chunks(2) {
        for p in row {
            data.extend_from_slice(&[9, 9, 9, 9]); // rgb
            data.extend_from_slice(&p[2].to_be_bytes());
            data.extend_from_slice(&p[1].to_be_bytes());
            data.extend_from_slice(&p[0].to_be_bytes());
            data.extend_from_slice(&[0; 4]); // padding inside the point
        }
        data.extend_from_slice(&[7; 8]); // padding at the end of the row
    }
    let msg = PointCloud2 {
        height: 2,
        width: 2,
        fields: vec![
            field("rgb", 0, PointField::UINT32),
            field("z", 4, PointField::FLOAT64),
            field("y", 12, PointField::FLOAT64),
            field("x", 20, PointField::FLOAT64),
        ],
        is_bigendian: true,
        point_step: 32,
        row_step: 72,
        data,
        is_dense: true, // wrong on purpose: NaN points are dropped whatever it says
        ..PointCloud2::default()
    };
    let got = decode_xyz(&msg).unwrap();
    assert_eq!(
        got.points,
        vec![
            [0.1f64 as f32, 0.2f64 as f32, 0.3f64 as f32],
            [-1.5, 2.5, -3.5],
            [4.0, 5.0, 6.0]
        ]
    );
    assert_eq!(got.dropped_non_finite, 1);
}

#[test]
fn integer_channels_are_read_as_numbers() {
    // int16 x, uint8 y, int8 z: little-endian, 4-byte points.
    let mut data = Vec::new();
    data.extend_from_slice(&(-300i16).to_le_bytes());
    data.push(200);
    data.push((-5i8) as u8);
    let msg = PointCloud2 {
        height: 1,
        width: 1,
        fields: vec![
            field("x", 0, PointField::INT16),
            field("y", 2, PointField::UINT8),
            field("z", 3, PointField::INT8),
        ],
        point_step: 4,
        row_step: 4,
        data,
        ..PointCloud2::default()
    };
    assert_eq!(
        decode_xyz(&msg).unwrap().points,
        vec![[-300.0, 200.0, -5.0]]
    );
}

fn err(msg: &PointCloud2) -> String {
    decode_xyz(msg).unwrap_err().to_string()
}

#[test]
fn malformed_clouds_are_errors_naming_the_field() {
    let mut m = xyz12();
    m.fields.truncate(2);
    assert_eq!(
        err(&m),
        "PointCloud2.fields has no \"z\" field (fields: x, y): expected x, y and z"
    );

    let mut m = xyz12();
    m.fields.clear();
    assert_eq!(
        err(&m),
        "PointCloud2.fields has no \"x\" field (fields: none): expected x, y and z"
    );

    let mut m = xyz12();
    m.data.truncate(23);
    assert_eq!(
        err(&m),
        "PointCloud2.data: 23 bytes, but row_step 24 x height 1 = 24 are claimed (truncated cloud)"
    );

    let mut m = xyz12();
    m.width = 0;
    assert_eq!(
        err(&m),
        "PointCloud2 has no usable point: width 0 x height 1 = 0 points"
    );

    let mut m = xyz12();
    m.fields[1].datatype = 9;
    assert_eq!(
        err(&m),
        "PointCloud2.fields[1] (\"y\"): datatype 9: expected 1..=8 (INT8, UINT8, INT16, UINT16, \
         INT32, UINT32, FLOAT32, FLOAT64)"
    );

    let mut m = xyz12();
    m.fields[2].offset = 10;
    assert_eq!(
        err(&m),
        "PointCloud2.fields[2] (\"z\"): offset 10 + 4 bytes runs past point_step 12"
    );

    let mut m = xyz12();
    m.fields[0].count = 0;
    assert_eq!(
        err(&m),
        "PointCloud2.fields[0] (\"x\"): count 0: expected at least 1 value"
    );

    let mut m = xyz12();
    m.row_step = 20;
    assert_eq!(
        err(&m),
        "PointCloud2.row_step: 20 is less than width 2 x point_step 12 = 24"
    );

    let mut m = xyz12();
    m.point_step = 0;
    assert_eq!(
        err(&m),
        "PointCloud2.point_step: 0: expected the bytes of one point"
    );

    let m = encode_xyz(
        &[[f32::NAN, 0.0, 0.0], [0.0, f32::INFINITY, 0.0]],
        Header::default(),
    );
    assert!(!m.is_dense);
    assert_eq!(
        err(&m),
        "PointCloud2 has no usable point: all 2 points have a NaN or infinite coordinate"
    );
}

/// A header claiming 4 billion points over 24 bytes of data is refused before allocating.
#[test]
fn huge_claims_are_refused_before_allocating() {
    let mut m = xyz12();
    m.width = u32::MAX;
    m.height = u32::MAX;
    m.row_step = u32::MAX;
    assert!(err(&m).starts_with("PointCloud2.row_step: 4294967295 is less than width"));
    m.point_step = 1;
    m.fields = vec![
        field("x", 0, PointField::UINT8),
        field("y", 0, PointField::UINT8),
        field("z", 0, PointField::UINT8),
    ];
    assert_eq!(
        err(&m),
        "PointCloud2.data: 24 bytes, but row_step 4294967295 x height 4294967295 = \
         18446744065119617025 are claimed (truncated cloud)"
    );
}
