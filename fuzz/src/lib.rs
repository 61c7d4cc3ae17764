//! Helpers shared by the fuzz targets: a scratch folder for the readers that take a path, and
//! the splitting of one fuzz input into the several files some readers need.
//!
//! The targets call only the public API of the library crates; a reader that takes a path gets
//! the input written to a file in a per-process folder (on `/dev/shm` when it exists, so the
//! disk is not worn and the writes are fast).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Separates the parts of an input for targets that read several files (a feature file and its
/// sidecar, a grid dataset's three files). Seeds use it; the fuzzer learns it from them.
pub const SPLIT: &[u8] = b"\n--8<--\n";

/// The per-process scratch folder (kept for the life of the process; `run-all.sh` removes the
/// folders of finished runs).
pub fn scratch() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let base = if Path::new("/dev/shm").is_dir() {
            PathBuf::from("/dev/shm")
        } else {
            std::env::temp_dir()
        };
        let dir = base.join(format!("topograsp-fuzz-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("create the scratch folder");
        dir
    })
}

/// A fresh, empty subfolder `name` of the scratch folder.
pub fn fresh_dir(name: &str) -> PathBuf {
    let dir = scratch().join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create a scratch subfolder");
    dir
}

/// Writes `bytes` to `dir/name` and returns the path.
pub fn put(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).expect("write a scratch file");
    p
}

/// The first `n` parts of `data` separated by [`SPLIT`]; missing parts are empty and the last
/// part keeps any further separators.
pub fn split(data: &[u8], n: usize) -> Vec<&[u8]> {
    let mut parts = Vec::with_capacity(n);
    let mut rest = data;
    while parts.len() + 1 < n {
        match find(rest, SPLIT) {
            Some(at) => {
                parts.push(&rest[..at]);
                rest = &rest[at + SPLIT.len()..];
            }
            None => break,
        }
    }
    parts.push(rest);
    while parts.len() < n {
        parts.push(&[]);
    }
    parts
}

/// Joins parts with [`SPLIT`] (for seeds).
pub fn join(parts: &[&[u8]]) -> Vec<u8> {
    parts.join(SPLIT)
}

fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

/// A small matrix of `n_cols` columns with finite values of several magnitudes, to run a model
/// that a reader accepted (it must answer without panicking).
pub fn probe_rows(n_cols: usize) -> Vec<f64> {
    let n_cols = n_cols.min(1 << 16);
    let values = [0.0, 1.0, -1.0, 0.5, 1e-300, -3.25e5];
    (0..3 * n_cols)
        .map(|k| values[k % values.len()] * (1.0 + (k / n_cols) as f64))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_and_join_round_trip() {
        let parts: [&[u8]; 3] = [b"a", b"", b"c"];
        assert_eq!(split(&join(&parts), 3), parts.to_vec());
        assert_eq!(split(b"x", 3), vec![&b"x"[..], b"", b""]);
    }
}

/// Feature sets on a few windows.
pub mod windows {
    use topograsp_features::extract::CELLS;
    use topograsp_features::FeatureSet;

    /// Extracts `set` on a flat, a ramp and a one-tall-cell window: every value is finite.
    pub fn check_set(set: &FeatureSet) {
        let mut out = vec![0.0; set.len()];
        let flat = [0.1f64; CELLS];
        let mut ramp = [0.0f64; CELLS];
        for (k, v) in ramp.iter_mut().enumerate() {
            *v = (k % 14) as f64 * 0.01 + (k / 14) as f64 * 0.003;
        }
        let mut tall = [0.0f64; CELLS];
        tall[7 * 14 + 7] = 0.3;
        for cells in [&flat, &ramp, &tall] {
            set.extract_cells(cells, &mut out);
            if let Some(k) = out.iter().position(|v| !v.is_finite()) {
                panic!("feature {} is {}", set.names()[k], out[k]);
            }
        }
    }
}

/// Feature files read back.
pub mod features {
    use topograsp_features::files::{FeatureFile, FeatureRows};
    use topograsp_features::Result;

    /// What the two readers of one file returned must agree: the labelled reader accepts a
    /// file only when the row reader does, with the same values; every row has its line,
    /// group and source.
    pub fn check(rows: Result<FeatureRows>, labelled: Result<FeatureFile>) {
        let Ok(rows) = rows else {
            assert!(
                labelled.is_err(),
                "read_features took a file read_feature_rows refused"
            );
            return;
        };
        let n = rows.n_rows();
        assert_eq!(rows.x.len(), n * rows.n_features);
        assert_eq!(rows.labels.len(), n);
        assert_eq!(rows.groups.len(), n);
        assert_eq!(rows.sources.len(), n);
        assert_eq!(rows.feature_names.len(), rows.n_features);
        for i in 0..n {
            let _ = rows.place(i);
        }
        if let Ok(f) = labelled {
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(f.dataset.features().data), bits(&rows.x));
        }
    }
}

/// Model files that loaded.
pub mod models {
    use topograsp_learn::model_file::ModelFile;
    use topograsp_learn::{MatRef, Model};

    /// A model that loaded scores rows of its width: one finite score per row, a label +1 or
    /// -1 per row, probabilities in [0, 1]; a round trip through bytes gives the same file.
    pub fn check(file: &ModelFile) {
        let d = file.model.n_features();
        if d == 0 || d > 1 << 16 {
            return;
        }
        let mut x = crate::probe_rows(d);
        file.scaler.transform_in_place(&mut x, d);
        let x = MatRef::new(&x, d).unwrap();
        // A crafted scaler may map these rows to infinity (a std of 1e-310): then the model
        // refuses them, an error, not a panic.
        let Ok(scores) = file.model.decision_function(x) else {
            assert!(file.model.predict(x).is_err() || !x.data.iter().all(|v| v.is_finite()));
            return;
        };
        assert_eq!(scores.len(), 3);
        let labels = file.model.predict(x).expect("predict");
        assert!(labels.iter().all(|&l| l == 1 || l == -1), "{labels:?}");
        if let Some(p) = file.model.predict_proba(x).expect("predict_proba") {
            assert!(p.iter().all(|p| (0.0..=1.0).contains(p)), "{p:?}");
        }
        let bytes = file.to_bytes().expect("a loaded model encodes");
        let back = ModelFile::from_bytes(&bytes, std::path::Path::new("again.model"))
            .expect("an encoded model loads");
        assert_eq!(back.to_bytes().unwrap(), bytes);
    }
}
