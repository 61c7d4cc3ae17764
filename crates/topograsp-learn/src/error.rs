//! The learning crate's error type.

use std::path::PathBuf;

/// Result alias of this crate.
pub type Result<T, E = LearnError> = std::result::Result<T, E>;

/// What can go wrong while fitting, predicting, scaling, splitting or reading model files.
#[derive(Debug, thiserror::Error)]
pub enum LearnError {
    /// The training data has rows of one class only.
    #[error(
        "the training data holds only one class ({label:+}); a classifier needs both +1 and -1"
    )]
    OneClass {
        /// The only label present.
        label: i8,
    },
    /// The data has no rows.
    #[error("the data has no rows")]
    Empty,
    /// A feature value is NaN or infinite.
    #[error("feature {col} of row {row} is {value} (features must be finite)")]
    NonFinite {
        /// Row index (0-based).
        row: usize,
        /// Column index (0-based).
        col: usize,
        /// The offending value.
        value: f64,
    },
    /// A label other than +1 or -1.
    #[error("label of row {row} is {label} (expected +1 or -1)")]
    BadLabel {
        /// Row index (0-based).
        row: usize,
        /// The offending label.
        label: i64,
    },
    /// The matrix at predict time has another number of features than at fit time.
    #[error("the model was fitted on {expected} features but got {got}")]
    FeatureCount {
        /// Features at fit time.
        expected: usize,
        /// Features given now.
        got: usize,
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
