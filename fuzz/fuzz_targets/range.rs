//! libsvm svm-scale range files: a range that parses scales a row of its width.
#![no_main]
use libfuzzer_sys::fuzz_target;
use std::path::Path;
use topograsp_learn::scale::parse_range;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(s) = parse_range(text, Path::new("fuzz.range")) else {
        return;
    };
    let d = s.n_features().unwrap_or(1).max(1);
    let mut row = topograsp_fuzz::probe_rows(d);
    row.truncate(d);
    s.transform_in_place(&mut row, d);
});
