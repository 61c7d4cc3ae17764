//! `topograsp train`, `evaluate`, `cv`, `compare`, `predict`.
use std::process::ExitCode;

/// Arguments of `topograsp train`.
#[derive(Debug, clap::Args)]
pub struct TrainArgs {}
/// Arguments of `topograsp evaluate`.
#[derive(Debug, clap::Args)]
pub struct EvaluateArgs {}
/// Arguments of `topograsp cv`.
#[derive(Debug, clap::Args)]
pub struct CvArgs {}
/// Arguments of `topograsp compare`.
#[derive(Debug, clap::Args)]
pub struct CompareArgs {}
/// Arguments of `topograsp predict`.
#[derive(Debug, clap::Args)]
pub struct PredictArgs {}

pub fn train(_: TrainArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`topograsp train` is not built yet")
}
pub fn evaluate(_: EvaluateArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`topograsp evaluate` is not built yet")
}
pub fn cv(_: CvArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`topograsp cv` is not built yet")
}
pub fn compare(_: CompareArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`topograsp compare` is not built yet")
}
pub fn predict(_: PredictArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("`topograsp predict` is not built yet")
}
