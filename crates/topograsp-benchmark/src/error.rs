//! The benchmark's errors.

/// What can go wrong in a benchmark run.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// Reading or checking a table folder failed.
    #[error(transparent)]
    Synth(#[from] topograsp_synth::SynthError),
    /// A table's cloud could not be read (the reader's message names the file; wrapping it
    /// with the path again printed `path: path: ...`).
    #[error(transparent)]
    Cloud(#[from] topograsp_cloud::CloudError),
    /// A planner failed.
    #[error(transparent)]
    Planner(#[from] topograsp_planner::PlannerError),
    /// The judge refused a grasp or the gripper.
    #[error(transparent)]
    Judge(#[from] topograsp_judge::JudgeError),
    /// A run parameter is out of range.
    #[error("bad benchmark parameter: {0}")]
    Config(String),
    /// The caller asked the run to stop ([`crate::run::run_cancellable`]).
    #[error("the benchmark run was cancelled")]
    Cancelled,
}

/// `Result` with [`BenchError`].
pub type Result<T, E = BenchError> = std::result::Result<T, E>;
