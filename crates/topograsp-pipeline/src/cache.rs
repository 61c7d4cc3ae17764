//! Stage artifacts on disk: `<out>/cache/<stage>/<key>/`, one folder per artifact.
//!
//! The key is a blake3 hash of everything the artifact depends on (its inputs' keys, its
//! parameters and the stage's format version), so a change anywhere upstream gives a new key
//! and a stale artifact is simply never looked at again. An artifact folder is built under a
//! temporary name, its `manifest.json` (size and blake3 of every file) is written last, and the
//! folder is then renamed into place: a killed run leaves either a complete artifact or a
//! temporary folder that the next run removes. A lookup re-hashes every file against the
//! manifest, so a truncated or edited artifact is found and recomputed (with a warning).

use std::io::Read;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{PipelineError, Result};

/// Format of `manifest.json` itself.
const MANIFEST_FORMAT: &str = "topograsp-artifact-1";
/// Name of the manifest inside an artifact folder.
pub const MANIFEST: &str = "manifest.json";

/// A cache key: 32 hex digits of a blake3 hash.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Key(pub String);

impl std::fmt::Display for Key {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// Builds a key from named parts; each part is length-prefixed so `("ab","c")` != `("a","bc")`.
#[derive(Debug, Clone)]
pub struct KeyBuilder(blake3::Hasher);

impl KeyBuilder {
    /// Starts a key for `stage` with the stage's `format_version`.
    pub fn new(stage: &str, format_version: u32) -> Self {
        let mut h = blake3::Hasher::new();
        h.update(b"topograsp-cache-key\0");
        let mut kb = KeyBuilder(h);
        kb = kb.part("stage", stage.as_bytes());
        kb.part("format", &format_version.to_le_bytes())
    }

    /// Adds a named part.
    pub fn part(mut self, name: &str, value: &[u8]) -> Self {
        for bytes in [name.as_bytes(), value] {
            self.0.update(&(bytes.len() as u64).to_le_bytes());
            self.0.update(bytes);
        }
        self
    }

    /// Adds a named text part.
    pub fn text(self, name: &str, value: &str) -> Self {
        self.part(name, value.as_bytes())
    }

    /// Adds another key.
    pub fn key(self, name: &str, key: &Key) -> Self {
        self.part(name, key.0.as_bytes())
    }

    /// Adds anything serialisable, as its JSON text.
    pub fn json<T: Serialize>(self, name: &str, value: &T) -> Self {
        let text = serde_json::to_string(value).expect("cache key parts serialise");
        self.text(name, &text)
    }

    /// The key.
    pub fn finish(self) -> Key {
        let h = self.0.finalize();
        Key(h.to_hex()[..32].to_string())
    }
}

/// One file of an artifact.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FileEntry {
    /// Name inside the artifact folder (may contain `/`).
    pub name: String,
    /// Size in bytes.
    pub bytes: u64,
    /// blake3 of the contents, hex.
    pub blake3: String,
}

/// The manifest of an artifact, written last.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Manifest format.
    pub format: String,
    /// Stage name.
    pub stage: String,
    /// The artifact's key.
    pub key: Key,
    /// Every file but the manifest, sorted by name.
    pub files: Vec<FileEntry>,
}

/// What a lookup found.
#[derive(Debug, Clone, PartialEq)]
pub enum Lookup {
    /// A complete artifact whose files match its manifest.
    Valid(PathBuf),
    /// No artifact under this key.
    Missing,
    /// An artifact folder that is damaged; the reason says how.
    Corrupt(String),
}

/// Hashes a file's contents.
pub fn hash_file(path: &Path) -> std::io::Result<(u64, String)> {
    let mut f = std::fs::File::open(path)?;
    let mut h = blake3::Hasher::new();
    let mut buf = vec![0u8; 1 << 16];
    let mut n = 0u64;
    loop {
        let k = f.read(&mut buf)?;
        if k == 0 {
            break;
        }
        n += k as u64;
        h.update(&buf[..k]);
    }
    Ok((n, h.finalize().to_hex().to_string()))
}

fn list_files(root: &Path, dir: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
    for e in std::fs::read_dir(dir)? {
        let e = e?;
        let p = e.path();
        if e.file_type()?.is_dir() {
            list_files(root, &p, out)?;
        } else {
            out.push(p.strip_prefix(root).expect("below root").to_path_buf());
        }
    }
    Ok(())
}

/// The artifact store of one output folder.
#[derive(Debug, Clone)]
pub struct Cache {
    root: PathBuf,
}

impl Cache {
    /// The store under `root` (usually `<out>/cache`).
    pub fn new(root: impl Into<PathBuf>) -> Self {
        Cache { root: root.into() }
    }

