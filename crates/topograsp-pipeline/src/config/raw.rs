//! The experiment file's raw (serde) layer: types only, and the known keys of each table for
//! unknown-key errors; what the values mean is checked in [`super::parse`].

use std::path::PathBuf;

use serde::Deserialize;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Raw {
    pub(super) output: Option<PathBuf>,
    pub(super) seed: Option<u64>,
    pub(super) scale: Option<String>,
    pub(super) data: RawData,
    pub(super) test: Option<RawData>,
    pub(super) grid: Option<RawGrid>,
    pub(super) augment: Option<RawAugment>,
    pub(super) features: RawFeatures,
    #[serde(default)]
    pub(super) learner: Vec<RawLearner>,
    pub(super) grasp_benchmark: Option<RawGraspBenchmark>,
    pub(super) inner_cv: Option<RawInnerCv>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawInnerCv {
    pub(super) folds: Option<usize>,
    pub(super) metric: Option<String>,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct RawData {
    // [test] only
    pub(super) protocol: Option<String>,
    pub(super) test_portion: Option<f64>,
    // data sources
    pub(super) synth: Option<RawSynth>,
    pub(super) dataset: Option<PathBuf>,
    pub(super) grids: Option<PathBuf>,
    pub(super) positive: Option<PathBuf>,
    pub(super) negative: Option<PathBuf>,
    pub(super) camera: Option<RawCamera>,
    pub(super) cornell: Option<PathBuf>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSynth {
    pub(super) preset: String,
    pub(super) seed: Option<u64>,
    pub(super) scenes: Option<usize>,
    pub(super) test_scenes: Option<usize>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawCamera {
    pub(super) translation_m: Option<[f64; 3]>,
    pub(super) roll_deg: Option<f64>,
    pub(super) pitch_deg: Option<f64>,
    pub(super) yaw_deg: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawGrid {
    pub(super) rows: Option<usize>,
    pub(super) cols: Option<usize>,
    pub(super) resolution_m: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawAugment {
    pub(super) flips: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFeatures {
    pub(super) sets: Vec<RawSet>,
    pub(super) haf_count: Option<usize>,
    pub(super) haf_grasping_compat: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub(super) enum RawSet {
    Spec(String),
    Named { name: String, spec: String },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLearner {
    pub(super) name: String,
    pub(super) label: Option<String>,
    #[serde(default)]
    pub(super) params: toml::Table,
}

/// Known keys of each table, for unknown-key errors with a did-you-mean.
pub(super) const TOP_KEYS: &[&str] = &[
    "output",
    "seed",
    "scale",
    "data",
    "test",
    "grid",
    "augment",
    "features",
    "learner",
    "grasp_benchmark",
    "inner_cv",
];
pub(super) const INNER_CV_KEYS: &[&str] = &["folds", "metric"];
pub(super) const DATA_KEYS: &[&str] = &[
    "synth", "dataset", "grids", "positive", "negative", "camera", "cornell",
];
pub(super) const TEST_KEYS: &[&str] = &[
    "protocol",
    "test_portion",
    "dataset",
    "grids",
    "positive",
    "negative",
    "camera",
    "cornell",
];
pub(super) const SYNTH_KEYS: &[&str] = &["preset", "seed", "scenes", "test_scenes"];
pub(super) const CAMERA_KEYS: &[&str] = &["translation_m", "roll_deg", "pitch_deg", "yaw_deg"];
pub(super) const GRID_KEYS: &[&str] = &["rows", "cols", "resolution_m"];
pub(super) const AUGMENT_KEYS: &[&str] = &["flips"];
pub(super) const FEATURES_KEYS: &[&str] = &["sets", "haf_count", "haf_grasping_compat"];
pub(super) const SET_KEYS: &[&str] = &["name", "spec"];
pub(super) const LEARNER_KEYS: &[&str] = &["name", "label", "params"];

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawGraspBenchmark {
    pub(super) preset: Option<String>,
    pub(super) tables: Option<usize>,
    pub(super) seed: Option<u64>,
    pub(super) scenes: Option<PathBuf>,
    pub(super) top_k: Option<usize>,
    pub(super) finger_depth_m: Option<f64>,
    pub(super) roll_step_deg: Option<f64>,
    pub(super) runs: Option<Vec<String>>,
    pub(super) gripper: Option<RawGripper>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawGripper {
    pub(super) finger_thickness_m: Option<f64>,
    pub(super) finger_width_m: Option<f64>,
    pub(super) finger_length_m: Option<f64>,
    pub(super) palm_width_m: Option<f64>,
    pub(super) palm_length_m: Option<f64>,
    pub(super) stroke_m: Option<f64>,
    pub(super) min_depth_m: Option<f64>,
    pub(super) friction: Option<f64>,
    pub(super) com_tolerance_m: Option<f64>,
}

pub(super) const GRASP_BENCHMARK_KEYS: &[&str] = &[
    "preset",
    "tables",
    "seed",
    "scenes",
    "top_k",
    "finger_depth_m",
    "roll_step_deg",
    "runs",
    "gripper",
];
pub(super) const GRIPPER_KEYS: &[&str] = &[
    "finger_thickness_m",
    "finger_width_m",
    "finger_length_m",
    "palm_width_m",
    "palm_length_m",
    "stroke_m",
    "min_depth_m",
    "friction",
    "com_tolerance_m",
];
