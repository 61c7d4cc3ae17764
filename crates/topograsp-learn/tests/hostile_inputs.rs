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
    let e = parse_libsvm_model(&text, "m.model", None)
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        format!(
            "m.model: 33 support vectors of {MAX_FEATURES} features are more than \
             {MAX_DENSE_VALUES} values"
        )
    );
}

/// The bytes of a fuzz input, wrapped in a valid model-file header (length and CRC), as the
/// model_payload fuzz target does.
fn with_header(payload: &[u8]) -> Vec<u8> {
    use topograsp_learn::model_file::{FORMAT_VERSION, MAGIC};
    let mut b = MAGIC.to_vec();
    b.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    b.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    b.extend_from_slice(&crc32fast::hash(payload).to_le_bytes());
    b.extend_from_slice(payload);
    b
}

fn fuzz_input(name: &str) -> Vec<u8> {
    std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/fuzz")
            .join(name),
    )
    .unwrap()
}

/// Found by the model_payload fuzz target: a knn model whose k-d tree has no nodes passed the structural check, and scoring a row indexed the missing root.
#[test]
fn issue_16_fuzz_a_knn_k_d_tree_without_nodes_is_refused_at_load() {
    use topograsp_learn::model_file::ModelFile;
    let bytes = with_header(&fuzz_input("model_payload_knn_empty_kd_tree.bin"));
    let e = ModelFile::from_bytes(&bytes, Path::new("m.tgm"))
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "m.tgm: the knn model is inconsistent: k-d tree has no nodes"
    );
}

/// The k-d tree of a knn model file must hold every training row once in the leaves reached
/// from its root, else queries index missing nodes or miss neighbours.
#[test]
fn issue_16_a_knn_k_d_tree_must_cover_its_rows_once() {
    use serde_json::{json, Value};
    use topograsp_learn::learners::{AnyModel, LearnerSpec};
    use topograsp_learn::Dataset;
    let x: Vec<f64> = (0..40).map(|k| f64::from(k * 7 % 11)).collect();
    let y = (0..20).map(|i| if i % 2 == 0 { 1 } else { -1 }).collect();
    let ds = Dataset::new(x, 2, y).unwrap();
    let spec = LearnerSpec::parse("knn", &[("algorithm".into(), "kd_tree".into())]).unwrap();
    let model = spec.fit(&ds).unwrap();
    assert_eq!(model.check(), Ok(()));
    let edited = |edit: &dyn Fn(&mut Value)| {
        let mut v = serde_json::to_value(&model).unwrap();
        edit(&mut v["Knn"]["kd"]);
        let m: AnyModel = serde_json::from_value(v).unwrap();
        m.check().unwrap_err()
    };
    assert_eq!(
        edited(&|kd| {
            kd["nodes"] = json!([]);
            kd["boxes"] = json!([]);
        }),
        "k-d tree has no nodes"
    );
    assert_eq!(edited(&|kd| kd["perm"][1] = kd["perm"][0].clone()), {
        let v = serde_json::to_value(&model).unwrap();
        format!(
            "k-d tree lists training row {} twice",
            v["Knn"]["kd"]["perm"][0]
        )
    });
    // The root as a leaf covering only the first 3 rows.
    assert_eq!(
        edited(&|kd| kd["nodes"][0] = json!({"start": 0, "end": 3, "left": 0, "right": 0})),
        "k-d tree leaves cover 3 of the 20 training rows"
    );
}

/// Found by the model_payload fuzz target: a knn model with one training value of 6e23 (below
/// the old f32 threshold 1e30, but its square overflows f32) made every approximate distance
/// NaN in the brute-force search, which then indexed its k-th candidate out of bounds.
#[test]
fn issue_16_fuzz_knn_with_a_value_of_6e23_predicts_like_the_exact_search() {
    use topograsp_learn::learners::LearnerSpec;
    use topograsp_learn::model_file::ModelFile;
    use topograsp_learn::{Dataset, MatRef, Model};
    let bytes = with_header(&fuzz_input("model_payload_knn_short_candidates.bin"));
    let file = ModelFile::from_bytes(&bytes, Path::new("m.tgm")).unwrap();
    let probes = [0.0, 1.0, 0.5, -1.0, 94192.0, 0.5, 1.5, 2.0, 0.5];
    let x = MatRef::new(&probes, 3).unwrap();
    let brute = file.model.predict(x).unwrap();
    // The same training rows, searched by the k-d tree (exact, in f64).
    let v = serde_json::to_value(&file.model).unwrap();
    let train: Vec<f64> = serde_json::from_value(v["Knn"]["x"].clone()).unwrap();
    let y: Vec<i8> = serde_json::from_value(v["Knn"]["y"].clone()).unwrap();
    let ds = Dataset::new(train, 3, y).unwrap();
    let kd = LearnerSpec::parse("knn", &[("algorithm".into(), "kd_tree".into())])
        .unwrap()
        .fit(&ds)
        .unwrap();
    assert_eq!(brute, kd.predict(x).unwrap());
    assert_eq!(
        file.model.decision_function(x).unwrap(),
        kd.decision_function(x).unwrap()
    );
}

/// Found by the model_payload fuzz target: a model file whose min-max scaler has a min above
/// its max scaled rows to -3e303; the distance-weighted knn then saw every squared distance
/// overflow to infinity, every weight 0, and answered 0 / 0 = NaN. Both are fixed: the file is
/// refused, and equally (infinitely) far neighbours vote equally.
#[test]
fn issue_16_fuzz_reversed_scaler_ranges_and_infinite_distances() {
    use topograsp_learn::learners::LearnerSpec;
    use topograsp_learn::model_file::ModelFile;
    use topograsp_learn::{Dataset, MatRef, Model};
    let bytes = with_header(&fuzz_input("model_payload_nan_probability.bin"));
    let e = ModelFile::from_bytes(&bytes, Path::new("m.tgm"))
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        "m.tgm: the scaler is inconsistent: min[0] = 3.4632829592892886e-304 is above max[0] = \
         2.172923689946e-312 (expected min <= max)"
    );
    let e = parse_range("x\n0 1\n1 3 1\n", Path::new("r"))
        .unwrap_err()
        .to_string();
    assert_eq!(e, "r: line 3: min 3 is above max 1 (expected min <= max)");
    // Distance weights, training rows near 1e300, a probe 1e300 away from all of them.
    let ds = Dataset::new(vec![1e300, -1e300, 9e299, -9e299], 1, vec![1, -1, 1, -1]).unwrap();
    let spec = LearnerSpec::parse(
        "knn",
        &[
            ("weights".into(), "distance".into()),
            ("k".into(), "2".into()),
        ],
    )
    .unwrap();
    let m = spec.fit(&ds).unwrap();
    let far = [-1.7e308, 1.7e308];
    let p = m
        .predict_proba(MatRef::new(&far, 1).unwrap())
        .unwrap()
        .unwrap();
    // Every squared distance is infinite: the nearest two are rows 0 and 1 (ties go to the
    // lower row), +1 and -1, and they vote equally.
    assert_eq!(p, vec![0.5, 0.5]);
}
