//! `topograsp features extract|generate`.
use std::process::ExitCode;

/// `topograsp features ...`
#[derive(Debug, clap::Subcommand)]
pub enum FeaturesCommand {
    /// Extract features.
    Extract,
}

pub fn features(_: FeaturesCommand) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`topograsp features` is not built yet")
}
