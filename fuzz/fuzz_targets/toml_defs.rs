//! topograsp's TOML feature definitions (all five families): definitions that parse compile
//! into a feature set whose values on a few windows are finite.
#![no_main]
use libfuzzer_sys::fuzz_target;
use topograsp_features::tomldefs::parse_toml_defs;
use topograsp_features::FeatureSet;
use topograsp_fuzz::windows;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let Ok(defs) = parse_toml_defs(&text, "defs.toml") else {
        return;
    };
    for compat in [false, true] {
        if let Ok(set) = FeatureSet::new("defs.toml", defs.clone(), compat) {
            windows::check_set(&set);
        }
    }
});
