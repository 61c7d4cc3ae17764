//! From the raw layer to the checked [`Experiment`]: every value's meaning, range and
//! consistency, each error naming its key and line.

use std::path::{Path, PathBuf};

use super::check::{resolve, suggestion, Checker};
use super::raw::*;
use super::*;
use crate::error::Result;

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

pub(super) fn param_text(v: &toml::Value) -> Option<String> {
    match v {
        toml::Value::String(s) => Some(s.clone()),
        toml::Value::Integer(i) => Some(i.to_string()),
        toml::Value::Float(f) => Some(f.to_string()),
        toml::Value::Boolean(b) => Some(b.to_string()),
        _ => None,
    }
}

impl Experiment {
    pub(super) fn from_raw(raw: Raw, ck: &Checker<'_>) -> Result<Experiment> {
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
                    || test.cornell.is_some()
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
                        "protocol \"separate\" needs a test set in [test] (dataset, grids, cornell, or positive + negative); \
                         only [data].synth brings its own test part"
                            .into(),
                    ));
                };
                (Protocol::Separate, Some(t))
            }
            other => {
                if test.dataset.is_some()
                    || test.grids.is_some()
                    || test.cornell.is_some()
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
            let mut grid = Vec::new();
            for (k, v) in &l.params {
                let key = format!("learner.params.{k}");
                if let toml::Value::Array(values) = v {
                    grid.push((k.clone(), grid_values(ck, &key, i, &l.name, k, values)?));
                    continue;
                }
                let text = param_text(v).ok_or_else(|| {
                    ck.err(
                        &key,
                        format!("bad value for key `learner[{i}].params.{k}` ({}): expected a string, number, boolean or a list of them (a grid)", l.name),
                    )
                })?;
                params.push((k.clone(), text));
            }
            let n_sets: usize = grid
                .iter()
                .map(|(_, v): &(String, Vec<String>)| v.len())
                .product();
            if n_sets > MAX_GRID_SETS {
                return Err(ck.err(
                    "learner.params",
                    format!("the grid of [[learner]] {} ({}) has {n_sets} parameter sets; at most {MAX_GRID_SETS} are allowed", i + 1, l.name),
                ));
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
                grid,
            });
        }
        let inner_cv = match &raw.inner_cv {
            Some(c) => Some(inner_cv(ck, c, &learners)?),
            None => None,
        };
        // Set names of different learners' grids must not meet (`a[k=1]` twice).
        let mut names: Vec<String> = Vec::new();
        for l in &learners {
            let sets = l.param_sets();
            if sets.len() == 1 {
                continue;
            }
            for p in sets {
                if names.contains(&p.name) || learners.iter().any(|o| o.label == p.name) {
                    return Err(ck.err(
                        "learner.label",
                        format!(
                            "two [[learner]] runs are named {:?}; give one a distinct `label`",
                            p.name
                        ),
                    ));
                }
                names.push(p.name);
            }
        }
        let mut experiment = Experiment {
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
            grasp_benchmark: None,
            inner_cv,
        };
        let run_ids: Vec<String> = experiment.runs().into_iter().map(|r| r.id).collect();
        let grasp_benchmark = match &raw.grasp_benchmark {
            Some(g) => Some(super::grasp_benchmark::grasp_benchmark(
                ck, &base, g, &protocol, &run_ids,
            )?),
            None => None,
        };
        experiment.grasp_benchmark = grasp_benchmark;
        Ok(experiment)
    }
}

/// The values of a list parameter (a grid axis): scalars, at least one, no repeats.
fn grid_values(
    ck: &Checker<'_>,
    key: &str,
    i: usize,
    learner: &str,
    k: &str,
    values: &[toml::Value],
) -> Result<Vec<String>> {
    if values.is_empty() {
        return Err(ck.err(
            key,
            format!("key `learner[{i}].params.{k}` ({learner}) is an empty list; give at least one value, e.g. [0.1, 1, 10]"),
        ));
    }
    let mut out: Vec<String> = Vec::new();
    for v in values {
        let text = param_text(v).ok_or_else(|| {
            ck.err(
                key,
                format!("bad value in the list of key `learner[{i}].params.{k}` ({learner}): expected strings, numbers or booleans"),
            )
        })?;
        if out.contains(&text) {
            return Err(ck.err(
                key,
                format!("the list of key `learner[{i}].params.{k}` ({learner}) holds {text} twice"),
            ));
        }
        out.push(text);
    }
    Ok(out)
}

/// `inner_cv = { folds = 3, metric = "f1" }`: folds 2..=20, a known metric, and a grid to
/// choose from.
fn inner_cv(ck: &Checker<'_>, c: &RawInnerCv, learners: &[LearnerEntry]) -> Result<InnerCv> {
    let folds = c.folds.unwrap_or(3);
    if !(2..=20).contains(&folds) {
        return Err(ck.err(
            "inner_cv.folds",
            format!("bad value {folds} for key `inner_cv.folds`; expected 2..=20 inner folds"),
        ));
    }
    let metric = match &c.metric {
        Some(m) => GridMetric::parse(ck.choice("inner_cv.metric", m, &GridMetric::NAMES)?)
            .expect("a name of GridMetric::NAMES"),
        None => GridMetric::Accuracy,
    };
    if learners.iter().all(|l| l.grid.is_empty()) {
        return Err(ck.err(
            "inner_cv",
            "key `inner_cv` chooses among a learner's parameter sets, but no [[learner]] has a \
             list parameter (e.g. params = { C = [0.1, 1, 10] }); remove it or add a grid"
                .into(),
        ));
    }
    Ok(InnerCv { folds, metric })
}

/// Protocol `leave-one-chunk-out`: no test portion, and data whose scenes have chunks.
pub(super) fn leave_one_chunk_out(
    ck: &Checker<'_>,
    test: &RawData,
    data: &Source,
) -> Result<Protocol> {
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

pub(super) fn source(
    ck: &Checker<'_>,
    base: &Path,
    d: &RawData,
    table: &str,
    part: &str,
) -> Result<Source> {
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
    if d.cornell.is_some() {
        kinds.push("cornell");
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
                "[{table}] has {what}; give exactly one of `{table}.synth`, `{table}.dataset`, `{table}.grids`, `{table}.cornell`, or `{table}.positive` + `{table}.negative`"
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
    if let Some(p) = &d.cornell {
        return Ok(Source::Cornell {
            dir: existing(&format!("{table}.cornell"), p)?,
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
