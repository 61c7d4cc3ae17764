//! A full disk and two runs on one output folder (issue 16): a run whose output folder fills
//! up fails with a clear error and leaves the cache valid, so it resumes once there is room;
//! a second run on a folder in use refuses naming the lock (or waits with `--wait`), and
//! neither corrupts the other.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

mod support;
use support::*;

/// A tmpfs of `size` bytes mounted on `dir` for as long as it lives.
struct Tmpfs(PathBuf);

impl Tmpfs {
    fn mount(dir: &Path, size: u64) -> Result<Tmpfs, String> {
        std::fs::create_dir_all(dir).unwrap();
        let out = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir)
            .output()
            .map_err(|e| format!("mount: {e}"))?;
        if !out.status.success() {
            return Err(String::from_utf8_lossy(&out.stderr).trim().to_string());
        }
        Ok(Tmpfs(dir.to_path_buf()))
    }

    fn resize(&self, size: u64) {
        let out = Command::new("mount")
            .args(["-o", &format!("remount,size={size}")])
            .arg(&self.0)
            .output()
            .unwrap();
        assert!(out.status.success(), "{out:?}");
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg("-l").arg(&self.0).status();
    }
}

fn is_root() -> bool {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("Uid:"))
                .map(|l| l.split_whitespace().nth(2) == Some("0"))
        })
        .unwrap_or(false)
}

/// Bytes of the files below `dir`, each rounded up to 4 KiB pages as tmpfs stores them.
fn tmpfs_bytes(dir: &Path) -> u64 {
    files_of(dir)
        .iter()
        .map(|f| std::fs::metadata(dir.join(f)).unwrap().len().div_ceil(4096) * 4096)
        .sum()
}

#[test]
fn issue16_a_full_disk_fails_clearly_and_leaves_the_cache_valid() {
    if !is_root() {
        eprintln!(
            "skipping issue16_a_full_disk_fails_clearly_and_leaves_the_cache_valid: mounting a \
             small tmpfs needs root (CI runs as root)"
        );
        return;
    }
    let root = tempfile::tempdir().unwrap();
    let reference = root.path().join("reference");
    setup(&reference);
    let out = run_cmd(&reference).output().unwrap();
    assert!(out.status.success(), "{out:?}");
    let expected = comparable(&reference.join("out"));
    let needed = tmpfs_bytes(&reference);
    // fill up in the synth clouds (about 90 % of the bytes), in the grids, features, models
    // and results, and while the results files are written
    for share in [0.5, 0.93, 0.95, 0.97, 0.985, 0.995] {
        let dir = root.path().join(format!("disk{share}"));
        let size = ((needed as f64 * share) as u64).div_ceil(4096) * 4096;
        let disk = match Tmpfs::mount(&dir, size) {
            Ok(d) => d,
            Err(e) if std::env::var_os("CI").is_none() => {
                eprintln!("skipping: root, but cannot mount a tmpfs here: {e}");
                return;
            }
            Err(e) => panic!("CI runs as root and must mount a tmpfs: {e}"),
        };
        setup(&dir);
        let out = run_cmd(&dir).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        if out.status.success() {
            // tmpfs rounding may leave just enough room: then the run is whole
            assert!(
                share > 0.98,
                "{share}: a run on {size} of {needed} bytes passed"
            );
        } else {
            assert_eq!(out.status.code(), Some(2), "{err}");
            // the error names the file being written (below the output folder) and the cause
            let line = err
                .lines()
                .find(|l| l.starts_with("error: "))
                .unwrap_or_else(|| panic!("{err}"));
            assert!(
                line.contains("out/") || line.starts_with("error: stage "),
                "{share}: {err}"
            );
            assert!(err.contains("No space left on device"), "{share}: {err}");
            // what to do, once, whichever layer met the full disk
            assert_eq!(
                err.matches("the disk is full: free some space").count(),
                1,
                "{err}"
            );
            eprintln!("{share} of {needed} bytes: {line}");
            assert!(
                err.lines().any(|l| l.contains("out/")),
                "{share}: no file named: {err}"
            );
            // nothing half-done is taken for complete, nothing half-written is left
            check_leftovers(&dir.join("out"));
            let stray: Vec<String> = files_of(&dir)
                .into_iter()
                .filter(|f| f.contains("/.tmp-") || f.contains(".topograsp-"))
                .collect();
            assert!(stray.is_empty(), "{share}: {stray:?}");
            assert!(!dir.join("out/results.json").exists() || share > 0.98);
        }
        // with room again, the run resumes and gives the uninterrupted results
        disk.resize(needed * 2 + (1 << 20));
        let again = run_cmd(&dir).output().unwrap();
        assert!(again.status.success(), "{share}: {again:?}");
        let warned = String::from_utf8_lossy(&again.stderr);
        assert!(!warned.contains("warning: "), "{share}: {warned}");
        let got = comparable(&dir.join("out"));
        assert_eq!(got.0, expected.0, "{share}: results.json");
        assert_eq!(got.1, expected.1, "{share}: results.csv");
        check_clean(&dir.join("out"));
        drop(disk);
    }
}

