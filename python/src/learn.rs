//! Models (the same `.model` files as the CLI), the learners' parameter tables, metrics,
//! cross-validation and significance tests, on numpy matrices.

use std::path::PathBuf;
use std::sync::Arc;

use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyType};
use serde_json::json;
use topograsp_learn::learners::{learner_table, LearnerSpec};
use topograsp_learn::metrics::{Metrics, Summary};
use topograsp_learn::model_file::ModelFile;
use topograsp_learn::protocol::{self, labels_of, Protocol, Scaling};
use topograsp_learn::scale::{read_range_file, ScaleMethod};
use topograsp_learn::{stats, Dataset, MatRef, Model as _};

use crate::arrays::{check_len, matrix, out1, rows, vector};
use crate::errors::{detached, py_err, value_err, Failure, OrFailure};

/// A fitted model with its scaling, feature spec and names: what a `.model` file holds.
#[pyclass(frozen, module = "topograsp._native", name = "Model")]
pub struct Model {
    pub file: Arc<ModelFile>,
}

/// The scaling named `scale`, or the libsvm range file `range_file` (padded to `d` features).
fn scaling(scale: &str, range_file: Option<PathBuf>, d: usize) -> PyResult<Scaling> {
    match range_file {
        None => Ok(Scaling::Fit(ScaleMethod::parse(scale).map_err(py_err)?)),
        Some(p) => {
            let s = read_range_file(&p).map_err(py_err)?;
            let s = s.padded_to(d).map_err(|e| {
                value_err(format!(
                    "range file {} does not fit the data: {e}",
                    p.display()
                ))
            })?;
            Ok(Scaling::Fixed(s))
        }
    }
}

/// The labelled dataset of `x` (`n x d`), `y` (+1 / -1) and optional groups and chunks.
pub fn dataset(
    x: &PyReadonlyArray2<'_, f64>,
    y: &PyReadonlyArray1<'_, i8>,
    groups: Option<PyReadonlyArray1<'_, u64>>,
    chunks: Option<PyReadonlyArray1<'_, u8>>,
) -> PyResult<Dataset> {
    let (xv, n, d) = matrix(x, "X")?;
    let yv = vector(y, "y")?;
    check_len(yv.len(), n, "y")?;
    let mut data = Dataset::new(xv, d, yv).map_err(py_err)?;
    if let Some(g) = groups {
        let g = vector(&g, "groups")?;
        check_len(g.len(), n, "groups")?;
        data = data.with_groups(g).map_err(py_err)?;
    }
    if let Some(c) = chunks {
        let c = vector(&c, "chunks")?;
        check_len(c.len(), n, "chunks")?;
        data = data.with_chunks(Some(c)).map_err(py_err)?;
    }
    Ok(data)
}

#[pymethods]
impl Model {
    /// Fits `learner` with `params` (name=value pairs as on the CLI) on `x` (`n x d`
    /// float64) and `y` (+1 / -1), scaling fitted on these rows (`scale`) or taken from a
    /// libsvm range file.
    #[staticmethod]
    #[pyo3(signature = (x, y, learner, params, scale="minmax", range_file=None, feature_spec="custom", feature_names=None, groups=None))]
    #[allow(clippy::too_many_arguments)]
    fn train(
        py: Python<'_>,
        x: PyReadonlyArray2<'_, f64>,
        y: PyReadonlyArray1<'_, i8>,
        learner: &str,
        params: Vec<(String, String)>,
        scale: &str,
        range_file: Option<PathBuf>,
        feature_spec: &str,
        feature_names: Option<Vec<String>>,
        groups: Option<PyReadonlyArray1<'_, u64>>,
    ) -> PyResult<Model> {
        let spec = LearnerSpec::parse(learner, &params).map_err(py_err)?;
        let mut data = dataset(&x, &y, groups, None)?;
        if let Some(names) = feature_names {
            data = data.with_feature_names(names).map_err(py_err)?;
        }
        let sc = scaling(scale, range_file, data.n_features())?;
        let feature_spec = feature_spec.to_string();
        let file = detached(py, || {
            let t = protocol::fit_scaled(&spec, &sc, &data).or_failure()?;
            Ok::<_, Failure>(ModelFile::new(
                &spec,
                t.model,
                t.scaler,
                &feature_spec,
                &data,
                t.build_seconds,
            ))
        })?;
        Ok(Model {
            file: Arc::new(file),
        })
    }

