//! The one error type of this crate: every message names the file, the place in it and what
//! was expected there.

use std::fmt;
use std::io;

/// Where in a file something went wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Place {
    /// A line of a text header or of ascii data (1-based).
    Line(usize),
    /// One whitespace-separated value on a line (both 1-based) and the field it belongs to.
    Field {
        /// 1-based line number.
        line: usize,
        /// 1-based position of the value on its line (not counting a header keyword).
        column: usize,
        /// The name of the field the value belongs to.
        name: String,
    },
    /// A byte offset from the start of the file (0-based).
    Byte(usize),
}

impl fmt::Display for Place {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Place::Line(line) => write!(f, "line {line}"),
            Place::Field { line, column, name } => {
                write!(f, "line {line}, value {column} (field {name})")
            }
            Place::Byte(offset) => write!(f, "byte offset {offset}"),
        }
    }
}

/// What can go wrong reading or writing a point cloud.
#[derive(Debug, thiserror::Error)]
pub enum CloudError {
    /// The file could not be read or written.
    #[error("{file}: {action}: {source}")]
    Io {
        /// The file's path as given.
        file: String,
        /// "cannot read" or "cannot write".
        action: &'static str,
        /// The operating system's error.
        #[source]
        source: io::Error,
    },
    /// The file's extension is not one this crate reads.
    #[error("{file}: unknown point cloud extension {extension:?}: expected .pcd or .ply")]
    UnknownExtension {
        /// The file's path as given.
        file: String,
        /// The extension found (empty when there is none).
        extension: String,
    },
    /// The file's content is malformed.
    #[error("{file}: {place}: {message}")]
    Format {
        /// The file's path (or the name given for a buffer).
        file: String,
        /// Where the problem is.
        place: Place,
        /// What was wrong and what was expected.
        message: String,
    },
}

impl CloudError {
    /// A format error at `place` of `file`.
    pub fn format(file: &str, place: Place, message: impl Into<String>) -> Self {
        CloudError::Format {
            file: file.to_string(),
            place,
            message: message.into(),
        }
    }

    /// The place of a format error, if this is one.
    pub fn place(&self) -> Option<&Place> {
        match self {
            CloudError::Format { place, .. } => Some(place),
            _ => None,
        }
    }
}

/// This crate's result type.
pub type Result<T, E = CloudError> = std::result::Result<T, E>;
