//! The SVM, SGD and logistic learners against hand-solved problems and against the stored
//! scikit-learn / libsvm outputs of `bench/reference_svm.py` on `tests/data/small.svmlight`.

use proptest::prelude::*;
use serde_json::Value;
use std::path::Path;
use topograsp_learn::logistic::LogisticParams;
use topograsp_learn::sgd::{Penalty, SgdLoss, SgdParams};
use topograsp_learn::svm::smo;
use topograsp_learn::svm_linear::{LinearLoss, LinearSolver, SvmLinearParams};
use topograsp_learn::svm_rbf::{Gamma, SvmRbfParams};
use topograsp_learn::{DataError, Dataset, LearnError, Learner, MatRef, Model, Params};

fn data_dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

/// The fixed test set: dense svmlight, labels +1/-1, every feature written.
fn small() -> Dataset {
    let text = std::fs::read_to_string(data_dir().join("small.svmlight")).unwrap();
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for line in text.lines() {
        let mut it = line.split_whitespace();
        y.push(it.next().unwrap().parse::<i8>().unwrap());
        for (k, tok) in it.enumerate() {
            let (idx, v) = tok.split_once(':').unwrap();
            assert_eq!(idx.parse::<usize>().unwrap(), k + 1);
            x.push(v.parse::<f64>().unwrap());
        }
    }
    Dataset::new(x, 10, y).unwrap()
}

fn reference(name: &str) -> Value {
    let text = std::fs::read_to_string(data_dir().join("reference_svm.json")).unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    v["models"][name].clone()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn ints(v: &Value) -> Vec<i64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_i64().unwrap())
        .collect()
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn labels_of(p: &[i8]) -> Vec<i64> {
    p.iter().map(|&v| i64::from(v)).collect()
}

#[test]
fn svm_rbf_matches_libsvm_via_sklearn_svc() {
    let data = small();
    for (name, gamma, c) in [
        ("svc_rbf_auto", Gamma::Auto, 1.0),
        ("svc_rbf_scale", Gamma::Scale, 1.0),
        ("svc_rbf_c10", Gamma::Value(0.05), 10.0),
    ] {
        let r = reference(name);
        let p = SvmRbfParams {
            c,
            gamma,
            ..Default::default()
        };
        let m = p.fit(&data).unwrap();
        assert!(
            (m.gamma - r["params"]["gamma"].as_f64().unwrap()).abs() < 1e-12,
            "{name}"
        );
        let dec = m.decision_function(data.features()).unwrap();
        // scikit-learn's bundled libsvm stops at a slightly different point than libsvm 3.x
        // itself (the two differ by 1e-3 on these rows, see the next test); both are within
        // the tolerance of the optimum.
        let diff = max_abs_diff(&dec, &floats(&r["decision"]));
        assert!(diff < 2e-3, "{name}: decision values differ by {diff}");
        assert_eq!(
            labels_of(&m.predict(data.features()).unwrap()),
            ints(&r["predict"])
        );
        if name == "svc_rbf_auto" {
            // The same problem solved by libsvm 3.x (the Python package of libsvm itself),
            // with the whole kernel matrix precomputed and with a cache of two rows (LRU
            // path, rows swapped by shrinking).
            let lib = floats(&reference("libsvm_rbf")["decision"]);
            let diff = max_abs_diff(&dec, &lib);
            assert!(diff < 1e-6, "libsvm: decision values differ by {diff}");
            let small_cache = SvmRbfParams {
                cache_mb: 0.001,
                ..p.clone()
            }
            .fit(&data)
            .unwrap();
            let dec2 = small_cache.decision_function(data.features()).unwrap();
            let diff = max_abs_diff(&dec2, &lib);
            assert!(
                diff < 1e-6,
                "libsvm (LRU cache): decision values differ by {diff}"
            );
            let no_shrink = SvmRbfParams {
                shrinking: false,
                ..p.clone()
            }
            .fit(&data)
            .unwrap();
            let dec3 = no_shrink.decision_function(data.features()).unwrap();
            assert!(max_abs_diff(&dec3, &lib) < 2e-3);
        }
        let mut support = m.support.clone();
        support.sort_unstable();
        let mut want: Vec<usize> = ints(&r["support"]).iter().map(|&v| v as usize).collect();
        want.sort_unstable();
        assert_eq!(support, want, "{name}: support vectors");
        assert!(
            (-m.rho - r["intercept"].as_f64().unwrap()).abs() < 2e-3,
            "{name}"
        );
    }
}

