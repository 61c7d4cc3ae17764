//! The Grasp Evaluator in the browser: the HTTP front end behind `topograsp serve`.
//!
//! One embedded single-page UI (HTML, CSS and JS written in this crate under `assets/`,
//! compiled in with `include_str!`; nothing fetched from elsewhere) and a JSON API under
//! `/api/` documented by the OpenAPI document at `/api/openapi.json`. Every button of the page
//! is one API call, and every call is a library call the CLI makes too: experiments are
//! checked by `topograsp_pipeline::Experiment::parse` and run by `engine::run` (through its
//! cache, so a cancelled run resumes), learners come from `learner_table`, mode 4 is
//! `evaluate::evaluate_files`, grasps are `topograsp_planner::Planner::plan` and its picture is
//! the planner's `GraspView`. This crate only adds HTTP: routing, the run queue, progress as
//! server-sent events, and the safety rules below.
//!
//! Safety: binds 127.0.0.1 by default; any other address needs a token, which every API call
//! must then carry (`Authorization: Bearer TOKEN`, or `?token=` for links and event
//! streams); every path is resolved inside the root folder (no `..`, symlinks followed and
//! checked); request bodies are limited; uploads go to a temporary folder under the root;
//! requests from other sites are refused (Host and Origin checks); one run at a time per
//! output folder, with a bounded queue.
//!
//! ```no_run
//! # async fn demo() -> Result<(), topograsp_web::WebError> {
//! let config = topograsp_web::Config::new(std::path::PathBuf::from("."));
//! let server = topograsp_web::Server::bind(config).await?;
//! println!("{}", server.url());
//! server.serve().await
//! # }
//! ```

mod api;
mod assets;
mod error;
mod guard;
mod paths;
pub mod requests;
mod runs;

use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::path::PathBuf;
use std::sync::Arc;

pub use error::{ApiError, WebError};
pub use paths::Root;

/// How to serve.
#[derive(Debug, Clone)]
pub struct Config {
    /// Address to bind (default 127.0.0.1).
    pub bind: IpAddr,
    /// Port (0 = any free port).
    pub port: u16,
    /// The folder every path of the API stays in.
    pub root: PathBuf,
    /// The token every API call must carry; required when `bind` is not a loopback address.
    pub token: Option<String>,
    /// Runs waiting for their output folder at most (more are refused with 429).
    pub max_queued: usize,
    /// Largest JSON request body, bytes.
    pub max_body_bytes: usize,
    /// Largest upload (a scene's cloud), bytes.
    pub max_upload_bytes: usize,
}

impl Config {
    /// Loopback, any free port, `root`, no token, 4 queued runs, 1 MiB bodies, 256 MiB
    /// uploads.
    pub fn new(root: PathBuf) -> Config {
        Config {
            bind: IpAddr::V4(Ipv4Addr::LOCALHOST),
            port: 0,
            root,
            token: None,
            max_queued: 4,
            max_body_bytes: 1 << 20,
            max_upload_bytes: 256 << 20,
        }
    }
}

/// A random token of 32 hex digits (128 bits from the operating system's generator).
pub fn generate_token() -> String {
    use rand::RngCore;
    let mut bytes = [0u8; 16];
    rand::rng().fill_bytes(&mut bytes);
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// What every handler shares.
#[derive(Debug)]
pub(crate) struct AppState {
    pub(crate) root: Root,
    pub(crate) token: Option<String>,
    pub(crate) config: Config,
    pub(crate) addr: SocketAddr,
    pub(crate) runs: runs::Runs,
}

/// A bound server: its address is known before it serves.
#[derive(Debug)]
pub struct Server {
    listener: tokio::net::TcpListener,
    state: Arc<AppState>,
}

impl Server {
    /// Checks `config` (a token for non-loopback addresses, an existing root folder) and binds.
    pub async fn bind(config: Config) -> Result<Server, WebError> {
        if !config.bind.is_loopback() && config.token.is_none() {
            return Err(WebError::TokenRequired(config.bind));
        }
        if let Some(t) = &config.token {
            if t.len() < 8 || !t.chars().all(|c| c.is_ascii_graphic()) {
                return Err(WebError::BadToken);
            }
        }
        let root = Root::new(&config.root)?;
        let addr = SocketAddr::new(config.bind, config.port);
        let listener = tokio::net::TcpListener::bind(addr)
            .await
            .map_err(|source| WebError::Bind { addr, source })?;
        let addr = listener
            .local_addr()
            .map_err(|source| WebError::Bind { addr, source })?;
        let state = Arc::new(AppState {
            root,
            token: config.token.clone(),
            runs: runs::Runs::new(config.max_queued),
            config,
            addr,
        });
        Ok(Server { listener, state })
    }

    /// The address it listens on.
    pub fn addr(&self) -> SocketAddr {
        self.state.addr
    }

    /// The page's address (with `?token=` when a token is set).
    pub fn url(&self) -> String {
        let host = match self.state.addr.ip() {
            IpAddr::V6(ip) => format!("[{ip}]"),
            IpAddr::V4(ip) => ip.to_string(),
        };
        let base = format!("http://{host}:{}/", self.state.addr.port());
        match &self.state.token {
            Some(t) => format!("{base}?token={t}"),
            None => base,
        }
    }

    /// The root folder, as resolved.
    pub fn root(&self) -> &std::path::Path {
        self.state.root.path()
    }

    /// Serves until the process ends.
    pub async fn serve(self) -> Result<(), WebError> {
        self.serve_until(std::future::pending()).await
    }

    /// Serves until `shutdown` completes (e.g. Ctrl-C).
    pub async fn serve_until(
        self,
        shutdown: impl std::future::Future<Output = ()> + Send + 'static,
    ) -> Result<(), WebError> {
        let addr = self.state.addr;
        let app = api::router(self.state);
        axum::serve(self.listener, app)
            .with_graceful_shutdown(shutdown)
            .await
            .map_err(|source| WebError::Bind { addr, source })
    }
}

/// Binds, calls `ready` with the bound server (to print its URL), and serves until Ctrl-C, on
/// a runtime of its own: what `topograsp serve` calls. On Ctrl-C, runs going on are cancelled
/// (their finished stages stay cached, so starting them again resumes) and open connections get
/// a few seconds to close.
pub fn serve_blocking(config: Config, ready: impl FnOnce(&Server)) -> Result<(), WebError> {
    const GRACE: std::time::Duration = std::time::Duration::from_secs(10);
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(|source| WebError::Bind {
            addr: SocketAddr::new(config.bind, config.port),
            source,
        })?;
    let outcome = rt.block_on(async move {
        let server = Server::bind(config).await?;
        ready(&server);
        let state = server.state.clone();
        let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
        let serving = server.serve_until(async move {
            let _ = stopped.await;
        });
        tokio::pin!(serving);
        tokio::select! {
            r = &mut serving => return r,
            _ = tokio::signal::ctrl_c() => {}
        }
        state.runs.cancel_all();
        let _ = stop.send(());
        // Progress streams end when their runs have stopped; past the grace time the
        // remaining connections are dropped.
        tokio::time::timeout(GRACE, serving).await.unwrap_or(Ok(()))
    });
    rt.shutdown_timeout(GRACE);
    outcome
}
