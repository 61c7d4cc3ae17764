//! Errors across the boundary: a library error becomes the Python exception its cause calls for
//! (`FileNotFoundError`, `PermissionError`, `OSError`, else `ValueError`) with the message the
//! CLI prints (the error and its causes); a panic becomes a `RuntimeError` instead of aborting
//! the interpreter; long calls run with the GIL released.

use std::any::Any;
use std::error::Error;
use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::exceptions::{
    PyFileNotFoundError, PyIsADirectoryError, PyOSError, PyPermissionError, PyRuntimeError,
    PyValueError,
};
use pyo3::{PyErr, PyResult, Python};

/// Which Python exception an error becomes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A file or folder that does not exist.
    NotFound,
    /// The operating system refused access.
    Permission,
    /// A folder where a file was expected.
    IsADirectory,
    /// Any other input/output failure.
    Os,
    /// Bad input: a malformed file, a bad parameter, a wrong shape.
    Value,
    /// A bug in topograsp (a panic).
    Internal,
}

/// A failure on its way to Python: what it becomes and its message. Plain data, so it can be
/// made while the GIL is released.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Failure {
    /// The exception type.
    pub kind: Kind,
    /// The message.
    pub message: String,
}

impl Failure {
    /// A `ValueError` with `message`.
    pub fn value(message: impl Into<String>) -> Self {
        Failure {
            kind: Kind::Value,
            message: message.into(),
        }
    }

    /// The failure of a library error: its message is the error's text followed by each cause
    /// not already part of it (`caused by: ...`, as the CLI prints them); its kind comes from
    /// the first `std::io::Error` in the chain.
    pub fn of(err: &(dyn Error + 'static)) -> Self {
        let mut kind = Kind::Value;
        let mut next: Option<&(dyn Error + 'static)> = Some(err);
        while let (Kind::Value, Some(e)) = (kind, next) {
            if let Some(io) = e.downcast_ref::<std::io::Error>() {
                kind = match io.kind() {
                    std::io::ErrorKind::NotFound => Kind::NotFound,
                    std::io::ErrorKind::PermissionDenied => Kind::Permission,
                    std::io::ErrorKind::IsADirectory => Kind::IsADirectory,
                    _ => Kind::Os,
                };
            }
            next = e.source();
        }
        let mut message = err.to_string();
        for cause in topograsp_io::causes::causes(err) {
            message.push_str("\n  caused by: ");
            message.push_str(&cause);
        }
        Failure { kind, message }
    }

    /// The failure of a caught panic.
    pub fn panic(payload: Box<dyn Any + Send>) -> Self {
        let what = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".to_string());
        Failure {
            kind: Kind::Internal,
            message: format!(
                "internal error in topograsp (a bug; please report it with the input): {what}"
            ),
        }
    }
}

impl From<Failure> for PyErr {
    fn from(f: Failure) -> PyErr {
        match f.kind {
            Kind::NotFound => PyFileNotFoundError::new_err(f.message),
            Kind::Permission => PyPermissionError::new_err(f.message),
            Kind::IsADirectory => PyIsADirectoryError::new_err(f.message),
            Kind::Os => PyOSError::new_err(f.message),
            Kind::Value => PyValueError::new_err(f.message),
            Kind::Internal => PyRuntimeError::new_err(f.message),
        }
    }
}

/// Converts any library error into a Python exception.
pub fn py_err<E: Error + 'static>(err: E) -> PyErr {
    Failure::of(&err).into()
}

/// A `ValueError`.
pub fn value_err(message: impl Into<String>) -> PyErr {
    Failure::value(message).into()
}

/// Runs `work` with the GIL released (other Python threads run meanwhile; rayon inside uses
/// every core), catching a panic, and converts its error.
pub fn detached<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce() -> Result<T, Failure> + Send,
{
    let out = py.detach(|| match catch_unwind(AssertUnwindSafe(work)) {
        Ok(r) => r,
        Err(payload) => Err(Failure::panic(payload)),
    });
    out.map_err(PyErr::from)
}

/// `Result<T, E>` into `Result<T, Failure>` (for the closures of [`detached`]).
pub trait OrFailure<T> {
    /// The error as a [`Failure`].
    fn or_failure(self) -> Result<T, Failure>;
}

impl<T, E: Error + 'static> OrFailure<T> for Result<T, E> {
    fn or_failure(self) -> Result<T, Failure> {
        self.map_err(|e| Failure::of(&e))
    }
}
