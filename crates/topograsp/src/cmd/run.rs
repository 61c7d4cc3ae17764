//! `topograsp init`, `run`, `demo`.
use std::process::ExitCode;

/// Arguments of `topograsp init`.
#[derive(Debug, clap::Args)]
pub struct InitArgs {}
/// Arguments of `topograsp run`.
#[derive(Debug, clap::Args)]
pub struct RunArgs {}
/// Arguments of `topograsp demo`.
#[derive(Debug, clap::Args)]
pub struct DemoArgs {}

pub fn init(_: InitArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`topograsp init` is not built yet")
}
pub fn run(_: RunArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`topograsp run` is not built yet")
}
pub fn demo(_: DemoArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`topograsp demo` is not built yet")
}
