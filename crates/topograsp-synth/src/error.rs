//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong while generating or reading a synthetic dataset.
#[derive(Debug, thiserror::Error)]
pub enum SynthError {
    /// A file or folder could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A manifest is not valid JSON or does not have the expected fields.
    #[error("{}: line {line}, column {column}: {message}", path.display())]
    Json {
        /// The manifest file.
        path: PathBuf,
        /// 1-based line of the problem.
        line: usize,
        /// 1-based column of the problem.
        column: usize,
        /// What serde_json said.
        message: String,
    },
    /// A manifest parses but one of its values is wrong.
    #[error("{}: {message}", path.display())]
    Manifest {
        /// The manifest file (or the folder that should hold one).
        path: PathBuf,
        /// What was wrong and what was expected.
        message: String,
    },
    /// A generator parameter is out of its range.
    #[error("invalid synth parameter {name}: {message}")]
    Config {
        /// The parameter's field name.
        name: &'static str,
        /// What was wrong and what was expected.
        message: String,
    },
    /// Writing a point cloud failed.
    #[error("{}: {message}", path.display())]
    Cloud {
        /// The PCD file.
        path: PathBuf,
        /// The cloud writer's message.
        message: String,
    },
}

/// `Result` with [`SynthError`].
pub type Result<T, E = SynthError> = std::result::Result<T, E>;
