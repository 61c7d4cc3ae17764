//! The run lock: one run at a time per output folder.
//!
//! Two runs writing one output folder would remove each other's temporary artifacts
//! ([`crate::cache::Cache::clean_temporaries`]) and interleave `state.json` and the results
//! files. So [`crate::engine::run`] first takes an exclusive lock on `<out>/run.lock`; a second
//! run on the same folder either refuses at once with [`PipelineError::Locked`] (naming the
//! lock file and the process holding it) or waits for it ([`LockWait::Wait`]), as a front end
//! chooses. The web app queues runs per output folder and the Python package runs
//! experiments too: they all go through this lock.
//!
//! The lock is an advisory whole-file lock of the operating system (`flock` on Unix), held by
//! the open file: the kernel releases it when the process ends, however it ends (a `kill -9`
//! included), so there is never a stale lock to remove by hand. The file itself stays; it only
//! holds the last holder's process id, for messages.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};
use std::time::Duration;

use crate::error::{PipelineError, Result};

/// Name of the lock file in an output folder.
pub const LOCK_FILE: &str = "run.lock";

/// How often a waiting run tries the lock again (and asks whether it is cancelled).
const POLL: Duration = Duration::from_millis(100);

/// What a run does when another one holds the lock.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LockWait {
    /// Fail at once with [`PipelineError::Locked`].
    #[default]
    Refuse,
    /// Wait until the other run ends (saying so once); a waiting run can still be cancelled.
    Wait,
}

/// The exclusive lock of one output folder, held until dropped.
#[derive(Debug)]
pub struct RunLock {
    // Closing the file releases the lock.
    _file: File,
    path: PathBuf,
}

impl RunLock {
    /// The lock file of output folder `out`.
    pub fn path_in(out: &Path) -> PathBuf {
        out.join(LOCK_FILE)
    }

    /// Takes the lock of output folder `out` (created if missing), or fails at once with
    /// [`PipelineError::Locked`] when another run holds it.
    pub fn try_acquire(out: &Path) -> Result<RunLock> {
        let (file, path) = open(out)?;
        match file.try_lock() {
            Ok(()) => Ok(RunLock::held(file, path)),
            Err(TryLockError::WouldBlock) => Err(locked(&file, path)),
            Err(TryLockError::Error(e)) => Err(PipelineError::io(path, e)),
        }
    }

    /// Takes the lock of output folder `out`; when another run holds it, refuses or waits as
    /// `wait` says. Waiting, it calls `waiting` once with a line saying what it waits for
    /// (the engine passes it to [`crate::engine::Progress::warn`]), and returns
    /// [`PipelineError::Cancelled`] as soon as `cancelled()` says so.
    pub fn acquire(
        out: &Path,
        wait: LockWait,
        waiting: &dyn Fn(&str),
        cancelled: &dyn Fn() -> bool,
    ) -> Result<RunLock> {
        let (file, path) = open(out)?;
        let mut told = false;
        loop {
            match file.try_lock() {
                Ok(()) => return Ok(RunLock::held(file, path)),
                Err(TryLockError::WouldBlock) => {}
                Err(TryLockError::Error(e)) => return Err(PipelineError::io(path, e)),
            }
            if wait == LockWait::Refuse {
                return Err(locked(&file, path));
            }
            if cancelled() {
                return Err(PipelineError::Cancelled);
            }
            if !told {
                waiting(&format!(
                    "{}: another run is using this output folder ({}); waiting for it to finish",
                    path.display(),
                    holder(&file)
                ));
                told = true;
            }
            std::thread::sleep(POLL);
        }
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn held(mut file: File, path: PathBuf) -> RunLock {
        // Who holds it, for the messages of those who find it taken. Best effort: a full disk
        // must not stop a run that has its lock.
        let _ = file
            .set_len(0)
            .and_then(|_| file.rewind())
            .and_then(|_| writeln!(file, "pid {}", std::process::id()));
        RunLock { _file: file, path }
    }
}

fn open(out: &Path) -> Result<(File, PathBuf)> {
    std::fs::create_dir_all(out).map_err(|e| PipelineError::io(out, e))?;
    let path = RunLock::path_in(out);
    let file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(|e| PipelineError::io(&path, e))?;
    Ok((file, path))
}

/// `process 1234`, from the lock file (the holder wrote it when it took the lock).
fn holder(mut file: &File) -> String {
    let mut text = String::new();
    let _ = file.rewind();
    let _ = file.take(64).read_to_string(&mut text);
    match text.trim().strip_prefix("pid ") {
        Some(pid) if !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit()) => {
            format!("held by process {pid}")
        }
        _ => "held by another process".to_string(),
    }
}