#[test]
fn svm_linear_solves_liblinears_problem_and_approximates_svc() {
    let data = small();
    for (name, loss) in [
        ("linearsvc_hinge", LinearLoss::Hinge),
        ("linearsvc_squared_hinge", LinearLoss::SquaredHinge),
    ] {
        let r = reference(name);
        let p = SvmLinearParams {
            loss,
            tol: 1e-6,
            max_iter: 100_000,
            ..Default::default()
        };
        let m = p.fit(&data).unwrap();
        assert!(m.converged, "{name}");
        let dec = m.decision_function(data.features()).unwrap();
        let diff = max_abs_diff(&dec, &floats(&r["decision"]));
        assert!(diff < 1e-3, "{name}: decision values differ by {diff}");
        assert_eq!(
            labels_of(&m.predict(data.features()).unwrap()),
            ints(&r["predict"])
        );
    }
    // SVC(kernel='linear') has an unpenalised bias: the default (hinge, bias 1) gets its
    // predictions on all but a few rows of 200.
    let r = reference("svc_linear");
    let m = SvmLinearParams::default().fit(&data).unwrap();
    let pred = labels_of(&m.predict(data.features()).unwrap());
    let same = pred
        .iter()
        .zip(ints(&r["predict"]))
        .filter(|(a, b)| **a == *b)
        .count();
    assert!(same >= 196, "only {same} of 200 predictions agree with SVC");
}

#[test]
fn sgd_without_shuffling_reproduces_sklearn() {
    let data = small();
    for loss in ["modified_huber", "hinge", "log_loss"] {
        for penalty in ["l2", "l1", "elasticnet"] {
            let name = format!("sgd_{loss}_{penalty}");
            let r = reference(&name);
            let p = SgdParams::from_pairs(&[
                ("loss".into(), loss.into()),
                ("penalty".into(), penalty.into()),
                ("shuffle".into(), "false".into()),
                ("max_iter".into(), "4".into()),
                ("tol".into(), "none".into()),
            ])
            .unwrap();
            let m = p.fit(&data).unwrap();
            assert_eq!(m.epochs as i64, r["n_iter"].as_i64().unwrap(), "{name}");
            let w = floats(&r["coef"]);
            let scale = w.iter().fold(1.0f64, |a, v| a.max(v.abs()));
            let dw = max_abs_diff(&m.w, &w);
            assert!(dw < 1e-6 * scale, "{name}: weights differ by {dw}");
            let b = r["intercept"].as_f64().unwrap();
            assert!((m.intercept - b).abs() < 1e-6 * b.abs().max(1.0), "{name}");
            assert_eq!(
                labels_of(&m.predict(data.features()).unwrap()),
                ints(&r["predict"])
            );
            if let Some(pr) = r.get("proba") {
                let ours = m.predict_proba(data.features()).unwrap().unwrap();
                let dp = max_abs_diff(&ours, &floats(pr));
                assert!(dp < 1e-4, "{name}: probabilities differ by {dp}");
            } else {
                assert!(m.predict_proba(data.features()).unwrap().is_none());
            }
        }
    }
    // The converged default run: SGD with the optimal rate and a small alpha is chaotic
    // (scikit-learn itself lands on other weights when X is multiplied by 1 + 1e-14), so the
    // order of additions in a dot product parts the paths after a few epochs; compare what a
    // user sees: the accuracy.
    let r = reference("sgd_default_noshuffle");
    let m = SgdParams {
        shuffle: false,
        ..Default::default()
    }
    .fit(&data)
    .unwrap();
    let pred = m.predict(data.features()).unwrap();
    let acc = pred
        .iter()
        .zip(data.labels())
        .filter(|(a, b)| a == b)
        .count() as f64
        / 200.0;
    let want = r["accuracy"].as_f64().unwrap();
    assert!(
        (acc - want).abs() <= 0.05,
        "accuracy {acc} vs sklearn {want}"
    );
}

