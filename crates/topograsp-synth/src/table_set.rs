//! A folder of table scenes on disk: `DIR/scenes/table_*.pcd` (points in the camera frame,
//! binary_compressed) and `DIR/manifest.json` (the generator's parameters and, per table, its
//! file, layout, camera pose, point count and every object's exact primitive geometry).
//!
//! Table `i` draws every random choice from its own stream ([`crate::tables::table_rng`]), so
//! the bytes do not depend on the number of threads; the manifest is written last, so a folder
//! with a manifest is complete. Reading checks everything a judge relies on (finite, positive
//! sizes; supports that exist; at most [`crate::tables::MAX_OBJECTS`] objects a table) and
//! refuses a manifest larger than [`MAX_MANIFEST_BYTES`], each error naming the field.
//!
//! ```
//! use topograsp_synth::table_set::{generate_tables, TableManifest};
//! use topograsp_synth::tables::TableConfig;
//! let dir = tempfile::tempdir().unwrap();
//! let config = TableConfig { tables: 2, seed: 3, ..TableConfig::bench() };
//! let summary = generate_tables(&config, dir.path(), &|| {}).unwrap();
//! assert_eq!(summary.tables, 2);
//! let m = TableManifest::read(dir.path()).unwrap();
//! let t = &m.tables[0];
//! let cloud = topograsp_cloud::read_cloud(&dir.path().join(&t.file)).unwrap();
//! assert_eq!(cloud.cloud.len(), t.points);
//! // camera frame -> table frame: every point lies on the 60 x 40 cm table
//! let p = t.camera.table_from_camera().apply_f32(cloud.cloud.points[0]);
//! assert!(p[0].abs() <= 0.305 && p[1].abs() <= 0.205); // 5 mm for depth noise
//! ```

use std::io::Write;
use std::path::{Component, Path, PathBuf};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use topograsp_cloud::frames::CameraPose;
use topograsp_cloud::pcd::{try_encode_pcd, PcdEncoding};
use topograsp_cloud::Cloud;

use crate::error::{Result, SynthError};
use crate::scene::{ObjectKind, SceneObject};
use crate::tables::{generate_table, table_rng, Layout, TableConfig, MAX_OBJECTS, MAX_TABLES};

/// The manifest's file name.
pub const TABLE_MANIFEST_FILE: &str = "manifest.json";

pub use crate::files::{kind_of, TABLES_KIND};

/// The version of the table manifest layout this crate writes and reads.
pub const TABLE_FORMAT_VERSION: u32 = 1;

/// The largest manifest read, bytes (500 tables take about 1 MB).
pub const MAX_MANIFEST_BYTES: u64 = 256 << 20;

/// The contents of a table folder's `manifest.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TableManifest {
    /// Layout version ([`TABLE_FORMAT_VERSION`]).
    pub format_version: u32,
    /// Always [`TABLES_KIND`].
    pub kind: String,
    /// The program that wrote it.
    pub generator: String,
    /// The seed of every table.
    pub seed: u64,
    /// Every parameter of the generator.
    pub config: TableConfig,
    /// The tables, in generation order.
    pub tables: Vec<TableRecord>,
}

/// One table of a manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TableRecord {
    /// Index of the table (its random stream is derived from it).
    pub index: u64,
    /// The PCD file, relative to the manifest's folder, `/` separators.
    pub file: String,
    /// How the objects stand.
    pub layout: Layout,
    /// The camera's pose: `camera.table_from_camera()` maps the file's points to the table frame.
    pub camera: CameraPose,
    /// Number of points in the file.
    pub points: usize,
    /// Every object's exact geometry in the table frame.
    pub objects: Vec<SceneObject>,
}

/// The file of table `index`, relative to the folder.
pub fn table_file(index: u64) -> String {
    format!("scenes/table_{index:05}.pcd")
}

impl TableManifest {
    /// A manifest written by this version of the crate.
    pub fn new(config: TableConfig, tables: Vec<TableRecord>) -> Self {
        Self {
            format_version: TABLE_FORMAT_VERSION,
            kind: TABLES_KIND.to_string(),
            generator: format!("topograsp-synth {}", env!("CARGO_PKG_VERSION")),
            seed: config.seed,
            config,
            tables,
        }
    }

