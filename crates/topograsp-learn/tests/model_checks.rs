//! Model files that pass the checksum but hold an inconsistent model: every learner's
//! structural check, the ensembles', and the file's own (learner name, feature names, scaler).
//! Each case builds a valid file around a corrupted model and asserts the exact message.

use serde_json::{json, Value};
use std::path::Path;
use topograsp_learn::learners::{list_learners, AnyModel, LearnerSpec};
use topograsp_learn::model_file::ModelFile;
use topograsp_learn::{Dataset, Scaler};

/// 24 rows, 2 features, separable by the first feature with some overlap in the second.
fn data() -> Dataset {
    let mut x = Vec::new();
    let mut y = Vec::new();
    for i in 0..24 {
        let a = f64::from(i) / 4.0 - 3.0;
        let b = f64::from((i * 7) % 5) / 5.0 - 0.5;
        x.extend_from_slice(&[a, b]);
        y.push(if a + 0.3 * b > 0.0 { 1 } else { -1 });
    }
    Dataset::new(x, 2, y).unwrap()
}

fn pairs(p: &[(&str, &str)]) -> Vec<(String, String)> {
    p.iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

fn fit(name: &str, p: &[(&str, &str)]) -> (LearnerSpec, AnyModel) {
    let spec = LearnerSpec::parse(name, &pairs(p)).unwrap();
    let model = spec.fit(&data()).unwrap();
    (spec, model)
}

/// The load error of a file holding `file`, encoded with a valid checksum.
fn load_error(file: &ModelFile) -> String {
    let bytes = file.to_bytes().unwrap();
    ModelFile::from_bytes(&bytes, Path::new("m.tgm"))
        .unwrap_err()
        .to_string()
}

/// The load error of a file holding `model` (fitted by `spec`) unscaled.
fn model_error(spec: &LearnerSpec, model: AnyModel) -> String {
    load_error(&ModelFile::new(
        spec,
        model,
        Scaler::None,
        "custom",
        &data(),
        0.0,
    ))
}

/// `model` with its JSON form edited by `edit`.
fn edited(model: &AnyModel, edit: impl FnOnce(&mut Value)) -> AnyModel {
    let mut v = serde_json::to_value(model).unwrap();
    edit(&mut v);
    serde_json::from_value(v).unwrap()
}

#[test]
fn every_learners_fitted_model_passes_its_check() {
    let d = data();
    for info in list_learners() {
        let spec = LearnerSpec::parse(info.name, &[]).unwrap();
        let model = spec.fit(&d).unwrap();
        assert_eq!(model.check(), Ok(()), "{}", info.name);
        let file = ModelFile::new(&spec, model, Scaler::None, "custom", &d, 0.0);
        let back = ModelFile::from_bytes(&file.to_bytes().unwrap(), Path::new("m.tgm")).unwrap();
        assert_eq!(back, file, "{}", info.name);
    }
    // With Platt scaling and a scaler as well.
    for name in ["svm-linear", "svm-rbf"] {
        let (spec, model) = fit(name, &[("probability", "true")]);
        let scaler = Scaler::Standard {
            means: vec![0.0, 0.1],
            stds: vec![1.0, 0.0],
        };
        let file = ModelFile::new(&spec, model, scaler, "custom", &data(), 0.0);
        assert!(ModelFile::from_bytes(&file.to_bytes().unwrap(), Path::new("m.tgm")).is_ok());
    }
}

#[test]
fn svm_linear_with_bad_numbers_is_refused() {
    let (spec, model) = fit("svm-linear", &[("probability", "true")]);
    let AnyModel::SvmLinear(good) = model else {
        panic!()
    };
    let with = |f: &dyn Fn(&mut topograsp_learn::svm_linear::SvmLinearModel)| {
        let mut m = good.clone();
        f(&mut m);
        model_error(&spec, AnyModel::SvmLinear(m))
    };
    assert_eq!(
        with(&|m| m.w[1] = f64::NAN),
        "m.tgm: the svm-linear model is inconsistent: weight w[1] is NaN (every value must be \
         finite)"
    );
    assert_eq!(
        with(&|m| m.intercept = f64::INFINITY),
        "m.tgm: the svm-linear model is inconsistent: the intercept is inf (it must be finite)"
    );
    assert_eq!(
        with(&|m| m.prob_ab = Some((-1.0, f64::NAN))),
        "m.tgm: the svm-linear model is inconsistent: the Platt sigmoid (A, B) = (-1, NaN) is \
         not finite"
    );
    assert_eq!(
        with(&|m| m.w.clear()),
        "m.tgm: the svm-linear model is inconsistent: it has no weights (expected one per \
         feature)"
    );
    // Weights of the wrong length: the file names the 2 features it was trained on.
    assert_eq!(
        with(&|m| m.w.push(0.5)),
        "m.tgm: the svm-linear model takes 3 features but the file names 2"
    );
}

#[test]
fn svm_rbf_with_inconsistent_support_vectors_is_refused() {
    let (spec, model) = fit("svm-rbf", &[("probability", "true")]);
    let AnyModel::SvmRbf(good) = model else {
        panic!()
    };
    let n = good.n_support();
    assert!(n >= 2 && good.support.len() == n);
    let with = |f: &dyn Fn(&mut topograsp_learn::svm_rbf::SvmRbfModel)| {
        let mut m = good.clone();
        f(&mut m);
        model_error(&spec, AnyModel::SvmRbf(m))
            .strip_prefix("m.tgm: the svm-rbf model is inconsistent: ")
            .expect("a model error")
            .to_string()
    };
    assert_eq!(
        with(&|m| m.gamma = 0.0),
        "the kernel gamma is 0 (expected a finite number > 0)"
    );
    assert_eq!(
        with(&|m| m.gamma = -0.5),
        "the kernel gamma is -0.5 (expected a finite number > 0)"
    );
    assert_eq!(
        with(&|m| m.rho = f64::NAN),
        "rho is NaN (it must be finite)"
    );
    assert_eq!(
        with(&|m| {
            m.sv.pop();
        }),
        format!(
            "{} support-vector values for {n} coefficients of 2 features (expected {n} x 2)",
            2 * n - 1
        )
    );
    assert_eq!(
        with(&|m| {
            m.coef.pop();
        }),
        format!(
            "{} support-vector values for {} coefficients of 2 features (expected {} x 2)",
            2 * n,
            n - 1,
            n - 1
        )
    );
    assert_eq!(
        with(&|m| {
            m.sv_norms.pop();
        }),
        format!(
            "{} support-vector norms for {n} coefficients (expected one per support vector)",
            n - 1
        )
    );
    assert_eq!(
        with(&|m| m.support.push(0)),
        format!(
            "{} training-row indices for {n} support vectors (expected {n}, or none)",
            n + 1
        )
    );
    assert_eq!(
        with(&|m| m.coef[1] = f64::NEG_INFINITY),
        "coefficient coef[1] is -inf (every value must be finite)"
    );
    assert_eq!(
        with(&|m| m.sv[3] = f64::NAN),
        "feature 1 of support vector 1 is NaN (every value must be finite)"
    );
    let (stored, actual) = (good.sv_norms[0] + 1.0, good.sv_norms[0]);
    assert_eq!(
        with(&|m| m.sv_norms[0] += 1.0),
        format!(
            "the stored squared norm of support vector 0 is {stored} but its values give {actual}"
        )
    );
    assert_eq!(
        with(&|m| m.prob_ab = Some((f64::INFINITY, 0.0))),
        "the Platt sigmoid (A, B) = (inf, 0) is not finite"
    );
    assert_eq!(
        with(&|m| m.n_features = 0),
        "it has 0 features (expected at least 1)"
    );
    // A feature count so large that support vectors x features overflows.
    assert_eq!(
        with(&|m| m.n_features = usize::MAX),
        format!(
            "{} support-vector values for {n} coefficients of {} features (expected {n} x {})",
            2 * n,
            usize::MAX,
            usize::MAX
        )
    );
}

#[test]
fn sgd_and_logistic_with_bad_weights_are_refused() {
    let (spec, model) = fit("sgd", &[]);
    let AnyModel::Sgd(mut m) = model else {
        panic!()
    };
    m.w[0] = f64::NAN;
    assert_eq!(
        model_error(&spec, AnyModel::Sgd(m)),
        "m.tgm: the sgd model is inconsistent: weight w[0] is NaN (every value must be finite)"
    );
    let (spec, model) = fit("logistic", &[]);
    let AnyModel::Logistic(mut m) = model else {
        panic!()
    };
    m.intercept = f64::NAN;
    assert_eq!(
        model_error(&spec, AnyModel::Logistic(m)),
        "m.tgm: the logistic model is inconsistent: the intercept is NaN (it must be finite)"
    );
}

#[test]
fn knn_with_a_bad_label_or_value_is_refused() {
    let (spec, model) = fit("knn", &[]);
    let bad = edited(&model, |v| v["Knn"]["y"][5] = json!(0));
    assert_eq!(
        model_error(&spec, bad),
        "m.tgm: the knn model is inconsistent: label of training row 5 is 0 (expected +1 or -1)"
    );
    let AnyModel::Knn(m) = &model else { panic!() };
    assert_eq!(m.check(), Ok(()));
}

#[test]
fn ensembles_check_their_members() {
    let (spec, model) = fit("vote", &[("learners", "svm-linear;logistic")]);
    assert_eq!(
        model_error(
            &spec,
            edited(&model, |v| v["Vote"]["n_features"] = json!(3))
        ),
        "m.tgm: the vote model is inconsistent: member 0 (svm-linear) takes 2 features but the \
         vote takes 3"
    );
    assert_eq!(
        model_error(&spec, edited(&model, |v| v["Vote"]["members"] = json!([]))),
        "m.tgm: the vote model is inconsistent: it has no members (expected at least one)"
    );
    let nested = edited(&model, |v| {
        let inner = v.clone();
        v["Vote"]["members"][1] = inner;
    });
    assert_eq!(
        model_error(&spec, nested),
        "m.tgm: the vote model is inconsistent: member 1 is a vote model (members of vote \
         cannot be vote or stack)"
    );
    let (spec, model) = fit("vote", &[("learners", "logistic;knn")]);
    let bad_member = edited(&model, |v| v["Vote"]["members"][1]["Knn"]["k"] = json!(25));
    assert_eq!(
        model_error(&spec, bad_member),
        "m.tgm: the vote model is inconsistent: member 1 (knn): k = 25 for 24 training rows"
    );

    let (spec, model) = fit("stack", &[("learners", "logistic;knn"), ("folds", "3")]);
    assert_eq!(
        model_error(&spec, edited(&model, |v| v["Stack"]["base"] = json!([]))),
        "m.tgm: the stack model is inconsistent: it has no base learners (expected at least one)"
    );
    let bad_final = edited(&model, |v| {
        v["Stack"]["final_model"]["Logistic"]["w"] = json!([0.5]);
    });
    assert_eq!(
        model_error(&spec, bad_final),
        "m.tgm: the stack model is inconsistent: the final model does not take one value per \
         base learner"
    );
    let (_, vote) = fit("vote", &[("learners", "logistic")]);
    let final_vote = edited(&model, |v| {
        v["Stack"]["final_model"] = serde_json::to_value(&vote).unwrap();
    });
    assert_eq!(
        model_error(&spec, final_vote),
        "m.tgm: the stack model is inconsistent: the final model is a vote model (it cannot be \
         vote or stack)"
    );
    let bad_base = edited(&model, |v| v["Stack"]["base"][1]["Knn"]["k"] = json!(0));
    assert_eq!(
        model_error(&spec, bad_base),
        "m.tgm: the stack model is inconsistent: base learner 1 (knn): k = 0 for 24 training rows"
    );
}

#[test]
fn the_file_must_agree_with_its_model() {
    let (spec, model) = fit("logistic", &[]);
    let file = ModelFile::new(&spec, model, Scaler::None, "custom", &data(), 0.0);
    let mut f = file.clone();
    f.learner = "svm-rbf".into();
    assert_eq!(
        load_error(&f),
        "m.tgm: the file names learner \"svm-rbf\" but holds a logistic model"
    );
    let mut f = file.clone();
    f.feature_names.push("f3".into());
    assert_eq!(
        load_error(&f),
        "m.tgm: the logistic model takes 2 features but the file names 3"
    );
    let minmax = |mins: Vec<f64>, maxs: Vec<f64>| Scaler::MinMax {
        lower: -1.0,
        upper: 1.0,
        mins,
        maxs,
    };
    let with_scaler = |s: Scaler| {
        let mut f = file.clone();
        f.scaler = s;
        load_error(&f)
    };
    assert_eq!(
        with_scaler(minmax(vec![0.0, 0.0, 0.0], vec![1.0, 1.0, 1.0])),
        "m.tgm: the scaler is inconsistent: 3 min values for a model of 2 features (expected \
         one per feature)"
    );
    assert_eq!(
        with_scaler(minmax(vec![0.0, 0.0], vec![1.0])),
        "m.tgm: the scaler is inconsistent: 1 max values for a model of 2 features (expected \
         one per feature)"
    );
    assert_eq!(
        with_scaler(minmax(vec![0.0, f64::NAN], vec![1.0, 1.0])),
        "m.tgm: the scaler is inconsistent: min[1] is NaN (every value must be finite)"
    );
    assert_eq!(
        with_scaler(Scaler::MinMax {
            lower: f64::NAN,
            upper: 1.0,
            mins: vec![0.0; 2],
            maxs: vec![1.0; 2],
        }),
        "m.tgm: the scaler is inconsistent: the target range [NaN, 1] is not finite"
    );
    assert_eq!(
        with_scaler(Scaler::Standard {
            means: vec![0.0; 2],
            stds: vec![1.0, -2.0],
        }),
        "m.tgm: the scaler is inconsistent: std[1] is -2 (expected >= 0)"
    );
}
