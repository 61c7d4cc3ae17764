//! A feature family must be registered in every place CONTRIBUTING's recipe names; this test
//! fails when one is forgotten (issue 12).

use std::path::Path;

use topograsp_features::set::{builtin, parse_spec, BUILTIN_NAMES};
use topograsp_features::tomldefs::{parse_toml_defs, to_toml};
use topograsp_features::{Family, SpecOptions};

/// Every variant, by a match that stops compiling when a variant is added: the new family must
/// then be given its index here and be put in `Family::ALL`.
fn index(f: Family) -> usize {
    match f {
        Family::Haf => 0,
        Family::Shaf => 1,
        Family::Cf => 2,
        Family::Dicf => 3,
        Family::Bcf => 4,
    }
}

#[test]
fn every_family_is_registered_everywhere() {
    // defs.rs: Family::ALL lists every variant, in order; names round-trip
    let idx: Vec<usize> = Family::ALL.iter().map(|&f| index(f)).collect();
    assert_eq!(
        idx,
        (0..Family::ALL.len()).collect::<Vec<_>>(),
        "Family::ALL"
    );
    let docs = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/features.md"),
    )
    .unwrap();
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../README.md"))
            .unwrap();
    let all = parse_spec("all", &SpecOptions::default())
        .unwrap()
        .features()
        .to_vec();
    for f in Family::ALL {
        let name = f.name();
        assert_eq!(
            Family::from_name(name),
            Some(f),
            "Family::from_name({name})"
        );
        // set.rs: a built-in set of that name, made of that family only, and part of `all`
        assert!(BUILTIN_NAMES.contains(&name), "BUILTIN_NAMES lacks {name}");
        let defs = builtin(name).unwrap();
        assert!(!defs.is_empty(), "builtin({name})");
        assert!(defs.iter().all(|d| d.def.family() == f), "builtin({name})");
        assert!(
            all.iter().any(|d| d.def.family() == f),
            "`all` has no {name}"
        );
        // extract.rs: the set compiles and extracts one value per definition
        let set = parse_spec(name, &SpecOptions::default()).unwrap();
        let mut out = vec![f64::NAN; set.len()];
        set.extract_cells(&[0.0; 196], &mut out);
        assert!(out.iter().all(|v| v.is_finite()), "{name} on a flat window");
        // tomldefs.rs: `kind = "<name>"` writes and reads back the same definitions
        let text = to_toml(&defs, "registry test");
        assert!(text.contains(&format!("kind = \"{name}\"")), "{text}");
        assert_eq!(
            parse_toml_defs(&text, "t.toml").unwrap(),
            defs,
            "{name} in TOML"
        );
        // docs: the family has its section in docs/features.md and a line in the README
        let upper = name.to_ascii_uppercase();
        assert!(
            docs.contains(&upper),
            "docs/features.md does not describe {upper}"
        );
        assert!(readme.contains(&upper), "README does not name {upper}");
    }
    // `all` is exactly the families in order
    let families: Vec<Family> = all.iter().map(|d| d.def.family()).collect();
    let mut order = families.clone();
    order.dedup();
    assert_eq!(order, Family::ALL);
}