    /// The manifest file for `path`: `path` itself when it is a file, else
    /// `path/manifest.json`.
    pub fn file_in(path: &Path) -> PathBuf {
        if path.is_file() {
            path.to_path_buf()
        } else {
            path.join(TABLE_MANIFEST_FILE)
        }
    }

    /// The folder table files are relative to, for a `path` given to [`TableManifest::read`].
    pub fn folder_of(path: &Path) -> PathBuf {
        crate::files::folder_of(path)
    }

    /// Reads and checks the manifest of a table folder (or the file itself).
    pub fn read(path: &Path) -> Result<TableManifest> {
        let file = Self::file_in(path);
        let io = |source| SynthError::Io {
            path: file.clone(),
            source,
        };
        let len = std::fs::metadata(&file).map_err(io)?.len();
        if len > MAX_MANIFEST_BYTES {
            return Err(SynthError::Manifest {
                path: file.clone(),
                message: format!(
                    "{len} bytes: a table manifest is at most {MAX_MANIFEST_BYTES} bytes"
                ),
            });
        }
        let bytes = std::fs::read(&file).map_err(io)?;
        let manifest: TableManifest = serde_json::from_slice(&bytes).map_err(|e| {
            let message = if kind_of(&bytes).as_deref() != Some(TABLES_KIND) {
                format!(
                    "{e}: not a table-scene manifest (expected \"kind\": \"{TABLES_KIND}\", \
                     written by `topograsp synth --preset bench`)"
                )
            } else {
                e.to_string()
            };
            SynthError::Json {
                path: file.clone(),
                line: e.line(),
                column: e.column(),
                message,
            }
        })?;
        manifest.check().map_err(|message| SynthError::Manifest {
            path: file.clone(),
            message,
        })?;
        Ok(manifest)
    }

    /// Checks what serde cannot: version, kind, parameters, file names, geometry, supports.
    pub fn check(&self) -> std::result::Result<(), String> {
        if self.format_version != TABLE_FORMAT_VERSION {
            return Err(format!(
                "format_version is {}, this program reads version {TABLE_FORMAT_VERSION}",
                self.format_version
            ));
        }
        if self.kind != TABLES_KIND {
            return Err(format!("kind is {:?}, expected {TABLES_KIND:?}", self.kind));
        }
        self.config.validate().map_err(|e| format!("config: {e}"))?;
        if self.tables.len() > MAX_TABLES {
            return Err(format!(
                "{} tables: at most {MAX_TABLES}",
                self.tables.len()
            ));
        }
        let mut files: Vec<&str> = Vec::with_capacity(self.tables.len());
        for (k, t) in self.tables.iter().enumerate() {
            let p = Path::new(&t.file);
            let relative =
                !t.file.is_empty() && p.components().all(|c| matches!(c, Component::Normal(_)));
            if !relative {
                return Err(format!(
                    "tables[{k}].file is {:?}, expected a relative path inside the folder",
                    t.file
                ));
            }
            if t.objects.len() > MAX_OBJECTS {
                return Err(format!(
                    "tables[{k}] has {} objects, at most {MAX_OBJECTS}",
                    t.objects.len()
                ));
            }
            for (j, o) in t.objects.iter().enumerate() {
                o.shape
                    .check()
                    .map_err(|m| format!("tables[{k}].objects[{j}].shape: {m}"))?;
                if let Some(s) = o.resting_on {
                    if s >= t.objects.len() || s == j {
                        return Err(format!(
                            "tables[{k}].objects[{j}].resting_on is {s}, expected the index \
                             of another object (0..{})",
                            t.objects.len()
                        ));
                    }
                }
            }
            files.push(&t.file);
        }
        files.sort_unstable();
        if let Some(w) = files.windows(2).find(|w| w[0] == w[1]) {
            return Err(format!("file {:?} is listed twice", w[0]));
        }
        Ok(())
    }

    /// Writes `dir/manifest.json` atomically (pretty JSON, fixed field order, shortest
    /// round-trip floats: the same manifest gives the same bytes everywhere).
    pub fn write(&self, dir: &Path) -> Result<()> {
        let path = dir.join(TABLE_MANIFEST_FILE);
        topograsp_io::write_atomic(&path, |w| {
            serde_json::to_writer_pretty(&mut *w, self).map_err(std::io::Error::other)?;
            w.write_all(b"\n")
        })
        .map_err(|source| SynthError::Io { path, source })
    }
}

