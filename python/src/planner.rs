//! The grasp planner: a model (built-in, a model file, a libsvm model or a `Model`) and a
//! configuration checked once; `plan` releases the GIL, so threads plan in parallel.

use std::path::PathBuf;
use std::sync::Arc;

use numpy::PyReadonlyArray2;
use pyo3::prelude::*;
use serde_json::{json, Value};
use topograsp_planner::{
    default_centre_m, EvalKernel, GraspModel, ModelSource, OptionNames, Planner as Search,
    PlannerConfig,
};

use crate::arrays::points;
use crate::errors::{detached, py_err, value_err, OrFailure};
use crate::learn::Model;

/// A planner: the search configuration and the model, checked.
#[pyclass(frozen, module = "topograsp._native", name = "Planner")]
pub struct Planner {
    /// The checked search with its centre, when the centre was given.
    fixed: Option<Arc<Search>>,
    model: GraspModel,
    config: PlannerConfig,
}

/// The default configuration (haf_grasping's with `haf_grasping_compat`) as JSON.
#[pyfunction]
pub fn planner_defaults(haf_grasping_compat: bool) -> PyResult<String> {
    let cfg = if haf_grasping_compat {
        PlannerConfig::haf_grasping()
    } else {
        PlannerConfig::default()
    };
    serde_json::to_string(&cfg).map_err(py_err)
}

/// The configuration of a JSON object of `PlannerConfig` fields, `kernel` and `evaluation`
/// also as text (`haf`, `single`, `d_row:d_col:weight,...`; `scores`, `votes`).
fn config_of(text: &str) -> PyResult<PlannerConfig> {
    let mut v: Value = serde_json::from_str(text).map_err(py_err)?;
    if let Some(Value::String(k)) = v.get("kernel") {
        let kernel = EvalKernel::parse(k).map_err(py_err)?;
        v["kernel"] = serde_json::to_value(kernel).map_err(py_err)?;
    }
    if let Some(Value::String(e)) = v.get("evaluation") {
        v["evaluation"] = json!(match e.as_str() {
            "scores" | "Scores" => "Scores",
            "votes" | "Votes" => "Votes",
            other =>
                return Err(value_err(format!(
                    "evaluation {other:?}: expected scores or votes"
                ))),
        });
    }
    serde_json::from_value(v).map_err(|e| value_err(format!("planner configuration: {e}")))
}

/// How the binding spells the model options in errors.
const NAMES: OptionNames = OptionNames {
    model: "model=PATH",
    features: "features",
    range: "range_file",
    compat: "haf_grasping_compat",
};

/// The grasp model of `model`: `None` = the built-in one, a `Model`, or a path to a topograsp
/// model file or (with `features`) a libsvm model (the planner's rules and messages,
/// [`ModelSource::load_options`], as `topograsp grasp`).
fn grasp_model(
    py: Python<'_>,
    model: Option<&Bound<'_, PyAny>>,
    features: Option<String>,
    range_file: Option<PathBuf>,
    compat: bool,
) -> PyResult<GraspModel> {
    let path: Option<PathBuf> = match model {
        None => None,
        Some(m) => {
            if let Ok(m) = m.cast::<Model>() {
                if features.is_some() || range_file.is_some() {
                    return Err(value_err(
                        "a topograsp.Model carries its own scaling and features: drop features \
                         and range_file",
                    ));
                }
                let file = (*m.get().file).clone();
                return GraspModel::from_model_file(file, compat).map_err(py_err);
            }
            Some(m.extract().map_err(|_| {
                pyo3::exceptions::PyTypeError::new_err(
                    "model: expected None (the built-in model), a topograsp.Model or a path",
                )
            })?)
        }
    };
    detached(py, || {
        ModelSource::load_options(
            path.as_deref(),
            features.as_deref(),
            range_file.as_deref(),
            compat,
            &NAMES,
        )
        .or_failure()
    })
}

#[pymethods]
impl Planner {
    /// A planner for `model` with the configuration `config_json` (all `PlannerConfig`
    /// fields); `centre` `None` searches around each cloud's default centre.
    #[new]
    #[pyo3(signature = (model, config_json, centre=None, features=None, range_file=None))]
    fn new(
        py: Python<'_>,
        model: Option<&Bound<'_, PyAny>>,
        config_json: &str,
        centre: Option<[f64; 3]>,
        features: Option<String>,
        range_file: Option<PathBuf>,
    ) -> PyResult<Self> {
        let mut config = config_of(config_json)?;
        let gm = grasp_model(py, model, features, range_file, config.haf_grasping_quirks)?;
        config.centre_m = centre.unwrap_or([0.0; 3]);
        // Checked now, so that a bad option fails here and not at the first plan.
        let search = Search::new(gm.clone(), config.clone()).map_err(py_err)?;
        Ok(Planner {
            fixed: centre.map(|_| Arc::new(search)),
            model: gm,
            config,
        })
    }

    /// The checked configuration as JSON (`centre_m` is the origin when each cloud gets its
    /// own default centre).
    #[getter]
    fn config_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.config).map_err(py_err)
    }

    /// One line saying what the model is.
    #[getter]
    fn description(&self) -> String {
        self.model.description().to_string()
    }

    /// Searches `points` (`(N, 3)` float32, z up, table at z = 0) for grasps: JSON with
    /// `grasps` (best first), `windows_scored`, `rolls`, `grid_side` and `centre`.
    fn plan(&self, py: Python<'_>, points_xyz: PyReadonlyArray2<'_, f32>) -> PyResult<String> {
        let p = points(&points_xyz, "points")?;
        let fixed = self.fixed.clone();
        let (model, config) = (&self.model, &self.config);
        detached(py, || {
            let search = match fixed {
                Some(s) => s,
                None => {
                    let mut cfg = config.clone();
                    cfg.centre_m = default_centre_m(&p);
                    Arc::new(Search::new(model.clone(), cfg).or_failure()?)
                }
            };
            let found = search.plan(&p).or_failure()?;
            Ok(json!({
                "grasps": found.grasps,
                "windows_scored": found.windows_scored,
                "rolls": found.rolls,
                "grid_side": found.grid_side,
                "centre": search.config().centre_m,
            })
            .to_string())
        })
    }
}