/// Waits until `path` exists (the first run has taken the lock and is working).
fn wait_for(path: &Path) {
    let t = Instant::now();
    while !path.exists() {
        assert!(
            t.elapsed() < Duration::from_secs(60),
            "{} never came",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn issue16_a_second_run_on_a_folder_in_use_refuses_or_waits() {
    let root = tempfile::tempdir().unwrap();
    let reference = root.path().join("reference");
    setup(&reference);
    assert!(run_cmd(&reference).output().unwrap().status.success());
    let expected = comparable(&reference.join("out"));

    let dir = root.path().join("shared");
    setup(&dir);
    // the first run stops in the middle of its second model (files written, no manifest)
    let mut first = run_cmd(&dir);
    first.env("TOPOGRASP_PIPELINE_PAUSE", "models:2");
    let (mut first, lines) = start(first);
    let paused = lines
        .iter()
        .any(|l| l.starts_with("topograsp-pause models 2"));
    assert!(paused, "the first run never reached its pause");
    let lock = Path::new("out").join("run.lock");

    // a second one refuses at once, naming the lock file and the first run's process
    let out = run_cmd(&dir).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(&format!(
            "{}: another run is using this output folder (held by process {}); wait for it to \
             finish (topograsp run --wait) or use another output folder",
            lock.display(),
            first.id()
        )),
        "{err}"
    );
    // ... and touched nothing: the first run's half-built model is still there
    let models = dir.join("out/cache/models");
    let temporaries = |d: &Path| -> usize {
        std::fs::read_dir(d)
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .unwrap()
                    .file_name()
                    .to_string_lossy()
                    .starts_with(".tmp-")
            })
            .count()
    };
    assert_eq!(temporaries(&models), 1);
    assert!(!dir.join("out/results.json").exists());

    // with --wait it says what it waits for, and goes on once the first run is gone
    let mut waiting = run_cmd(&dir);
    waiting.arg("--wait");
    let (mut second, second_lines) = start(waiting);
    let said = second_lines
        .iter()
        .find(|l| l.starts_with("warning: "))
        .unwrap();
    assert_eq!(
        said,
        format!(
            "warning: {}: another run is using this output folder (held by process {}); \
             waiting for it to finish",
            lock.display(),
            first.id()
        )
    );
    std::thread::sleep(Duration::from_millis(300));
    assert!(second.try_wait().unwrap().is_none(), "it did not wait");
    assert_eq!(temporaries(&models), 1, "the waiting run touched the cache");
    first.kill().unwrap(); // the kernel releases a killed process's lock
    first.wait().unwrap();
    let rest: Vec<String> = second_lines.iter().collect();
    assert!(second.wait().unwrap().success(), "{rest:?}");
    let got = comparable(&dir.join("out"));
    assert_eq!(got.0, expected.0);
    assert_eq!(got.1, expected.1);
    check_clean(&dir.join("out"));
    // the lock file stays (empty of meaning once its holder is gone), runs go on
    wait_for(&dir.join("out/run.lock"));
    assert!(run_cmd(&dir).output().unwrap().status.success());
}
