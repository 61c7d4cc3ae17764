//! `topograsp train`, `evaluate`, `cv`, `compare`, `predict`: the evaluation subcommands.
//!
//! Metrics follow `topograsp_learn::metrics` (positive class +1 "the grasp succeeds",
//! confusion matrix `[[TN, FP], [FN, TP]]`, scikit-learn's zero-division rule); protocols,
//! scaling fitted on the training rows only, and fold summaries come from
//! `topograsp_learn::protocol`, the same code `topograsp run` uses. Labels are derived from the
//! model's scores (`score > 0` => +1, the `Model` contract), so the one timed call per test set
//! is `decision_function`.
//!
//! One file per topic: `args` (clap), `train` (train, evaluate, predict), `cv`, `compare`,
//! `render` (text and JSON).

mod args;
mod compare;
mod cv;
mod render;
mod train;

pub use args::{CompareArgs, CvArgs, EvaluateArgs, PredictArgs, TrainArgs};
pub use compare::compare;
pub use cv::cv;
pub use train::{evaluate, predict, train};
