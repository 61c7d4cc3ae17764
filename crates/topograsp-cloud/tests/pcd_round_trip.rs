//! Random field layouts and random record bytes survive a write and read in every encoding.

use proptest::prelude::*;
use topograsp_cloud::pcd::{
    parse_pcd, parse_pcd_full, FieldKind, PcdCloud, PcdEncoding, PcdField, PcdHeader,
};

fn field_strategy() -> impl Strategy<Value = PcdField> {
    let kinds = prop_oneof![
        Just((FieldKind::Float, 4)),
        Just((FieldKind::Float, 8)),
        Just((FieldKind::Signed, 1)),
        Just((FieldKind::Signed, 2)),
        Just((FieldKind::Signed, 4)),
        Just((FieldKind::Signed, 8)),
        Just((FieldKind::Unsigned, 1)),
        Just((FieldKind::Unsigned, 2)),
        Just((FieldKind::Unsigned, 4)),
        Just((FieldKind::Unsigned, 8)),
    ];
    let names = prop_oneof![
        Just("rgb"),
        Just("rgba"),
        Just("intensity"),
        Just("_"),
        Just("normal")
    ];
    (names, kinds, 1usize..4).prop_map(|(name, (kind, size), count)| PcdField {
        name: name.to_string(),
        size,
        kind,
        count,
    })
}

fn cloud_strategy() -> impl Strategy<Value = PcdCloud> {
    (
        proptest::collection::vec(field_strategy(), 0..5),
        0usize..4,
        0usize..30,
        any::<u64>(),
    )
        .prop_map(|(mut fields, at, n, seed)| {
            let xyz: Vec<PcdField> = ["x", "y", "z"]
                .iter()
                .map(|a| PcdField::new(a, 4, FieldKind::Float))
                .collect();
            let at = at.min(fields.len());
            fields.splice(at..at, xyz);
            let header = PcdHeader::unorganized(fields, n, PcdEncoding::Binary);
            let mut s = seed | 1;
            let records = (0..n * header.point_size())
                .map(|_| {
                    s ^= s << 13;
                    s ^= s >> 7;
                    s ^= s << 17;
                    (s >> 24) as u8
                })
                .collect();
            PcdCloud { header, records }
        })
}

/// Equal, except that a NaN float (not a packed colour) read from ascii may change payload.
fn same_records(a: &PcdCloud, b: &[u8]) -> bool {
    let ps = a.header.point_size();
    let mut offsets = Vec::new();
    let mut o = 0;
    for f in &a.header.fields {
        for _ in 0..f.count {
            offsets.push((o, f));
            o += f.size;
        }
    }
    a.records
        .chunks_exact(ps.max(1))
        .zip(b.chunks_exact(ps.max(1)))
        .all(|(ra, rb)| {
            offsets.iter().all(|&(o, f)| {
                let (va, vb) = (&ra[o..o + f.size], &rb[o..o + f.size]);
                let packed = (f.name == "rgb" || f.name == "rgba") && f.size == 4;
                match (f.kind, f.size) {
                    (FieldKind::Float, 4) if !packed => {
                        let (x, y) = (
                            f32::from_le_bytes(va.try_into().unwrap()),
                            f32::from_le_bytes(vb.try_into().unwrap()),
                        );
                        x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan())
                    }
                    (FieldKind::Float, 8) => {
                        let (x, y) = (
                            f64::from_le_bytes(va.try_into().unwrap()),
                            f64::from_le_bytes(vb.try_into().unwrap()),
                        );
                        x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan())
                    }
                    _ => va == vb,
                }
            })
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 120, ..ProptestConfig::default() })]

    #[test]
    fn random_layouts_round_trip(pcd in cloud_strategy()) {
        let (xyz, dropped) = pcd.cloud();
        for enc in PcdEncoding::ALL {
            let bytes = pcd.encode(enc).unwrap();
            let (back, warnings) = parse_pcd_full(&bytes, "r.pcd").unwrap();
            prop_assert!(warnings.is_empty());
            prop_assert_eq!(&back.header.fields, &pcd.header.fields);
            if enc == PcdEncoding::Ascii {
                prop_assert_eq!(back.records.len(), pcd.records.len());
                prop_assert!(same_records(&pcd, &back.records), "{:?}", enc);
            } else {
                prop_assert_eq!(&back.records, &pcd.records);
            }
            let fast = parse_pcd(&bytes, "r.pcd").unwrap();
            prop_assert_eq!(&fast.cloud, &xyz);
            prop_assert_eq!(fast.dropped_non_finite, dropped);
        }
    }
}
