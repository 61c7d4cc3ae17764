//! The grasp page: models to choose from, and one planner search on a scene with the picture
//! description the page's canvas draws (the same [`GraspView`] `topograsp grasp --picture`
//! renders).

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use axum::extract::State;
use axum::Json;
use serde_json::{json, Value};
use topograsp_cloud::read_cloud;
use topograsp_planner::picture::GraspView;
use topograsp_planner::{GraspModel, ModelSource, Planner, PlannerError};

use super::{AppResult, JsonBody};
use crate::requests::GraspBody;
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

/// The model a request names: the built-in one, or a topograsp model file under the root
/// (the planner's loader: libsvm models need feature definitions, which the page does not
/// take). A file that cannot be read is the server's failure (500), one that is no usable
/// model the request's (422).
fn load_model(root: &crate::Root, given: Option<&str>) -> AppResult<(GraspModel, String)> {
    let (source, name) = match given {
        None | Some(BUILTIN) | Some("") => (ModelSource::BuiltIn, BUILTIN.to_string()),
        Some(g) => {
            let path = root.existing(g)?;
            let name = root.relative(&path);
            (ModelSource::File(path), name)
        }
    };
    match source.load(false) {
        Ok(m) => Ok((m, name)),
        Err(e @ PlannerError::Read { .. }) => Err(ApiError::failed("cannot read", &e)),
        Err(e) if source == ModelSource::BuiltIn => Err(ApiError::failed("built-in model", &e)),
        Err(e) => Err(ApiError::invalid("bad model", &e)),
    }
}

fn plan_blocking(root: crate::Root, scene: PathBuf, b: GraspBody) -> AppResult<Value> {
    let loaded = read_cloud(&scene).map_err(|e| ApiError::invalid("bad cloud", &e))?;
    let warnings: Vec<String> = loaded.warnings.iter().map(|w| w.to_string()).collect();
    let points = &loaded.cloud.points;
    let (model, model_name) = load_model(&root, b.model.as_deref())?;
    let default_centre = match loaded.cloud.bounds() {
        Some((lo, hi)) => [
            (lo[0] as f64 + hi[0] as f64) / 2.0,
            (lo[1] as f64 + hi[1] as f64) / 2.0,
            0.0,
        ],
        None => [0.0; 3],
    };
    let cfg = b.planner_config(default_centre)?;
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
