//! `topograsp serve`: the Grasp Evaluator in the browser (the `topograsp-web` crate).
use std::io::Write;
use std::net::IpAddr;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use topograsp_web::{generate_token, serve_blocking, Config};

/// Arguments of `topograsp serve` (its help is the subcommand's doc comment in main.rs).
#[derive(Debug, clap::Args)]
pub struct ServeArgs {
    /// Port to listen on (0 = any free port; the URL printed says which).
    #[arg(long, default_value_t = 8765)]
    pub port: u16,
    /// Address to listen on. Anything but a loopback address (127.0.0.1, ::1) is reachable
    /// from other machines and needs a token: --token, or one is generated and printed.
    #[arg(long, default_value = "127.0.0.1", value_name = "ADDR")]
    pub bind: IpAddr,
    /// The folder the page may read and write in (folder browser, experiments, outputs,
    /// uploads); paths outside it are refused.
    #[arg(long, default_value = ".", value_name = "DIR")]
    pub root: PathBuf,
    /// A token every API call must carry (at least 8 characters); the printed URL holds it.
    #[arg(long, value_name = "TOKEN")]
    pub token: Option<String>,
    /// Open the page in the default browser (xdg-open / open).
    #[arg(long)]
    pub open: bool,
    /// Runs that may wait for their output folder at once; more are refused.
    #[arg(long, default_value_t = 4, value_name = "N")]
    pub max_queued: usize,
}

/// Runs `topograsp serve` until Ctrl-C.
pub fn serve(a: ServeArgs) -> Result<ExitCode> {
    let mut config = Config::new(a.root.clone());
    config.bind = a.bind;
    config.port = a.port;
    config.max_queued = a.max_queued;
    config.token = a.token.clone();
    let generated = !a.bind.is_loopback() && a.token.is_none();
    if generated {
        config.token = Some(generate_token());
    }
    let open = a.open;
    serve_blocking(config, |server| {
        let url = server.url();
        // The URL alone on stdout's first line, for scripts; the rest to stderr.
        println!("{url}");
        let _ = std::io::stdout().flush();
        eprintln!(
            "topograsp serve: the Grasp Evaluator at {url} (root {}); Ctrl-C stops",
            server.root().display()
        );
        if generated {
            eprintln!(
                "listening on {} with a generated token: every API call needs it (it is in the URL above)",
                server.addr()
            );
        }
        if open {
            let opener = if cfg!(target_os = "macos") { "open" } else { "xdg-open" };
            if let Err(e) = std::process::Command::new(opener).arg(&url).spawn() {
                eprintln!("warning: --open: could not start {opener}: {e}; open {url} yourself");
            }
        }
    })
    .with_context(|| format!("topograsp serve (root {})", a.root.display()))?;
    Ok(ExitCode::SUCCESS)
}