    /// Reads a model file (as `topograsp train` writes it), checked.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Model> {
        let file = detached(py, || ModelFile::load(&path).or_failure())?;
        Ok(Model {
            file: Arc::new(file),
        })
    }

    /// A model from the bytes of a model file.
    #[staticmethod]
    fn from_bytes(py: Python<'_>, data: Vec<u8>) -> PyResult<Model> {
        let file = detached(py, || {
            ModelFile::from_bytes(&data, std::path::Path::new("<bytes>")).or_failure()
        })?;
        Ok(Model {
            file: Arc::new(file),
        })
    }

    /// Writes the model file atomically.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let f = self.file.clone();
        detached(py, || f.save(&path).or_failure())
    }

    /// The model file's bytes.
    fn to_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let b = self.file.to_bytes().map_err(py_err)?;
        Ok(PyBytes::new(py, &b))
    }

    /// Pickling goes through the model file's bytes (data only, checked on loading).
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyBytes>,))> {
        let ty: Bound<'py, PyType> = slf.get_type();
        let bytes = slf.get().to_bytes(slf.py())?;
        Ok((ty.getattr("from_bytes")?, (bytes,)))
    }

    /// The decision value per row of `x` (unscaled): larger = more likely a grasp, `> 0`
    /// predicts +1.
    fn decision_function<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (xv, d) = rows(&x, "X")?;
        let f = self.file.clone();
        let s = detached(py, || f.decision_function_rows(xv, d).or_failure())?;
        Ok(out1(py, s))
    }

    /// +1 where the decision value is > 0, else -1.
    fn predict<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<Bound<'py, PyArray1<i8>>> {
        let (xv, d) = rows(&x, "X")?;
        let f = self.file.clone();
        let s = detached(py, || f.decision_function_rows(xv, d).or_failure())?;
        Ok(out1(py, labels_of(&s)))
    }

    /// The probability of +1 per row, for learners that have one.
    fn predict_proba<'py>(
        &self,
        py: Python<'py>,
        x: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (xv, d) = rows(&x, "X")?;
        let f = self.file.clone();
        let p = detached(py, || f.predict_proba_rows(xv, d).or_failure())?;
        match p {
            Some(p) => Ok(out1(py, p)),
            None => Err(pyo3::exceptions::PyAttributeError::new_err(format!(
                "the {} model has no probabilities (svm-rbf has them with probability=true; \
                 see topograsp.learners())",
                self.file.learner
            ))),
        }
    }

    /// Whether `predict_proba` answers.
    #[getter]
    fn has_proba(&self) -> bool {
        let d = self.file.model.n_features();
        MatRef::new(&[], d)
            .ok()
            .and_then(|m| self.file.model.predict_proba(m).ok())
            .flatten()
            .is_some()
    }

    /// The learner's name.
    #[getter]
    fn learner(&self) -> String {
        self.file.learner.clone()
    }

    /// Every parameter's effective value, as text.
    #[getter]
    fn params(&self) -> Vec<(String, String)> {
        self.file.params.clone()
    }

    /// The feature spec the model was trained on (e.g. `bcf`).
    #[getter]
    fn feature_spec(&self) -> String {
        self.file.feature_spec.clone()
    }

    /// The feature names, in column order.
    #[getter]
    fn feature_names(&self) -> Vec<String> {
        self.file.feature_names.clone()
    }

    /// Number of features the model takes.
    #[getter]
    fn n_features(&self) -> usize {
        self.file.model.n_features()
    }

    /// The scaling, as text.
    #[getter]
    fn scaling(&self) -> String {
        self.file.scaler.describe()
    }

    /// Seconds the fit took.
    #[getter]
    fn build_seconds(&self) -> f64 {
        self.file.build_seconds
    }

    /// The topograsp version that wrote the model.
    #[getter]
    fn tool_version(&self) -> String {
        self.file.tool_version.clone()
    }

    fn __repr__(&self) -> String {
        let params: Vec<String> = self
            .file
            .params
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect();
        format!(
            "Model({} on {} features ({}), {}; scaling {})",
            self.file.learner,
            self.file.model.n_features(),
            self.file.feature_spec,
            params.join(" "),
            self.file.scaler.describe()
        )
    }
}

/// The learners' parameter tables as JSON (`topograsp learners --format json`).
#[pyfunction]
pub fn learners_json(names: Vec<String>) -> PyResult<String> {
    let t = learner_table(&names).map_err(py_err)?;
    serde_json::to_string(&t).map_err(py_err)
}

/// Whether `learner` with `params` fits models that answer `predict_proba` (known before
/// fitting); an unknown learner or parameter raises the CLI's error.
#[pyfunction]
pub fn learner_has_proba(learner: &str, params: Vec<(String, String)>) -> PyResult<bool> {
    Ok(LearnerSpec::parse(learner, &params)
        .map_err(py_err)?
        .has_proba())
}

