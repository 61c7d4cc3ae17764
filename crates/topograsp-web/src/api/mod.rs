//! The router: the page, its assets and the JSON API (see `assets/openapi.json`).

mod experiment;
mod files;
mod grasp;

use std::sync::Arc;

use axum::extract::{DefaultBodyLimit, FromRequest, Request, State};
use axum::http::{header, StatusCode};
use axum::middleware;
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
use serde::de::DeserializeOwned;

use crate::{assets, guard, ApiError, AppState};

pub(crate) type AppResult<T> = Result<T, ApiError>;

/// Every route (the OpenAPI document lists the same paths; a test checks both agree).
pub(crate) fn router(state: Arc<AppState>) -> Router {
    let body_limit = state.config.max_body_bytes;
    let upload_limit = state.config.max_upload_bytes;
    let api = Router::new()
        .route("/api/info", get(info))
        .route("/api/openapi.json", get(openapi))
        .route("/api/options", get(experiment::options))
        .route("/api/learners", get(experiment::learners))
        .route("/api/learners/check", post(experiment::check_learner))
        .route("/api/protocol", get(experiment::protocol))
        .route("/api/experiments/check", post(experiment::check))
        .route(
            "/api/runs",
            get(experiment::list_runs).post(experiment::start_run),
        )
        .route("/api/runs/{id}", get(experiment::get_run))
        .route("/api/runs/{id}/cancel", post(experiment::cancel_run))
        .route("/api/runs/{id}/events", get(experiment::events))
        .route("/api/evaluate", post(experiment::evaluate))
        .route("/api/past-runs", get(files::past_runs))
        .route("/api/results", get(files::results))
        .route("/api/plot", get(files::plot))
        .route("/api/files", get(files::list))
        .route("/api/file", get(files::download).put(files::save))
        .route("/api/models", get(grasp::models))
        .route("/api/grasp", post(grasp::plan))
        .layer(DefaultBodyLimit::max(body_limit));
    let upload = Router::new()
        .route("/api/upload", post(files::upload))
        .layer(DefaultBodyLimit::max(upload_limit));
    Router::new()
        .route("/", get(assets::index))
        .route("/assets/{name}", get(assets::asset))
        .merge(api)
        .merge(upload)
        .fallback(not_found)
        .layer(middleware::from_fn_with_state(state.clone(), guard::guard))
        .with_state(state)
}

async fn not_found(req: Request) -> ApiError {
    ApiError::not_found(format!("no route {} {}", req.method(), req.uri().path()))
}

/// `GET /api/info`: version, root, limits.
async fn info(State(s): State<Arc<AppState>>) -> Json<serde_json::Value> {
    Json(serde_json::json!({
        "tool": "topograsp",
        "version": env!("CARGO_PKG_VERSION"),
        "root": s.root.path(),
        "token_required": s.token.is_some(),
        "max_queued": s.config.max_queued,
        "max_body_bytes": s.config.max_body_bytes,
        "max_upload_bytes": s.config.max_upload_bytes,
    }))
}

/// `GET /api/openapi.json`.
async fn openapi() -> Response {
    (
        [(header::CONTENT_TYPE, "application/json")],
        assets::OPENAPI,
    )
        .into_response()
}

/// A JSON body, its errors as [`ApiError`]s: 413 past the size limit, 415 without a JSON
/// content type, 400 for JSON that does not fit (serde's message, with line and column).
pub(crate) struct JsonBody<T>(pub T);

impl<T: DeserializeOwned, S: Send + Sync> FromRequest<S> for JsonBody<T> {
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &S) -> Result<Self, Self::Rejection> {
        let json = req
            .headers()
            .get(header::CONTENT_TYPE)
            .and_then(|v| v.to_str().ok())
            .is_some_and(|v| v.starts_with("application/json"));
        if !json {
            return Err(ApiError::new(
                StatusCode::UNSUPPORTED_MEDIA_TYPE,
                "unsupported media type",
                "send the body as JSON with Content-Type: application/json",
            ));
        }
        let bytes = body_bytes(req, state).await?;
        crate::requests::decode(&bytes).map(JsonBody)
    }
}

/// The body's bytes, or 413 past the route's limit.
pub(crate) async fn body_bytes<S: Send + Sync>(
    req: Request,
    state: &S,
) -> Result<axum::body::Bytes, ApiError> {
    axum::body::Bytes::from_request(req, state)
        .await
        .map_err(|e| {
            let status = e.status();
            if status == StatusCode::PAYLOAD_TOO_LARGE {
                ApiError::new(
                    status,
                    "body too large",
                    "the request body is larger than this server accepts (see max_body_bytes and max_upload_bytes in /api/info)",
                )
            } else {
                ApiError::new(status, "bad body", e.body_text())
            }
        })
}
