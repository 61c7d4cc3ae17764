//! `topograsp grid`, `grids`, `show`.
use std::process::ExitCode;

/// Arguments of `topograsp grid`.
#[derive(Debug, clap::Args)]
pub struct GridArgs {}
/// Arguments of `topograsp grids`.
#[derive(Debug, clap::Args)]
pub struct GridsArgs {}
/// Arguments of `topograsp show`.
#[derive(Debug, clap::Args)]
pub struct ShowArgs {}

pub fn grid(_: GridArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`topograsp grid` is not built yet")
}
pub fn grids(_: GridsArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`topograsp grids` is not built yet")
}
pub fn show(_: ShowArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`topograsp show` is not built yet")
}