/// Every metric of `scores` against `y` (+1 / -1), labels from `scores > 0`, as JSON (the
/// numbers of `topograsp evaluate --format json`).
#[pyfunction]
pub fn metrics_json(
    y: PyReadonlyArray1<'_, i8>,
    scores: PyReadonlyArray1<'_, f64>,
) -> PyResult<String> {
    let y = vector(&y, "y")?;
    let s = vector(&scores, "scores")?;
    check_len(s.len(), y.len(), "scores")?;
    let m = Metrics::compute(&y, &labels_of(&s), &s).map_err(py_err)?;
    serde_json::to_string(&m).map_err(py_err)
}

/// Cross-validation of one learner under one protocol, as `topograsp cv --format json`.
#[pyfunction]
#[pyo3(signature = (x, y, learner, params, protocol, test_portion, seed, scale, groups=None, chunks=None, range_file=None))]
#[allow(clippy::too_many_arguments)]
pub fn cross_validate_json(
    py: Python<'_>,
    x: PyReadonlyArray2<'_, f64>,
    y: PyReadonlyArray1<'_, i8>,
    learner: &str,
    params: Vec<(String, String)>,
    protocol: &str,
    test_portion: Option<f64>,
    seed: u64,
    scale: &str,
    groups: Option<PyReadonlyArray1<'_, u64>>,
    chunks: Option<PyReadonlyArray1<'_, u8>>,
    range_file: Option<PathBuf>,
) -> PyResult<String> {
    let spec = LearnerSpec::parse_seeded(learner, &params, seed).map_err(py_err)?;
    if protocol == "separate" {
        return Err(value_err(
            "protocol \"separate\" has no split: train a Model and score the test set",
        ));
    }
    let p = Protocol::from_name(protocol, test_portion).map_err(py_err)?;
    let data = dataset(&x, &y, groups, chunks)?;
    let sc = scaling(scale, range_file, data.n_features())?;
    let (folds, summary) = detached(py, || {
        protocol::cross_validate(&spec, &sc, &data, &p, seed, |_| Ok(())).or_failure()
    })?;
    let times =
        |f: fn(&protocol::FoldResult) -> f64| Summary::of(&folds.iter().map(f).collect::<Vec<_>>());
    let params: serde_json::Map<String, serde_json::Value> = spec
        .values()
        .into_iter()
        .map(|(k, v)| (k, serde_json::Value::String(v)))
        .collect();
    let v = json!({
        "protocol": p.describe(),
        "seed": seed,
        "learner": spec.name(),
        "params": params,
        "scaling": sc.name(),
        "n_instances": data.n_rows(),
        "folds": folds,
        "summary": summary,
        "build_seconds": times(|f| f.build_seconds),
        "predict_seconds": times(|f| f.predict_seconds),
        "std": protocol::STD_CONVENTION,
    });
    Ok(v.to_string())
}

/// McNemar's exact test: (A right and B wrong, A wrong and B right, two-sided p-value).
#[pyfunction]
pub fn mcnemar(
    y: PyReadonlyArray1<'_, i8>,
    pred_a: PyReadonlyArray1<'_, i8>,
    pred_b: PyReadonlyArray1<'_, i8>,
) -> PyResult<(u64, u64, f64)> {
    let y = vector(&y, "y")?;
    let a = vector(&pred_a, "pred_a")?;
    let b = vector(&pred_b, "pred_b")?;
    let r = stats::mcnemar_exact(&y, &a, &b).map_err(py_err)?;
    Ok((r.a_right_b_wrong, r.a_wrong_b_right, r.p_value))
}

/// Dietterich's 5x2cv paired t-test of two learners (`NAME` or `NAME:k=v,k=v`) on the error
/// rate: (t, df, p-value, the 5 x 2 differences A minus B).
#[pyfunction]
#[pyo3(signature = (x, y, learner_a, learner_b, grouped, seed, scale, groups=None))]
#[allow(clippy::too_many_arguments)]
pub fn five_by_two_cv(
    py: Python<'_>,
    x: PyReadonlyArray2<'_, f64>,
    y: PyReadonlyArray1<'_, i8>,
    learner_a: &str,
    learner_b: &str,
    grouped: bool,
    seed: u64,
    scale: &str,
    groups: Option<PyReadonlyArray1<'_, u64>>,
) -> PyResult<(f64, f64, f64, Vec<[f64; 2]>)> {
    let la = LearnerSpec::parse_text(learner_a).map_err(py_err)?;
    let lb = LearnerSpec::parse_text(learner_b).map_err(py_err)?;
    let data = dataset(&x, &y, groups, None)?;
    let sc = Scaling::Fit(ScaleMethod::parse(scale).map_err(py_err)?);
    let (t, diffs) = detached(py, || {
        protocol::five_by_two_cv(&la, &lb, &sc, &data, grouped, seed, || {}).or_failure()
    })?;
    Ok((t.t, t.df, t.p_value, diffs.to_vec()))
}
