//! `topograsp synth`.
use std::process::ExitCode;

/// Arguments of `topograsp synth`.
#[derive(Debug, clap::Args)]
pub struct SynthArgs {}

pub fn synth(_: SynthArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`topograsp synth` is not built yet")
}
