//! `manifest.json`: what a synthetic dataset folder holds.
//!
//! A split folder (`DIR/train/`, `DIR/test/`) holds `positive/*.pcd`, `negative/*.pcd` and
//! `manifest.json`: the generator's seed and parameters and, per scene, its file (relative to
//! the manifest's folder), label, chunk, camera pose, the labelling rule's verdict and every
//! object's exact geometry. The points in a scene's PCD file are in the camera frame;
//! `camera.table_from_camera()` maps them to the table frame (thesis eq. 4.1).
//!
//! ```
//! use topograsp_synth::manifest::Manifest;
//! let dir = tempfile::tempdir().unwrap();
//! let manifest = Manifest::new(7, "train", Default::default(), Vec::new());
//! manifest.write(dir.path()).unwrap();
//! assert_eq!(Manifest::read(dir.path()).unwrap(), manifest);
//! ```

use std::io::Write;
use std::path::{Component, Path, PathBuf};

use serde::{Deserialize, Serialize};
use topograsp_cloud::frames::CameraPose;

use crate::config::SynthConfig;
use crate::error::{Result, SynthError};
use crate::scene::SceneObject;

/// The manifest's file name inside a split folder.
pub const MANIFEST_FILE: &str = "manifest.json";

/// The version of the manifest layout this crate writes and reads.
pub const FORMAT_VERSION: u32 = 1;

/// The contents of one split folder's `manifest.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Layout version ([`FORMAT_VERSION`]).
    pub format_version: u32,
    /// The program that wrote it, e.g. `topograsp-synth 0.1.0`.
    pub generator: String,
    /// The seed the whole dataset (all splits) was generated from.
    pub seed: u64,
    /// Which split this folder is: `train` or `test` (or another name given by the caller).
    pub split: String,
    /// Every parameter of the generator.
    pub config: SynthConfig,
    /// The scenes, in generation order.
    pub scenes: Vec<SceneRecord>,
}

/// One scene of a manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SceneRecord {
    /// Index of the scene in its split (the per-scene random stream is derived from it).
    pub index: u64,
    /// The PCD file, relative to the manifest's folder, with `/` separators
    /// (e.g. `positive/scene_00012.pcd`).
    pub file: String,
    /// +1 when the grasp succeeds by the labelling rule, -1 when it fails.
    pub label: i8,
    /// Cross-validation chunk, 1..=5 (disjoint, balanced per label).
    pub chunk: u8,
    /// The camera's pose: `camera.table_from_camera()` maps the file's points to the table frame.
    pub camera: CameraPose,
    /// The rule's verdict: `graspable` for a positive, else the failure cause
    /// (see [`crate::label::Cause`]).
    pub cause: String,
    /// Index in `objects` of the object under the scene centre (the one to grasp), if any.
    pub centre_object: Option<usize>,
    /// Extent of that object along the closing axis (table x), metres, if measured.
    pub width_m: Option<f64>,
    /// The smaller of the two finger depths (object top minus the surface at a finger), metres,
    /// if measured.
    pub depth_m: Option<f64>,
    /// Number of points in the file.
    pub points: usize,
    /// Every object's exact geometry in the table frame.
    pub objects: Vec<SceneObject>,
}

impl Manifest {
    /// A manifest written by this version of the crate.
    pub fn new(seed: u64, split: &str, config: SynthConfig, scenes: Vec<SceneRecord>) -> Self {
        Self {
            format_version: FORMAT_VERSION,
            generator: format!("topograsp-synth {}", env!("CARGO_PKG_VERSION")),
            seed,
            split: split.to_string(),
            config,
            scenes,
        }
    }

    /// The `manifest.json` that `path` names: `path` itself when it is a file, else
    /// `path/manifest.json`.
    pub fn file_in(path: &Path) -> PathBuf {
        if path.is_file() {
            path.to_path_buf()
        } else {
            path.join(MANIFEST_FILE)
        }
    }

    /// The folder that scene files are relative to, for a `path` given to [`Manifest::read`].
    pub fn folder_of(path: &Path) -> PathBuf {
        crate::files::folder_of(path)
    }

