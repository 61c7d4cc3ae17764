//! Errors: [`WebError`] when the server cannot start, [`ApiError`] as every failed call's
//! answer (`{"error": short kind, "detail": the CLI's message}` with a status code).

use std::net::{IpAddr, SocketAddr};

use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use topograsp_io::causes::one_line;

/// Why the server could not start.
#[derive(Debug, thiserror::Error)]
pub enum WebError {
    /// A non-loopback address without a token.
    #[error("--bind {0} is reachable from other machines: it needs --token (or let `topograsp serve` generate one)")]
    TokenRequired(IpAddr),
    /// A token too short or with spaces or control characters.
    #[error("--token must be at least 8 printable characters without spaces")]
    BadToken,
    /// The root folder is not a readable folder.
    #[error("--root {path}: {message}")]
    Root {
        /// The folder as given.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// Binding or serving failed.
    #[error("cannot listen on {addr}: {source}")]
    Bind {
        /// The address.
        addr: SocketAddr,
        /// The cause.
        source: std::io::Error,
    },
}

/// A failed API call: status code, a short kind and the full message.
#[derive(Debug, Clone, PartialEq)]
pub struct ApiError {
    /// HTTP status.
    pub status: StatusCode,
    /// Short kind (`bad request`, `path outside the root`, ...).
    pub error: String,
    /// The message: the same text the CLI prints, with its causes after `: `.
    pub detail: String,
}

impl ApiError {
    /// An error of `status` with kind `error` and message `detail`.
    pub fn new(status: StatusCode, error: &str, detail: impl Into<String>) -> ApiError {
        ApiError {
            status,
            error: error.into(),
            detail: detail.into(),
        }
    }

    /// 400 with a message.
    pub fn bad_request(detail: impl Into<String>) -> ApiError {
        ApiError::new(StatusCode::BAD_REQUEST, "bad request", detail)
    }

    /// 404 with a message.
    pub fn not_found(detail: impl Into<String>) -> ApiError {
        ApiError::new(StatusCode::NOT_FOUND, "not found", detail)
    }

    /// 422: the input is well-formed but wrong (an experiment, a parameter); `detail` is the
    /// library's message with its cause chain.
    pub fn invalid(error: &str, err: &dyn std::error::Error) -> ApiError {
        ApiError::new(StatusCode::UNPROCESSABLE_ENTITY, error, one_line(err))
    }

    /// 500: a library call failed on the server's side (I/O, a damaged file).
    pub fn failed(error: &str, err: &dyn std::error::Error) -> ApiError {
        ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, error, one_line(err))
    }

    /// The JSON body.
    pub fn body(&self) -> serde_json::Value {
        serde_json::json!({ "error": self.error, "detail": self.detail })
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        (self.status, axum::Json(self.body())).into_response()
    }
}

impl std::fmt::Display for ApiError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.error, self.detail)
    }
}

impl std::error::Error for ApiError {}
