//! A saved model scored on a feature file: what `topograsp evaluate`, `predict` and `compare`
//! compute, and the web page's mode 4 ("Test a created model"), so the front ends share one
//! rule for feature widths and names.

use std::path::Path;
use std::time::Instant;

use serde_json::{json, Value};
use topograsp_features::files::{read_features, Format};
use topograsp_learn::metrics::Metrics;
use topograsp_learn::model_file::ModelFile;
use topograsp_learn::protocol::labels_of;
use topograsp_learn::{Dataset, LearnError, MatRef, Model};

/// Why a model could not score a feature file.
#[derive(Debug, thiserror::Error)]
pub enum ScoreError {
    /// The file's rows do not fit the model (the message names the file and both widths).
    #[error("{0}")]
    Mismatch(String),
    /// Reading the model or feature file, scaling or predicting failed.
    #[error(transparent)]
    Learn(#[from] LearnError),
    /// The feature file could not be read.
    #[error(transparent)]
    Features(#[from] topograsp_features::FeatureError),
}

/// A model's scores on a feature file.
#[derive(Debug, Clone, PartialEq)]
pub struct Scored {
    /// One decision value per row (`> 0` predicts +1).
    pub scores: Vec<f64>,
    /// Time of the model's decision function over all rows.
    pub predict_seconds: f64,
    /// Warnings for people (a feature named differently from the model's).
    pub warnings: Vec<String>,
}

/// The model's scores on a scaled copy of `data` read from `what`.
pub fn score(mf: &ModelFile, data: &Dataset, what: &Path) -> Result<Scored, ScoreError> {
    score_rows(
        mf,
        data.features().data,
        data.n_features(),
        &data.feature_names,
        what,
    )
}

/// The model's scores on a scaled copy of the row-major `x` (`n_features` columns named
/// `names`, read from `what`).
///
/// An svmlight file without sidecar names no width: its rows are as wide as its highest index,
/// so trailing zero attributes are missing. Such rows are padded with zeros to the model's
/// width, as libsvm reads them; any other width mismatch is an error.
pub fn score_rows(
    mf: &ModelFile,
    x: &[f64],
    n_features: usize,
    names: &[String],
    what: &Path,
) -> Result<Scored, ScoreError> {
    let expected = mf.model.n_features();
    // A file without names (svmlight or .npy without sidecar) reads as f1, f2, ...
    let unnamed = names
        .iter()
        .enumerate()
        .all(|(k, n)| *n == format!("f{}", k + 1));
    let svmlight = Format::from_path(what) == Format::Svmlight;
    let mut x = x.to_vec();
    if unnamed && svmlight && n_features < expected && n_features > 0 {
        x = x
            .chunks_exact(n_features)
            .flat_map(|row| {
                row.iter()
                    .copied()
                    .chain(std::iter::repeat_n(0.0, expected - n_features))
            })
            .collect();
    } else if n_features != expected {
        return Err(ScoreError::Mismatch(format!(
            "{} has {} features but the model was trained on {expected} ({})",
            what.display(),
            n_features,
            if mf.feature_spec.is_empty() {
                "unknown spec".to_string()
            } else {
                format!("feature spec {:?}", mf.feature_spec)
            }
        )));
    }
    let n_features = expected;
    let mut warnings = Vec::new();
    if !unnamed && mf.feature_names.len() == n_features && mf.feature_names != names {
        let k = mf
            .feature_names
            .iter()
            .zip(names)
            .position(|(a, b)| a != b)
            .unwrap_or(0);
        warnings.push(format!(
            "{}: feature {} is named {:?} but the model's is {:?}",
            what.display(),
            k + 1,
            names[k],
            mf.feature_names[k]
        ));
    }
    mf.scaler.check_features(n_features)?;
    mf.scaler.transform_in_place(&mut x, n_features);
    let t0 = Instant::now();
    let scores = mf
        .model
        .decision_function(MatRef::new(&x, n_features).map_err(LearnError::from)?)?;
    Ok(Scored {
        scores,
        predict_seconds: t0.elapsed().as_secs_f64(),
        warnings,
    })
}

/// Every metric of a model on a labelled feature file.
#[derive(Debug, Clone)]
pub struct Evaluation {
    /// The model file as loaded.
    pub model: ModelFile,
    /// Its metrics on the file's rows.
    pub metrics: Metrics,
    /// Time of the decision function over all rows.
    pub predict_seconds: f64,
    /// Warnings for people.
    pub warnings: Vec<String>,
}

impl Evaluation {
    /// The JSON object of `topograsp evaluate --format json`: precision, recall, f1, accuracy,
    /// auroc, confusion_matrix, roc, n_instances, times, learner, params, scaling,
    /// zero_division.
    pub fn to_json(&self) -> Value {
        evaluation_json(&self.metrics, &self.model, self.predict_seconds)
    }
}

/// Loads the model at `model` and the labelled feature file at `features` and computes every
/// metric (`topograsp evaluate`).
pub fn evaluate_files(model: &Path, features: &Path) -> Result<Evaluation, ScoreError> {
    let mf = ModelFile::load(model)?;
    let data = read_features(features)?.dataset;
    let s = score(&mf, &data, features)?;
    let metrics = Metrics::compute(data.labels(), &labels_of(&s.scores), &s.scores)?;
    Ok(Evaluation {
        model: mf,
        metrics,
        predict_seconds: s.predict_seconds,
        warnings: s.warnings,
    })
}

/// The JSON object of one evaluation (see [`Evaluation::to_json`]).
pub fn evaluation_json(m: &Metrics, mf: &ModelFile, predict_seconds: f64) -> Value {
    let n = m.n_instances.max(1) as f64;
    let params: serde_json::Map<String, Value> = mf
        .params
        .iter()
        .map(|(k, v)| (k.clone(), Value::String(v.clone())))
        .collect();
    json!({
        "precision": m.precision,
        "recall": m.recall,
        "f1": m.f1,
        "accuracy": m.accuracy,
        "auroc": m.auroc,
        "confusion_matrix": m.confusion_matrix,
        "roc": m.roc,
        "n_instances": m.n_instances,
        "predict_seconds": predict_seconds,
        "predict_seconds_per_instance": predict_seconds / n,
        "build_seconds": mf.build_seconds,
        "learner": mf.learner,
        "params": Value::Object(params),
        "scaling": mf.scaler.describe(),
        "zero_division": m.zero_division,
    })
}
