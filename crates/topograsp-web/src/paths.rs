//! The root folder: every path a client names is resolved inside it, or refused.
//!
//! A client path is relative to the root (or absolute and inside it). It may not contain `..`;
//! its real location, with every symlink resolved, must be inside the root's real location.
//! For a path that does not exist yet (an output folder, a file to save) the same holds for
//! its nearest existing ancestor.

use std::path::{Component, Path, PathBuf};

use axum::http::StatusCode;

use crate::{ApiError, WebError};

/// The root folder, canonical.
#[derive(Debug, Clone)]
pub struct Root {
    path: PathBuf,
}

fn outside(given: &str, why: &str) -> ApiError {
    ApiError::new(
        StatusCode::FORBIDDEN,
        "path outside the root",
        format!("{given:?}: {why}"),
    )
}

impl Root {
    /// The root at `dir` (which must be an existing folder).
    pub fn new(dir: &Path) -> Result<Root, WebError> {
        let err = |message: String| WebError::Root {
            path: dir.display().to_string(),
            message,
        };
        let path = dir.canonicalize().map_err(|e| err(e.to_string()))?;
        if !path.is_dir() {
            return Err(err("not a folder".into()));
        }
        Ok(Root { path })
    }

    /// The root's real location.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// `given` joined to the root, refusing `..` and absolute paths outside it (lexically).
    fn join(&self, given: &str) -> Result<PathBuf, ApiError> {
        if given.contains('\0') {
            return Err(ApiError::bad_request(format!(
                "{given:?}: a path cannot hold a NUL byte"
            )));
        }
        let p = Path::new(given);
        if p.components().any(|c| c == Component::ParentDir) {
            return Err(outside(given, "`..` is not allowed in paths"));
        }
        let full = if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.path.join(p)
        };
        Ok(full)
    }

    /// An existing file or folder named by a client, as its real location inside the root.
    pub fn existing(&self, given: &str) -> Result<PathBuf, ApiError> {
        let full = self.join(given)?;
        let real = full.canonicalize().map_err(|e| {
            if self.contains_lexically(&full) {
                ApiError::not_found(format!("{given:?}: {e}"))
            } else {
                outside(
                    given,
                    &format!("not inside the root {}", self.path.display()),
                )
            }
        })?;
        self.inside(given, &real)?;
        Ok(real)
    }

    /// A path that may not exist yet (a file to write, an output folder): its nearest existing
    /// ancestor must be inside the root, and the path itself, when it exists, too.
    pub fn writable(&self, given: &str) -> Result<PathBuf, ApiError> {
        let full = self.join(given)?;
        self.check_path(given, &full)?;
        Ok(full)
    }

    /// Checks an absolute path the server was handed another way (a path inside an experiment
    /// file, resolved by the experiment checker): refused unless it is inside the root.
    pub fn check_path(&self, given: &str, full: &Path) -> Result<(), ApiError> {
        if full.components().any(|c| c == Component::ParentDir) {
            return Err(outside(given, "`..` is not allowed in paths"));
        }
        let mut probe = full.to_path_buf();
        let mut tail = Vec::new();
        loop {
            match probe.canonicalize() {
                Ok(real) => {
                    let mut real = real;
                    for t in tail.iter().rev() {
                        real.push(t);
                    }
                    return self.inside(given, &real);
                }
                Err(_) => {
                    let Some(name) = probe.file_name().map(|n| n.to_os_string()) else {
                        return Err(outside(given, "no part of it exists"));
                    };
                    tail.push(name);
                    if !probe.pop() {
                        return Err(outside(given, "no part of it exists"));
                    }
                }
            }
        }
    }

    fn contains_lexically(&self, full: &Path) -> bool {
        full.starts_with(&self.path)
    }

    fn inside(&self, given: &str, real: &Path) -> Result<(), ApiError> {
        if real.starts_with(&self.path) {
            Ok(())
        } else {
            Err(outside(
                given,
                &format!(
                    "it is {} (symlinks resolved), not inside the root {}",
                    real.display(),
                    self.path.display()
                ),
            ))
        }
    }

    /// `path` relative to the root, for display (`.` for the root itself); unchanged when it is
    /// not inside.
    pub fn relative(&self, path: &Path) -> String {
        match path.strip_prefix(&self.path) {
            Ok(r) if r.as_os_str().is_empty() => ".".into(),
            Ok(r) => r.display().to_string(),
            Err(_) => path.display().to_string(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_stay_inside_the_root() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join("data")).unwrap();
        std::fs::write(dir.path().join("data/a.pcd"), b"x").unwrap();
        let root = Root::new(&dir.path().join("data")).unwrap();
        assert_eq!(root.existing("a.pcd").unwrap(), root.path().join("a.pcd"));
        let e = root.existing("../data/a.pcd").unwrap_err();
        assert_eq!(e.status, StatusCode::FORBIDDEN);
        assert_eq!(e.detail, "\"../data/a.pcd\": `..` is not allowed in paths");
        let e = root.existing("/etc/passwd").unwrap_err();
        assert_eq!(e.status, StatusCode::FORBIDDEN);
        assert!(e.detail.contains("not inside the root"), "{}", e.detail);
        let e = root.existing("missing.pcd").unwrap_err();
        assert_eq!(e.status, StatusCode::NOT_FOUND);
        // A symlink out of the root is refused, for reading and for writing through it.
        std::fs::write(dir.path().join("secret"), b"s").unwrap();
        std::os::unix::fs::symlink(dir.path().join("secret"), root.path().join("link")).unwrap();
        std::os::unix::fs::symlink(dir.path(), root.path().join("up")).unwrap();
        let e = root.existing("link").unwrap_err();
        assert_eq!(e.status, StatusCode::FORBIDDEN);
        assert!(e.detail.contains("symlinks resolved"), "{}", e.detail);
        let e = root.writable("up/new-folder/results").unwrap_err();
        assert_eq!(e.status, StatusCode::FORBIDDEN);
        // A new path under an existing folder inside the root is fine.
        assert_eq!(
            root.writable("out/run1").unwrap(),
            root.path().join("out/run1")
        );
        assert_eq!(root.relative(&root.path().join("out/run1")), "out/run1");
        assert_eq!(root.relative(root.path()), ".");
    }
}