    /// Reads and checks the manifest of a split folder (`DIR/train`), or the `manifest.json`
    /// file itself. Given a dataset root holding `train/` and `test/`, the error names the
    /// split folders to pass instead.
    pub fn read(path: &Path) -> Result<Manifest> {
        let file = Self::file_in(path);
        let bytes = match std::fs::read(&file) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound && path.is_dir() => {
                let splits: Vec<String> = ["train", "test"]
                    .iter()
                    .filter(|s| path.join(s).join(MANIFEST_FILE).is_file())
                    .map(|s| path.join(s).display().to_string())
                    .collect();
                let started = ["positive", "negative"]
                    .iter()
                    .any(|s| path.join(s).is_dir());
                let message = if started && splits.is_empty() {
                    format!(
                        "no {MANIFEST_FILE} here: an incomplete synth split (the manifest is \
                         written last; a `topograsp synth` that was stopped leaves none): \
                         run it again"
                    )
                } else if splits.is_empty() {
                    format!("no {MANIFEST_FILE} here: expected a synth split folder (made by `topograsp synth`)")
                } else {
                    format!(
                        "no {MANIFEST_FILE} here: this is a dataset root; pass one of its split folders: {}",
                        splits.join(", ")
                    )
                };
                return Err(SynthError::Manifest {
                    path: path.to_path_buf(),
                    message,
                });
            }
            Err(source) => return Err(SynthError::Io { path: file, source }),
        };
        let manifest: Manifest = serde_json::from_slice(&bytes).map_err(|e| {
            if crate::files::kind_of(&bytes).as_deref() == Some(crate::files::TABLES_KIND) {
                return SynthError::Manifest {
                    path: file.clone(),
                    message: "this is a table-scene manifest (`topograsp synth --preset bench`), \
                              not a patch split: `topograsp bench grasps --scenes` reads it"
                        .into(),
                };
            }
            SynthError::Json {
                path: file.clone(),
                line: e.line(),
                column: e.column(),
                message: e.to_string(),
            }
        })?;
        manifest.check().map_err(|message| SynthError::Manifest {
            path: file.clone(),
            message,
        })?;
        Ok(manifest)
    }

    /// Checks the values serde cannot: version, labels, chunks, file names.
    pub fn check(&self) -> std::result::Result<(), String> {
        if self.format_version != FORMAT_VERSION {
            return Err(format!(
                "format_version is {}, this program reads version {FORMAT_VERSION}",
                self.format_version
            ));
        }
        let mut files: Vec<&str> = Vec::with_capacity(self.scenes.len());
        for (k, s) in self.scenes.iter().enumerate() {
            if s.label != 1 && s.label != -1 {
                return Err(format!(
                    "scenes[{k}].label is {}, expected 1 or -1",
                    s.label
                ));
            }
            if !(1..=5).contains(&s.chunk) {
                return Err(format!("scenes[{k}].chunk is {}, expected 1..=5", s.chunk));
            }
            let p = Path::new(&s.file);
            let relative =
                !s.file.is_empty() && p.components().all(|c| matches!(c, Component::Normal(_)));
            if !relative {
                return Err(format!(
                    "scenes[{k}].file is {:?}, expected a relative path inside the folder",
                    s.file
                ));
            }
            if let Some(c) = s.centre_object {
                if c >= s.objects.len() {
                    return Err(format!(
                        "scenes[{k}].centre_object is {c}, but the scene has {} objects",
                        s.objects.len()
                    ));
                }
            }
            files.push(&s.file);
        }
        files.sort_unstable();
        if let Some(w) = files.windows(2).find(|w| w[0] == w[1]) {
            return Err(format!("file {:?} is listed twice", w[0]));
        }
        Ok(())
    }

    /// Writes `dir/manifest.json` atomically (pretty JSON, fields in a fixed order, floats in
    /// shortest round-trip form, so the same manifest gives the same bytes everywhere).
    pub fn write(&self, dir: &Path) -> Result<()> {
        let path = dir.join(MANIFEST_FILE);
        topograsp_io::write_atomic(&path, |w| {
            serde_json::to_writer_pretty(&mut *w, self).map_err(std::io::Error::other)?;
            w.write_all(b"\n")
        })
        .map_err(|source| SynthError::Io { path, source })
    }

    /// The full path of a scene's file, for the folder the manifest was read from.
    pub fn scene_path(folder: &Path, record: &SceneRecord) -> PathBuf {
        folder.join(&record.file)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{ObjectKind, Shape};

    fn record(file: &str, label: i8, chunk: u8) -> SceneRecord {
        SceneRecord {
            index: 3,
            file: file.to_string(),
            label,
            chunk,
            camera: CameraPose {
                translation_m: [0.01, -0.2, 0.7],
                roll_rad: -2.1,
                pitch_rad: 0.1,
                yaw_rad: 1.0 / 3.0,
            },
            cause: "graspable".to_string(),
            centre_object: Some(0),
            width_m: Some(0.061),
            depth_m: Some(0.1 + 0.2),
            points: 1234,
            objects: vec![
                SceneObject {
                    kind: ObjectKind::Box,
                    shape: Shape::Box {
                        centre_m: [0.0, 0.001, 0.05],
                        size_m: [0.06, 0.04, 0.1],
                        yaw_rad: std::f64::consts::PI / 7.0,
                    },
                    resting_on: None,
                },
                SceneObject {
                    kind: ObjectKind::Cup,
                    shape: Shape::Cup {
                        base_m: [0.05, 0.05, 0.1],
                        radius_m: 0.04,
                        height_m: 0.09,
                        wall_m: 0.004,
                        bottom_m: 0.006,
                    },
                    resting_on: Some(0),
                },
            ],
        }
    }

    #[test]
    fn round_trip_is_exact_and_byte_stable() {
        let dir = tempfile::tempdir().unwrap();
        let m = Manifest::new(
            42,
            "train",
            SynthConfig::default(),
            vec![
                record("positive/scene_00003.pcd", 1, 2),
                record("negative/b.pcd", -1, 5),
            ],
        );
        m.write(dir.path()).unwrap();
        let first = std::fs::read(dir.path().join(MANIFEST_FILE)).unwrap();
        let back = Manifest::read(dir.path()).unwrap();
        assert_eq!(back, m);
        // reading the file itself works too, and the folder of scene files is its parent
        let file = dir.path().join(MANIFEST_FILE);
        assert_eq!(Manifest::read(&file).unwrap(), m);
        assert_eq!(Manifest::folder_of(&file), dir.path());
        back.write(dir.path()).unwrap();
        assert_eq!(std::fs::read(&file).unwrap(), first);
    }

    #[test]
    fn bad_values_are_reported_with_the_field() {
        let dir = tempfile::tempdir().unwrap();
        let mut m = Manifest::new(
            1,
            "test",
            SynthConfig::default(),
            vec![record("a.pcd", 1, 1)],
        );
        m.scenes[0].chunk = 6;
        m.write(dir.path()).unwrap();
        let e = Manifest::read(dir.path()).unwrap_err().to_string();
        assert!(e.ends_with("scenes[0].chunk is 6, expected 1..=5"), "{e}");
        m.scenes[0].chunk = 1;
        m.scenes[0].label = 0;
        m.write(dir.path()).unwrap();
        let e = Manifest::read(dir.path()).unwrap_err().to_string();
        assert!(e.ends_with("scenes[0].label is 0, expected 1 or -1"), "{e}");
        m.scenes[0].label = 1;
        m.scenes[0].file = "../x.pcd".into();
        m.write(dir.path()).unwrap();
        let e = Manifest::read(dir.path()).unwrap_err().to_string();
        assert!(e.contains("expected a relative path"), "{e}");
    }

    #[test]
    fn broken_json_names_line_and_column() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(
            dir.path().join(MANIFEST_FILE),
            "{\n  \"format_version\": x\n}",
        )
        .unwrap();
        let e = Manifest::read(dir.path()).unwrap_err();
        match e {
            SynthError::Json { line, column, .. } => assert_eq!((line, column), (2, 21)),
            other => panic!("unexpected {other}"),
        }
    }

    #[test]
    fn dataset_root_points_to_its_splits() {
        let dir = tempfile::tempdir().unwrap();
        let m = Manifest::new(1, "train", SynthConfig::default(), Vec::new());
        m.write(&dir.path().join("train")).unwrap();
        let e = Manifest::read(dir.path()).unwrap_err().to_string();
        assert!(e.contains("this is a dataset root"), "{e}");
        assert!(e.contains("train"), "{e}");
        let empty = tempfile::tempdir().unwrap();
        let e = Manifest::read(empty.path()).unwrap_err().to_string();
        assert!(e.contains("expected a synth split folder"), "{e}");
    }
}
