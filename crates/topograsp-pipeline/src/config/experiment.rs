//! The checked experiment: its sources, feature sets, learners, protocol and scaling, in
//! metres and radians, paths resolved.

use std::path::{Path, PathBuf};

use super::check::Checker;
use super::raw::Raw;
use super::{Protocol, ScaleMethod};
use crate::error::{PipelineError, Result};

/// A camera pose in the experiment file, turned into metres and radians.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Camera {
    /// Camera position offset `d` of the thesis's eq. 4.1, metres.
    pub translation_m: [f64; 3],
    /// Roll, radians.
    pub roll_rad: f64,
    /// Pitch, radians.
    pub pitch_rad: f64,
    /// Yaw, radians.
    pub yaw_rad: f64,
}

/// Where a set of labelled scenes comes from.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Source {
    /// A synth preset, generated into the cache; `part` is `train` or `test`.
    Synth {
        /// Preset name.
        preset: String,
        /// Generator seed.
        seed: u64,
        /// Training scenes when not the preset's.
        scenes: Option<usize>,
        /// Test scenes when not the preset's.
        test_scenes: Option<usize>,
        /// `train` or `test`.
        part: String,
    },
    /// A folder written by `topograsp synth` (with `manifest.json`): each scene's own pose.
    Manifest {
        /// The folder.
        dir: PathBuf,
    },
    /// Folders of positive and negative point clouds seen from one camera pose.
    Folders {
        /// Successful grasps.
        positive: PathBuf,
        /// Failed grasps.
        negative: PathBuf,
        /// The camera pose of every cloud.
        camera: Camera,
    },
    /// A saved grid dataset (`topograsp grids -o DIR`).
    Grids {
        /// The dataset folder.
        dir: PathBuf,
    },
    /// The Cornell grasping dataset's folder, imported by `topograsp_import` with its defaults
    /// (`DIR/z.txt` or `DIR/processedData/z.txt` for the objects, 5 object folds as chunks).
    Cornell {
        /// The folder (holding 01 ... 10 and z.txt).
        dir: PathBuf,
    },
}

/// One feature set of the matrix: a display name (`HAF-SHAF`) and a spec (`haf,shaf`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FeatureSetEntry {
    /// Name in tables and plots.
    pub name: String,
    /// Comma list of built-ins and definition files/folders (paths resolved).
    pub spec: String,
}

/// One learner of the matrix.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LearnerEntry {
    /// The learner (`svm-rbf`, `knn`, ...).
    pub name: String,
    /// Name in tables and plots (default: the learner's name); unique.
    pub label: String,
    /// `name=value` parameters, in file order (the ones given as one value).
    pub params: Vec<(String, String)>,
    /// The parameters given as lists (`C = [0.1, 1, 10]`), in file order: the axes of the
    /// learner's grid ([`LearnerEntry::param_sets`]).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub grid: Vec<(String, Vec<String>)>,
}

impl LearnerEntry {
    /// The learner's parameter sets: one per combination of its list values (the last list
    /// varying fastest), or the one set of its parameters.
    pub fn param_sets(&self) -> Vec<super::ParamSet> {
        super::grid::expand(&self.label, &self.params, &self.grid)
    }
}

/// A checked experiment.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Experiment {
    /// Where the file was (paths in it are relative to its folder).
    pub file: PathBuf,
    /// Output folder (results, report, cache).
    pub output: PathBuf,
    /// Seed of splits and learners.
    pub seed: u64,
    /// The training (or, for cross-validation, the whole) data.
    pub data: Source,
    /// How results are measured.
    pub protocol: Protocol,
    /// The separate test set of protocol `separate` (`None` for the others, which split
    /// `data`).
    pub test: Option<Source>,
    /// Grid rows.
    pub grid_rows: usize,
    /// Grid columns.
    pub grid_cols: usize,
    /// Grid cell size, metres.
    pub grid_resolution_m: f64,
    /// Add the three flipped copies of every grid.
    pub augment_flips: bool,
    /// Feature sets.
    pub feature_sets: Vec<FeatureSetEntry>,
    /// How many lines of a Fischinger definition file are HAF (the rest SHAF).
    pub haf_count: Option<usize>,
    /// Use haf_grasping's production feature rules (4th HAF region ignored, SHAF -1 at GDiff = 0).
    pub haf_grasping_compat: bool,
    /// Learners.
    pub learners: Vec<LearnerEntry>,
    /// Scaling.
    pub scale: ScaleMethod,
    /// The grasp-success benchmark of every run's model (`[grasp_benchmark]`), if asked for.
    pub grasp_benchmark: Option<super::GraspBenchmark>,
    /// The inner cross-validation choosing the best parameter set of each learner's grid per
    /// (feature set, outer fold) (`inner_cv`); without it every set is a run of its own.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub inner_cv: Option<super::InnerCv>,
}

impl Experiment {
    /// The separate test set, for protocol `separate`.
    pub fn separate_test(&self) -> Option<&Source> {
        self.test.as_ref()
    }

    /// Reads and checks the experiment file at `path`.
    pub fn read(path: &Path) -> Result<Experiment> {
        let text = std::fs::read_to_string(path).map_err(|e| PipelineError::io(path, e))?;
        Experiment::parse(&text, path)
    }

    /// Checks the experiment `text`; `path` names the file in errors and anchors relative paths.
    pub fn parse(text: &str, path: &Path) -> Result<Experiment> {
        let ck = Checker { path, text };
        let cfg_err = |e: toml::de::Error| PipelineError::Config {
            path: path.to_path_buf(),
            message: e.to_string().trim_end().to_string(),
        };
        let table: toml::Table = toml::from_str(text).map_err(cfg_err)?;
        ck.walk(&table)?;
        let raw: Raw = toml::from_str(text).map_err(cfg_err)?;
        Experiment::from_raw(raw, &ck)
    }
}
