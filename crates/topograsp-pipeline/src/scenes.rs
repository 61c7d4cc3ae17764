//! The labelled scenes of a source, as the grid batch takes them ([`SceneItem`]): one function
//! per kind of source, used by `topograsp grids` and the pipeline's grids stage alike, so a
//! scene's group and chunk are decided in one place.
//!
//! The rule: `group` is always the scene (an original and its flips share it); `chunk` is the
//! synth scene's chunk (1-5) from the manifest, and `None` for folders of clouds, which have
//! none. (A saved grid dataset carries both in its own `index.csv`.)

use std::path::{Path, PathBuf};

use topograsp_cloud::RigidTransform;
use topograsp_grid::batch::SceneItem;
use topograsp_synth::Manifest;

/// The cloud files (`.pcd`, `.ply`, any case) directly inside `dir`, sorted by name.
pub fn cloud_files(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    for e in std::fs::read_dir(dir)? {
        let p = e?.path();
        let ext = p
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        if p.is_file() && matches!(ext.as_deref(), Some("pcd") | Some("ply")) {
            files.push(p);
        }
    }
    files.sort();
    Ok(files)
}

/// The clouds of a folder of successful grasps (+1) and one of failed grasps (-1), all seen
/// through `table_from_camera`: positives first, each folder sorted by name; group = the
/// cloud's number in that order; no chunks. The error names the folder (and which one, as
/// `what` calls them, e.g. `--positive` or `data.positive`) that cannot be read or holds no
/// cloud.
pub fn folder_items(
    folders: [(&Path, &str); 2],
    table_from_camera: RigidTransform,
) -> Result<Vec<SceneItem>, String> {
    let mut items = Vec::new();
    for ((dir, what), label) in folders.into_iter().zip([1i8, -1]) {
        let files = cloud_files(dir)
            .map_err(|e| format!("{what}: reading folder {}: {e}", dir.display()))?;
        if files.is_empty() {
            return Err(format!("{what}: no .pcd or .ply file in {}", dir.display()));
        }
        for path in files {
            items.push(SceneItem {
                path,
                label,
                group: items.len() as u64,
                chunk: None,
                table_from_camera,
            });
        }
    }
    Ok(items)
}

/// The scenes of a `topograsp synth` split folder (or its `manifest.json`): each scene's own
/// camera pose and label, group = the scene's index, chunk = its chunk.
pub fn synth_items(dir: &Path) -> Result<Vec<SceneItem>, String> {
    let manifest = Manifest::read(dir).map_err(|e| e.to_string())?;
    if manifest.scenes.is_empty() {
        return Err(format!(
            "{}: the manifest lists no scene",
            Manifest::file_in(dir).display()
        ));
    }
    let folder = Manifest::folder_of(dir);
    Ok(manifest
        .scenes
        .iter()
        .map(|s| SceneItem {
            path: Manifest::scene_path(&folder, s),
            label: s.label,
            group: s.index,
            chunk: Some(s.chunk),
            table_from_camera: s.camera.table_from_camera(),
        })
        .collect())
}