#[test]
fn logistic_reaches_sklearns_optimum() {
    let data = small();
    let r = reference("logistic");
    let m = LogisticParams {
        tol: 1e-8,
        ..Default::default()
    }
    .fit(&data)
    .unwrap();
    assert!(m.converged);
    assert!(max_abs_diff(&m.w, &floats(&r["coef"])) < 1e-6);
    assert!((m.intercept - r["intercept"].as_f64().unwrap()).abs() < 1e-6);
    let p = m.predict_proba(data.features()).unwrap().unwrap();
    assert!(max_abs_diff(&p, &floats(&r["proba"])) < 1e-7);
    assert_eq!(
        labels_of(&m.predict(data.features()).unwrap()),
        ints(&r["predict"])
    );
    // The default tolerance gives the same predictions.
    let d = LogisticParams::default().fit(&data).unwrap();
    assert_eq!(
        labels_of(&d.predict(data.features()).unwrap()),
        ints(&r["predict"])
    );
}

/// Hard-margin problem solved by hand: -1 at (0, 0) and (-1, 0.5), +1 at (2, 0) and (3, 1).
/// The maximal margin is the line x1 = 1: w = (1, 0), b = -1, support vectors (0,0), (2,0)
/// with alpha = |w|^2 / 2 = 0.5 each.
fn separable() -> Dataset {
    Dataset::new(
        vec![0.0, 0.0, -1.0, 0.5, 2.0, 0.0, 3.0, 1.0],
        2,
        vec![-1, -1, 1, 1],
    )
    .unwrap()
}

#[test]
fn smo_with_linear_kernel_finds_the_hand_computed_margin() {
    let d = separable();
    let sol = smo::solve(
        d.features().data,
        2,
        d.labels(),
        smo::Kernel::Linear,
        100.0,
        1e-9,
        true,
        1 << 20,
        0,
    );
    assert!(sol.converged);
    let want = [0.5, 0.0, 0.5, 0.0];
    assert!(max_abs_diff(&sol.alpha, &want) < 1e-9, "{:?}", sol.alpha);
    assert!((sol.rho - 1.0).abs() < 1e-9, "rho {}", sol.rho);
}

#[test]
fn svm_linear_finds_the_hand_computed_margin() {
    // With the bias as a feature of value 1, the penalty 0.5 (w1^2 + w2^2 + b^2) is smallest
    // at the same w = (1, 0), b = -1 here (hand check: b = -t needs w1 = (1 + t) / 2, t >= 1).
    let d = separable();
    for loss in [LinearLoss::Hinge, LinearLoss::SquaredHinge] {
        let m = SvmLinearParams {
            c: 1e6,
            loss,
            tol: 1e-9,
            max_iter: 100_000,
            ..Default::default()
        }
        .fit(&d)
        .unwrap();
        assert!(
            max_abs_diff(&m.w, &[1.0, 0.0]) < 1e-4,
            "{loss:?}: {:?}",
            m.w
        );
        assert!(
            (m.intercept + 1.0).abs() < 1e-4,
            "{loss:?}: {}",
            m.intercept
        );
        let dec = m.decision_function(d.features()).unwrap();
        assert!(
            max_abs_diff(&dec, &[-1.0, -2.0, 1.0, 2.0]) < 1e-3,
            "{dec:?}"
        );
    }
}

#[test]
fn svm_rbf_separates_xor_symmetrically() {
    let x = vec![0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 1.0, 0.0];
    let d = Dataset::new(x, 2, vec![-1, -1, 1, 1]).unwrap();
    let m = SvmRbfParams {
        c: 10.0,
        gamma: Gamma::Value(1.0),
        tol: 1e-9,
        ..Default::default()
    }
    .fit(&d)
    .unwrap();
    assert_eq!(m.predict(d.features()).unwrap(), vec![-1, -1, 1, 1]);
    assert_eq!(m.n_support(), 4);
    // By symmetry all four decision values have one magnitude, and rho = 0. By hand:
    // alpha (1 - 2e^-1 + e^-2) = 1 for the KKT condition f(x_i) y_i = 1 (alpha < C).
    let dec = m.decision_function(d.features()).unwrap();
    let alpha = 1.0 / (1.0 - 2.0 * (-1.0f64).exp() + (-2.0f64).exp());
    for (k, f) in dec.iter().enumerate() {
        assert!((f.abs() - 1.0).abs() < 1e-6, "{k}: {f}");
    }
    assert!(m.rho.abs() < 1e-6);
    for c in &m.coef {
        assert!((c.abs() - alpha).abs() < 1e-6, "{c} vs {alpha}");
    }
    // The centre is on the boundary.
    let centre = m
        .decision_function(MatRef::new(&[0.5, 0.5], 2).unwrap())
        .unwrap();
    assert!(centre[0].abs() < 1e-6);
}

