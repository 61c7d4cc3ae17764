//! Issue 16: feature files that claim huge sizes are refused at once, naming the file, the
//! line and the limit, before anything is allocated for the claim; inputs found by the fuzz
//! targets (fuzz/) that once crashed a reader are kept here as regression tests.

use topograsp_features::files::{read_feature_rows, read_features};
use topograsp_io::limits::{MAX_DENSE_VALUES, MAX_FEATURES};

fn npy_header(descr: &str, shape: &str) -> Vec<u8> {
    let mut h = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    while !(10 + h.len() + 1).is_multiple_of(64) {
        h.push(' ');
    }
    h.push('\n');
    let mut b = b"\x93NUMPY\x01\x00".to_vec();
    b.extend_from_slice(&(h.len() as u16).to_le_bytes());
    b.extend_from_slice(h.as_bytes());
    b
}

#[test]
fn issue_16_an_svmlight_index_above_the_limit_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("f.svm");
    std::fs::write(&p, "+1 1:0.5\n-1 2:1 4294967295:1\n").unwrap();
    let e = read_feature_rows(&p).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}:2: index 4294967295 is above the limit of 1048576 features",
            p.display()
        )
    );
    // An index that does not even fit in 64 bits is no positive integer.
    std::fs::write(&p, "+1 99999999999999999999999:1\n").unwrap();
    let e = read_feature_rows(&p).unwrap_err().to_string();
    assert!(e.contains("is not a positive integer"), "{e}");
}

#[test]
fn issue_16_a_sparse_file_describing_a_huge_matrix_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("f.svm");
    // 33 short lines describe 33 x 2^20 values: more than the limit for a sparse file.
    std::fs::write(&p, format!("+1 {MAX_FEATURES}:1\n").repeat(33)).unwrap();
    let e = read_features(&p).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: 33 rows of {MAX_FEATURES} features are more than the limit of \
             {MAX_DENSE_VALUES} values for a sparse file",
            p.display()
        )
    );
    // 32 such rows are at the limit and read.
    std::fs::write(&p, format!("-1 {MAX_FEATURES}:1\n").repeat(32)).unwrap();
    let rows = read_feature_rows(&p).unwrap();
    assert_eq!((rows.n_rows(), rows.n_features), (32, MAX_FEATURES));
}

#[test]
fn issue_16_an_npy_of_no_rows_but_endless_columns_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("f.npy");
    // Shape (0, 2^64 - 1) needs no data bytes, but naming its columns f1, f2, ... never ended.
    std::fs::write(&p, npy_header("<f8", "(0, 18446744073709551615)")).unwrap();
    let e = read_feature_rows(&p).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: array of shape [0, 18446744073709551615]: 18446744073709551615 features are \
             above the limit of 1048576",
            p.display()
        )
    );
    std::fs::write(&p, npy_header("<f8", "(3, 1099511627776)")).unwrap();
    let e = read_feature_rows(&p).unwrap_err().to_string();
    assert!(e.contains("needs 26388279066624"), "{e}");
}

#[test]
fn issue_16_a_csv_header_of_more_attributes_than_the_limit_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("f.csv");
    let mut text = String::from("label");
    for k in 0..=MAX_FEATURES {
        text.push_str(&format!(",a{k}"));
    }
    text.push('\n');
    std::fs::write(&p, text).unwrap();
    let e = read_feature_rows(&p).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}:1: 1048577 attributes are above the limit of 1048576 features",
            p.display()
        )
    );
}

/// NaN and infinite features are refused where they are written, with the file and line
/// (before, `predict` said only "feature 0 of row 0 is NaN"); an empty file has no rows to
/// train or evaluate on.
#[test]
fn issue_16_non_finite_values_and_empty_files_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let e = |name: &str, bytes: &[u8]| {
        let p = dir.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        (
            p.display().to_string(),
            read_features(&p).unwrap_err().to_string(),
        )
    };
    let (p, m) = e("f.svm", b"+1 1:0.5\n-1 1:1 2:nan\n");
    assert_eq!(
        m,
        format!("{p}:2: value of index 2: \"nan\" is not finite (features must be finite numbers)")
    );
    let (p, m) = e("f.csv", b"label,a,b\n+1,0.5,-inf\n");
    assert_eq!(
        m,
        format!("{p}:2: column 3 (b): \"-inf\" is not finite (features must be finite numbers)")
    );
    let mut npy = npy_header("<f8", "(2, 2)");
    for v in [0.0f64, 1.0, 2.0, f64::INFINITY] {
        npy.extend_from_slice(&v.to_le_bytes());
    }
    let (p, m) = e("f.npy", &npy);
    assert_eq!(
        m,
        format!("{p}, row 2: column 2 is inf (features must be finite numbers)")
    );
    for (name, text) in [
        ("e.svm", ""),
        ("e.csv", "label,a\n"),
        ("c.svm", "# only a comment\n"),
    ] {
        let (p, m) = e(name, text.as_bytes());
        assert_eq!(
            m,
            format!(
                "{p}: no rows: train, evaluate, cv and compare need labelled rows (+1 = grasp \
                 succeeds, -1 = fails)"
            )
        );
    }
    // An empty file still has rows to predict: none.
    let p = dir.path().join("e.svm");
    assert_eq!(read_feature_rows(&p).unwrap().n_rows(), 0);
}
