//! The mask pictures in docs/features.md are what the code computes.

use std::path::Path;

use topograsp_features::circles::ascii_mask;
use topograsp_features::{parse_spec, Family, FeatureDef, Region};

fn picture(regions: &[Region], shaf: bool) -> String {
    let mut s = String::new();
    for i in 0..14u8 {
        let row: Vec<String> = (0..14u8)
            .map(|j| {
                let inside = |r: &Region| r.x1 <= i && i <= r.x2 && r.y1 <= j && j <= r.y2;
                if shaf {
                    match regions.iter().position(inside) {
                        Some(k) => (k + 1).to_string(),
                        None => ".".into(),
                    }
                } else if regions.iter().any(inside) {
                    let w: f64 = regions.iter().filter(|r| inside(r)).map(|r| r.weight).sum();
                    if w > 0.0 {
                        "+"
                    } else if w < 0.0 {
                        "-"
                    } else {
                        "0"
                    }
                    .into()
                } else {
                    ".".into()
                }
            })
            .collect();
        s.push_str(&row.join(" "));
        s.push('\n');
    }
    s
}

#[test]
fn mask_pictures_match_the_code() {
    let doc = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/features.md");
    let text = std::fs::read_to_string(&doc).unwrap();
    let sets = parse_spec("haf,shaf", &Default::default()).unwrap();
    let mut checked = 0;
    for block in text.split("```text\nmask ").skip(1) {
        let (head, rest) = block.split_once('\n').unwrap();
        let body = &rest[..rest.find("```").unwrap()];
        let want = match head.split_once(' ') {
            Some((fam, r)) => {
                let family = Family::from_name(fam).unwrap();
                ascii_mask(family, r.parse().unwrap())
            }
            None => {
                let f = sets.features().iter().find(|f| f.name == head).unwrap();
                match &f.def {
                    FeatureDef::Haf { regions } => picture(regions, false),
                    FeatureDef::Shaf { regions } => picture(regions, true),
                    _ => unreachable!(),
                }
            }
        };
        assert_eq!(body, want, "picture `mask {head}` in docs/features.md");
        checked += 1;
    }
    assert_eq!(checked, 7 + 6 + 7 + 2);
}