#[test]
fn probabilities_are_monotone_seeded_and_in_range() {
    let data = small();
    let rbf = SvmRbfParams {
        probability: true,
        seed: 3,
        ..Default::default()
    };
    let m = rbf.fit(&data).unwrap();
    let again = rbf.fit(&data).unwrap();
    assert_eq!(m.prob_ab, again.prob_ab, "same seed, same sigmoid");
    let (a, _) = m.prob_ab.unwrap();
    assert!(a < 0.0);
    let dec = m.decision_function(data.features()).unwrap();
    let p = m.predict_proba(data.features()).unwrap().unwrap();
    let mut pairs: Vec<(f64, f64)> = dec.into_iter().zip(p).collect();
    pairs.sort_by(|x, y| x.0.total_cmp(&y.0));
    assert!(pairs.windows(2).all(|w| w[0].1 <= w[1].1));
    assert!(pairs.iter().all(|(_, p)| (0.0..=1.0).contains(p)));
    let lin = SvmLinearParams {
        probability: true,
        ..Default::default()
    }
    .fit(&data)
    .unwrap();
    let pl = lin.predict_proba(data.features()).unwrap().unwrap();
    let pred = lin.predict(data.features()).unwrap();
    let agree = pl
        .iter()
        .zip(&pred)
        .filter(|(p, l)| (**p > 0.5) == (**l > 0))
        .count();
    assert!(agree >= 190, "{agree}");
    // Without probability=true there is none.
    let plain = SvmRbfParams::default().fit(&data).unwrap();
    assert!(plain.predict_proba(data.features()).unwrap().is_none());
}

fn assert_round_trip<M>(m: &M, x: MatRef<'_>)
where
    M: Model + serde::Serialize + serde::de::DeserializeOwned,
{
    let json = serde_json::to_string(m).unwrap();
    let back: M = serde_json::from_str(&json).unwrap();
    assert_eq!(back.predict(x).unwrap(), m.predict(x).unwrap());
    assert_eq!(
        back.predict_proba(x).unwrap().is_some(),
        m.predict_proba(x).unwrap().is_some()
    );
    let bytes = postcard::to_allocvec(m).unwrap();
    let back: M = postcard::from_bytes(&bytes).unwrap();
    assert_eq!(
        back.decision_function(x).unwrap(),
        m.decision_function(x).unwrap()
    );
}

#[test]
fn models_survive_save_and_load() {
    let data = small();
    let x = data.features();
    assert_round_trip(
        &SvmRbfParams {
            probability: true,
            ..Default::default()
        }
        .fit(&data)
        .unwrap(),
        x,
    );
    assert_round_trip(&SvmLinearParams::default().fit(&data).unwrap(), x);
    assert_round_trip(&SgdParams::default().fit(&data).unwrap(), x);
    assert_round_trip(&LogisticParams::default().fit(&data).unwrap(), x);
}

fn check_errors<L: Learner>(p: &L) {
    let one = Dataset::new(vec![0.0, 1.0, 2.0, 3.0], 2, vec![1, 1]).unwrap();
    assert!(matches!(
        p.fit(&one),
        Err(LearnError::Data(DataError::OneClass { label: 1 }))
    ));
    let nan = Dataset::new(vec![0.0, f64::NAN, 2.0, 3.0], 2, vec![1, -1]).unwrap();
    assert!(matches!(
        p.fit(&nan),
        Err(LearnError::Data(DataError::NonFinite {
            row: 0,
            col: 1,
            ..
        }))
    ));
    let inf = Dataset::new(vec![0.0, 1.0, f64::INFINITY, 3.0], 2, vec![1, -1]).unwrap();
    assert!(matches!(
        p.fit(&inf),
        Err(LearnError::Data(DataError::NonFinite {
            row: 1,
            col: 0,
            ..
        }))
    ));
    let empty = Dataset::new(vec![], 2, vec![]).unwrap();
    assert!(matches!(
        p.fit(&empty),
        Err(LearnError::Data(DataError::Empty))
    ));
    let ok = Dataset::new(vec![0.0, 1.0, 2.0, 3.0], 2, vec![1, -1]).unwrap();
    let m = p.fit(&ok).unwrap();
    let e = m
        .decision_function(MatRef::new(&[1.0, 2.0, 3.0], 3).unwrap())
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "the model was fitted on 2 features but got 3"
    );
    assert!(m
        .predict(MatRef::new(&[1.0, 2.0, 3.0], 3).unwrap())
        .is_err());
    assert!(matches!(
        m.predict(MatRef::new(&[1.0, f64::NAN], 2).unwrap()),
        Err(LearnError::Data(DataError::NonFinite { .. }))
    ));
}