/// Counts of a table folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TableSummary {
    /// The folder.
    pub dir: PathBuf,
    /// Tables written.
    pub tables: usize,
    /// Tables per layout, in the order of [`Layout::ALL`].
    pub by_layout: Vec<(Layout, usize)>,
    /// Objects per kind (kinds that occur), in kind order.
    pub by_kind: Vec<(ObjectKind, usize)>,
    /// Points written, all tables together.
    pub points: usize,
}

impl TableSummary {
    /// The counts of a manifest.
    pub fn of(dir: &Path, m: &TableManifest) -> Self {
        let mut by_layout: Vec<(Layout, usize)> = Layout::ALL.iter().map(|&l| (l, 0)).collect();
        let mut kinds = std::collections::BTreeMap::new();
        for t in &m.tables {
            if let Some(e) = by_layout.iter_mut().find(|e| e.0 == t.layout) {
                e.1 += 1;
            }
            for o in &t.objects {
                *kinds.entry(o.kind).or_insert(0) += 1;
            }
        }
        TableSummary {
            dir: dir.to_path_buf(),
            tables: m.tables.len(),
            by_layout,
            by_kind: kinds.into_iter().collect(),
            points: m.tables.iter().map(|t| t.points).sum(),
        }
    }
}

impl std::fmt::Display for TableSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "tables: {} in {} ({} points)",
            self.tables,
            self.dir.display(),
            self.points
        )?;
        writeln!(f, "  layout")?;
        for (l, k) in &self.by_layout {
            writeln!(f, "    {:<12}{k:>6}", l.as_str())?;
        }
        writeln!(f, "  objects")?;
        for (kind, k) in &self.by_kind {
            let name = serde_json::to_string(kind).unwrap_or_default();
            writeln!(f, "    {:<12}{k:>6}", name.trim_matches('"'))?;
        }
        Ok(())
    }
}

