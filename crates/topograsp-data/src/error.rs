//! The data crate's error type: what can be wrong with a feature matrix and its labels.
//!
//! The crates above wrap it transparently (`LearnError::Data`, `FeatureError::Data`), so its
//! messages reach the user unchanged.

/// Result alias of this crate.
pub type Result<T, E = DataError> = std::result::Result<T, E>;

/// What can be wrong with a dataset or a matrix view.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DataError {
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
    /// The shape of a matrix or of a per-row list is inconsistent.
    #[error("{0}")]
    Shape(String),
}