#[test]
fn bad_data_gives_errors_not_panics() {
    check_errors(&SvmRbfParams::default());
    check_errors(&SvmLinearParams::default());
    check_errors(&SgdParams::default());
    check_errors(&LogisticParams::default());
}

#[test]
fn parameters_from_text() {
    let p = SvmRbfParams::from_pairs(&[
        ("C".into(), "10".into()),
        ("gamma".into(), "0.01".into()),
        ("probability".into(), "true".into()),
    ])
    .unwrap();
    assert_eq!(p.c, 10.0);
    assert_eq!(p.gamma, Gamma::Value(0.01));
    assert!(p.probability);
    assert_eq!(p.values()[1], ("gamma".to_string(), "0.01".to_string()));
    let e = SvmRbfParams::from_pairs(&[("gama".into(), "1".into())]).unwrap_err();
    let msg = e.to_string();
    assert!(msg.starts_with("learner svm-rbf has no parameter \"gama\"; its parameters are: C (default 1; > 0), gamma (default auto;"), "{msg}");
    let e = SvmLinearParams::from_pairs(&[("loss".into(), "l1".into())]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "learner svm-linear: parameter loss = \"l1\" is not valid (expected hinge | squared_hinge)"
    );
    let s = SgdParams::from_pairs(&[
        ("loss".into(), "log".into()),
        ("penalty".into(), "l1".into()),
        ("tol".into(), "none".into()),
    ])
    .unwrap();
    assert_eq!(
        (s.loss, s.penalty, s.tol),
        (SgdLoss::Log, Penalty::L1, None)
    );
    assert!(SgdParams::from_pairs(&[("alpha".into(), "0".into())]).is_err());
    assert!(LogisticParams::from_pairs(&[("C".into(), "-1".into())]).is_err());
    // Every described parameter can be set back from its printed value.
    fn round<P: Params + PartialEq + std::fmt::Debug>(p: P) {
        let back = P::from_pairs(&p.values()).unwrap();
        assert_eq!(back, p);
        assert_eq!(
            P::describe().iter().map(|i| i.name).collect::<Vec<_>>(),
            p.values()
                .iter()
                .map(|(k, _)| k.as_str())
                .collect::<Vec<_>>()
        );
    }
    round(SvmRbfParams::default());
    round(SvmLinearParams::default());
    round(SvmLinearParams {
        solver: LinearSolver::Smo,
        shrinking: false,
        smo_tol: 1e-4,
        cache_mb: 64.0,
        ..Default::default()
    });
    round(SgdParams::default());
    round(LogisticParams::default());
}

