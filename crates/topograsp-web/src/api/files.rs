//! Files under the root: the folder browser, downloads, saving experiment files, uploads,
//! past runs, results and their plots.

use std::path::Path;
use std::sync::Arc;
use std::time::UNIX_EPOCH;

use axum::extract::{Query, Request, State};
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::Deserialize;
use serde_json::{json, Value};
use topograsp_pipeline::results::{find_past_runs, Results};

use super::{body_bytes, AppResult};
use crate::{ApiError, AppState};

/// Name of the folder under the root that uploads go to.
pub(crate) const UPLOADS: &str = ".topograsp-uploads";
/// Largest file served, bytes.
const MAX_DOWNLOAD: u64 = 1 << 30;

#[derive(Debug, Deserialize)]
pub(crate) struct PathQuery {
    #[serde(default)]
    path: Option<String>,
    #[serde(default)]
    dir: Option<String>,
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    inline: Option<bool>,
}

/// What a folder entry is, for the browser's icons and filters.
fn kind_of(path: &Path, is_dir: bool) -> &'static str {
    if is_dir {
        if path.join("results.json").is_file() {
            "run"
        } else if path.join("manifest.json").is_file() {
            "synth"
        } else if path.join("grids.npy").is_file() {
            "grids"
        } else {
            "folder"
        }
    } else {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        match ext.as_str() {
            "pcd" | "ply" => "cloud",
            "tgm" | "model" => "model",
            "toml" => "experiment",
            "svm" | "csv" | "npy" => "features",
            "json" => "json",
            "html" => "report",
            _ => "file",
        }
    }
}

/// `GET /api/files?path=`: one folder's entries (folders first, then by name; hidden
/// entries left out except the uploads folder).
pub(crate) async fn list(
    State(s): State<Arc<AppState>>,
    Query(q): Query<PathQuery>,
) -> AppResult<Json<Value>> {
    let given = q.path.unwrap_or_else(|| ".".into());
    let dir = s.root.existing(&given)?;
    if !dir.is_dir() {
        return Err(ApiError::bad_request(format!("{given:?} is not a folder")));
    }
    let rd = std::fs::read_dir(&dir).map_err(|e| ApiError::failed("cannot list", &e))?;
    let mut entries = Vec::new();
    for e in rd.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') && name != UPLOADS {
            continue;
        }
        let path = e.path();
        let meta = match std::fs::metadata(&path) {
            Ok(m) => m,
            Err(_) => continue,
        };
        // A symlink out of the root is not listed.
        if s.root.existing(&path.to_string_lossy()).is_err() {
            continue;
        }
        let is_dir = meta.is_dir();
        entries.push(json!({
            "name": name,
            "path": s.root.relative(&path),
            "kind": kind_of(&path, is_dir),
            "dir": is_dir,
            "bytes": if is_dir { Value::Null } else { json!(meta.len()) },
            "modified_unix_s": meta.modified().ok().and_then(|t| t.duration_since(UNIX_EPOCH).ok()).map(|d| d.as_secs()),
        }));
        if entries.len() >= 5000 {
            break;
        }
    }
    entries.sort_by(|a, b| {
        (
            !a["dir"].as_bool().unwrap_or(false),
            a["name"].as_str().unwrap_or(""),
        )
            .cmp(&(
                !b["dir"].as_bool().unwrap_or(false),
                b["name"].as_str().unwrap_or(""),
            ))
    });
    let rel = s.root.relative(&dir);
    let parent =
        (dir != s.root.path()).then(|| s.root.relative(dir.parent().unwrap_or(s.root.path())));
    Ok(Json(
        json!({ "path": rel, "parent": parent, "kind": kind_of(&dir, true), "entries": entries }),
    ))
}

fn content_type(path: &Path) -> &'static str {
    match path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .as_deref()
    {
        Some("json") => "application/json",
        Some("csv") => "text/csv; charset=utf-8",
        Some("html") => "text/html; charset=utf-8",
        Some("toml") | Some("txt") | Some("svm") => "text/plain; charset=utf-8",
        Some("png") => "image/png",
        Some("svg") => "image/svg+xml",
        _ => "application/octet-stream",
    }
}

