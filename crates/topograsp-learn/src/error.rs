//! The learning crate's error type; data errors (`topograsp-data`) pass through it unchanged.

use std::path::PathBuf;

/// Result alias of this crate.
pub type Result<T, E = LearnError> = std::result::Result<T, E>;

/// What can go wrong while fitting, predicting, scaling, splitting or reading model files.
#[derive(Debug, thiserror::Error)]
pub enum LearnError {
    /// The data or a matrix view is not valid (no rows, one class, a NaN, a bad label, a
    /// feature-count mismatch): `topograsp-data`'s error, passed through unchanged.
    #[error(transparent)]
    Data(#[from] topograsp_data::DataError),
    /// A model's score of finite features is beyond `f64` (the features are far larger than
    /// the data the model was fitted on, or than its weights allow).
    #[error(
        "row {row}: the model's score is {value}, beyond the range of f64: the features are too \
         large for this model (scale them, e.g. --scale standard)"
    )]
    ScoreOverflow {
        /// Row index (0-based).
        row: usize,
        /// The score (infinite or NaN).
        value: f64,
    },
    /// The shape of a matrix is inconsistent.
    #[error("{0}")]
    Shape(String),
    /// A parameter is unknown or has a bad value; the message lists what is accepted.
    #[error("{0}")]
    Param(String),
    /// An invalid argument other than a learner parameter (a split fraction, a fold count...).
    #[error("{0}")]
    Invalid(String),
    /// A model or range file could not be read or is not valid.
    #[error("{path}: {reason}")]
    File {
        /// The file.
        path: PathBuf,
        /// What was wrong and what was expected.
        reason: String,
    },
    /// An I/O error with the file it concerns.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}