/// Generates `cfg.tables` tables into `out_dir` (`scenes/` and `manifest.json`), calling
/// `progress` once per finished table. Stale `scenes/table_*.pcd` files are removed.
pub fn generate_tables(
    cfg: &TableConfig,
    out_dir: &Path,
    progress: &(dyn Fn() + Sync),
) -> Result<TableSummary> {
    cfg.validate()?;
    // the manifest marks a complete folder: none is left while the scenes change
    crate::dataset::remove_manifest(out_dir)?;
    let scenes = out_dir.join("scenes");
    std::fs::create_dir_all(&scenes).map_err(|source| SynthError::Io {
        path: scenes.clone(),
        source,
    })?;
    let records: Vec<Result<TableRecord>> = (0..cfg.tables)
        .into_par_iter()
        .map(|i| {
            let g = generate_table(&mut table_rng(cfg.seed, i as u64), cfg);
            let file = table_file(i as u64);
            let path = out_dir.join(&file);
            let cloud = Cloud::from_points(g.points_in_camera);
            let bytes = try_encode_pcd(&cloud, PcdEncoding::BinaryCompressed).map_err(|e| {
                SynthError::Cloud {
                    path: path.clone(),
                    message: e.to_string(),
                }
            })?;
            crate::files::write_scene_file(&path, &bytes)
                .map_err(|source| SynthError::Io { path, source })?;
            progress();
            Ok(TableRecord {
                index: i as u64,
                file,
                layout: g.layout,
                camera: g.camera,
                points: cloud.len(),
                objects: g.scene.objects,
            })
        })
        .collect();
    let tables = records.into_iter().collect::<Result<Vec<_>>>()?;
    // stale files of an earlier, larger run
    let keep: std::collections::BTreeSet<&str> = tables.iter().map(|t| t.file.as_str()).collect();
    let entries = std::fs::read_dir(&scenes).map_err(|source| SynthError::Io {
        path: scenes.clone(),
        source,
    })?;
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if topograsp_io::is_temporary(&name) {
            let p = e.path();
            std::fs::remove_file(&p).map_err(|source| SynthError::Io { path: p, source })?;
        } else if name.starts_with("table_")
            && name.ends_with(".pcd")
            && !keep.contains(format!("scenes/{name}").as_str())
        {
            let p = e.path();
            std::fs::remove_file(&p).map_err(|source| SynthError::Io { path: p, source })?;
        }
    }
    crate::dataset::remove_temporaries(out_dir)?;
    let manifest = TableManifest::new(*cfg, tables);
    manifest.write(out_dir)?;
    Ok(TableSummary::of(out_dir, &manifest))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Shape;

    fn manifest() -> TableManifest {
        let objects = vec![
            SceneObject {
                kind: ObjectKind::Book,
                shape: Shape::Box {
                    centre_m: [0.0, 0.0, 0.01],
                    size_m: [0.2, 0.15, 0.02],
                    yaw_rad: 0.3,
                },
                resting_on: None,
            },
            SceneObject {
                kind: ObjectKind::Can,
                shape: Shape::Cylinder {
                    base_m: [0.01, 0.0, 0.02],
                    radius_m: 0.03,
                    height_m: 0.1,
                },
                resting_on: Some(0),
            },
        ];
        TableManifest::new(
            TableConfig {
                tables: 1,
                ..TableConfig::bench()
            },
            vec![TableRecord {
                index: 0,
                file: table_file(0),
                layout: Layout::Heap,
                camera: CameraPose {
                    translation_m: [0.0, 0.1, 0.9],
                    roll_rad: 2.9,
                    pitch_rad: 0.1,
                    yaw_rad: 1.0 / 3.0,
                },
                points: 10,
                objects,
            }],
        )
    }

    #[test]
    fn round_trip_is_exact_and_byte_stable() {
        let dir = tempfile::tempdir().unwrap();
        let m = manifest();
        m.write(dir.path()).unwrap();
        let first = std::fs::read(dir.path().join(TABLE_MANIFEST_FILE)).unwrap();
        let back = TableManifest::read(dir.path()).unwrap();
        assert_eq!(back, m);
        back.write(dir.path()).unwrap();
        assert_eq!(
            std::fs::read(dir.path().join(TABLE_MANIFEST_FILE)).unwrap(),
            first
        );
    }

    #[test]
    fn bad_values_name_the_field() {
        let dir = tempfile::tempdir().unwrap();
        let read_err = |m: &TableManifest| {
            m.write(dir.path()).unwrap();
            TableManifest::read(dir.path()).unwrap_err().to_string()
        };
        let mut m = manifest();
        m.tables[0].objects[1].resting_on = Some(1);
        let e = read_err(&m);
        assert!(
            e.ends_with(
                "tables[0].objects[1].resting_on is 1, expected the index of another object (0..2)"
            ),
            "{e}"
        );
        let mut m = manifest();
        if let Shape::Cylinder { radius_m, .. } = &mut m.tables[0].objects[1].shape {
            *radius_m = 0.0;
        }
        let e = read_err(&m);
        assert!(
            e.ends_with(
                "tables[0].objects[1].shape: radius_m 0: expected a positive size in metres"
            ),
            "{e}"
        );
        let mut m = manifest();
        m.tables[0].file = "/etc/x.pcd".into();
        assert!(read_err(&m).contains("expected a relative path"));
        let mut m = manifest();
        m.tables[0].objects = vec![m.tables[0].objects[0]; MAX_OBJECTS + 1];
        assert!(read_err(&m).ends_with("tables[0] has 21 objects, at most 20"));
        let mut m = manifest();
        m.kind = "patches".into();
        assert!(read_err(&m).ends_with("kind is \"patches\", expected \"tables\""));
    }

    #[test]
    fn a_patch_manifest_is_told_apart() {
        let dir = tempfile::tempdir().unwrap();
        crate::Manifest::new(1, "train", Default::default(), Vec::new())
            .write(dir.path())
            .unwrap();
        let e = TableManifest::read(dir.path()).unwrap_err().to_string();
        assert!(e.contains("not a table-scene manifest"), "{e}");
        // and the patch reader names the table folder for what it is
        manifest().write(dir.path()).unwrap();
        let e = crate::Manifest::read(dir.path()).unwrap_err().to_string();
        assert!(e.contains("a table-scene manifest"), "{e}");
    }
}
