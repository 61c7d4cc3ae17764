//! `topograsp grasp`.
use std::process::ExitCode;

/// Arguments of `topograsp grasp`.
#[derive(Debug, clap::Args)]
pub struct GraspArgs {}

pub fn grasp(_: GraspArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`topograsp grasp` is not built yet")
}
