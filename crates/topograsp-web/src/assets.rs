//! The page and its assets, compiled into the binary (`assets/` of this crate): plain HTML,
//! CSS and JS written here, no build step, nothing fetched from elsewhere.

use axum::extract::Path;
use axum::http::header;
use axum::response::{IntoResponse, Response};

use crate::ApiError;

const INDEX: &str = include_str!("../assets/index.html");
const APP_JS: &str = include_str!("../assets/app.js");
const GRASP_JS: &str = include_str!("../assets/grasp.js");
const STYLE: &str = include_str!("../assets/style.css");
/// The API's OpenAPI 3.1 document.
pub(crate) const OPENAPI: &str = include_str!("../assets/openapi.json");

/// The page's content security policy: nothing but this server, no inline scripts.
const CSP: &str = "default-src 'self'; img-src 'self' data:; style-src 'self'; script-src 'self'; connect-src 'self'; frame-ancestors 'none'; base-uri 'none'; form-action 'none'";

fn page(body: &'static str, content_type: &'static str) -> Response {
    (
        [
            (header::CONTENT_TYPE, content_type),
            (header::CONTENT_SECURITY_POLICY, CSP),
            (header::X_CONTENT_TYPE_OPTIONS, "nosniff"),
            (header::CACHE_CONTROL, "no-cache"),
        ],
        body,
    )
        .into_response()
}

/// `GET /`.
pub(crate) async fn index() -> Response {
    page(INDEX, "text/html; charset=utf-8")
}

/// `GET /assets/{name}`.
pub(crate) async fn asset(Path(name): Path<String>) -> Response {
    match name.as_str() {
        "app.js" => page(APP_JS, "text/javascript; charset=utf-8"),
        "grasp.js" => page(GRASP_JS, "text/javascript; charset=utf-8"),
        "style.css" => page(STYLE, "text/css; charset=utf-8"),
        _ => ApiError::not_found(format!("no asset {name:?}")).into_response(),
    }
}