#[test]
fn l1_penalty_zeroes_weights_of_noise_features() {
    // Feature 0 decides the label, features 1..4 are noise: a strong L1 penalty keeps the
    // first weight and zeroes some of the others exactly (truncated gradient).
    let mut x = Vec::new();
    let mut y = Vec::new();
    for i in 0..200 {
        let v = (i as f64 / 199.0) * 2.0 - 1.0;
        let noise = |k: usize| (((i * 7919 + k * 104_729) % 1000) as f64 / 1000.0 - 0.5) * 0.1;
        x.extend_from_slice(&[v, noise(1), noise(2), noise(3), noise(4)]);
        y.push(if v > 0.0 { 1 } else { -1 });
    }
    let d = Dataset::new(x, 5, y).unwrap();
    let m = SgdParams {
        penalty: Penalty::L1,
        alpha: 0.01,
        ..Default::default()
    }
    .fit(&d)
    .unwrap();
    assert!(m.w[0] > 0.5, "{:?}", m.w);
    assert!(m.w[1..].contains(&0.0), "{:?}", m.w);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, .. ProptestConfig::default() })]

    #[test]
    fn permuting_training_rows_keeps_svm_predictions(seed in 0u64..1000) {
        use rand::seq::SliceRandom;
        use rand::SeedableRng;
        let data = small();
        let mut order: Vec<usize> = (0..data.n_rows()).collect();
        order.shuffle(&mut rand_chacha::ChaCha8Rng::seed_from_u64(seed));
        let permuted = data.subset(&order);
        let x = data.features();
        let rbf = SvmRbfParams { tol: 1e-6, ..Default::default() };
        prop_assert_eq!(
            rbf.fit(&data).unwrap().predict(x).unwrap(),
            rbf.fit(&permuted).unwrap().predict(x).unwrap()
        );
        let lin = SvmLinearParams { tol: 1e-6, max_iter: 100_000, seed, ..Default::default() };
        prop_assert_eq!(
            lin.fit(&data).unwrap().predict(x).unwrap(),
            lin.fit(&permuted).unwrap().predict(x).unwrap()
        );
    }
}

#[test]
fn libsvm_model_files_load_and_score_as_libsvm() {
    use topograsp_learn::libsvm_model::{
        read_libsvm_model, write_libsvm_linear, write_libsvm_rbf, LibsvmModel,
    };
    let data = small();
    let x = data.features();
    // A model written by libsvm 3.x's own svm_save_model.
    let LibsvmModel::Rbf(m) =
        read_libsvm_model(&data_dir().join("libsvm_rbf.model"), Some(10)).unwrap()
    else {
        panic!("an rbf model")
    };
    let r = reference("libsvm_rbf");
    let diff = max_abs_diff(&m.decision_function(x).unwrap(), &floats(&r["decision"]));
    assert!(
        diff < 1e-9,
        "decision values differ from libsvm's by {diff}"
    );
    // Ours, written and read back: the same decisions.
    let dir = tempfile::tempdir().unwrap();
    let fitted = SvmRbfParams {
        probability: true,
        ..Default::default()
    }
    .fit(&data)
    .unwrap();
    let path = dir.path().join("rbf.model");
    write_libsvm_rbf(&path, &fitted).unwrap();
    let LibsvmModel::Rbf(back) = read_libsvm_model(&path, Some(10)).unwrap() else {
        panic!()
    };
    let (a, b) = (
        fitted.decision_function(x).unwrap(),
        back.decision_function(x).unwrap(),
    );
    assert!(max_abs_diff(&a, &b) < 1e-12);
    assert_eq!(back.prob_ab, fitted.prob_ab);
    let lin = SvmLinearParams::default().fit(&data).unwrap();
    let path = dir.path().join("linear.model");
    write_libsvm_linear(&path, &lin).unwrap();
    let LibsvmModel::Linear(back) = read_libsvm_model(&path, Some(10)).unwrap() else {
        panic!()
    };
    assert_eq!(back.w, lin.w);
    assert_eq!(back.intercept, lin.intercept);
    let missing = read_libsvm_model(&dir.path().join("none.model"), None).unwrap_err();
    assert!(missing.to_string().contains("none.model"), "{missing}");
}

/// `|a - b| <= rel * max(1, |b|)` for every pair; returns the worst `|a - b| / max(1, |b|)`.
fn max_rel_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs() / y.abs().max(1.0))
        .fold(0.0, f64::max)
}

