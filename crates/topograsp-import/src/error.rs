//! The import crate's error type: what stops an import as a whole (an unreadable folder, a
//! folder that is not a dataset of the expected kind, a bad object mapping, bad options). One
//! bad image or rectangle never does: those are reported per file ([`crate::report`]).

use std::path::PathBuf;

/// What can stop an import.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    /// A file or folder could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The folder is not a dataset of the expected layout; the text says what was expected.
    #[error("{dir}: {reason}")]
    Layout {
        /// The folder given.
        dir: PathBuf,
        /// What was found and what was expected.
        reason: String,
    },
    /// A text file (object mapping, list of pairs) is malformed at a line.
    #[error("{file}{}: {reason}", line.map(|l| format!(": line {l}")).unwrap_or_default())]
    Format {
        /// The file.
        file: PathBuf,
        /// 1-based line, when the problem is on one line.
        line: Option<usize>,
        /// What was wrong and what was expected.
        reason: String,
    },
    /// An option is out of range; the text names it and the range.
    #[error("bad import option: {0}")]
    Options(String),
    /// The grid layer refused something (a grid size, writing the dataset).
    #[error(transparent)]
    Grid(#[from] topograsp_grid::GridError),
}

impl ImportError {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        ImportError::Io {
            path: path.into(),
            source,
        }
    }
}

/// `Result` with [`ImportError`].
pub type Result<T, E = ImportError> = std::result::Result<T, E>;