fn locked(file: &File, lock: PathBuf) -> PipelineError {
    PipelineError::Locked {
        holder: holder(file),
        lock,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::RefCell;
    use std::sync::atomic::{AtomicBool, Ordering};

    fn never() -> bool {
        false
    }

    #[test]
    fn a_second_lock_is_refused_naming_the_file_and_the_holder() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out");
        let first = RunLock::try_acquire(&out).unwrap();
        assert_eq!(first.path(), out.join("run.lock"));
        let e = RunLock::try_acquire(&out).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!(
                "{}: another run is using this output folder (held by process {}); wait for it \
                 to finish (topograsp run --wait) or use another output folder",
                out.join("run.lock").display(),
                std::process::id()
            )
        );
        let e = RunLock::acquire(&out, LockWait::Refuse, &|_| {}, &never).unwrap_err();
        assert!(matches!(e, PipelineError::Locked { .. }), "{e}");
        drop(first);
        // released: the next one gets it, and the file is kept
        let again = RunLock::try_acquire(&out).unwrap();
        assert_eq!(
            std::fs::read_to_string(again.path()).unwrap(),
            format!("pid {}\n", std::process::id())
        );
    }

    #[test]
    fn a_waiting_run_gets_the_lock_when_the_holder_lets_go() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().to_path_buf();
        let first = RunLock::try_acquire(&out).unwrap();
        let released = std::sync::Arc::new(AtomicBool::new(false));
        let r = released.clone();
        let t = std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(300));
            r.store(true, Ordering::SeqCst);
            drop(first);
        });
        let got = RunLock::acquire(&out, LockWait::Wait, &|_| {}, &never).unwrap();
        assert!(
            released.load(Ordering::SeqCst),
            "got the lock while it was held"
        );
        t.join().unwrap();
        drop(got);
    }

    #[test]
    fn a_waiting_run_says_what_it_waits_for_and_can_be_cancelled() {
        let dir = tempfile::tempdir().unwrap();
        let _first = RunLock::try_acquire(dir.path()).unwrap();
        let said = RefCell::new(Vec::new());
        // the poll after the message finds the run cancelled
        let cancelled = || !said.borrow().is_empty();
        let e = RunLock::acquire(
            dir.path(),
            LockWait::Wait,
            &|m| said.borrow_mut().push(m.to_string()),
            &cancelled,
        )
        .unwrap_err();
        assert!(matches!(e, PipelineError::Cancelled), "{e}");
        assert_eq!(
            *said.borrow(),
            [format!(
                "{}: another run is using this output folder (held by process {}); waiting for \
                 it to finish",
                dir.path().join("run.lock").display(),
                std::process::id()
            )]
        );
    }

    #[test]
    fn an_unwritable_lock_file_is_an_error_naming_it() {
        let dir = tempfile::tempdir().unwrap();
        // a folder where the lock file should be
        std::fs::create_dir_all(dir.path().join(LOCK_FILE)).unwrap();
        let e = RunLock::try_acquire(dir.path()).unwrap_err().to_string();
        assert!(
            e.starts_with(&format!("{}: ", dir.path().join(LOCK_FILE).display())),
            "{e}"
        );
    }
}
