//! The experiment file (TOML): what to run, read and checked before anything runs.
//!
//! Every key is known: an unknown key, a value of the wrong type or out of range is an error
//! that names the key (as `table.key`), its line where it can be found, what is accepted and,
//! for a misspelling, the nearest known word ("did you mean ...?"). See `docs/experiment.md`
//! for a commented example ([`EXAMPLE`] is the same text).

//!
//! One room per layer: `raw` (serde types and known keys), `check` (the checker: key, line,
//! did-you-mean), `experiment` (the checked types), `parse` (raw -> checked); and
//! `grasp_benchmark`, the optional `[grasp_benchmark]` table's checked type and checks;
//! `grid`, parameter grids (list values) and `inner_cv`.

mod check;
mod experiment;
mod grasp_benchmark;
mod grid;
mod parse;
mod raw;
#[cfg(test)]
mod tests;

pub use experiment::{Camera, Experiment, FeatureSetEntry, LearnerEntry, Source};
pub use grasp_benchmark::{
    wildcard_match, GraspBenchmark, GraspTables, DEFAULT_FINGER_DEPTH_M, TABLE_PRESETS,
};
pub use grid::{expand, GridMetric, InnerCv, ParamSet, RunCell, MAX_GRID_SETS};
pub use parse::feature_set_name;
pub(crate) use parse::NO_CHUNKS_IN_FOLDERS;
pub use topograsp_learn::did_you_mean;
pub use topograsp_learn::protocol::Protocol;
pub use topograsp_learn::scale::ScaleMethod;

/// The commented example experiment (`topograsp init` writes it; `docs/experiment.md` shows it).
pub const EXAMPLE: &str = include_str!("example.toml");

/// Built-in feature-set names: `topograsp-features`'s one list.
pub const BUILTIN_FEATURE_SETS: &[&str] = &topograsp_features::set::BUILTIN_NAMES;

/// Synth presets known to the file checker.
pub const PRESETS: &[&str] = &["thesis", "small"];
