//! The pipeline's error type.

use std::path::PathBuf;

/// Result alias of this crate.
pub type Result<T, E = PipelineError> = std::result::Result<T, E>;

/// A lower layer's error kept whole (its own cause chain included), or a message.
pub type Cause = Box<dyn std::error::Error + Send + Sync + 'static>;

/// What can stop an experiment.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// The experiment file is not valid: the message names the key and what was expected.
    #[error("{path}: {message}")]
    Config {
        /// The experiment file.
        path: PathBuf,
        /// What was wrong (key, value, expected, did-you-mean).
        message: String,
    },
    /// A stage failed on one input; artifacts written before stay valid. The lower layer's
    /// error is the [`source`](std::error::Error::source) (print the chain to see it all).
    #[error("stage {stage} failed on {input}")]
    Stage {
        /// The stage (`clouds`, `grids`, `features`, `models`, `results`, `report`).
        stage: &'static str,
        /// The input it was working on (a folder, a file, a run label).
        input: String,
        /// The cause: the lower layer's error, or a message.
        #[source]
        source: Cause,
    },
    /// The observer asked the run to stop ([`crate::engine::Progress::cancelled`]); every
    /// artifact finished before is cached and valid, so the next run resumes there.
    #[error("the run was cancelled; artifacts finished before are kept, a rerun resumes there")]
    Cancelled,
    /// Another run holds the output folder's lock ([`crate::lock::RunLock`]).
    #[error(
        "{}: another run is using this output folder ({holder}); wait for it to finish \
         (topograsp run --wait) or use another output folder",
        lock.display()
    )]
    Locked {
        /// The lock file (`<out>/run.lock`).
        lock: PathBuf,
        /// Who holds it (`held by process 1234`).
        holder: String,
    },
    /// A shard run or a merge needed artifacts that are not in the cache: the message names
    /// the units, the shard that should have made them and the command that makes them.
    #[error("{message}")]
    Missing {
        /// What is missing and what to run.
        message: String,
    },
    /// An I/O error with the file it concerns; a full disk says so and what to do.
    #[error("{path}: {source}{}", full_disk_hint(source))]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

impl PipelineError {
    /// A stage error whose cause is `source`: a lower layer's error (kept whole) or a message.
    pub fn stage(stage: &'static str, input: impl Into<String>, source: impl Into<Cause>) -> Self {
        PipelineError::Stage {
            stage,
            input: input.into(),
            source: source.into(),
        }
    }

    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        PipelineError::Io {
            path: path.into(),
            source,
        }
    }
}

/// What a full disk means for a run: nothing finished is lost.
fn full_disk_hint(e: &std::io::Error) -> &'static str {
    match e.kind() {
        std::io::ErrorKind::StorageFull | std::io::ErrorKind::QuotaExceeded => {
            " (the disk is full: free some space and run again; every finished artifact is \
             kept and the run resumes there)"
        }
        _ => "",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_full_disk_says_what_to_do() {
        let e = PipelineError::io(
            "out/results.json",
            std::io::Error::from_raw_os_error(28), // ENOSPC
        );
        assert_eq!(
            e.to_string(),
            "out/results.json: No space left on device (os error 28) (the disk is full: free \
             some space and run again; every finished artifact is kept and the run resumes there)"
        );
        let e = PipelineError::io("x", std::io::Error::from_raw_os_error(2));
        assert_eq!(e.to_string(), "x: No such file or directory (os error 2)");
    }
}
