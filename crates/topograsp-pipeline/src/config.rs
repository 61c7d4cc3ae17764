//! The experiment file (TOML): what to run, read and checked before anything runs.
//!
//! Every key is known: an unknown key, a value of the wrong type or out of range is an error
//! that names the key (as `table.key`), its line where it can be found, what is accepted and,
//! for a misspelling, the nearest known word ("did you mean ...?"). See `docs/experiment.md`
//! for a commented example ([`EXAMPLE`] is the same text).

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::error::{PipelineError, Result};

/// The commented example experiment (`topograsp init` writes it; `docs/experiment.md` shows it).
pub const EXAMPLE: &str = include_str!("example.toml");

pub use topograsp_learn::protocol::Protocol;
pub use topograsp_learn::scale::ScaleMethod;

/// Built-in feature-set names (of `topograsp-features`).
pub const BUILTIN_FEATURE_SETS: &[&str] = &["haf", "shaf", "cf", "dicf", "bcf", "all"];

/// Synth presets known to the file checker.
pub const PRESETS: &[&str] = &["thesis", "small"];

// ---------------------------------------------------------------------------------------------
// Raw (serde) layer: types only; meaning is checked in `Experiment::from_raw`.

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    output: Option<PathBuf>,
    seed: Option<u64>,
    scale: Option<String>,
    data: RawData,
    test: Option<RawData>,
    grid: Option<RawGrid>,
    augment: Option<RawAugment>,
    features: RawFeatures,
    #[serde(default)]
    learner: Vec<RawLearner>,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawData {
    // [test] only
    protocol: Option<String>,
    test_portion: Option<f64>,
    // data sources
    synth: Option<RawSynth>,
    dataset: Option<PathBuf>,
    grids: Option<PathBuf>,
    positive: Option<PathBuf>,
    negative: Option<PathBuf>,
    camera: Option<RawCamera>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSynth {
    preset: String,
    seed: Option<u64>,
    scenes: Option<usize>,
    test_scenes: Option<usize>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCamera {
    translation_m: Option<[f64; 3]>,
    roll_deg: Option<f64>,
    pitch_deg: Option<f64>,
    yaw_deg: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGrid {
    rows: Option<usize>,
    cols: Option<usize>,
    resolution_m: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAugment {
    flips: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFeatures {
    sets: Vec<RawSet>,
    haf_count: Option<usize>,
    haf_grasping_compat: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum RawSet {
    Spec(String),
    Named { name: String, spec: String },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLearner {
    name: String,
    label: Option<String>,
    #[serde(default)]
    params: toml::Table,
}

/// Known keys of each table, for unknown-key errors with a did-you-mean.
const TOP_KEYS: &[&str] = &[
    "output", "seed", "scale", "data", "test", "grid", "augment", "features", "learner",
];
const DATA_KEYS: &[&str] = &[
    "synth", "dataset", "grids", "positive", "negative", "camera",
];
const TEST_KEYS: &[&str] = &[
    "protocol",
    "test_portion",
    "dataset",
    "grids",
    "positive",
    "negative",
    "camera",
];
const SYNTH_KEYS: &[&str] = &["preset", "seed", "scenes", "test_scenes"];
const CAMERA_KEYS: &[&str] = &["translation_m", "roll_deg", "pitch_deg", "yaw_deg"];
const GRID_KEYS: &[&str] = &["rows", "cols", "resolution_m"];
const AUGMENT_KEYS: &[&str] = &["flips"];
const FEATURES_KEYS: &[&str] = &["sets", "haf_count", "haf_grasping_compat"];
const SET_KEYS: &[&str] = &["name", "spec"];
const LEARNER_KEYS: &[&str] = &["name", "label", "params"];

// ---------------------------------------------------------------------------------------------
// Checked layer.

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
    /// `name=value` parameters, in file order.
    pub params: Vec<(String, String)>,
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
    /// Reproduce haf_grasping's production feature code bit for bit.
    pub haf_grasping_compat: bool,
    /// Learners.
    pub learners: Vec<LearnerEntry>,
    /// Scaling.
    pub scale: ScaleMethod,
}

pub use topograsp_learn::did_you_mean;

fn suggestion(word: &str, candidates: &[&str]) -> String {
    match did_you_mean(word, candidates) {
        Some(c) => format!("; did you mean `{c}`?"),
        None => String::new(),
    }
}

/// The 1-based line where `key` is set (`key =`, `key.`, or a `[table]`/`[[table]]` header).
fn line_of(text: &str, key: &str) -> Option<usize> {
    let last = key.rsplit('.').next().unwrap_or(key);
    text.lines()
        .position(|l| {
            let t = l.trim_start();
            let t = t.trim_start_matches('[').trim_start_matches('{');
            if let Some(rest) = t.strip_prefix(last) {
                let rest = rest.trim_start();
                rest.starts_with('=') || rest.starts_with('.') || rest.starts_with(']')
            } else {
                // inline tables: `x = { key = ... }`
                l.contains(&format!("{{ {last} ")) || l.contains(&format!(", {last} "))
            }
        })
        .map(|i| i + 1)
}

struct Checker<'a> {
    path: &'a Path,
    text: &'a str,
}

impl Checker<'_> {
    fn err(&self, key: &str, message: String) -> PipelineError {
        let at = match line_of(self.text, key) {
            Some(l) => format!("line {l}: "),
            None => String::new(),
        };
        PipelineError::Config {
            path: self.path.to_path_buf(),
            message: format!("{at}{message}"),
        }
    }

    fn keys(&self, table: &toml::Table, prefix: &str, known: &[&str]) -> Result<()> {
        for k in table.keys() {
            if !known.contains(&k.as_str()) {
                let full = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                let where_ = if prefix.is_empty() {
                    "at the top level".to_string()
                } else {
                    format!("in [{prefix}]")
                };
                return Err(self.err(
                    &full,
                    format!(
                        "unknown key `{full}`{}; known keys {where_}: {}",
                        suggestion(k, known),
                        known.join(", ")
                    ),
                ));
            }
        }
        Ok(())
    }

    fn sub<'t>(&self, table: &'t toml::Table, key: &str) -> Option<&'t toml::Table> {
        table.get(key).and_then(|v| v.as_table())
    }

    /// Walks every table checking its keys (before typed parsing, for better messages).
    fn walk(&self, top: &toml::Table) -> Result<()> {
        self.keys(top, "", TOP_KEYS)?;
        for (name, known) in [("data", DATA_KEYS), ("test", TEST_KEYS)] {
            if let Some(t) = self.sub(top, name) {
                self.keys(t, name, known)?;
                if let Some(s) = self.sub(t, "synth") {
                    self.keys(s, &format!("{name}.synth"), SYNTH_KEYS)?;
                }
                if let Some(c) = self.sub(t, "camera") {
                    self.keys(c, &format!("{name}.camera"), CAMERA_KEYS)?;
                }
            }
        }
        if let Some(t) = self.sub(top, "grid") {
            self.keys(t, "grid", GRID_KEYS)?;
        }
        if let Some(t) = self.sub(top, "augment") {
            self.keys(t, "augment", AUGMENT_KEYS)?;
        }
        if let Some(t) = self.sub(top, "features") {
            self.keys(t, "features", FEATURES_KEYS)?;
            if let Some(sets) = t.get("sets").and_then(|v| v.as_array()) {
                for s in sets {
                    if let Some(st) = s.as_table() {
                        self.keys(st, "features.sets", SET_KEYS)?;
                    }
                }
            }
        }
        if let Some(ls) = top.get("learner").and_then(|v| v.as_array()) {
            for l in ls {
                if let Some(lt) = l.as_table() {
                    self.keys(lt, "learner", LEARNER_KEYS)?;
                }
            }
        }
        Ok(())
    }

    fn choice<'c>(&self, key: &str, value: &str, allowed: &[&'c str]) -> Result<&'c str> {
        allowed
            .iter()
            .find(|a| **a == value)
            .copied()
            .ok_or_else(|| {
                self.err(
                    key,
                    format!(
                        "bad value {value:?} for key `{key}`{}; expected one of {}",
                        suggestion(value, allowed),
                        allowed.join(", ")
                    ),
                )
            })
    }
}

