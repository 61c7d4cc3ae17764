//! Past experiments under a folder: every `results.json` found, newest first, so a front end
//! can offer them to reopen (the web page's "past runs" list).

use std::path::{Path, PathBuf};
use std::time::UNIX_EPOCH;

use serde::Serialize;

use super::Results;

/// One experiment output folder holding a readable `results.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PastRun {
    /// The output folder.
    pub dir: PathBuf,
    /// When `results.json` was last written, seconds since the Unix epoch.
    pub modified_unix_s: u64,
    /// Runs (feature set x learner) in it.
    pub runs: usize,
    /// The protocol of its runs (`kfold k=5`, `separate`...).
    pub protocol: String,
    /// The entry point (`pcd`, `grids`, `features`, `model`).
    pub from: String,
    /// The best run by accuracy (McNemar's reference), when there is one.
    pub best: Option<String>,
    /// That run's accuracy.
    pub best_accuracy: Option<f64>,
}

/// Folders never searched: caches (thousands of artifacts), hidden folders and build outputs.
fn skipped(name: &str) -> bool {
    name.starts_with('.') || name == "cache" || name == "target" || name == "node_modules"
}

/// Every folder under `root` (itself included, at most `max_depth` levels down, symlinks not
/// followed) with a `results.json` that reads as one, newest first, at most `limit`. Folders
/// that cannot be listed and files that are not results are passed over.
pub fn find_past_runs(root: &Path, max_depth: usize, limit: usize) -> Vec<PastRun> {
    let mut found = Vec::new();
    let mut stack = vec![(root.to_path_buf(), 0usize)];
    // A bound on folders visited, so a huge tree cannot stall the caller.
    let mut budget = 20_000usize;
    while let Some((dir, depth)) = stack.pop() {
        if budget == 0 {
            break;
        }
        budget -= 1;
        let file = dir.join("results.json");
        if file.is_file() {
            if let Ok(r) = Results::read_json(&file) {
                let modified_unix_s = std::fs::metadata(&file)
                    .and_then(|m| m.modified())
                    .ok()
                    .and_then(|t| t.duration_since(UNIX_EPOCH).ok())
                    .map_or(0, |d| d.as_secs());
                let best = r
                    .mcnemar
                    .as_ref()
                    .map(|m| m.best.clone())
                    .or_else(|| (r.runs.len() == 1).then(|| r.runs[0].id.clone()));
                let best_accuracy = best.as_ref().and_then(|b| {
                    r.runs
                        .iter()
                        .find(|x| &x.id == b)
                        .map(|x| x.scores.accuracy)
                });
                found.push(PastRun {
                    dir: dir.clone(),
                    modified_unix_s,
                    runs: r.runs.len(),
                    protocol: r
                        .runs
                        .first()
                        .map(|x| x.protocol.clone())
                        .unwrap_or_default(),
                    from: r.from.clone(),
                    best,
                    best_accuracy,
                });
            }
        }
        if depth >= max_depth {
            continue;
        }
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        let mut subs: Vec<PathBuf> = entries
            .filter_map(|e| e.ok())
            .filter(|e| e.file_type().map(|t| t.is_dir()).unwrap_or(false))
            .filter(|e| !skipped(&e.file_name().to_string_lossy()))
            .map(|e| e.path())
            .collect();
        subs.sort();
        for s in subs.into_iter().rev() {
            stack.push((s, depth + 1));
        }
    }
    found.sort_by(|a, b| {
        b.modified_unix_s
            .cmp(&a.modified_unix_s)
            .then_with(|| a.dir.cmp(&b.dir))
    });
    found.truncate(limit);
    found
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::results::tests::sample;

    #[test]
    fn past_runs_are_found_to_the_depth_skipping_caches_hidden_and_broken_ones() {
        let dir = tempfile::tempdir().unwrap();
        let root = dir.path();
        let r = sample();
        for d in ["a", "b/c", "b/c/d/e", "cache/x", ".hidden"] {
            std::fs::create_dir_all(root.join(d)).unwrap();
            r.write_json(&root.join(d).join("results.json")).unwrap();
        }
        std::fs::create_dir_all(root.join("broken")).unwrap();
        std::fs::write(root.join("broken/results.json"), "{").unwrap();
        let found = find_past_runs(root, 2, 100);
        let mut dirs: Vec<PathBuf> = found.iter().map(|p| p.dir.clone()).collect();
        dirs.sort();
        // b/c/d/e is 4 levels down; cache/ and .hidden/ are never searched.
        assert_eq!(dirs, [root.join("a"), root.join("b/c")]);
        let a = found.iter().find(|p| p.dir == root.join("a")).unwrap();
        assert_eq!(
            (a.runs, a.protocol.as_str(), a.from.as_str()),
            (2, "separate", "pcd")
        );
        assert_eq!(
            (a.best.as_deref(), a.best_accuracy),
            (Some("CF/tree"), None)
        );
        assert_eq!(find_past_runs(root, 4, 1).len(), 1);
        assert_eq!(find_past_runs(root, 4, 100).len(), 3);
    }
}
