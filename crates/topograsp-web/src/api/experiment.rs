//! Experiments: options, learners and their parameter check, protocols, checking an
//! experiment, starting, listing, cancelling and streaming runs, and mode 4 (a saved model on
//! a test set).

use std::convert::Infallible;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

use axum::extract::{Path as UrlPath, Query, State};
use axum::http::StatusCode;
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::Json;
use futures_util::Stream;
use serde::Deserialize;
use serde_json::{json, Value};
use topograsp_learn::learners::learner_table;
use topograsp_learn::protocol::Protocol;
use topograsp_learn::scale::ScaleMethod;
use topograsp_pipeline::config::{Source, BUILTIN_FEATURE_SETS, PRESETS};
use topograsp_pipeline::Experiment;

use super::{AppResult, JsonBody};
use crate::requests::{EvaluateBody, ExperimentBody, LearnerCheck};
use crate::runs::RunInfo;
use crate::{ApiError, AppState, Root};

/// `GET /api/options`: what the form's choices are.
pub(crate) async fn options() -> Json<Value> {
    Json(json!({
        "presets": PRESETS,
        "feature_sets": BUILTIN_FEATURE_SETS,
        "protocols": Protocol::NAMES,
        "scalings": ScaleMethod::NAMES,
        "entries": ["pcd", "grids", "features", "model"],
        "stages": crate::runs::STAGES,
    }))
}

/// `GET /api/learners`: `topograsp learners --format json`.
pub(crate) async fn learners() -> AppResult<Json<Value>> {
    let table = learner_table::<&str>(&[]).map_err(|e| ApiError::failed("learners", &e))?;
    Ok(Json(
        serde_json::to_value(table).expect("the table serialises"),
    ))
}

/// `POST /api/learners/check`: each parameter checked by the learner's own parser (the texts
/// `topograsp train --param` prints), then all together; the effective values on success.
pub(crate) async fn check_learner(JsonBody(c): JsonBody<LearnerCheck>) -> AppResult<Json<Value>> {
    Ok(Json(c.answer()?))
}

#[derive(Debug, Deserialize)]
pub(crate) struct ProtocolQuery {
    name: String,
    test_portion: Option<f64>,
}

/// What the page shows of a protocol: its text and fold count.
fn protocol_json(p: &Protocol) -> Value {
    let folds = match *p {
        Protocol::Kfold { k } | Protocol::GroupedKfold { k } => json!(k),
        Protocol::LeaveOneChunkOut => Value::Null,
        _ => json!(1),
    };
    let test_portion = match *p {
        Protocol::Holdout { p } | Protocol::GroupedHoldout { p } => json!(p),
        Protocol::Kfold { k } | Protocol::GroupedKfold { k } => json!(1.0 / k as f64),
        _ => Value::Null,
    };
    json!({
        "name": p.name(),
        "describe": p.describe(),
        "test_portion": test_portion,
        "folds": folds,
        "folds_text": match *p {
            Protocol::Kfold { k } | Protocol::GroupedKfold { k } => format!("{k} folds (k = floor(1 / p))"),
            Protocol::LeaveOneChunkOut => "one fold per chunk of the data (5 for synth data)".into(),
            Protocol::Separate => "one model, tested on the separate test set".into(),
            _ => "one model, tested on the held-out part".into(),
        },
    })
}

/// `GET /api/protocol?name=&test_portion=`: the protocol's text and fold count.
pub(crate) async fn protocol(Query(q): Query<ProtocolQuery>) -> AppResult<Json<Value>> {
    let p = Protocol::from_name(&q.name, q.test_portion)
        .map_err(|e| ApiError::invalid("bad protocol", &e))?;
    Ok(Json(protocol_json(&p)))
}

/// Every path an experiment names must be inside the root.
fn confine(root: &Root, exp: &Experiment) -> AppResult<()> {
    let check = |p: &Path, key: &str| root.check_path(&format!("{key} = {}", p.display()), p);
    check(&exp.output, "output")?;
    for (src, table) in [(Some(&exp.data), "data"), (exp.test.as_ref(), "test")] {
        match src {
            Some(Source::Manifest { dir }) => check(dir, &format!("{table}.dataset"))?,
            Some(Source::Grids { dir }) => check(dir, &format!("{table}.grids"))?,
            Some(Source::Folders {
                positive, negative, ..
            }) => {
                check(positive, &format!("{table}.positive"))?;
                check(negative, &format!("{table}.negative"))?;
            }
            _ => {}
        }
    }
    for set in &exp.feature_sets {
        for part in set.spec.split(',') {
            if !BUILTIN_FEATURE_SETS.contains(&part) {
                check(Path::new(part), "features.sets")?;
            }
        }
    }
    Ok(())
}

