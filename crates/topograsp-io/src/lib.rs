//! Small I/O helpers shared by every topograsp crate.
//!
//! * [`write_atomic`]: write a file through a temporary file in the same folder that is renamed
//!   into place, so a reader never sees a half-written file, even if the process is killed;
//!   [`remove_temporaries`] removes the temporary files a killed process left.
//! * [`npy`]: read and write NumPy `.npy` arrays (format 1.0, little-endian `f32`/`f64`,
//!   C order), so grid datasets and feature matrices open in Python with `numpy.load`.
//! * [`limits`]: the sizes every reader accepts from a file.
//! * [`causes`]: the causes of an error worth printing under its message, each once, for
//!   every front end.
//! * [`array`]: arrays handed over in memory (numpy's dtype, shape, strides and buffer), checked
//!   and read into row-major values.
//!
//! ```
//! let dir = tempfile::tempdir().unwrap();
//! let path = dir.path().join("hello.txt");
//! topograsp_io::write_atomic(&path, |w| {
//!     use std::io::Write;
//!     writeln!(w, "hello")
//! })
//! .unwrap();
//! assert_eq!(std::fs::read_to_string(&path).unwrap(), "hello\n");
//! ```

pub mod array;
pub mod causes;
pub mod limits;
pub mod npy;

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

/// The name of a temporary file of [`write_atomic`] starts with this...
pub const TEMP_PREFIX: &str = ".topograsp-";
/// ... and ends with this (a random part in between keeps concurrent writers apart).
pub const TEMP_SUFFIX: &str = ".tmp";

/// Whether `name` (a file name, without folders) is a temporary file of [`write_atomic`].
pub fn is_temporary(name: &str) -> bool {
    name.len() > TEMP_PREFIX.len() + TEMP_SUFFIX.len()
        && name.starts_with(TEMP_PREFIX)
        && name.ends_with(TEMP_SUFFIX)
}

/// Removes the temporary files of [`write_atomic`] in `dir` (not below it), which a process
/// killed while writing leaves behind; returns how many went. Call it only from the one
/// process that writes into `dir`: another's file under construction would go too. A missing
/// `dir` has none.
pub fn remove_temporaries(dir: &Path) -> io::Result<usize> {
    let entries = match std::fs::read_dir(dir) {
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(0),
        r => r?,
    };
    let mut removed = 0;
    for e in entries {
        let e = e?;
        if is_temporary(&e.file_name().to_string_lossy()) && e.file_type()?.is_file() {
            std::fs::remove_file(e.path())?;
            removed += 1;
        }
    }
    Ok(removed)
}

/// Writes `path` atomically: `fill` writes into a temporary file in the same folder, which is
/// flushed, synced and renamed over `path` only when `fill` succeeds. On any error the
/// temporary file is removed and `path` is left as it was.
pub fn write_atomic<F>(path: &Path, fill: F) -> io::Result<()>
where
    F: FnOnce(&mut BufWriter<File>) -> io::Result<()>,
{
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir)?;
    let mut builder = tempfile::Builder::new();
    builder.prefix(TEMP_PREFIX).suffix(TEMP_SUFFIX);
    // A temporary file is private (0600) by default; the result is an ordinary output file, so
    // it gets the mode `File::create` would give it (0666 less the umask).
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let tmp = builder.tempfile_in(dir)?;
    let (file, tmp_path) = tmp.into_parts();
    let mut w = BufWriter::with_capacity(1 << 16, file);
    fill(&mut w)?;
    w.flush()?;
    let file = w.into_inner().map_err(|e| e.into_error())?;
    // Replacing a file keeps its mode (as writing into it would).
    if let Ok(old) = std::fs::metadata(path) {
        file.set_permissions(old.permissions())?;
    }
    file.sync_all()?;
    drop(file);
    tmp_path.persist(path).map_err(|e| e.error)?;
    Ok(())
}

/// Writes `bytes` to `path` atomically (see [`write_atomic`]).
pub fn write_bytes_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_atomic(path, |w| w.write_all(bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(unix)]
    #[test]
    fn new_files_get_an_ordinary_mode_and_replaced_files_keep_theirs() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let plain = dir.path().join("plain.txt");
        std::fs::File::create(&plain).unwrap();
        let atomic = dir.path().join("atomic.txt");
        write_bytes_atomic(&atomic, b"x").unwrap();
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        if mode(&plain) == 0o600 {
            eprintln!("skipping: the umask gives new files 0600, as the temporary file's default");
            return;
        }
        assert_eq!(mode(&atomic), mode(&plain));
        // A replaced file keeps its own mode.
        std::fs::set_permissions(&atomic, std::fs::Permissions::from_mode(0o640)).unwrap();
        write_bytes_atomic(&atomic, b"y").unwrap();
        assert_eq!(mode(&atomic), 0o640);
        assert_eq!(std::fs::read(&atomic).unwrap(), b"y");
    }

    #[test]
    fn failed_write_leaves_old_file_and_no_temp() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        write_bytes_atomic(&path, b"old").unwrap();
        let err = write_atomic(&path, |w| {
            w.write_all(b"new, half")?;
            Err(io::Error::other("boom"))
        })
        .unwrap_err();
        assert_eq!(err.to_string(), "boom");
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("a.txt")]);
    }

    #[test]
    fn remove_temporaries_takes_only_the_temporary_files_of_write_atomic() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        // what a killed write_atomic leaves, named as it names them
        let left = tempfile::Builder::new()
            .prefix(TEMP_PREFIX)
            .suffix(TEMP_SUFFIX)
            .tempfile_in(d)
            .unwrap()
            .into_temp_path()
            .keep()
            .unwrap();
        assert!(is_temporary(&left.file_name().unwrap().to_string_lossy()));
        for keep in [
            "a.tmp",
            ".topograsp-a.tmpx",
            "x.topograsp-a.tmp",
            ".topograsp-.tmp",
        ] {
            std::fs::write(d.join(keep), b"k").unwrap();
        }
        std::fs::create_dir_all(d.join("sub")).unwrap();
        std::fs::write(d.join("sub/.topograsp-b.tmp"), b"k").unwrap();
        std::fs::create_dir_all(d.join(".topograsp-folder.tmp")).unwrap();
        assert_eq!(remove_temporaries(d).unwrap(), 1);
        assert!(!left.exists());
        let mut names: Vec<_> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(
            names,
            [
                ".topograsp-.tmp",
                ".topograsp-a.tmpx",
                ".topograsp-folder.tmp",
                "a.tmp",
                "sub",
                "x.topograsp-a.tmp"
            ]
        );
        assert!(d.join("sub/.topograsp-b.tmp").exists());
        assert_eq!(remove_temporaries(&d.join("missing")).unwrap(), 0);
    }

    #[test]
    fn creates_missing_parent_folders() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x/y/z.bin");
        write_bytes_atomic(&path, &[1, 2, 3]).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), vec![1, 2, 3]);
    }
}
