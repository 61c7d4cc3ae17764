//! Who may call: a middleware in front of every route.
//!
//! * **Host**: on a loopback bind the `Host` header must name a loopback host (`localhost`,
//!   `127.x.x.x`, `[::1]`; any port, so SSH port forwarding works), which defeats DNS
//!   rebinding; on other binds the token does that job.
//! * **Origin**: a request that says where it comes from (`Origin`, `Sec-Fetch-Site`) must come
//!   from this page itself (`Origin` = `http://` + `Host`), so another site open in the same
//!   browser cannot drive the API.
//! * **Token**: with a token set, every `/api/` call carries it as `Authorization: Bearer TOKEN`
//!   or `?token=TOKEN` (for links and `EventSource`, which cannot set headers).

use std::sync::Arc;

use axum::extract::{Request, State};
use axum::http::{header, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use crate::{ApiError, AppState};

/// Whether `host` (a Host header value, port included or not) names this machine's loopback.
pub(crate) fn is_loopback_host(host: &str) -> bool {
    let name = if let Some(rest) = host.strip_prefix('[') {
        match rest.split_once(']') {
            Some((ip, _)) => ip,
            None => return false,
        }
    } else {
        host.rsplit_once(':').map_or(host, |(h, _)| h)
    };
    if name.eq_ignore_ascii_case("localhost") {
        return true;
    }
    name.parse::<std::net::IpAddr>()
        .map(|ip| ip.is_loopback())
        .unwrap_or(false)
}

fn forbidden(error: &str, detail: String) -> Response {
    ApiError::new(StatusCode::FORBIDDEN, error, detail).into_response()
}

/// Compares without stopping at the first difference.
fn same(a: &str, b: &str) -> bool {
    a.len() == b.len()
        && a.bytes()
            .zip(b.bytes())
            .fold(0u8, |acc, (x, y)| acc | (x ^ y))
            == 0
}

fn query_token(query: &str) -> Option<&str> {
    query.split('&').find_map(|kv| kv.strip_prefix("token="))
}

pub(crate) async fn guard(
    State(state): State<Arc<AppState>>,
    req: Request,
    next: Next,
) -> Response {
    let headers = req.headers();
    let host = headers
        .get(header::HOST)
        .and_then(|h| h.to_str().ok())
        .unwrap_or("")
        .to_string();
    if host.is_empty() {
        return forbidden("bad host", "the request has no Host header".into());
    }
    if state.addr.ip().is_loopback() && !is_loopback_host(&host) {
        return forbidden(
            "bad host",
            format!(
                "Host {host:?} is not this machine's loopback; open the page at http://127.0.0.1:{}/ (or forward the port with ssh -L)",
                state.addr.port()
            ),
        );
    }
    if let Some(site) = headers.get("sec-fetch-site").and_then(|h| h.to_str().ok()) {
        if site == "cross-site" || site == "same-site" {
            return forbidden(
                "cross-site request",
                format!("requests from other sites are refused (Sec-Fetch-Site: {site})"),
            );
        }
    }
    if let Some(origin) = headers.get(header::ORIGIN) {
        let origin = origin.to_str().unwrap_or("");
        let ours = format!("http://{host}");
        if origin != ours {
            return forbidden(
                "cross-site request",
                format!("Origin {origin:?} is not this page ({ours}); requests from other sites are refused"),
            );
        }
    }
    if let Some(token) = &state.token {
        if req.uri().path().starts_with("/api/") {
            let given = headers
                .get(header::AUTHORIZATION)
                .and_then(|h| h.to_str().ok())
                .and_then(|h| h.strip_prefix("Bearer "))
                .or_else(|| req.uri().query().and_then(query_token));
            match given {
                Some(g) if same(g, token) => {}
                Some(_) => {
                    return ApiError::new(
                        StatusCode::UNAUTHORIZED,
                        "bad token",
                        "the token does not match the one `topograsp serve` printed",
                    )
                    .into_response()
                }
                None => {
                    return ApiError::new(
                        StatusCode::UNAUTHORIZED,
                        "token required",
                        "this server needs its token: open the URL `topograsp serve` printed (it ends in ?token=...), or send Authorization: Bearer TOKEN",
                    )
                    .into_response()
                }
            }
        }
    }
    next.run(req).await
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loopback_hosts() {
        for h in [
            "localhost",
            "localhost:8080",
            "127.0.0.1:1",
            "127.3.4.5",
            "[::1]:80",
            "LOCALHOST:9",
        ] {
            assert!(is_loopback_host(h), "{h}");
        }
        for h in [
            "evil.example",
            "evil.example:8080",
            "10.0.0.1:80",
            "[::2]:80",
            "localhost.evil:80",
            "",
        ] {
            assert!(!is_loopback_host(h), "{h}");
        }
        assert!(same("abc", "abc") && !same("abc", "abd") && !same("abc", "ab"));
        assert_eq!(query_token("a=1&token=xyz&b=2"), Some("xyz"));
    }
}