/// Parses and checks an experiment as `topograsp run` does (keys, values, paths inside the
/// root, every learner's parameters).
fn checked(root: &Root, body: &ExperimentBody) -> AppResult<(Experiment, PathBuf)> {
    let file = root.writable(body.file_name())?;
    let exp = body.experiment(&file)?;
    confine(root, &exp)?;
    Ok((exp, file))
}

/// `POST /api/experiments/check`: the checked experiment, its protocol and matrix size.
pub(crate) async fn check(
    State(s): State<Arc<AppState>>,
    JsonBody(body): JsonBody<ExperimentBody>,
) -> AppResult<Json<Value>> {
    let (exp, _) = checked(&s.root, &body)?;
    Ok(Json(json!({
        "ok": true,
        "experiment": exp,
        "output": s.root.relative(&exp.output),
        "protocol": protocol_json(&exp.protocol),
        "scale": exp.scale.name(),
        "runs": exp.runs().len(),
    })))
}

/// `POST /api/runs`: checks and queues an experiment (202 with the run).
pub(crate) async fn start_run(
    State(s): State<Arc<AppState>>,
    JsonBody(body): JsonBody<ExperimentBody>,
) -> AppResult<(StatusCode, Json<RunInfo>)> {
    let from = body.entry()?;
    let (exp, file) = checked(&s.root, &body)?;
    let output = s.root.relative(&exp.output);
    let info = s
        .runs
        .submit(exp, from, output, (body.toml, s.root.relative(&file)))?;
    Ok((StatusCode::ACCEPTED, Json(info)))
}

/// `GET /api/runs`: this server's runs, newest first.
pub(crate) async fn list_runs(State(s): State<Arc<AppState>>) -> Json<Vec<RunInfo>> {
    Json(s.runs.all())
}

/// `GET /api/runs/{id}`.
pub(crate) async fn get_run(
    State(s): State<Arc<AppState>>,
    UrlPath(id): UrlPath<u64>,
) -> AppResult<Json<RunInfo>> {
    Ok(Json(s.runs.get(id)?.info()))
}

/// `POST /api/runs/{id}/cancel`.
pub(crate) async fn cancel_run(
    State(s): State<Arc<AppState>>,
    UrlPath(id): UrlPath<u64>,
) -> AppResult<Json<RunInfo>> {
    Ok(Json(s.runs.cancel(id)?))
}

/// `GET /api/runs/{id}/events`: server-sent `progress` events, each the whole [`RunInfo`]
/// (the first at once, then on change, at most 10 a second); the stream ends after the run
/// has finished.
pub(crate) async fn events(
    State(s): State<Arc<AppState>>,
    UrlPath(id): UrlPath<u64>,
) -> AppResult<Sse<impl Stream<Item = Result<Event, Infallible>>>> {
    let rx = s.runs.get(id)?.subscribe();
    let stream =
        futures_util::stream::unfold((rx, true, false), |(mut rx, first, ended)| async move {
            if ended {
                return None;
            }
            if !first {
                rx.changed().await.ok()?;
                tokio::time::sleep(Duration::from_millis(100)).await;
            }
            let info = rx.borrow_and_update().clone();
            let finished = info.status.finished();
            let event = Event::default()
                .event("progress")
                .json_data(&info)
                .expect("run info serialises");
            Some((Ok(event), (rx, false, finished)))
        });
    Ok(Sse::new(stream).keep_alive(KeepAlive::default()))
}

/// `POST /api/evaluate`: mode 4, `topograsp evaluate --format json` on a model and a test set.
pub(crate) async fn evaluate(
    State(s): State<Arc<AppState>>,
    JsonBody(b): JsonBody<EvaluateBody>,
) -> AppResult<Json<Value>> {
    let model = s.root.existing(&b.model)?;
    let features = s.root.existing(&b.features)?;
    let (m, f) = (model.clone(), features.clone());
    let ev =
        tokio::task::spawn_blocking(move || topograsp_pipeline::evaluate::evaluate_files(&m, &f))
            .await
            .map_err(|e| ApiError::failed("evaluation failed", &e))?
            .map_err(|e| ApiError::invalid("evaluation failed", &e))?;
    let mut out = ev.to_json();
    out["model_file"] = json!(s.root.relative(&model));
    out["test_set"] = json!(s.root.relative(&features));
    out["feature_spec"] = json!(ev.model.feature_spec);
    out["n_features"] = json!(ev.model.feature_names.len());
    out["warnings"] = json!(ev.warnings);
    Ok(Json(out))
}
