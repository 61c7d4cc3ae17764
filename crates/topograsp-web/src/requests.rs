//! The JSON bodies the API accepts, decoded and checked without a socket, a runtime or a file.
//!
//! Every `POST` handler takes its body through [`decode`] and the checks here, then does what
//! needs the server (paths resolved inside the root, a run queued, a cloud read). Keeping this
//! step pure lets the fuzz target `web_requests` (issue 16) feed it any bytes, and lets a
//! second front end check the same bodies with the same messages.

use std::path::Path;

use axum::http::StatusCode;
use serde::de::DeserializeOwned;
use serde::Deserialize;
use serde_json::{json, Value};
use topograsp_learn::learners::LearnerSpec;
use topograsp_pipeline::engine::Entry;
use topograsp_pipeline::{adapters, Experiment};
use topograsp_planner::{short_number, PlannerConfig};

use crate::ApiError;
use topograsp_io::causes::one_line;

/// The routes whose bodies are JSON, as the router names them (the fuzz target picks one).
pub const JSON_ROUTES: [&str; 5] = [
    "/api/learners/check",
    "/api/experiments/check",
    "/api/runs",
    "/api/evaluate",
    "/api/grasp",
];

/// A JSON body as its type: 400 with serde's message (line and column) when it does not fit.
/// serde_json refuses nesting deeper than 128 levels, so a deep body is an error, not a stack
/// overflow; the body's size is limited before this by the router (`max_body_bytes`).
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, ApiError> {
    serde_json::from_slice(bytes)
        .map_err(|e| ApiError::bad_request(format!("the JSON body does not fit: {e}")))
}

/// A body of one of [`JSON_ROUTES`], decoded.
#[derive(Debug)]
pub enum Body {
    /// `POST /api/learners/check`.
    LearnerCheck(LearnerCheck),
    /// `POST /api/experiments/check` and `POST /api/runs`.
    Experiment(ExperimentBody),
    /// `POST /api/evaluate`.
    Evaluate(EvaluateBody),
    /// `POST /api/grasp`.
    Grasp(GraspBody),
}

/// Decodes the body of `route` (one of [`JSON_ROUTES`]); 404 for another route.
pub fn decode_route(route: &str, bytes: &[u8]) -> Result<Body, ApiError> {
    Ok(match route {
        "/api/learners/check" => Body::LearnerCheck(decode(bytes)?),
        "/api/experiments/check" | "/api/runs" => Body::Experiment(decode(bytes)?),
        "/api/evaluate" => Body::Evaluate(decode(bytes)?),
        "/api/grasp" => Body::Grasp(decode(bytes)?),
        _ => return Err(ApiError::not_found(format!("no JSON route {route}"))),
    })
}

/// `POST /api/learners/check`: a learner and its parameters as name = value texts.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearnerCheck {
    /// The learner's name (`topograsp learners`).
    pub name: String,
    /// `[name, value]` pairs, as `topograsp train --param name=value`.
    #[serde(default)]
    pub params: Vec<(String, String)>,
}

impl LearnerCheck {
    /// Each parameter checked by the learner's own parser (the texts `topograsp train --param`
    /// prints), then all together: `{ok, learner, errors: {param: message}, error, values}`.
    /// 422 for an unknown learner.
    pub fn answer(&self) -> Result<Value, ApiError> {
        if let Err(e) = LearnerSpec::parse(&self.name, &[]) {
            return Err(ApiError::invalid("unknown learner", &e));
        }
        let mut errors = serde_json::Map::new();
        for (k, v) in &self.params {
            if let Err(e) = LearnerSpec::parse(&self.name, &[(k.clone(), v.clone())]) {
                errors.insert(k.clone(), Value::String(one_line(&e)));
            }
        }
        let (ok, values, error) = match LearnerSpec::parse(&self.name, &self.params) {
            Ok(spec) => (errors.is_empty(), Some(spec.values()), None),
            Err(e) => (false, None, Some(one_line(&e))),
        };
        Ok(json!({
            "ok": ok,
            "learner": self.name,
            "errors": errors,
            "error": error,
            "values": values,
        }))
    }
}