#[test]
fn svm_linear_smo_gives_libsvms_linear_kernel_answers() {
    let data = small();
    let x = data.features();
    for (name, c, shrinking) in [
        ("libsvm_linear", 1.0, true),
        ("libsvm_linear_c10_noshrink", 10.0, false),
    ] {
        let r = reference(name);
        assert_eq!(r["labels"], serde_json::json!([1, -1]), "{name}");
        let p = SvmLinearParams {
            c,
            solver: LinearSolver::Smo,
            shrinking,
            ..Default::default()
        };
        // The whole kernel matrix at once, and an LRU cache of a few rows (rows swapped by
        // shrinking): the same solution.
        for cache_mb in [1024.0, 0.01] {
            let m = SvmLinearParams {
                cache_mb,
                ..p.clone()
            }
            .fit(&data)
            .unwrap();
            assert!(m.converged, "{name}");
            let dec = m.decision_function(x).unwrap();
            let diff = max_rel_diff(&dec, &floats(&r["decision"]));
            assert!(
                diff < 1e-6,
                "{name}, cache {cache_mb} MB: decision values differ by {diff} (relative)"
            );
            let diff = max_rel_diff(&m.w, &floats(&r["coef"]));
            assert!(diff < 1e-6, "{name}: weights differ by {diff}");
            let want_b = r["intercept"].as_f64().unwrap();
            assert!(
                (m.intercept - want_b).abs() < 1e-6,
                "{name}: intercept {} vs libsvm {want_b}",
                m.intercept
            );
            let want: Vec<i8> = floats(&r["decision"])
                .iter()
                .map(|&v| if v > 0.0 { 1 } else { -1 })
                .collect();
            assert_eq!(m.predict(x).unwrap(), want, "{name}");
        }
    }
    // scikit-learn's SVC(kernel='linear'): its bundled libsvm stops at a slightly different
    // point (as for svm-rbf; its decision values differ from libsvm 3.x's by 2.4e-3 on these
    // rows): the same predictions, decisions within 5e-3.
    let r = reference("svc_linear");
    let m = SvmLinearParams {
        solver: LinearSolver::Smo,
        ..Default::default()
    }
    .fit(&data)
    .unwrap();
    let dec = m.decision_function(x).unwrap();
    let diff = max_abs_diff(&dec, &floats(&r["decision"]));
    assert!(diff < 5e-3, "SVC: decision values differ by {diff}");
    assert_eq!(labels_of(&m.predict(x).unwrap()), ints(&r["predict"]));
    assert!(max_abs_diff(&m.w, &floats(&r["coef"])) < 2e-3);
}

#[test]
fn svm_linear_smo_rejects_the_other_solvers_parameters() {
    let data = small();
    let err = |pairs: &[(&str, &str)]| {
        let pairs: Vec<(String, String)> = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        SvmLinearParams::from_pairs(&pairs)
            .unwrap()
            .fit(&data)
            .unwrap_err()
            .to_string()
    };
    let dcd_only = "it applies only to solver=dcd; smo solves SVC's problem: hinge loss, an \
                    unregularised intercept, stopping by smo_tol";
    assert_eq!(
        err(&[("solver", "smo"), ("loss", "squared_hinge")]),
        format!(
            "learner svm-linear: parameter loss = \"squared_hinge\" cannot be used with \
             solver=smo ({dcd_only}; leave loss at its default hinge)"
        )
    );
    assert_eq!(
        err(&[("solver", "smo"), ("bias", "2")]),
        format!(
            "learner svm-linear: parameter bias = \"2\" cannot be used with solver=smo \
             ({dcd_only}; leave bias at its default 1)"
        )
    );
    assert_eq!(
        err(&[("solver", "smo"), ("tol", "0.001")]),
        format!(
            "learner svm-linear: parameter tol = \"0.001\" cannot be used with solver=smo \
             ({dcd_only}; leave tol at its default 0.1)"
        )
    );
    assert!(err(&[("solver", "smo"), ("max_iter", "5")]).contains("parameter max_iter = \"5\""));
    assert_eq!(
        err(&[("smo_tol", "0.01")]),
        "learner svm-linear: parameter smo_tol = \"0.01\" cannot be used with solver=dcd (it \
         applies only to solver=smo; leave smo_tol at its default 0.001)"
    );
    assert!(err(&[("cache_mb", "10")]).contains("parameter cache_mb = \"10\" cannot be used"));
    let e = SvmLinearParams::from_pairs(&[("solver".into(), "newton".into())]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "learner svm-linear: parameter solver = \"newton\" is not valid (expected dcd | smo)"
    );
    let e = SvmLinearParams {
        solver: LinearSolver::Smo,
        smo_tol: f64::NAN,
        ..Default::default()
    }
    .fit(&data)
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "learner svm-linear: parameter smo_tol = \"NaN\" is not valid (expected a finite number > 0)"
    );
    // Explicit defaults of the other solver are accepted.
    let p = SvmLinearParams::from_pairs(&[
        ("solver".into(), "smo".into()),
        ("loss".into(), "hinge".into()),
        ("bias".into(), "1".into()),
        ("smo_tol".into(), "0.001".into()),
    ])
    .unwrap();
    assert_eq!(p.solver, LinearSolver::Smo);
    p.fit(&data).unwrap();
    check_errors(&p);
}