    /// The store's folder.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// Where the artifact `stage`/`key` lives (whether or not it exists).
    pub fn dir(&self, stage: &str, key: &Key) -> PathBuf {
        self.root.join(stage).join(&key.0)
    }

    /// Looks up an artifact and checks every file against its manifest.
    pub fn lookup(&self, stage: &str, key: &Key) -> Lookup {
        let dir = self.dir(stage, key);
        if !dir.exists() {
            return Lookup::Missing;
        }
        match check(&dir, stage, key) {
            Ok(()) => Lookup::Valid(dir),
            Err(reason) => Lookup::Corrupt(reason),
        }
    }

    /// Builds an artifact: `fill` writes files into an empty temporary folder; then the manifest
    /// is written and the folder renamed to `stage/key` (replacing a corrupt one; when another
    /// process stored a valid one meanwhile, as shards sharing a folder may, that one stays and
    /// the new copy is dropped). On error nothing is left behind.
    pub fn store<F>(&self, stage: &str, key: &Key, fill: F) -> Result<PathBuf>
    where
        F: FnOnce(&Path) -> Result<()>,
    {
        let stage_dir = self.root.join(stage);
        std::fs::create_dir_all(&stage_dir).map_err(|e| PipelineError::io(&stage_dir, e))?;
        let tmp = stage_dir.join(format!(".tmp-{}-{}", key.0, std::process::id()));
        if tmp.exists() {
            std::fs::remove_dir_all(&tmp).map_err(|e| PipelineError::io(&tmp, e))?;
        }
        std::fs::create_dir_all(&tmp).map_err(|e| PipelineError::io(&tmp, e))?;
        let result = (|| {
            fill(&tmp)?;
            pause_point(stage);
            let mut names = Vec::new();
            list_files(&tmp, &tmp, &mut names).map_err(|e| PipelineError::io(&tmp, e))?;
            let mut files = Vec::new();
            for n in names {
                let p = tmp.join(&n);
                let (bytes, blake3) = hash_file(&p).map_err(|e| PipelineError::io(&p, e))?;
                files.push(FileEntry {
                    name: n.to_string_lossy().replace('\\', "/"),
                    bytes,
                    blake3,
                });
            }
            files.sort_by(|a, b| a.name.cmp(&b.name));
            let m = Manifest {
                format: MANIFEST_FORMAT.into(),
                stage: stage.into(),
                key: key.clone(),
                files,
            };
            let text = serde_json::to_vec_pretty(&m).expect("manifest serialises");
            let mp = tmp.join(MANIFEST);
            topograsp_io::write_bytes_atomic(&mp, &text).map_err(|e| PipelineError::io(&mp, e))?;
            let dest = self.dir(stage, key);
            if dest.exists() {
                if check(&dest, stage, key).is_ok() {
                    // another run (a shard sharing the folder) stored it meanwhile: keep
                    // theirs, which readers may be using (same inputs, same bytes)
                    std::fs::remove_dir_all(&tmp).map_err(|e| PipelineError::io(&tmp, e))?;
                    return Ok(dest);
                }
                std::fs::remove_dir_all(&dest).map_err(|e| PipelineError::io(&dest, e))?;
            }
            if let Err(e) = std::fs::rename(&tmp, &dest) {
                // the same race, one step later: their rename came between ours and the check
                if check(&dest, stage, key).is_ok() {
                    std::fs::remove_dir_all(&tmp).map_err(|e| PipelineError::io(&tmp, e))?;
                    return Ok(dest);
                }
                return Err(PipelineError::io(&dest, e));
            }
            Ok(dest)
        })();
        if result.is_err() {
            let _ = std::fs::remove_dir_all(&tmp);
        }
        result
    }

    /// Removes the temporary folders left by killed runs. Only a run holding the output
    /// folder's lock ([`crate::lock::RunLock`]) may call it: another run's folders under
    /// construction would go too.
    pub fn clean_temporaries(&self) {
        let Ok(stages) = std::fs::read_dir(&self.root) else {
            return;
        };
        for s in stages.flatten() {
            let Ok(entries) = std::fs::read_dir(s.path()) else {
                continue;
            };
            for e in entries.flatten() {
                if e.file_name().to_string_lossy().starts_with(".tmp-") {
                    let _ = std::fs::remove_dir_all(e.path());
                }
            }
        }
    }
}