fn resolve(base: &Path, p: &Path) -> PathBuf {
    let joined = if p.is_absolute() {
        p.to_path_buf()
    } else {
        base.join(p)
    };
    // drop `.` components: `dir/./x` -> `dir/x`
    let clean: PathBuf = joined
        .components()
        .filter(|c| !matches!(c, std::path::Component::CurDir))
        .collect();
    if clean.as_os_str().is_empty() {
        PathBuf::from(".")
    } else {
        clean
    }
}

/// Display name of a feature spec: `haf,shaf` -> `HAF-SHAF`, `all` -> `All`, a file -> its stem.
pub fn feature_set_name(spec: &str) -> String {
    spec.split(',')
        .map(|part| {
            let part = part.trim();
            match part {
                "all" => "All".to_string(),
                p if BUILTIN_FEATURE_SETS.contains(&p) => p.to_ascii_uppercase(),
                p => Path::new(p)
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_else(|| p.to_string()),
            }
        })
        .collect::<Vec<_>>()
        .join("-")
}

fn param_text(v: &toml::Value) -> Option<String> {
    match v {
        toml::Value::String(s) => Some(s.clone()),
        toml::Value::Integer(i) => Some(i.to_string()),
        toml::Value::Float(f) => Some(f.to_string()),
        toml::Value::Boolean(b) => Some(b.to_string()),
        _ => None,
    }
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

    fn from_raw(raw: Raw, ck: &Checker<'_>) -> Result<Experiment> {
        let base = ck.path.parent().map(Path::to_path_buf).unwrap_or_default();
        let base = if base.as_os_str().is_empty() {
            PathBuf::from(".")
        } else {
            base
        };
        let seed = raw.seed.unwrap_or(0);
        let output = resolve(
            &base,
            &raw.output.unwrap_or_else(|| PathBuf::from("topograsp-out")),
        );
        let data = source(ck, &base, &raw.data, "data", "train")?;
        if raw.data.protocol.is_some() || raw.data.test_portion.is_some() {
            let key = if raw.data.protocol.is_some() {
                "data.protocol"
            } else {
                "data.test_portion"
            };
            return Err(ck.err(key, format!("key `{key}` belongs in [test], not in [data]")));
        }
        let test = raw.test.unwrap_or_default();
        let protocol_name = match &test.protocol {
            Some(p) => ck.choice("test.protocol", p, Protocol::NAMES)?,
            None => "separate",
        };
        let (protocol, test_set) = match protocol_name {
            "separate" => {
                if test.test_portion.is_some() {
                    return Err(ck.err(
                        "test.test_portion",
                        "key `test.test_portion` is only for protocols holdout, grouped-holdout, \
                         kfold and grouped-kfold"
                            .into(),
                    ));
                }
                let has_own = test.dataset.is_some()
                    || test.grids.is_some()
                    || test.positive.is_some()
                    || test.negative.is_some();
                let t = if has_own {
                    source(ck, &base, &test, "test", "test")?
                } else if let Source::Synth {
                    preset,
                    seed,
                    scenes,
                    test_scenes,
                    ..
                } = &data
                {
                    Source::Synth {
                        preset: preset.clone(),
                        seed: *seed,
                        scenes: *scenes,
                        test_scenes: *test_scenes,
                        part: "test".into(),
                    }
                } else {
                    return Err(ck.err(
                        "test",
                        "protocol \"separate\" needs a test set in [test] (dataset, grids, or positive + negative); \
                         only [data].synth brings its own test part"
                            .into(),
                    ));
                };
                (Protocol::Separate, Some(t))
            }
            other => {
                if test.dataset.is_some()
                    || test.grids.is_some()
                    || test.positive.is_some()
                    || test.negative.is_some()
                    || test.camera.is_some()
                {
                    return Err(ck.err(
                        "test",
                        format!("protocol {other:?} splits [data]; a test set in [test] is only for protocol \"separate\""),
                    ));
                }
                if other == "leave-one-chunk-out" {
                    (leave_one_chunk_out(ck, &test, &data)?, None)
                } else {
                    let p = Protocol::from_name(other, test.test_portion).map_err(|e| {
                        let at = if test.test_portion.is_some() {
                            "test.test_portion"
                        } else {
                            "test.protocol"
                        };
                        ck.err(
                            at,
                            format!(
                                "bad value {} for key `test.test_portion` of protocol {other:?}: {e}",
                                test.test_portion.unwrap_or(0.5)
                            ),
                        )
                    })?;
                    (p, None)
                }
            }
        };
        let scale = match &raw.scale {
            Some(s) => ScaleMethod::parse(ck.choice("scale", s, &ScaleMethod::NAMES)?)
                .expect("a name of ScaleMethod::NAMES"),
            None => ScaleMethod::default(),
        };
        let grid = raw.grid.unwrap_or(RawGrid {
            rows: None,
            cols: None,
            resolution_m: None,
        });
        let grid_rows = grid.rows.unwrap_or(14);
        let grid_cols = grid.cols.unwrap_or(14);
        for (key, v) in [("grid.rows", grid_rows), ("grid.cols", grid_cols)] {
            if !(14..=1000).contains(&v) {
                return Err(ck.err(
                    key,
                    format!("bad value {v} for key `{key}`; expected 14..=1000 (features read 14 x 14 windows)"),
                ));
            }
        }
        let grid_resolution_m = grid.resolution_m.unwrap_or(0.01);
        if !(grid_resolution_m.is_finite() && grid_resolution_m > 0.0 && grid_resolution_m <= 1.0) {
            return Err(ck.err(
                "grid.resolution_m",
                format!("bad value {grid_resolution_m} for key `grid.resolution_m`; expected metres in (0, 1], e.g. 0.01"),
            ));
        }
        let augment_flips = raw.augment.and_then(|a| a.flips).unwrap_or(false);

        if raw.features.sets.is_empty() {
            return Err(ck.err(
                "features.sets",
                "key `features.sets` is empty; list at least one feature set, e.g. [\"haf\", \"cf\"]".into(),
            ));
        }
        let mut feature_sets = Vec::new();
        for s in &raw.features.sets {
            let (name, spec) = match s {
                RawSet::Spec(spec) => (None, spec.clone()),
                RawSet::Named { name, spec } => (Some(name.clone()), spec.clone()),
            };
            let mut parts = Vec::new();
            for part in spec.split(',').map(str::trim) {
                if part.is_empty() {
                    return Err(ck.err(
                        "features.sets",
                        format!("feature set {spec:?} in `features.sets` has an empty entry"),
                    ));
                }
                if BUILTIN_FEATURE_SETS.contains(&part) {
                    parts.push(part.to_string());
                    continue;
                }
                let p = resolve(&base, Path::new(part));
                if !p.exists() {
                    return Err(ck.err(
                        "features.sets",
                        format!(
                            "feature set {part:?} in `features.sets` is neither a built-in ({}) nor an existing file or folder{}",
                            BUILTIN_FEATURE_SETS.join(", "),
                            suggestion(part, BUILTIN_FEATURE_SETS)
                        ),
                    ));
                }
                parts.push(p.to_string_lossy().into_owned());
            }
            let name = name.unwrap_or_else(|| feature_set_name(&spec));
            if feature_sets
                .iter()
                .any(|f: &FeatureSetEntry| f.name == name)
            {
                return Err(ck.err(
                    "features.sets",
                    format!(
                        "two feature sets in `features.sets` are named {name:?}; give one a `name`"
                    ),
                ));
            }
            feature_sets.push(FeatureSetEntry {
                name,
                spec: parts.join(","),
            });
        }
        if let Some(0) = raw.features.haf_count {
            return Err(ck.err(
                "features.haf_count",
                "bad value 0 for key `features.haf_count`; expected a positive count (haf_grasping uses 302)".into(),
            ));
        }

        if raw.learner.is_empty() {
            return Err(ck.err(
                "learner",
                "no [[learner]] tables; add at least one, e.g. [[learner]] name = \"svm-linear\""
                    .into(),
            ));
        }
        let mut learners: Vec<LearnerEntry> = Vec::new();
        for (i, l) in raw.learner.iter().enumerate() {
            let mut params = Vec::new();
            for (k, v) in &l.params {
                let text = param_text(v).ok_or_else(|| {
                    ck.err(
                        &format!("learner.params.{k}"),
                        format!("bad value for key `learner[{i}].params.{k}` ({}): expected a string, number or boolean", l.name),
                    )
                })?;
                params.push((k.clone(), text));
            }
            let label = l.label.clone().unwrap_or_else(|| l.name.clone());
            if learners.iter().any(|e| e.label == label) {
                return Err(ck.err(
                    "learner",
                    format!("two [[learner]] tables have the label {label:?}; give one a distinct `label`"),
                ));
            }
            learners.push(LearnerEntry {
                name: l.name.clone(),
                label,
                params,
            });
        }
        Ok(Experiment {
            file: ck.path.to_path_buf(),
            output,
            seed,
            data,
            protocol,
            test: test_set,
            grid_rows,
            grid_cols,
            grid_resolution_m,
            augment_flips,
            feature_sets,
            haf_count: raw.features.haf_count,
            haf_grasping_compat: raw.features.haf_grasping_compat.unwrap_or(false),
            learners,
            scale,
        })
    }
}