/// `GET /api/file?path=[&inline=true]`: a file's bytes (as an attachment unless `inline`).
pub(crate) async fn download(
    State(s): State<Arc<AppState>>,
    Query(q): Query<PathQuery>,
) -> AppResult<Response> {
    let given = q
        .path
        .ok_or_else(|| ApiError::bad_request("missing query parameter `path`"))?;
    let path = s.root.existing(&given)?;
    let meta = std::fs::metadata(&path).map_err(|e| ApiError::failed("cannot read", &e))?;
    if !meta.is_file() {
        return Err(ApiError::bad_request(format!("{given:?} is not a file")));
    }
    if meta.len() > MAX_DOWNLOAD {
        return Err(ApiError::new(
            StatusCode::PAYLOAD_TOO_LARGE,
            "file too large",
            format!(
                "{given:?} has {} bytes; the limit is {MAX_DOWNLOAD}",
                meta.len()
            ),
        ));
    }
    let bytes = tokio::fs::read(&path)
        .await
        .map_err(|e| ApiError::failed("cannot read", &e))?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().replace(['"', '\\'], "_"))
        .unwrap_or_default();
    let disposition = if q.inline.unwrap_or(false) {
        "inline".to_string()
    } else {
        format!("attachment; filename=\"{name}\"")
    };
    Ok((
        [
            (header::CONTENT_TYPE, content_type(&path).to_string()),
            (header::CONTENT_DISPOSITION, disposition),
            // A served report.html may not run scripts or load anything.
            (
                header::CONTENT_SECURITY_POLICY,
                "default-src 'none'; style-src 'unsafe-inline'; img-src data:".to_string(),
            ),
        ],
        bytes,
    )
        .into_response())
}

/// `PUT /api/file?path=NAME.toml`: saves an experiment file (the body, UTF-8 text),
/// atomically; only `.toml` files are written.
pub(crate) async fn save(
    State(s): State<Arc<AppState>>,
    Query(q): Query<PathQuery>,
    req: Request,
) -> AppResult<Json<Value>> {
    let given = q
        .path
        .ok_or_else(|| ApiError::bad_request("missing query parameter `path`"))?;
    if !given.ends_with(".toml") {
        return Err(ApiError::bad_request(format!(
            "{given:?}: only experiment files (.toml) are saved"
        )));
    }
    let path = s.root.writable(&given)?;
    let bytes = body_bytes(req, &()).await?;
    let text = std::str::from_utf8(&bytes)
        .map_err(|e| ApiError::bad_request(format!("the body is not UTF-8 text: {e}")))?;
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(|e| ApiError::failed("cannot save", &e))?;
    }
    topograsp_io::write_bytes_atomic(&path, text.as_bytes())
        .map_err(|e| ApiError::failed("cannot save", &e))?;
    Ok(Json(
        json!({ "path": s.root.relative(&path), "bytes": text.len() }),
    ))
}

/// Keeps letters, digits, `.`, `-` and `_` of an uploaded file's name.
fn clean_name(name: &str) -> String {
    let base = name.rsplit(['/', '\\']).next().unwrap_or("");
    let s: String = base
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "._-".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    s.trim_start_matches('.').chars().take(100).collect()
}

/// `POST /api/upload?name=scene.pcd`: the body (a cloud or a model) saved under
/// `<root>/.topograsp-uploads/` with a random prefix; answers its path.
pub(crate) async fn upload(
    State(s): State<Arc<AppState>>,
    Query(q): Query<PathQuery>,
    req: Request,
) -> AppResult<(StatusCode, Json<Value>)> {
    let name = clean_name(q.name.as_deref().unwrap_or(""));
    let ext = Path::new(&name)
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if !["pcd", "ply", "tgm", "model"].contains(&ext.as_str()) {
        return Err(ApiError::bad_request(format!(
            "upload {name:?}: expected a point cloud (.pcd, .ply) or a model file (.tgm, .model)"
        )));
    }
    let bytes = body_bytes(req, &()).await?;
    let dir = s.root.path().join(UPLOADS);
    std::fs::create_dir_all(&dir).map_err(|e| ApiError::failed("cannot save the upload", &e))?;
    let path = dir.join(format!("{}-{name}", &crate::generate_token()[..8]));
    topograsp_io::write_bytes_atomic(&path, &bytes)
        .map_err(|e| ApiError::failed("cannot save the upload", &e))?;
    Ok((
        StatusCode::CREATED,
        Json(json!({ "path": s.root.relative(&path), "bytes": bytes.len() })),
    ))
}

