//! Issue 16: files that claim huge sizes are refused at once, with the file, the line and the
//! limit, before anything is allocated for the claim; inputs found by the fuzz targets
//! (fuzz/) that once crashed a reader are kept here as regression tests.

use std::path::Path;
use topograsp_io::limits::{MAX_DENSE_VALUES, MAX_FEATURES};
use topograsp_learn::libsvm_model::parse_libsvm_model;
use topograsp_learn::scale::{parse_range, read_range_file};

/// The issue's example: `train --range` with this line used to reserve 34 GB and abort.
#[test]
fn issue_16_a_range_index_of_u32_max_is_refused() {
    let e = parse_range("x\n-1 1\n4294967295 -1 1\n", Path::new("r.range")).unwrap_err();
    assert_eq!(
        e.to_string(),
        "r.range: line 3: index 4294967295 is above the limit of 1048576 features"
    );
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("range");
    std::fs::write(&p, "x\n-1 1\n1 0 1\n18446744073709551615 -1 1\n").unwrap();
    let e = read_range_file(&p).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: line 4: index 18446744073709551615 is above the limit of 1048576 features",
            p.display()
        )
    );
    // The limit itself is accepted.
    let s = parse_range(&format!("x\n0 1\n{MAX_FEATURES} 0 1\n"), Path::new("r")).unwrap();
    assert_eq!(s.n_features(), Some(MAX_FEATURES));
}

#[test]
fn issue_16_libsvm_models_are_bounded_by_the_shared_limits() {
    let head = "svm_type c_svc\nkernel_type rbf\ngamma 0.5\nnr_class 2\ntotal_sv 33\nrho 0\n\
                label 1 -1\nSV\n";
    let text = format!("{head}{}", format!("1 {MAX_FEATURES}:1\n").repeat(33));
    let e = parse_libsvm_model(&text, "m.model", None).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "m.model: 33 support vectors of {MAX_FEATURES} features are more than \
             {MAX_DENSE_VALUES} values"
        )
    );
}