/// Protocol `leave-one-chunk-out`: no test portion, and data whose scenes have chunks.
fn leave_one_chunk_out(ck: &Checker<'_>, test: &RawData, data: &Source) -> Result<Protocol> {
    if test.test_portion.is_some() {
        return Err(ck.err(
            "test.test_portion",
            "key `test.test_portion` is not for protocol \"leave-one-chunk-out\", which has one \
             fold per chunk of the data; remove it"
                .into(),
        ));
    }
    if let Source::Folders { .. } = data {
        return Err(ck.err("test.protocol", NO_CHUNKS_IN_FOLDERS.into()));
    }
    Ok(Protocol::LeaveOneChunkOut)
}

/// Why folders of clouds cannot be split by chunk, and what can.
pub(crate) const NO_CHUNKS_IN_FOLDERS: &str =
    "protocol \"leave-one-chunk-out\" in `test.protocol` needs \
     each scene's chunk, and folders of clouds (`data.positive` + `data.negative`) have none; \
     use `data.synth`, `data.dataset` (a `topograsp synth` folder: its manifest.json gives each \
     scene's chunk 1-5) or `data.grids` (a grid dataset made by `topograsp grids --dataset`, \
     whose index.csv holds each grid's chunk), or protocol \"grouped-kfold\"";

