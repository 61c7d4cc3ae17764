//! The on-disk plumbing that patch splits ([`crate::manifest`], [`crate::dataset`]) and table
//! folders ([`crate::table_set`]) share: where a manifest's files are relative to, which kind
//! of manifest a JSON document is, and how a scene file is put in place. It sits below both so
//! that neither imports the other.

use std::path::{Path, PathBuf};

use serde::Deserialize;

/// The `kind` a table manifest carries (patch-scene manifests have none).
pub const TABLES_KIND: &str = "tables";

/// The folder a manifest's files are relative to, for a `path` naming the folder or the
/// manifest file in it.
pub fn folder_of(path: &Path) -> PathBuf {
    if path.is_file() {
        match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        }
    } else {
        path.to_path_buf()
    }
}

/// The top-level `"kind"` of a JSON document, if it has a string one.
pub fn kind_of(bytes: &[u8]) -> Option<String> {
    #[derive(Deserialize)]
    struct Probe {
        kind: Option<String>,
    }
    serde_json::from_slice::<Probe>(bytes).ok()?.kind
}

/// Writes a scene file through a temporary file in the same folder that is renamed into place
/// (removed on error), like `topograsp_io::write_bytes_atomic` but without its per-file fsync:
/// syncing every one of thousands of scene files took three times as long as generating them.
/// A reader never sees a half-written file; the manifest, written last with a sync, is what
/// makes a split complete.
pub(crate) fn write_scene_file(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    use std::io::Write;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut tmp = tempfile::Builder::new()
        .prefix(topograsp_io::TEMP_PREFIX)
        .suffix(topograsp_io::TEMP_SUFFIX)
        .tempfile_in(dir)?;
    tmp.write_all(bytes)?;
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kind_of_reads_a_top_level_string_kind_only() {
        assert_eq!(
            kind_of(br#"{"kind": "tables", "x": 1}"#).as_deref(),
            Some("tables")
        );
        assert_eq!(kind_of(br#"{"format_version": 1}"#), None);
        assert_eq!(kind_of(br#"{"kind": 3}"#), None);
        assert_eq!(kind_of(b"not json"), None);
    }

    #[test]
    fn folder_of_a_file_is_its_parent_and_of_a_folder_itself() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("manifest.json");
        write_scene_file(&file, b"{}").unwrap();
        assert_eq!(std::fs::read(&file).unwrap(), b"{}");
        assert_eq!(folder_of(&file), dir.path());
        assert_eq!(folder_of(dir.path()), dir.path());
        // no temporary file is left beside it
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
