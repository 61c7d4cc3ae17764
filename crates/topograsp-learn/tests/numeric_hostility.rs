//! Issue 16, item 5: hostile numbers in every learner and scaler. NaN and infinite features,
//! no rows, one row, one class get a clear error; -0.0, denormals, values near 1e38 and
//! all-equal features get a model whose predictions are finite labels, scores and
//! probabilities. A property test per learner: finite training data and finite input rows give
//! finite predictions.

use proptest::prelude::*;
use topograsp_data::DataError;
use topograsp_learn::learners::{learner_names, AnyModel, LearnerSpec};
use topograsp_learn::scale::{fit_minmax, fit_standard};
use topograsp_learn::{Dataset, LearnError, MatRef, Model};

/// Every learner with the parameters it needs to run on small data (vote and stack name their
/// members; SVM-RBF also gets Platt probabilities so that predict_proba runs).
fn specs() -> Vec<LearnerSpec> {
    learner_names()
        .into_iter()
        .map(|name| {
            let p: Vec<(String, String)> = match name {
                "svm-rbf" => vec![("probability".into(), "true".into())],
                "vote" => vec![
                    ("learners".into(), "tree;knn;logistic".into()),
                    ("voting".into(), "soft".into()),
                ],
                "stack" => vec![
                    ("learners".into(), "tree;knn;sgd".into()),
                    ("folds".into(), "2".into()),
                ],
                _ => Vec::new(),
            };
            LearnerSpec::parse(name, &p).unwrap()
        })
        .collect()
}

/// Rows of `d` features: `values` cycled, labels alternating +1 / -1.
fn data(values: &[f64], rows: usize, d: usize) -> Dataset {
    let x = (0..rows * d).map(|k| values[k % values.len()]).collect();
    let y = (0..rows).map(|i| if i % 2 == 0 { 1 } else { -1 }).collect();
    Dataset::new(x, d, y).unwrap()
}

/// What a fitted model says about `x`: one finite score, a label +1 / -1 and (when it has
/// them) a probability in [0, 1] per row. With `may_overflow`, a linear model may instead
/// refuse rows far beyond its training data with [`LearnError::ScoreOverflow`].
fn assert_sane(name: &str, m: &AnyModel, x: &[f64], d: usize, may_overflow: bool) {
    let x = MatRef::new(x, d).unwrap();
    let scores = match m.decision_function(x) {
        Err(LearnError::ScoreOverflow { .. }) if may_overflow => {
            assert!(
                matches!(m.predict(x), Err(LearnError::ScoreOverflow { .. })),
                "{name}"
            );
            return;
        }
        r => r.unwrap_or_else(|e| panic!("{name}: {e}")),
    };
    assert_eq!(scores.len(), x.n_rows(), "{name}");
    assert!(
        scores.iter().all(|s| s.is_finite()),
        "{name}: scores {scores:?}"
    );
    let labels = m.predict(x).unwrap();
    assert!(
        labels.iter().all(|&l| l == 1 || l == -1),
        "{name}: {labels:?}"
    );
    if let Some(p) = m.predict_proba(x).unwrap() {
        assert!(
            p.iter().all(|p| (0.0..=1.0).contains(p)),
            "{name}: probabilities {p:?}"
        );
    }
}

/// The one way fitting finite data may fail: stochastic gradient descent (alone or as a
/// member) diverging on huge features, with a message saying what to do.
fn diverged(e: &LearnError) -> bool {
    e.to_string().starts_with("sgd diverged (")
        && e.to_string().ends_with("scale the features or raise alpha")
}

#[test]
fn non_finite_features_no_rows_one_row_one_class_are_clear_errors() {
    for spec in specs() {
        let name = spec.name();
        let e = |ds: &Dataset| spec.fit(ds).unwrap_err().to_string();
        let mut nan = data(&[0.5, -1.0, 2.0], 6, 3);
        nan.features_mut()[4] = f64::NAN;
        assert_eq!(
            e(&nan),
            "feature 1 of row 1 is NaN (features must be finite)",
            "{name}"
        );
        let mut inf = data(&[0.5, -1.0, 2.0], 6, 3);
        inf.features_mut()[17] = f64::NEG_INFINITY;
        assert_eq!(
            e(&inf),
            "feature 2 of row 5 is -inf (features must be finite)",
            "{name}"
        );
        assert_eq!(e(&data(&[1.0], 0, 2)), "the data has no rows", "{name}");
        assert_eq!(
            e(&data(&[1.0], 1, 2)),
            "the training data holds only one class (+1); a classifier needs both +1 and -1",
            "{name}"
        );
        let one_class = Dataset::new(vec![0.0, 1.0, 2.0, 3.0], 2, vec![-1, -1]).unwrap();
        assert_eq!(
            e(&one_class),
            "the training data holds only one class (-1); a classifier needs both +1 and -1",
            "{name}"
        );
    }
}