fn source(ck: &Checker<'_>, base: &Path, d: &RawData, table: &str, part: &str) -> Result<Source> {
    let mut kinds = Vec::new();
    if d.synth.is_some() {
        kinds.push("synth");
    }
    if d.dataset.is_some() {
        kinds.push("dataset");
    }
    if d.grids.is_some() {
        kinds.push("grids");
    }
    if d.positive.is_some() || d.negative.is_some() {
        kinds.push("positive/negative");
    }
    if kinds.len() != 1 {
        let what = if kinds.is_empty() {
            "no data source".to_string()
        } else {
            format!("several data sources ({})", kinds.join(", "))
        };
        return Err(ck.err(
            table,
            format!(
                "[{table}] has {what}; give exactly one of `{table}.synth`, `{table}.dataset`, `{table}.grids`, or `{table}.positive` + `{table}.negative`"
            ),
        ));
    }
    if d.camera.is_some() && d.positive.is_none() && d.negative.is_none() {
        return Err(ck.err(
            &format!("{table}.camera"),
            format!("key `{table}.camera` is only for `positive` + `negative` folders (synth datasets store each scene's pose)"),
        ));
    }
    if let Some(s) = &d.synth {
        let preset = ck.choice(&format!("{table}.synth.preset"), &s.preset, PRESETS)?;
        for (k, v) in [("scenes", s.scenes), ("test_scenes", s.test_scenes)] {
            if v == Some(0) {
                return Err(ck.err(
                    &format!("{table}.synth.{k}"),
                    format!("bad value 0 for key `{table}.synth.{k}`; expected a positive number of scenes"),
                ));
            }
        }
        return Ok(Source::Synth {
            preset: preset.to_string(),
            seed: s.seed.unwrap_or(0),
            scenes: s.scenes,
            test_scenes: s.test_scenes,
            part: part.to_string(),
        });
    }
    let existing = |key: &str, p: &Path| -> Result<PathBuf> {
        let full = resolve(base, p);
        if full.is_dir() {
            Ok(full)
        } else {
            Err(ck.err(
                key,
                format!("key `{key}`: {} is not a folder", full.display()),
            ))
        }
    };
    if let Some(p) = &d.dataset {
        return Ok(Source::Manifest {
            dir: existing(&format!("{table}.dataset"), p)?,
        });
    }
    if let Some(p) = &d.grids {
        return Ok(Source::Grids {
            dir: existing(&format!("{table}.grids"), p)?,
        });
    }
    let (Some(pos), Some(neg)) = (&d.positive, &d.negative) else {
        let missing = if d.positive.is_none() {
            "positive"
        } else {
            "negative"
        };
        return Err(ck.err(
            table,
            format!("[{table}] gives one folder of clouds but not `{table}.{missing}`"),
        ));
    };
    let cam = match &d.camera {
        None => Camera {
            translation_m: [0.0; 3],
            roll_rad: 0.0,
            pitch_rad: 0.0,
            yaw_rad: 0.0,
        },
        Some(c) => {
            let t = c.translation_m.unwrap_or([0.0; 3]);
            let vals = [
                ("translation_m", t[0]),
                ("translation_m", t[1]),
                ("translation_m", t[2]),
                ("roll_deg", c.roll_deg.unwrap_or(0.0)),
                ("pitch_deg", c.pitch_deg.unwrap_or(0.0)),
                ("yaw_deg", c.yaw_deg.unwrap_or(0.0)),
            ];
            if let Some((k, v)) = vals.iter().find(|(_, v)| !v.is_finite()) {
                return Err(ck.err(
                    &format!("{table}.camera.{k}"),
                    format!("bad value {v} for key `{table}.camera.{k}`; expected a finite number"),
                ));
            }
            Camera {
                translation_m: t,
                roll_rad: c.roll_deg.unwrap_or(0.0).to_radians(),
                pitch_rad: c.pitch_deg.unwrap_or(0.0).to_radians(),
                yaw_rad: c.yaw_deg.unwrap_or(0.0).to_radians(),
            }
        }
    };
    Ok(Source::Folders {
        positive: existing(&format!("{table}.positive"), pos)?,
        negative: existing(&format!("{table}.negative"), neg)?,
        camera: cam,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Experiment> {
        Experiment::parse(text, Path::new("/tmp/exp.toml"))
    }

    const MINIMAL: &str = r#"
[data]
synth = { preset = "small", seed = 3 }
[features]
sets = ["haf,shaf", "cf"]
[[learner]]
name = "knn"
params = { k = 3 }
"#;

    #[test]
    fn example_parses_to_the_thesis_matrix() {
        let e = parse(EXAMPLE).unwrap();
        assert_eq!(e.output, PathBuf::from("/tmp/topograsp-out"));
        assert!(e.separate_test().is_some());
        let names: Vec<_> = e.feature_sets.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["HAF", "HAF-SHAF", "CF", "DICF", "BCF", "All"]);
        let learners: Vec<_> = e.learners.iter().map(|l| l.name.as_str()).collect();
        assert_eq!(
            learners,
            ["svm-linear", "svm-rbf", "sgd", "knn", "tree", "forest"]
        );
        assert!(e.augment_flips);
    }

    #[test]
    fn minimal_file_gets_the_defaults() {
        let e = parse(MINIMAL).unwrap();
        assert_eq!(e.seed, 0);
        assert_eq!(
            (e.grid_rows, e.grid_cols, e.grid_resolution_m),
            (14, 14, 0.01)
        );
        assert_eq!(e.scale, ScaleMethod::MinMax);
        assert_eq!(e.protocol, Protocol::Separate);
        assert_eq!(
            e.test,
            Some(Source::Synth {
                preset: "small".into(),
                seed: 3,
                scenes: None,
                test_scenes: None,
                part: "test".into()
            })
        );
        assert_eq!(e.feature_sets[0].name, "HAF-SHAF");
        assert_eq!(e.feature_sets[0].spec, "haf,shaf");
        assert_eq!(
            e.learners[0].params,
            vec![("k".to_string(), "3".to_string())]
        );
    }

    #[test]
    fn unknown_key_names_the_key_its_line_and_a_suggestion() {
        let text = MINIMAL.replace("[features]", "[grid]\nresloution_m = 0.02\n[features]");
        let e = parse(&text).unwrap_err().to_string();
        assert_eq!(
            e,
            "/tmp/exp.toml: line 5: unknown key `grid.resloution_m`; did you mean `resolution_m`?; \
             known keys in [grid]: rows, cols, resolution_m"
        );
        let e = parse(&format!("sed = 1\n{MINIMAL}"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown key `sed`; did you mean `seed`?"), "{e}");
        assert!(e.contains("line 1:"), "{e}");
    }

    #[test]
    fn bad_values_name_the_key_and_what_is_accepted() {
        let text = format!("{MINIMAL}\n[test]\nprotocol = \"kfodl\"\n");
        let e = parse(&text).unwrap_err().to_string();
        assert!(
            e.contains("bad value \"kfodl\" for key `test.protocol`; did you mean `kfold`?; expected one of separate, holdout, grouped-holdout, kfold, grouped-kfold, leave-one-chunk-out"),
            "{e}"
        );
        let text = format!("{MINIMAL}\n[test]\nprotocol = \"holdout\"\ntest_portion = 1.5\n");
        let e = parse(&text).unwrap_err().to_string();
        assert!(
            e.contains("bad value 1.5 for key `test.test_portion`"),
            "{e}"
        );
        let text = MINIMAL.replace("\"cf\"", "\"cff\"");
        let e = parse(&text).unwrap_err().to_string();
        assert!(e.contains("\"cff\""), "{e}");
        assert!(e.contains("did you mean `cf`?"), "{e}");
        let text = format!("scale = \"min-max\"\n{MINIMAL}");
        let e = parse(&text).unwrap_err().to_string();
        assert!(e.contains("for key `scale`; did you mean `minmax`?"), "{e}");
        // a wrong type: toml's message with the line
        let text = MINIMAL.replace("seed = 3", "seed = \"x\"");
        let e = parse(&text).unwrap_err().to_string();
        assert!(e.contains("line 3"), "{e}");
    }

    #[test]
    fn kfold_uses_floor_of_one_over_p() {
        let text = format!("{MINIMAL}\n[test]\nprotocol = \"kfold\"\ntest_portion = 0.3\n");
        assert_eq!(parse(&text).unwrap().protocol, Protocol::Kfold { k: 3 });
        let text = format!("{MINIMAL}\n[test]\nprotocol = \"grouped-kfold\"\ntest_portion = 0.2\n");
        assert_eq!(
            parse(&text).unwrap().protocol,
            Protocol::GroupedKfold { k: 5 }
        );
        let text = format!("{MINIMAL}\n[test]\nprotocol = \"kfold\"\ntest_portion = 0.6\n");
        assert!(parse(&text)
            .unwrap_err()
            .to_string()
            .contains("k = floor(1/p) = 1"));
        let text = format!("{MINIMAL}\n[test]\nprotocol = \"holdout\"\n");
        assert_eq!(parse(&text).unwrap().protocol, Protocol::Holdout { p: 0.5 });
        let text =
            format!("{MINIMAL}\n[test]\nprotocol = \"grouped-holdout\"\ntest_portion = 0.25\n");
        assert_eq!(
            parse(&text).unwrap().protocol,
            Protocol::GroupedHoldout { p: 0.25 }
        );
    }

    #[test]
    fn leave_one_chunk_out_is_a_protocol_of_sources_with_chunks() {
        let loco = "\n[test]\nprotocol = \"leave-one-chunk-out\"\n";
        let e = parse(&format!("{MINIMAL}{loco}")).unwrap();
        assert_eq!(e.protocol, Protocol::LeaveOneChunkOut);
        assert_eq!(
            serde_json::to_value(&e).unwrap()["protocol"],
            serde_json::json!({ "kind": "leave-one-chunk-out" })
        );
        // the other protocols serialise as before
        let e = parse(MINIMAL).unwrap();
        assert_eq!(
            serde_json::to_value(&e).unwrap()["protocol"]["kind"],
            "separate"
        );
        // a synth folder or a grid dataset: accepted here, their chunks are read by the run
        let dir = tempfile::tempdir().unwrap();
        let folder = dir.path().display().to_string();
        for key in ["dataset", "grids"] {
            let text = MINIMAL.replace(
                "synth = { preset = \"small\", seed = 3 }",
                &format!("{key} = {folder:?}"),
            );
            let e = parse(&format!("{text}{loco}")).unwrap();
            assert_eq!(e.protocol, Protocol::LeaveOneChunkOut, "{key}");
        }
        // folders of clouds have no chunks: the key, its line and what is needed
        let text = MINIMAL.replace(
            "synth = { preset = \"small\", seed = 3 }",
            &format!("positive = {folder:?}\nnegative = {folder:?}"),
        );
        let e = parse(&format!("{text}{loco}")).unwrap_err().to_string();
        assert_eq!(
            e,
            "/tmp/exp.toml: line 12: protocol \"leave-one-chunk-out\" in `test.protocol` needs \
             each scene's chunk, and folders of clouds (`data.positive` + `data.negative`) have \
             none; use `data.synth`, `data.dataset` (a `topograsp synth` folder: its \
             manifest.json gives each scene's chunk 1-5) or `data.grids` (a grid dataset made by \
             `topograsp grids --dataset`, whose index.csv holds each grid's chunk), or protocol \
             \"grouped-kfold\""
        );
        // one fold per chunk: no test portion
        let e = parse(&format!("{MINIMAL}{loco}test_portion = 0.2\n"))
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "/tmp/exp.toml: line 12: key `test.test_portion` is not for protocol \
             \"leave-one-chunk-out\", which has one fold per chunk of the data; remove it"
        );
        // it splits [data]: no test set of its own
        let e = parse(&format!("{MINIMAL}{loco}dataset = {folder:?}\n"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(
                "protocol \"leave-one-chunk-out\" splits [data]; a test set in [test] is only \
                 for protocol \"separate\""
            ),
            "{e}"
        );
        // a misspelling is suggested
        let e = parse(&format!(
            "{MINIMAL}\n[test]\nprotocol = \"leave-one-chunk-ot\"\n"
        ))
        .unwrap_err()
        .to_string();
        assert!(e.contains("did you mean `leave-one-chunk-out`?"), "{e}");
    }

    #[test]
    fn data_needs_exactly_one_source() {
        let text = MINIMAL.replace("synth = { preset = \"small\", seed = 3 }", "");
        let e = parse(&text).unwrap_err().to_string();
        assert!(e.contains("[data] has no data source"), "{e}");
        let text = MINIMAL.replace("seed = 3 }", "seed = 3 }\ndataset = \"/tmp\"");
        let e = parse(&text).unwrap_err().to_string();
        assert!(e.contains("several data sources (synth, dataset)"), "{e}");
    }

    #[test]
    fn duplicate_labels_are_refused() {
        let text = format!("{MINIMAL}\n[[learner]]\nname = \"knn\"\n");
        let e = parse(&text).unwrap_err().to_string();
        assert!(
            e.contains("two [[learner]] tables have the label \"knn\""),
            "{e}"
        );
    }

    #[test]
    fn docs_show_the_same_example() {
        let doc = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/experiment.md");
        let text = std::fs::read_to_string(&doc).unwrap();
        let start = text.find("```toml\n").expect("a toml block") + "```toml\n".len();
        let end = start + text[start..].find("```").unwrap();
        assert_eq!(
            &text[start..end],
            EXAMPLE,
            "docs/experiment.md and src/example.toml differ"
        );
    }

    #[test]
    fn paths_are_relative_to_the_file_without_dot_components() {
        assert_eq!(
            resolve(Path::new("a/b"), Path::new(".")),
            PathBuf::from("a/b")
        );
        assert_eq!(
            resolve(Path::new("."), Path::new("./x")),
            PathBuf::from("x")
        );
        assert_eq!(resolve(Path::new("."), Path::new(".")), PathBuf::from("."));
        assert_eq!(
            resolve(Path::new("a"), Path::new("/abs/y")),
            PathBuf::from("/abs/y")
        );
    }

    #[test]
    fn did_you_mean_picks_near_words_only() {
        assert_eq!(did_you_mean("lerner", TOP_KEYS), Some("learner"));
        assert_eq!(did_you_mean("zzzzzz", TOP_KEYS), None);
    }
}