/// `POST /api/experiments/check` and `POST /api/runs`: an experiment file's text.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentBody {
    /// The experiment file's text.
    pub toml: String,
    /// Where it is (relative to the root); relative paths in it are relative to its folder.
    #[serde(default)]
    pub path: Option<String>,
    /// Entry point for `POST /api/runs` (default `pcd`).
    #[serde(default)]
    pub from: Option<String>,
}

impl ExperimentBody {
    /// The file name the experiment is checked as (`path`, default `experiment.toml`).
    pub fn file_name(&self) -> &str {
        self.path.as_deref().unwrap_or("experiment.toml")
    }

    /// The entry point `from` (400 for another value).
    pub fn entry(&self) -> Result<Entry, ApiError> {
        match self.from.as_deref() {
            None => Ok(Entry::Pcd),
            Some(f) => Entry::parse(f).ok_or_else(|| {
                ApiError::bad_request(format!(
                    "bad value {f:?} for `from`; expected pcd, grids, features or model"
                ))
            }),
        }
    }

    /// Parses the experiment as `topograsp run` does, as if it were the file `file` (keys,
    /// values, every learner's parameters); 422 naming the file. Whether its paths stay inside
    /// the server's root is the caller's check.
    pub fn experiment(&self, file: &Path) -> Result<Experiment, ApiError> {
        let exp = Experiment::parse(&self.toml, file)
            .map_err(|e| ApiError::invalid("bad experiment", &e))?;
        for l in &exp.learners {
            // every set of a parameter grid (the one set of a learner without lists)
            for p in l.param_sets() {
                adapters::learner_values(&l.name, &p.params, exp.seed).map_err(|e| {
                    ApiError::new(
                        StatusCode::UNPROCESSABLE_ENTITY,
                        "bad experiment",
                        format!(
                            "{}: [[learner]] {}: {}",
                            file.display(),
                            p.name,
                            one_line(e.as_ref())
                        ),
                    )
                })?;
            }
        }
        Ok(exp)
    }
}

/// `POST /api/evaluate`: a model file and a labelled feature file, relative to the root.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvaluateBody {
    /// A model file (`topograsp train`, or a run's planner-model.tgm), relative to the root.
    pub model: String,
    /// A labelled feature file (svmlight, csv or npy with sidecar), relative to the root.
    pub features: String,
}

/// `POST /api/grasp`: a scene, a model and the search's options.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraspBody {
    /// The scene's cloud (PCD or PLY) relative to the root.
    pub scene: String,
    /// `builtin` (default) or a topograsp model file relative to the root.
    #[serde(default)]
    pub model: Option<String>,
    /// Search centre in the cloud's frame, metres (default: the middle of its x-y extent).
    #[serde(default)]
    pub center: Option<[f64; 3]>,
    /// Search area, cm (default 18 x 30).
    #[serde(default)]
    pub area_cm: Option<[f64; 2]>,
    /// Roll step, degrees (default 15).
    #[serde(default)]
    pub roll_step_deg: Option<f64>,
    /// Grasps returned at most (default 5).
    #[serde(default)]
    pub top: Option<usize>,
    /// The gripper's widest opening, cm (default: none).
    #[serde(default)]
    pub max_opening_cm: Option<f64>,
    /// Smallest distance between grasps, cm (default 2).
    #[serde(default)]
    pub min_distance_cm: Option<f64>,
}

/// A 422 naming the grasp option.
fn field(name: &str, detail: String) -> ApiError {
    ApiError::new(
        StatusCode::UNPROCESSABLE_ENTITY,
        "bad grasp option",
        format!("{name}: {detail}"),
    )
}

