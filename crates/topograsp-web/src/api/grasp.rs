//! The grasp page: models to choose from, and one planner search on a scene with the picture
//! description the page's canvas draws (the same [`GraspView`] `topograsp grasp --picture`
//! renders).

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use axum::extract::State;
use axum::http::StatusCode;
use axum::Json;
use serde::Deserialize;
use serde_json::{json, Value};
use topograsp_cloud::read_cloud;
use topograsp_learn::model_file::{ModelFile, MAGIC};
use topograsp_planner::picture::GraspView;
use topograsp_planner::{GraspModel, Planner, PlannerConfig};

use super::{AppResult, JsonBody};
use crate::{ApiError, AppState};

/// The name of the built-in model in requests.
const BUILTIN: &str = "builtin";

/// `GET /api/models`: the built-in model and every model file under the root (at most 4
/// folders deep, caches and hidden folders skipped but the uploads folder).
pub(crate) async fn models(State(s): State<Arc<AppState>>) -> Json<Value> {
    let root = s.root.path().to_path_buf();
    let found = tokio::task::spawn_blocking(move || {
        let mut out = Vec::new();
        let mut stack = vec![(root, 0usize)];
        let mut budget = 5000usize;
        while let Some((dir, depth)) = stack.pop() {
            let Ok(rd) = std::fs::read_dir(&dir) else {
                continue;
            };
            for e in rd.flatten() {
                budget = budget.saturating_sub(1);
                if budget == 0 || out.len() >= 500 {
                    return out;
                }
                let name = e.file_name().to_string_lossy().into_owned();
                let Ok(t) = e.file_type() else { continue };
                if t.is_dir() {
                    let hidden = name.starts_with('.') && name != super::files::UPLOADS;
                    if depth < 4 && !hidden && name != "cache" && name != "target" {
                        stack.push((e.path(), depth + 1));
                    }
                } else if t.is_file() && (name.ends_with(".tgm") || name.ends_with(".model")) {
                    out.push(e.path());
                }
            }
        }
        out
    })
    .await
    .unwrap_or_default();
    let mut files: Vec<String> = found.iter().map(|p| s.root.relative(p)).collect();
    files.sort();
    Json(json!({
        "builtin": {
            "name": BUILTIN,
            "description": GraspModel::builtin().map(|m| m.description().to_string()).unwrap_or_default(),
        },
        "files": files,
    }))
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct GraspBody {
    /// The scene's cloud (PCD or PLY) relative to the root.
    scene: String,
    /// `builtin` (default) or a topograsp model file relative to the root.
    #[serde(default)]
    model: Option<String>,
    /// Search centre in the cloud's frame, metres (default: the middle of its x-y extent).
    #[serde(default)]
    center: Option<[f64; 3]>,
    /// Search area, cm (default 18 x 30).
    #[serde(default)]
    area_cm: Option<[f64; 2]>,
    /// Roll step, degrees (default 15).
    #[serde(default)]
    roll_step_deg: Option<f64>,
    /// Grasps returned at most (default 5).
    #[serde(default)]
    top: Option<usize>,
    /// The gripper's widest opening, cm (default: none).
    #[serde(default)]
    max_opening_cm: Option<f64>,
    /// Smallest distance between grasps, cm (default 2).
    #[serde(default)]
    min_distance_cm: Option<f64>,
}

fn field(name: &str, detail: String) -> ApiError {
    ApiError::new(
        StatusCode::UNPROCESSABLE_ENTITY,
        "bad grasp option",
        format!("{name}: {detail}"),
    )
}

fn load_model(root: &crate::Root, given: Option<&str>) -> AppResult<(GraspModel, String)> {
    match given {
        None | Some(BUILTIN) | Some("") => {
            let m = GraspModel::builtin().map_err(|e| ApiError::failed("built-in model", &e))?;
            Ok((m, BUILTIN.into()))
        }
        Some(g) => {
            let path = root.existing(g)?;
            let bytes = std::fs::read(&path).map_err(|e| ApiError::failed("cannot read", &e))?;
            if !bytes.starts_with(MAGIC) {
                return Err(ApiError::new(
                    StatusCode::UNPROCESSABLE_ENTITY,
                    "bad model",
                    format!(
                        "{} is not a topograsp model file (libsvm models need --features and --range: use `topograsp grasp --haf-grasping-compat`)",
                        path.display()
                    ),
                ));
            }
            let file = ModelFile::from_bytes(&bytes, &path)
                .map_err(|e| ApiError::invalid("bad model", &e))?;
            let m = GraspModel::from_model_file(file, false)
                .map_err(|e| ApiError::invalid("bad model", &e))?;
            Ok((m, root.relative(&path)))
        }
    }
}

fn plan_blocking(root: crate::Root, scene: PathBuf, b: GraspBody) -> AppResult<Value> {
    let loaded = read_cloud(&scene).map_err(|e| ApiError::invalid("bad cloud", &e))?;
    let warnings: Vec<String> = loaded.warnings.iter().map(|w| w.to_string()).collect();
    let points = &loaded.cloud.points;
    let (model, model_name) = load_model(&root, b.model.as_deref())?;
    let mut cfg = PlannerConfig::default();
    if let Some([x, y]) = b.area_cm {
        if !(x.is_finite() && y.is_finite() && x > 0.0 && y > 0.0 && x <= 200.0 && y <= 200.0) {
            return Err(field(
                "area_cm",
                format!("[{x}, {y}]: expected two sizes in (0, 200] cm"),
            ));
        }
        cfg.area_m = [x / 100.0, y / 100.0];
    }
    if let Some(r) = b.roll_step_deg {
        if !(r.is_finite() && r > 0.0 && r <= 180.0) {
            return Err(field(
                "roll_step_deg",
                format!("{r}: expected degrees in (0, 180]"),
            ));
        }
        cfg.roll_step_rad = r.to_radians();
    }
    if let Some(t) = b.top {
        if t == 0 || t > 100 {
            return Err(field("top", format!("{t}: expected 1..=100 grasps")));
        }
        cfg.top_n = t;
    }
    if let Some(o) = b.max_opening_cm {
        if !(o.is_finite() && o > 0.0) {
            return Err(field(
                "max_opening_cm",
                format!("{o}: expected centimetres > 0"),
            ));
        }
        cfg.max_opening_m = Some(o / 100.0);
    }
    if let Some(d) = b.min_distance_cm {
        if !(d.is_finite() && d >= 0.0) {
            return Err(field(
                "min_distance_cm",
                format!("{d}: expected centimetres >= 0"),
            ));
        }
        cfg.nms_distance_m = d / 100.0;
    }
    cfg.centre_m = match b.center {
        Some(c) if c.iter().all(|v| v.is_finite()) => c,
        Some(c) => return Err(field("center", format!("{c:?}: expected finite metres"))),
        None => match loaded.cloud.bounds() {
            Some((lo, hi)) => [
                (lo[0] as f64 + hi[0] as f64) / 2.0,
                (lo[1] as f64 + hi[1] as f64) / 2.0,
                0.0,
            ],
            None => [0.0; 3],
        },
    };
    let description = model.description().to_string();
    let planner =
        Planner::new(model, cfg).map_err(|e| ApiError::invalid("bad grasp option", &e))?;
    let start = Instant::now();
    let found = planner
        .plan(points)
        .map_err(|e| ApiError::invalid("grasp search failed", &e))?;
    let seconds = start.elapsed().as_secs_f64();
    let view = GraspView::new(&planner, points, &found.grasps);
    let bounds = loaded.cloud.bounds();
    Ok(json!({
        "scene": root.relative(&scene),
        "points": points.len(),
        "bounds_m": bounds.map(|(lo, hi)| json!([lo, hi])),
        "model": model_name,
        "model_description": description,
        "center": planner.config().centre_m,
        "rolls": found.rolls,
        "windows_scored": found.windows_scored,
        "grid_side": found.grid_side,
        "threshold": planner.config().min_score,
        "grasps": found.grasps,
        "seconds": seconds,
        "view": view,
        "warnings": warnings,
    }))
}

/// `POST /api/grasp`: `topograsp grasp` on a scene; answers its JSON (`grasps`, `seconds`)
/// with the search's figures and the picture description (`view`).
pub(crate) async fn plan(
    State(s): State<Arc<AppState>>,
    JsonBody(b): JsonBody<GraspBody>,
) -> AppResult<Json<Value>> {
    let scene = s.root.existing(&b.scene)?;
    if !Path::new(&scene).is_file() {
        return Err(ApiError::bad_request(format!(
            "{:?} is not a file",
            b.scene
        )));
    }
    let root = s.root.clone();
    let v = tokio::task::spawn_blocking(move || plan_blocking(root, scene, b))
        .await
        .map_err(|e| ApiError::failed("grasp search failed", &e))??;
    Ok(Json(v))
}