/// Removes the temporary files `topograsp_io::write_atomic` left in `dir` (not below it) when
/// a run was killed while writing (`.topograsp-*.tmp`). Same caveat as
/// [`Cache::clean_temporaries`]: hold the output folder's lock.
pub fn remove_temporary_files(dir: &Path) {
    // best effort: a file that cannot go now goes at the next run
    let _ = topograsp_io::remove_temporaries(dir);
}

fn check(dir: &Path, stage: &str, key: &Key) -> std::result::Result<(), String> {
    let mp = dir.join(MANIFEST);
    let text = std::fs::read(&mp).map_err(|e| format!("{}: {e}", mp.display()))?;
    let m: Manifest = serde_json::from_slice(&text)
        .map_err(|e| format!("{}: not a valid manifest: {e}", mp.display()))?;
    if m.format != MANIFEST_FORMAT || m.stage != stage || &m.key != key {
        return Err(format!(
            "{}: manifest is for {}/{} (format {}), expected {stage}/{key}",
            mp.display(),
            m.stage,
            m.key,
            m.format
        ));
    }
    for f in &m.files {
        // A name is relative and stays inside the artifact: `/dev/zero` or `../../x` would make
        // the check read (and hash forever, or outside the output folder) what is not its own.
        let inside = !f.name.is_empty()
            && Path::new(&f.name)
                .components()
                .all(|c| matches!(c, std::path::Component::Normal(_)));
        if !inside || f.name == MANIFEST {
            return Err(format!(
                "{}: file name {:?} is not a file of the artifact (expected a relative path \
                 inside its folder, not the manifest)",
                mp.display(),
                f.name
            ));
        }
        let p = dir.join(&f.name);
        if !p.is_file() {
            return Err(format!("{}: missing or not a regular file", p.display()));
        }
        let (bytes, hash) = hash_file(&p).map_err(|e| format!("{}: {e}", p.display()))?;
        if bytes != f.bytes {
            return Err(format!(
                "{}: {bytes} bytes, the manifest says {}",
                p.display(),
                f.bytes
            ));
        }
        if hash != f.blake3 {
            return Err(format!(
                "{}: contents changed since it was written (checksum mismatch)",
                p.display()
            ));
        }
    }
    Ok(())
}

