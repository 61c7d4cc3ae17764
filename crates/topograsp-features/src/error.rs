//! The error type of this crate.

use std::path::PathBuf;

/// Everything that can go wrong reading definitions, extracting features or reading and writing
/// feature files. Messages say what was wrong, where, and what was expected.
#[derive(Debug, thiserror::Error)]
pub enum FeatureError {
    /// A definition file (or text) has a bad entry; `place` is `file:line` (or `file` alone).
    #[error("{place}: {message}")]
    Definition {
        /// `file:line` of the bad entry.
        place: String,
        /// What was wrong and what was expected.
        message: String,
    },
    /// A feature specification (`haf,shaf,my_defs.toml`) names nothing usable.
    #[error("feature spec {spec:?}: {message}")]
    Spec {
        /// The whole spec as given.
        spec: String,
        /// What was wrong and what was expected.
        message: String,
    },
    /// A feature file has a bad line or field; `place` is `file:line` (or `file`).
    #[error("{place}: {message}")]
    File {
        /// `file:line` of the problem.
        place: String,
        /// What was wrong and what was expected.
        message: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Inputs of the wrong shape (a grid smaller than the window, a mask of the wrong length).
    #[error("{0}")]
    Shape(String),
    /// HAF generation cannot rank candidates on this data.
    #[error("HAF generation: {0}")]
    Generate(String),
    /// A dataset could not be built (`topograsp-data`'s error, passed through unchanged).
    #[error(transparent)]
    Data(#[from] topograsp_data::DataError),
}

/// `Result` with [`FeatureError`].
pub type Result<T, E = FeatureError> = std::result::Result<T, E>;

impl FeatureError {
    pub(crate) fn def(place: impl Into<String>, message: impl Into<String>) -> Self {
        FeatureError::Definition {
            place: place.into(),
            message: message.into(),
        }
    }

    pub(crate) fn file(place: impl Into<String>, message: impl Into<String>) -> Self {
        FeatureError::File {
            place: place.into(),
            message: message.into(),
        }
    }

    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        FeatureError::Io {
            path: path.into(),
            source,
        }
    }
}
