//! Every reader of the importer returns an error or a value on any input, never a panic
//! (the style guide's "every reader is a fuzz target"; there is no fuzz/ folder yet, so these
//! property tests stand in for it).

use proptest::prelude::*;
use topograsp_cloud::pcd::parse_pcd_full;
use topograsp_import::pixels::{pixel_cloud_of, PixelMapping};
use topograsp_import::rect::{parse_cornell, parse_jacquard, rotated_negatives, Corners};

fn cornellish() -> impl Strategy<Value = String> {
    prop::collection::vec(
        prop_oneof![
            Just("NaN".to_string()),
            Just("nan".to_string()),
            Just(" ".to_string()),
            Just("\n".to_string()),
            Just(";".to_string()),
            Just("1e308".to_string()),
            Just("-0".to_string()),
            (-1000.0f64..1000.0).prop_map(|v| v.to_string()),
            "[a-z0-9.;\\- ]{0,6}",
        ],
        0..40,
    )
    .prop_map(|v| v.join(""))
}

proptest! {
    #[test]
    fn rectangle_readers_never_panic(text in cornellish()) {
        let _ = parse_cornell(&text, "f.txt");
        if let Ok(entries) = parse_jacquard(&text, "g.txt") {
            let rects: Vec<_> = entries.iter().filter_map(|e| e.rect.as_ref().ok().copied()).collect();
            let _ = rotated_negatives(&rects);
            for r in &rects {
                let s = r.shape(Corners::PlateFirst);
                let _ = s.coordinates([0.0, 0.0]);
            }
        }
    }

    #[test]
    fn cornell_clouds_of_any_bytes_never_panic(
        body in prop::collection::vec(any::<u8>(), 0..200),
        index in prop::collection::vec(-5.0f64..400000.0, 0..5),
    ) {
        let mut text = String::from("FIELDS x y z rgb index\nSIZE 4 4 4 4 4\nTYPE F F F F U\n");
        text.push_str(&format!("POINTS {}\nDATA ascii\n", index.len()));
        for v in &index {
            text.push_str(&format!("1 2 3 0 {v}\n"));
        }
        for bytes in [text.into_bytes(), body] {
            if let Ok((pcd, _)) = parse_pcd_full(&bytes, "c.txt") {
                for m in [PixelMapping::cornell(), PixelMapping::Organised] {
                    let _ = pixel_cloud_of(&pcd, &m, 0.001, "c.txt");
                }
            }
        }
    }
}