/// Test hook: with `TOPOGRASP_PIPELINE_PAUSE=<stage>:<n>`, the n-th artifact (1-based) of
/// `stage` built by this process stops after its files are written and before its manifest,
/// prints `topograsp-pause <stage> <n>` to stderr and sleeps, so a test can kill the process
/// in the middle of a stage.
fn pause_point(stage: &str) {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static COUNT: AtomicUsize = AtomicUsize::new(0);
    let Ok(spec) = std::env::var("TOPOGRASP_PIPELINE_PAUSE") else {
        return;
    };
    let Some((s, n)) = spec.split_once(':') else {
        return;
    };
    if s != stage {
        return;
    }
    let k = COUNT.fetch_add(1, Ordering::SeqCst) + 1;
    if n.parse::<usize>().ok() == Some(k) {
        eprintln!("topograsp-pause {stage} {k}");
        loop {
            std::thread::sleep(std::time::Duration::from_secs(60));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(s: &str) -> Key {
        KeyBuilder::new("t", 1).text("x", s).finish()
    }

    #[test]
    fn keys_depend_on_every_part_and_its_boundaries() {
        let a = KeyBuilder::new("s", 1)
            .text("p", "ab")
            .text("q", "c")
            .finish();
        let b = KeyBuilder::new("s", 1)
            .text("p", "a")
            .text("q", "bc")
            .finish();
        let c = KeyBuilder::new("s", 2)
            .text("p", "ab")
            .text("q", "c")
            .finish();
        let a2 = KeyBuilder::new("s", 1)
            .text("p", "ab")
            .text("q", "c")
            .finish();
        assert_eq!(a, a2);
        assert_ne!(a, b);
        assert_ne!(a, c);
        assert_eq!(a.0.len(), 32);
    }

    #[test]
    fn store_then_lookup_then_detect_corruption() {
        let dir = tempfile::tempdir().unwrap();
        let cache = Cache::new(dir.path().join("cache"));
        let k = key("one");
        assert_eq!(cache.lookup("t", &k), Lookup::Missing);
        let p = cache
            .store("t", &k, |d| {
                std::fs::create_dir_all(d.join("sub")).unwrap();
                std::fs::write(d.join("a.bin"), [1u8, 2, 3]).unwrap();
                std::fs::write(d.join("sub/b.txt"), "hello").unwrap();
                Ok(())
            })
            .unwrap();
        assert_eq!(cache.lookup("t", &k), Lookup::Valid(p.clone()));
        let m: Manifest =
            serde_json::from_slice(&std::fs::read(p.join(MANIFEST)).unwrap()).unwrap();
        let names: Vec<_> = m.files.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["a.bin", "sub/b.txt"]);
        // same size, other bytes
        std::fs::write(p.join("a.bin"), [1u8, 2, 4]).unwrap();
        match cache.lookup("t", &k) {
            Lookup::Corrupt(r) => assert!(r.contains("checksum mismatch"), "{r}"),
            other => panic!("{other:?}"),
        }
        // truncated
        std::fs::write(p.join("a.bin"), [1u8]).unwrap();
        match cache.lookup("t", &k) {
            Lookup::Corrupt(r) => assert!(r.contains("1 bytes, the manifest says 3"), "{r}"),
            other => panic!("{other:?}"),
        }
        // a missing manifest (killed before it was written) is corrupt, and store replaces it
        std::fs::remove_file(p.join(MANIFEST)).unwrap();
        assert!(matches!(cache.lookup("t", &k), Lookup::Corrupt(_)));
        cache
            .store("t", &k, |d| {
                std::fs::write(d.join("a.bin"), [9u8]).unwrap();
                Ok(())
            })
            .unwrap();
        assert_eq!(cache.lookup("t", &k), Lookup::Valid(p.clone()));
        assert_eq!(std::fs::read(p.join("a.bin")).unwrap(), vec![9u8]);
        assert!(!p.join("sub").exists());
    }

    #[test]
    fn a_valid_artifact_another_process_stored_meanwhile_is_kept() {
        let dir = tempfile::tempdir().unwrap();
        let cache = Cache::new(dir.path());
        let k = key("shared");
        let first = cache
            .store("t", &k, |d| {
                std::fs::write(d.join("a"), "first").unwrap();
                Ok(())
            })
            .unwrap();
        // a second shard computed the same unit at the same time and stores it after
        let second = cache
            .store("t", &k, |d| {
                std::fs::write(d.join("a"), "second").unwrap();
                Ok(())
            })
            .unwrap();
        assert_eq!(first, second);
        assert_eq!(std::fs::read_to_string(first.join("a")).unwrap(), "first");
        assert_eq!(cache.lookup("t", &k), Lookup::Valid(first));
        // its temporary folder is gone
        assert_eq!(std::fs::read_dir(dir.path().join("t")).unwrap().count(), 1);
    }

    #[test]
    fn a_failed_fill_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let cache = Cache::new(dir.path());
        let k = key("two");
        let err = cache
            .store("t", &k, |d| {
                std::fs::write(d.join("half"), "x").unwrap();
                Err(PipelineError::stage("models", "x", "boom"))
            })
            .unwrap_err();
        assert_eq!(err.to_string(), "stage models failed on x");
        assert_eq!(
            std::error::Error::source(&err).map(|s| s.to_string()),
            Some("boom".to_string())
        );
        assert_eq!(cache.lookup("t", &k), Lookup::Missing);
        assert_eq!(std::fs::read_dir(dir.path().join("t")).unwrap().count(), 0);
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]
        /// Any change of one byte, or a truncation, of a stored file is found.
        #[test]
        fn any_damage_is_detected(
            bytes in proptest::collection::vec(proptest::prelude::any::<u8>(), 1..2000),
            at in proptest::prelude::any::<proptest::sample::Index>(),
            flip in 1u8..=255,
            truncate in proptest::prelude::any::<bool>(),
        ) {
            let dir = tempfile::tempdir().unwrap();
            let cache = Cache::new(dir.path());
            let k = key("p");
            let p = cache
                .store("t", &k, |d| {
                    std::fs::write(d.join("f"), &bytes).unwrap();
                    Ok(())
                })
                .unwrap();
            proptest::prop_assert_eq!(cache.lookup("t", &k), Lookup::Valid(p.clone()));
            let mut damaged = bytes.clone();
            let i = at.index(bytes.len());
            if truncate {
                damaged.truncate(i);
            } else {
                damaged[i] ^= flip;
            }
            std::fs::write(p.join("f"), &damaged).unwrap();
            proptest::prop_assert!(matches!(cache.lookup("t", &k), Lookup::Corrupt(_)));
        }
    }

    #[test]
    fn temporaries_of_killed_runs_are_removed() {
        let dir = tempfile::tempdir().unwrap();
        let cache = Cache::new(dir.path());
        std::fs::create_dir_all(dir.path().join("t/.tmp-abc-1")).unwrap();
        std::fs::create_dir_all(dir.path().join("t/keep")).unwrap();
        cache.clean_temporaries();
        assert!(!dir.path().join("t/.tmp-abc-1").exists());
        assert!(dir.path().join("t/keep").exists());
    }
}