impl GraspBody {
    /// The planner configuration of the options, from `PlannerConfig::default()`, checked by
    /// `PlannerConfig::validate`; 422 naming the first option out of its range. The centre is `center`, or `default_centre` (the
    /// middle of the cloud, which the caller knows) when it is not given.
    pub fn planner_config(&self, default_centre: [f64; 3]) -> Result<PlannerConfig, ApiError> {
        let mut cfg = PlannerConfig::default();
        if let Some([x, y]) = self.area_cm {
            if !(x.is_finite() && y.is_finite() && x > 0.0 && y > 0.0 && x <= 200.0 && y <= 200.0) {
                return Err(field(
                    "area_cm",
                    format!(
                        "[{}, {}]: expected two sizes in (0, 200] cm",
                        short_number(x),
                        short_number(y)
                    ),
                ));
            }
            cfg.area_m = [x / 100.0, y / 100.0];
        }
        if let Some(r) = self.roll_step_deg {
            if !(r.is_finite() && r > 0.0 && r <= 180.0) {
                return Err(field(
                    "roll_step_deg",
                    format!("{}: expected degrees in (0, 180]", short_number(r)),
                ));
            }
            cfg.roll_step_rad = r.to_radians();
        }
        if let Some(t) = self.top {
            if t == 0 || t > 100 {
                return Err(field("top", format!("{t}: expected 1..=100 grasps")));
            }
            cfg.top_n = t;
        }
        if let Some(o) = self.max_opening_cm {
            if !(o.is_finite() && o > 0.0) {
                return Err(field(
                    "max_opening_cm",
                    format!("{}: expected centimetres > 0", short_number(o)),
                ));
            }
            cfg.max_opening_m = Some(o / 100.0);
        }
        if let Some(d) = self.min_distance_cm {
            if !(d.is_finite() && d >= 0.0) {
                return Err(field(
                    "min_distance_cm",
                    format!("{}: expected centimetres >= 0", short_number(d)),
                ));
            }
            cfg.nms_distance_m = d / 100.0;
        }
        cfg.centre_m = match self.center {
            Some(c) if c.iter().all(|v| v.is_finite()) => c,
            Some(c) => return Err(field("center", format!("{c:?}: expected finite metres"))),
            None => default_centre,
        };
        // The planner's own check, for what the ranges above cannot see (an area of 1e-323 cm
        // is positive but 0 m).
        cfg.validate()
            .map_err(|e| ApiError::invalid("bad grasp option", &e))?;
        Ok(cfg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_json_route_decodes_or_names_what_does_not_fit() {
        let e = decode_route("/api/grasp", b"{\"scene\": 3}").unwrap_err();
        assert_eq!(e.status, StatusCode::BAD_REQUEST);
        assert_eq!(
            e.detail,
            "the JSON body does not fit: invalid type: integer `3`, expected a string at line 1 column 11"
        );
        let e = decode_route(
            "/api/evaluate",
            b"{\"model\": \"m\", \"features\": \"f\", \"x\": 1}",
        )
        .unwrap_err();
        assert!(e.detail.contains("unknown field `x`"), "{}", e.detail);
        // Deep nesting stops at the first value of the wrong type, long before serde_json's
        // recursion limit.
        let deep = format!("{}{}", "[".repeat(100_000), "]".repeat(100_000));
        for route in JSON_ROUTES {
            let e = decode_route(route, deep.as_bytes()).unwrap_err();
            assert!(
                e.detail
                    .starts_with("the JSON body does not fit: invalid type: sequence"),
                "{route}: {}",
                e.detail
            );
        }
        let e = decode_route("/api/nothing", b"{}").unwrap_err();
        assert_eq!(e.status, StatusCode::NOT_FOUND);
        for route in JSON_ROUTES {
            let e = decode_route(route, b"").unwrap_err();
            assert_eq!(e.status, StatusCode::BAD_REQUEST, "{route}");
        }
    }

    #[test]
    fn grasp_options_become_the_planner_configuration_or_name_the_option() {
        let b: GraspBody = decode(
            br#"{"scene": "s.pcd", "area_cm": [10, 20], "roll_step_deg": 90, "top": 3,
                 "max_opening_cm": 8, "min_distance_cm": 0}"#,
        )
        .unwrap();
        let cfg = b.planner_config([1.0, 2.0, 0.0]).unwrap();
        assert_eq!(cfg.area_m, [0.1, 0.2]);
        assert_eq!(cfg.roll_step_rad, std::f64::consts::FRAC_PI_2);
        assert_eq!(cfg.top_n, 3);
        assert_eq!(cfg.max_opening_m, Some(0.08));
        assert_eq!(cfg.nms_distance_m, 0.0);
        assert_eq!(cfg.centre_m, [1.0, 2.0, 0.0]);
        cfg.validate().unwrap();
        let cases: [(&str, &str); 9] = [
            (
                r#""area_cm": [0, 20]"#,
                "area_cm: [0, 20]: expected two sizes in (0, 200] cm",
            ),
            // huge numbers in exponent form, not 301 digits
            (
                r#""area_cm": [1e300, 20]"#,
                "area_cm: [1e300, 20]: expected two sizes in (0, 200] cm",
            ),
            (
                r#""roll_step_deg": -1e300"#,
                "roll_step_deg: -1e300: expected degrees in (0, 180]",
            ),
            (
                r#""roll_step_deg": 180.5"#,
                "roll_step_deg: 180.5: expected degrees in (0, 180]",
            ),
            (r#""top": 0"#, "top: 0: expected 1..=100 grasps"),
            (
                r#""max_opening_cm": -0.0"#,
                "max_opening_cm: -0: expected centimetres > 0",
            ),
            (
                r#""min_distance_cm": -1"#,
                "min_distance_cm: -1: expected centimetres >= 0",
            ),
            (r#""center": [0, 0, 1e309]"#, "the JSON body does not fit"),
            (
                r#""area_cm": [5e-324, 10]"#,
                "bad planner configuration: area_m = [0.0, 0.1]: expected two sizes in (0, 2] metres",
            ),
        ];
        for (option, message) in cases {
            let text = format!(r#"{{"scene": "s.pcd", {option}}}"#);
            let e = match decode::<GraspBody>(text.as_bytes()) {
                Ok(b) => b.planner_config([0.0; 3]).unwrap_err(),
                Err(e) => e,
            };
            assert!(e.detail.starts_with(message), "{option}: {}", e.detail);
        }
    }

    #[test]
    fn experiments_and_learners_are_checked_by_the_libraries_parsers() {
        let b: ExperimentBody = decode(br#"{"toml": "nonsense = 1", "from": "grids"}"#).unwrap();
        assert!(matches!(b.entry(), Ok(Entry::Grids)));
        assert_eq!(b.file_name(), "experiment.toml");
        let e = b.experiment(Path::new("/r/experiment.toml")).unwrap_err();
        assert_eq!(e.status, StatusCode::UNPROCESSABLE_ENTITY);
        assert!(e.detail.starts_with("/r/experiment.toml"), "{}", e.detail);
        let b: ExperimentBody = decode(br#"{"toml": "", "from": "clouds"}"#).unwrap();
        assert_eq!(
            b.entry().unwrap_err().detail,
            "bad value \"clouds\" for `from`; expected pcd, grids, features or model"
        );
        let c: LearnerCheck = decode(br#"{"name": "knn", "params": [["k", "0"]]}"#).unwrap();
        let v = c.answer().unwrap();
        assert_eq!(v["ok"], json!(false));
        assert!(v["errors"]["k"].is_string(), "{v}");
        let c: LearnerCheck = decode(br#"{"name": "no-such-learner"}"#).unwrap();
        assert_eq!(c.answer().unwrap_err().error, "unknown learner");
    }
}