#[test]
fn svm_linear_smo_probabilities_and_save_load() {
    let data = small();
    let x = data.features();
    let p = SvmLinearParams {
        solver: LinearSolver::Smo,
        probability: true,
        ..Default::default()
    };
    let m = p.fit(&data).unwrap();
    let (a, b) = m.prob_ab.expect("a Platt sigmoid");
    assert!(
        a < 0.0,
        "P(+1) grows with the decision value (A = {a}, B = {b})"
    );
    let dec = m.decision_function(x).unwrap();
    let prob = m.predict_proba(x).unwrap().unwrap();
    for i in 0..dec.len() {
        assert!(prob[i] > 0.0 && prob[i] < 1.0);
        for j in 0..dec.len() {
            if dec[i] < dec[j] {
                assert!(prob[i] <= prob[j]);
            }
        }
    }
    // The same seed gives the same sigmoid; the decision values are those without Platt.
    assert_eq!(p.fit(&data).unwrap().prob_ab, m.prob_ab);
    let plain = SvmLinearParams {
        probability: false,
        ..p.clone()
    }
    .fit(&data)
    .unwrap();
    assert_eq!(plain.decision_function(x).unwrap(), dec);
    assert_round_trip(&m, x);
    // Through the model file of the CLI and the planner.
    use topograsp_learn::learners::{AnyModel, LearnerSpec};
    use topograsp_learn::model_file::ModelFile;
    let spec = LearnerSpec::parse("svm-linear", &p.values()).unwrap();
    let any = spec.fit(&data).unwrap();
    assert!(matches!(&any, AnyModel::SvmLinear(fitted) if *fitted == m));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("smo.tgm");
    let file = ModelFile::new(
        &spec,
        any,
        topograsp_learn::Scaler::None,
        "test",
        &data,
        0.0,
    );
    file.save(&path).unwrap();
    let back = ModelFile::load(&path).unwrap();
    assert_eq!(back, file);
    assert!(back
        .params
        .contains(&("solver".to_string(), "smo".to_string())));
    assert_eq!(back.model.decision_function(x).unwrap(), dec);
}

#[test]
fn svm_linear_lists_its_solver_parameters() {
    let info = SvmLinearParams::describe();
    let line = |name: &str| {
        let p = info.iter().find(|p| p.name == name).unwrap();
        format!("{} {} [{}] {}", p.name, p.default, p.range, p.meaning)
    };
    assert_eq!(
        line("solver"),
        "solver dcd [dcd | smo] dcd: liblinear's dual coordinate descent; smo: libsvm's SMO, as \
         SVC(kernel='linear')"
    );
    assert_eq!(
        line("smo_tol"),
        "smo_tol 0.001 [> 0] solver=smo: stopping tolerance on the KKT violation (libsvm -e)"
    );
    assert_eq!(
        line("cache_mb"),
        "cache_mb 1024 [> 0] solver=smo: kernel cache size in MB (libsvm -m)"
    );
    // The existing parameters keep their texts and defaults.
    assert_eq!(
        line("tol"),
        "tol 0.1 [> 0] stop when a full pass has max - min projected gradient <= this \
         (liblinear -e)"
    );
    let names: Vec<&str> = info.iter().map(|p| p.name).collect();
    assert_eq!(
        names,
        [
            "C",
            "solver",
            "loss",
            "tol",
            "max_iter",
            "bias",
            "shrinking",
            "smo_tol",
            "cache_mb",
            "probability",
            "seed"
        ]
    );
}