/// `GET /api/past-runs`: folders under the root with a `results.json`, newest first.
pub(crate) async fn past_runs(State(s): State<Arc<AppState>>) -> Json<Value> {
    let root = s.root.path().to_path_buf();
    let found = tokio::task::spawn_blocking(move || find_past_runs(&root, 4, 200))
        .await
        .unwrap_or_default();
    let list: Vec<Value> = found
        .into_iter()
        .map(|p| {
            let mut v = serde_json::to_value(&p).expect("past run serialises");
            v["dir"] = json!(s.root.relative(&p.dir));
            v
        })
        .collect();
    Json(Value::Array(list))
}

fn read_results(s: &AppState, given: &str) -> AppResult<(std::path::PathBuf, Results)> {
    let dir = s.root.existing(given)?;
    let file = dir.join("results.json");
    if !file.is_file() {
        return Err(ApiError::not_found(format!(
            "{given:?} has no results.json (is it an experiment's output folder?)"
        )));
    }
    let r = Results::read_json(&file).map_err(|e| ApiError::invalid("bad results", &e))?;
    Ok((dir, r))
}

/// `GET /api/results?dir=`: an output folder's `results.json`, the summary table, the plots
/// and the files to download (results, report, the planner pick's model, every run's models).
pub(crate) async fn results(
    State(s): State<Arc<AppState>>,
    Query(q): Query<PathQuery>,
) -> AppResult<Json<Value>> {
    let given = q
        .dir
        .ok_or_else(|| ApiError::bad_request("missing query parameter `dir`"))?;
    let (dir, r) = read_results(&s, &given)?;
    let mut files = Vec::new();
    for name in [
        "results.json",
        "results.csv",
        "report.html",
        "planner-model.tgm",
    ] {
        let p = dir.join(name);
        if p.is_file() {
            files.push(json!({ "name": name, "path": s.root.relative(&p) }));
        }
    }
    let mut models = Vec::new();
    for run in &r.runs {
        for (k, key) in run.model_keys.iter().enumerate() {
            let p = dir.join("cache").join("models").join(key).join("model.bin");
            if p.is_file() {
                models.push(json!({
                    "run": run.id,
                    "fold": k + 1,
                    "name": format!("{} fold {}.tgm", run.id.replace('/', "-"), k + 1),
                    "path": s.root.relative(&p),
                }));
            }
        }
    }
    Ok(Json(json!({
        "dir": s.root.relative(&dir),
        "results": r,
        "summary": r.summary_table(),
        "plots": topograsp_pipeline::report::plot_names(&r),
        "files": files,
        "models": models,
    })))
}

/// `GET /api/plot?dir=&name=`: one of the report's plots as SVG (`accuracy`, `f1`,
/// `roc:LEARNER`, `roc-run:RUN ID`).
pub(crate) async fn plot(
    State(s): State<Arc<AppState>>,
    Query(q): Query<PathQuery>,
) -> AppResult<Response> {
    let given = q
        .dir
        .ok_or_else(|| ApiError::bad_request("missing query parameter `dir`"))?;
    let name = q
        .name
        .ok_or_else(|| ApiError::bad_request("missing query parameter `name`"))?;
    let (_, r) = read_results(&s, &given)?;
    let svg = topograsp_pipeline::report::plot_svg(&r, &name).ok_or_else(|| {
        ApiError::not_found(format!(
            "no plot {name:?} for these results (plots: {})",
            topograsp_pipeline::report::plot_names(&r).join(", ")
        ))
    })?;
    Ok(([(header::CONTENT_TYPE, "image/svg+xml")], svg).into_response())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn upload_names_are_cleaned() {
        assert_eq!(clean_name("scene.pcd"), "scene.pcd");
        assert_eq!(clean_name("../../etc/x.pcd"), "x.pcd");
        assert_eq!(clean_name("C:\\a b\\my scene.ply"), "my_scene.ply");
        assert_eq!(clean_name("..pcd"), "pcd");
    }
}
