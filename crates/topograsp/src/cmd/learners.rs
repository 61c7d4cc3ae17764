//! `topograsp learners`.
use std::process::ExitCode;

/// Arguments of `topograsp learners`.
#[derive(Debug, clap::Args)]
pub struct LearnersArgs {}

pub fn learners(_: LearnersArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`topograsp learners` is not built yet")
}
