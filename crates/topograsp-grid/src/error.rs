//! The grid crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong in this crate.
#[derive(Debug, thiserror::Error)]
pub enum GridError {
    /// A parameter is out of range; the text names it and the expected range.
    #[error("bad grid configuration: {0}")]
    Config(String),
    /// A name or number given as text is not one this crate knows; the text says what is.
    #[error("{0}")]
    Parse(String),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A dataset file holds something unexpected.
    #[error("{path}{}: {reason}", line.map(|l| format!(", line {l}")).unwrap_or_default())]
    Format {
        /// The file.
        path: PathBuf,
        /// 1-based line, when the problem is on one line.
        line: Option<usize>,
        /// What was wrong and what was expected.
        reason: String,
    },
    /// An `.npy` file could not be read or written.
    #[error(transparent)]
    Npy(#[from] topograsp_io::npy::NpyError),
}

/// `Result` with [`GridError`].
pub type Result<T, E = GridError> = std::result::Result<T, E>;