#[test]
fn zeros_negative_zeros_denormals_huge_and_equal_values_give_sane_models() {
    let cases: [(&str, &[f64]); 6] = [
        ("all equal", &[0.25]),
        ("zeros and -0.0", &[0.0, -0.0, 0.0, -0.0, 0.0]),
        ("denormals", &[5e-324, -5e-324, 1e-310, 0.0, 2.2e-308]),
        ("1e38", &[1e38, -1e38, 3e38, 0.0, -2.5e38]),
        ("1e300", &[1e300, -1e300, 0.0, 1e299, 7e300]),
        ("mixed magnitudes", &[1e38, 1e-38, -0.0, 1.0, -1e-300, 12.5]),
    ];
    let probes: Vec<f64> = [0.0, -0.0, 1.0, 1e38, -1e38, 5e-324, 1e300, -3.5]
        .into_iter()
        .cycle()
        .take(8 * 3)
        .collect();
    let mut bad = Vec::new();
    for spec in specs() {
        for (what, values) in cases {
            let ds = data(values, 12, 3);
            let name = format!("{} on {what}", spec.name());
            let uses_sgd = matches!(spec.name(), "sgd" | "stack");
            let m = match spec.fit(&ds) {
                Ok(m) => m,
                Err(e) if uses_sgd && what == "1e300" && diverged(&e) => continue,
                Err(e) => {
                    bad.push(format!("{name}: {e}"));
                    continue;
                }
            };
            for (x, may_overflow) in [(ds.features().data, false), (&probes[..], true)] {
                let r = std::panic::catch_unwind(|| assert_sane(&name, &m, x, 3, may_overflow));
                if let Err(e) = r {
                    bad.push(format!("{name}: {:?}", e.downcast_ref::<String>()));
                }
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn scalers_of_constant_and_extreme_features_give_finite_values_or_an_error() {
    // A constant feature: min-max maps it to 0 (svm-scale skips it), standard to v - mean.
    let ds = data(&[2.0, 2.0, -0.0], 4, 3);
    for s in [
        fit_minmax(&ds, -1.0, 1.0).unwrap(),
        fit_standard(&ds).unwrap(),
    ] {
        let mut x = ds.features().data.to_vec();
        s.transform_in_place(&mut x, 3);
        assert!(x.iter().all(|v| v.is_finite()), "{s:?}: {x:?}");
    }
    let mut x = vec![2.0, 7.0, 0.0];
    fit_minmax(&ds, 0.0, 1.0)
        .unwrap()
        .transform_in_place(&mut x, 3);
    assert_eq!(x, vec![0.0, 0.0, 0.0]);
    let mut x = vec![2.0, 7.0, 0.0];
    fit_standard(&ds).unwrap().transform_in_place(&mut x, 3);
    assert_eq!(x, vec![0.0, 5.0, 0.0]);
    // A range wider than f64 holds: a clear error instead of NaN after scaling.
    let wide = data(&[1.7e308, 1.0, -1.7e308, 1.0], 4, 2);
    assert_eq!(
        fit_minmax(&wide, 0.0, 1.0).unwrap_err().to_string(),
        "feature 0 spans [-1.7e308, 1.7e308], too wide for min-max scaling onto [0, 1] in f64 \
         (rescale the feature)"
    );
    assert_eq!(
        fit_standard(&wide).unwrap_err().to_string(),
        "feature 0 has mean 0 and standard deviation inf, not finite: standard scaling cannot \
         use it (rescale the feature)"
    );
    assert!(matches!(
        fit_standard(&data(&[1.0], 0, 1)),
        Err(LearnError::Data(DataError::Empty))
    ));
    let mut nan = data(&[1.0], 2, 1);
    nan.features_mut()[1] = f64::NAN;
    assert_eq!(
        fit_minmax(&nan, 0.0, 1.0).unwrap_err().to_string(),
        "feature 0 of row 1 is NaN (features must be finite)"
    );
    // A fitted scaler maps the training range to finite values, however wide.
    let s = fit_minmax(&data(&[-8e307, 8e307], 2, 1), 0.0, 1.0).unwrap();
    let mut x = vec![-8e307, 8e307, 0.0, -4e307];
    s.transform_in_place(&mut x, 1);
    assert_eq!(x, vec![0.0, 1.0, 0.5, 0.25]);
    assert!(fit_minmax(&data(&[-8e307, 9e307], 2, 1), -1.0, 1.0).is_err());
}

/// Finite values over many magnitudes, zeros and negative zeros included.
fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -10.0..10.0f64,
        1 => Just(0.0),
        1 => Just(-0.0),
        1 => -1e30..1e30f64,
        1 => -1e-300..1e-300f64,
        1 => prop::sample::select(vec![1e38, -1e38, 5e-324, f64::MIN_POSITIVE]),
    ]
}

fn problem() -> impl Strategy<Value = (usize, Vec<f64>, Vec<f64>)> {
    (1usize..4, 8usize..16).prop_flat_map(|(d, n)| {
        (
            Just(d),
            prop::collection::vec(value(), n * d),
            prop::collection::vec(value(), 3 * d),
        )
    })
}

macro_rules! finite_predictions {
    ($($test:ident => $learner:expr),* $(,)?) => {$(
        proptest! {
            #![proptest_config(ProptestConfig::with_cases(48))]
            /// Finite training data and finite rows: finite scores, labels +1 / -1,
            /// probabilities in [0, 1] (or a clear error when the data cannot be fitted).
            #[test]
            fn $test((d, x, probes) in problem()) {
                let spec = specs().into_iter().find(|s| s.name() == $learner).unwrap();
                let n = x.len() / d;
                let y = (0..n).map(|i| if i % 2 == 0 { 1 } else { -1 }).collect();
                let ds = Dataset::new(x, d, y).unwrap();
                match spec.fit(&ds) {
                    Ok(m) => {
                        assert_sane($learner, &m, ds.features().data, d, false);
                        assert_sane($learner, &m, &probes, d, true);
                    }
                    Err(e) => prop_assert!(diverged(&e), "{}: {e}", $learner),
                }
            }
        }
    )*};
}

finite_predictions! {
    svm_linear_predictions_are_finite => "svm-linear",
    svm_rbf_predictions_are_finite => "svm-rbf",
    sgd_predictions_are_finite => "sgd",
    knn_predictions_are_finite => "knn",
    tree_predictions_are_finite => "tree",
    forest_predictions_are_finite => "forest",
    logistic_predictions_are_finite => "logistic",
    vote_predictions_are_finite => "vote",
    stack_predictions_are_finite => "stack",
}

#[test]
fn metrics_of_one_row_one_class_ties_and_signed_zeros_are_defined() {
    use topograsp_learn::metrics::{roc_curve, Metrics};
    assert!(matches!(
        Metrics::compute(&[], &[], &[]),
        Err(LearnError::Data(DataError::Empty))
    ));
    // One row of one class: accuracy 1, no AUROC, the undefined ratios flagged.
    let m = Metrics::compute(&[-1], &[-1], &[-0.5]).unwrap();
    assert_eq!(
        (m.accuracy, m.precision, m.recall, m.f1, m.auroc),
        (1.0, 0.0, 0.0, 0.0, None)
    );
    assert_eq!(m.zero_division, vec!["precision", "recall", "f1", "auroc"]);
    // -0.0 and 0.0 are one score (a tie counts 1/2); a denormal is above zero.
    assert_eq!(roc_curve(&[1, -1], &[0.0, -0.0]).unwrap().1, Some(0.5));
    assert_eq!(roc_curve(&[1, -1], &[5e-324, 0.0]).unwrap().1, Some(1.0));
    assert_eq!(roc_curve(&[1, -1], &[-1e308, 1e308]).unwrap().1, Some(0.0));
    let e = roc_curve(&[1, -1], &[f64::NAN, 0.0])
        .unwrap_err()
        .to_string();
    assert_eq!(e, "score of row 0 is NaN (scores must be finite)");
}
