//! The staged experiment (thesis Table 4.1): point clouds -> grid datasets -> one feature
//! matrix per feature set -> one model per (feature set, learner, fold) -> results -> report.
//!
//! Every stage's output is an artifact of the [`Cache`] whose key hashes its inputs' keys, its
//! parameters and the stage's format version. `state.json` in the output folder records the
//! keys of the latest run, so a later run can start from saved grids, saved feature matrices or
//! saved models (the thesis's four modes) without reading anything upstream.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};
use topograsp_learn::Dataset;

use crate::adapters::{self, GridDataset};
use crate::cache::{hash_file, Cache, Key, KeyBuilder, Lookup};
use crate::config::{Experiment, Source};
use crate::error::{PipelineError, Result};
use crate::results::{
    CacheEvent, CacheStatus, DataSize, McNemarRow, McNemarTable, PlannerPick, Results, RunResult,
    Scores, PLANNER_MODEL_FILE,
};
use topograsp_learn::protocol::{FoldSummary, Protocol, SplitRows};
use topograsp_learn::split::Split;

/// Format versions of each stage's artifacts: bump one to invalidate that stage's cache.
const CLOUDS_FORMAT: u32 = 1;
// 2: `info.json` records each grid's chunk (synth sources).
// 3: the grid dataset (format 2) holds each grid's chunk itself; `info.json` only the skipped.
const GRIDS_FORMAT: u32 = 3;
// 2: `meta.json` records the extraction time.
// 3: `chunks` come from the grid dataset, for every source that has them.
const FEATURES_FORMAT: u32 = 3;
const MODELS_FORMAT: u32 = 1;
const RESULTS_FORMAT: u32 = 2;
const STATE_FORMAT: u32 = 1;

/// Where a run starts (the thesis's four modes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Entry {
    /// From point clouds (or a synth preset): every stage, reusing valid artifacts.
    Pcd,
    /// From the grid datasets saved by an earlier run (point clouds are not read).
    Grids,
    /// From the feature matrices saved by an earlier run.
    Features,
    /// Test the models saved by an earlier run on the saved test set.
    Model,
}

impl Entry {
    /// The name as on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            Entry::Pcd => "pcd",
            Entry::Grids => "grids",
            Entry::Features => "features",
            Entry::Model => "model",
        }
    }

    /// Parses `pcd|grids|features|model`.
    pub fn parse(s: &str) -> Option<Entry> {
        match s {
            "pcd" => Some(Entry::Pcd),
            "grids" => Some(Entry::Grids),
            "features" => Some(Entry::Features),
            "model" => Some(Entry::Model),
            _ => None,
        }
    }
}

/// Progress reporting of a run; the CLI draws bars, tests use [`NoProgress`].
pub trait Progress: Sync {
    /// A stage starts with `total` units of work.
    fn stage(&self, name: &str, total: u64);
    /// `n` units are done.
    fn tick(&self, n: u64);
    /// The current stage is done.
    fn stage_done(&self);
    /// A warning (a corrupt artifact, a skipped file).
    fn warn(&self, message: &str);
}

/// Reports nothing (warnings go to stderr).
#[derive(Debug, Default)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn stage(&self, _: &str, _: u64) {}
    fn tick(&self, _: u64) {}
    fn stage_done(&self) {}
    fn warn(&self, message: &str) {
        eprintln!("warning: {message}");
    }
}

/// The keys of the latest run, so later runs can start from its artifacts.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct State {
    /// [`STATE_FORMAT`].
    pub format: u32,
    /// Grid datasets by role (`train`, `test`).
    pub grids: BTreeMap<String, Key>,
    /// Feature matrices by `role/feature set`.
    pub features: BTreeMap<String, Key>,
    /// Models by run id (`feature set/learner label`), one per fold.
    pub models: BTreeMap<String, Vec<Key>>,
}

impl State {
    fn path(out: &Path) -> PathBuf {
        out.join("state.json")
    }

    /// Reads `out/state.json` (an empty state when missing or unreadable).
    pub fn read(out: &Path) -> Option<State> {
        let bytes = std::fs::read(State::path(out)).ok()?;
        let s: State = serde_json::from_slice(&bytes).ok()?;
        (s.format == STATE_FORMAT).then_some(s)
    }

    fn write(&self, out: &Path) -> Result<()> {
        let p = State::path(out);
        let bytes = serde_json::to_vec_pretty(self).expect("state serialises");
        topograsp_io::write_bytes_atomic(&p, &bytes).map_err(|e| PipelineError::io(&p, e))
    }
}

/// Metadata of a feature artifact (`meta.json` beside `x.npy`).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct FeatureMeta {
    feature_set: String,
    spec: String,
    names: Vec<String>,
    labels: Vec<i8>,
    groups: Vec<u64>,
    sources: Vec<String>,
    /// Each row's chunk (1-5), for sources that record one (synth scenes, grid datasets made
    /// from them); `None` in others.
    #[serde(default)]
    chunks: Option<Vec<u8>>,
    skipped: usize,
    /// Wall-clock seconds the extraction of this matrix took (`None` in artifacts from before
    /// it was recorded).
    #[serde(default)]
    extract_seconds: Option<f64>,
}

impl FeatureMeta {
    /// Extraction seconds per instance, when recorded.
    fn per_instance_seconds(&self) -> Option<f64> {
        let n = self.labels.len();
        self.extract_seconds.filter(|_| n > 0).map(|s| s / n as f64)
    }
}

/// Metadata of a grid artifact (`info.json` beside the grid dataset).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct GridInfo {
    skipped: Vec<(String, String)>,
}

/// Metadata of a model artifact (`info.json` beside `model.bin`).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct ModelInfo {
    run: String,
    fold: usize,
    n_train: usize,
    build_seconds: f64,
    params: Vec<(String, String)>,
}

/// A results artifact (`result.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct ResultArtifact {
    run: RunResult,
    /// Per test instance (in test order): whether the run's prediction was right.
    correct: Vec<bool>,
}

/// One (feature set, learner) cell of the matrix.
#[derive(Debug, Clone)]
struct RunSpec {
    id: String,
    set: usize,
    learner: usize,
    params: Vec<(String, String)>,
}

struct Ctx<'a> {
    exp: &'a Experiment,
    cache: Cache,
    progress: &'a dyn Progress,
    events: Vec<CacheEvent>,
    stage_seconds: Vec<(String, f64)>,
}

impl Ctx<'_> {
    fn event(&mut self, stage: &str, item: &str, key: &Key, status: CacheStatus) {
        self.events.push(CacheEvent {
            stage: stage.into(),
            item: item.into(),
            key: key.0.clone(),
            status,
        });
    }

    /// Looks up `stage/key`; returns the folder when valid, or `None` (after a warning when
    /// corrupt) with the status a recompute will have.
    fn find(
        &self,
        stage: &str,
        item: &str,
        key: &Key,
    ) -> std::result::Result<PathBuf, CacheStatus> {
        match self.cache.lookup(stage, key) {
            Lookup::Valid(p) => Ok(p),
            Lookup::Missing => Err(CacheStatus::Computed),
            Lookup::Corrupt(reason) => {
                self.progress.warn(&format!(
                    "cached {stage} artifact for {item} is damaged ({reason}); recomputing it"
                ));
                Err(CacheStatus::Recomputed)
            }
        }
    }

    /// The folder of a saved artifact that must exist (entry points after `pcd`).
    fn saved(&self, stage: &'static str, item: &str, key: &Key, from: Entry) -> Result<PathBuf> {
        match self.cache.lookup(stage, key) {
            Lookup::Valid(p) => Ok(p),
            Lookup::Missing => Err(PipelineError::stage(
                stage,
                item,
                format!(
                    "the saved {stage} artifact {} is missing; it cannot be recomputed with --from {} (run with an earlier --from)",
                    self.cache.dir(stage, key).display(),
                    from.as_str()
                ),
            )),
            Lookup::Corrupt(r) => Err(PipelineError::stage(
                stage,
                item,
                format!(
                    "the saved {stage} artifact is damaged ({r}); it cannot be recomputed with --from {} (run with an earlier --from)",
                    from.as_str()
                ),
            )),
        }
    }

    fn timed<T>(&mut self, stage: &str, f: impl FnOnce(&mut Self) -> Result<T>) -> Result<T> {
        let t = Instant::now();
        let r = f(self);
        self.progress.stage_done();
        self.stage_seconds
            .push((stage.to_string(), t.elapsed().as_secs_f64()));
        r
    }
}

/// Runs the experiment from entry point `from`; writes `results.json`, `results.csv`,
/// `report.html`, `state.json` and (for protocols with one model per run) the planner pick's
/// model `planner-model.tgm` into the output folder and returns the results.
pub fn run(exp: &Experiment, from: Entry, progress: &dyn Progress) -> Result<Results> {
    let started = Instant::now();
    let out = exp.output.clone();
    std::fs::create_dir_all(&out).map_err(|e| PipelineError::io(&out, e))?;
    let cache = Cache::new(out.join("cache"));
    cache.clean_temporaries();
    let old_state = State::read(&out);
    let mut ctx = Ctx {
        exp,
        cache,
        progress,
        events: Vec::new(),
        stage_seconds: Vec::new(),
    };
    let mut state = State {
        format: STATE_FORMAT,
        ..State::default()
    };
    let need_old = |what: &str| -> Result<State> {
        old_state.clone().ok_or_else(|| {
            PipelineError::stage(
                "state",
                out.display().to_string(),
                format!(
                    "--from {what}: no earlier run recorded in {} (run with --from pcd first)",
                    State::path(&out).display()
                ),
            )
        })
    };

    // Validate every learner's parameters before any work.
    let mut runs = Vec::new();
    for (si, set) in exp.feature_sets.iter().enumerate() {
        for (li, l) in exp.learners.iter().enumerate() {
            let params = adapters::learner_values(&l.name, &l.params, exp.seed).map_err(|e| {
                PipelineError::Config {
                    path: exp.file.clone(),
                    message: format!("[[learner]] {}: {e}", l.label),
                }
            })?;
            runs.push(RunSpec {
                id: format!("{}/{}", set.name, l.label),
                set: si,
                learner: li,
                params,
            });
        }
    }
    let roles: Vec<&str> = match exp.separate_test() {
        Some(_) => vec!["train", "test"],
        None => vec!["train"],
    };

    // Stages 1-2: clouds -> grids.
    let grid_keys: BTreeMap<String, Key> = match from {
        Entry::Pcd => {
            let mut keys = BTreeMap::new();
            let sources: Vec<(&str, &Source)> = roles
                .iter()
                .map(|r| {
                    (
                        *r,
                        match (exp.separate_test(), *r) {
                            (Some(test), "test") => test,
                            _ => &exp.data,
                        },
                    )
                })
                .collect();
            let mut cloud_dirs = Vec::new();
            ctx.timed("clouds", |ctx| {
                for (role, src) in &sources {
                    cloud_dirs.push(clouds_stage(ctx, role, src)?);
                }
                Ok(())
            })?;
            ctx.timed("grids", |ctx| {
                for ((role, src), (src_key, dir)) in sources.iter().zip(&cloud_dirs) {
                    let k = grids_stage(ctx, role, src, src_key, dir.as_deref())?;
                    keys.insert(role.to_string(), k);
                }
                Ok(())
            })?;
            keys
        }
        Entry::Grids => {
            let old = need_old("grids")?;
            let mut keys = BTreeMap::new();
            for role in &roles {
                let k = old.grids.get(*role).cloned().ok_or_else(|| {
                    PipelineError::stage(
                        "grids",
                        *role,
                        "no saved grids for this role in state.json (run with --from pcd first)",
                    )
                })?;
                ctx.saved("grids", role, &k, from)?;
                ctx.event("grids", role, &k, CacheStatus::Loaded);
                keys.insert(role.to_string(), k);
            }
            keys
        }
        Entry::Features | Entry::Model => need_old(from.as_str())?.grids,
    };
    state.grids = grid_keys.clone();
    state.write(&out)?;

    // Stage 3: features.
    let mut feat_keys: BTreeMap<String, Key> = BTreeMap::new();
    match from {
        Entry::Pcd | Entry::Grids => {
            ctx.timed("features", |ctx| {
                features_stage(ctx, &roles, &grid_keys, &mut feat_keys)
            })?;
        }
        Entry::Features | Entry::Model => {
            let old = need_old(from.as_str())?;
            for role in &roles {
                for set in &exp.feature_sets {
                    let item = format!("{role}/{}", set.name);
                    let k = old.features.get(&item).cloned().ok_or_else(|| {
                        PipelineError::stage(
                            "features",
                            item.clone(),
                            "no saved feature matrix for it in state.json (run with an earlier --from)",
                        )
                    })?;
                    ctx.saved("features", &item, &k, from)?;
                    ctx.event("features", &item, &k, CacheStatus::Loaded);
                    feat_keys.insert(item, k);
                }
            }
        }
    }
    state.features = feat_keys.clone();
    state.write(&out)?;

    // Sizes and splits come from the first feature set's matrices (every set has the same rows).
    let first = &exp.feature_sets[0].name;
    let train_meta = read_meta(&ctx.cache, &feat_keys[&format!("train/{first}")])?;
    let test_meta = match roles.len() {
        2 => Some(read_meta(&ctx.cache, &feat_keys[&format!("test/{first}")])?),
        _ => None,
    };
    let folds = folds_of(exp, &train_meta, test_meta.as_ref())?;
    let fold_key = KeyBuilder::new("folds", 1).json("folds", &folds).finish();

    // Stage 4: models.
    let mut model_keys: BTreeMap<String, Vec<Key>> = BTreeMap::new();
    match from {
        Entry::Model => {
            let old = need_old("model")?;
            for r in &runs {
                let ks = old.models.get(&r.id).cloned().ok_or_else(|| {
                    PipelineError::stage(
                        "models",
                        r.id.clone(),
                        "no saved model for this run in state.json (run with an earlier --from)",
                    )
                })?;
                for (f, k) in ks.iter().enumerate() {
                    let item = format!("{} fold {}", r.id, f + 1);
                    ctx.saved("models", &item, k, from)?;
                    ctx.event("models", &item, k, CacheStatus::Loaded);
                }
                model_keys.insert(r.id.clone(), ks);
            }
        }
        _ => {
            ctx.timed("models", |ctx| {
                models_stage(ctx, &runs, &feat_keys, &folds, &fold_key, &mut model_keys)
            })?;
        }
    }
    state.models = model_keys.clone();
    state.write(&out)?;

    // Stage 5: results.
    let mut run_results = Vec::new();
    let mut correct = Vec::new();
    ctx.timed("results", |ctx| {
        ctx.progress.stage("results", runs.len() as u64);
        for r in &runs {
            let (rr, c) = results_stage(ctx, r, &feat_keys, &model_keys[&r.id], &folds, &fold_key)?;
            run_results.push(rr);
            correct.push(c);
            ctx.progress.tick(1);
        }
        Ok(())
    })?;

    let mcnemar = mcnemar_table(&run_results, &correct);
    let planner_pick = save_planner_model(&ctx.cache, &out, &run_results, &model_keys, &folds)?;
    let size = |m: &FeatureMeta| DataSize {
        instances: m.labels.len(),
        positives: m.labels.iter().filter(|&&l| l > 0).count(),
        negatives: m.labels.iter().filter(|&&l| l < 0).count(),
        groups: {
            let mut g = m.groups.clone();
            g.sort_unstable();
            g.dedup();
            g.len()
        },
        skipped: m.skipped,
    };
    let results = Results {
        tool: "topograsp".into(),
        version: env!("CARGO_PKG_VERSION").into(),
        experiment: serde_json::to_value(exp).expect("experiment serialises"),
        from: from.as_str().into(),
        train: size(&train_meta),
        test: test_meta.as_ref().map(size),
        runs: run_results,
        mcnemar,
        planner_pick,
        stage_seconds: ctx.stage_seconds.clone(),
        total_seconds: started.elapsed().as_secs_f64(),
        cache: ctx.events.clone(),
    };
    results.write_json(&out.join("results.json"))?;
    results.write_csv(&out.join("results.csv"))?;
    let html = crate::report::render(&results);
    let rp = out.join("report.html");
    topograsp_io::write_bytes_atomic(&rp, html.as_bytes())
        .map_err(|e| PipelineError::io(&rp, e))?;
    Ok(results)
}

/// Picks the planner's run ([`PlannerPick::of`]) and copies its model file to
/// `out/planner-model.tgm`. Protocols with more than one fold have no single model: then
/// nothing is saved and an earlier run's `planner-model.tgm` is removed, so the folder never
/// holds a model the results do not name.
fn save_planner_model(
    cache: &Cache,
    out: &Path,
    runs: &[RunResult],
    model_keys: &BTreeMap<String, Vec<Key>>,
    folds: &[Fold],
) -> Result<Option<PlannerPick>> {
    let dest = out.join(PLANNER_MODEL_FILE);
    let single = folds.len() == 1;
    let pick = PlannerPick::of(runs, single.then(|| PLANNER_MODEL_FILE.to_string()));
    match pick.as_ref().filter(|p| p.model_file.is_some()) {
        Some(p) => {
            let key = &model_keys[&p.run][0];
            let src = cache.dir("models", key).join("model.bin");
            let bytes = std::fs::read(&src).map_err(|e| PipelineError::io(&src, e))?;
            topograsp_io::write_bytes_atomic(&dest, &bytes)
                .map_err(|e| PipelineError::io(&dest, e))?;
        }
        None => match std::fs::remove_file(&dest) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(PipelineError::io(&dest, e));
            }
            _ => {}
        },
    }
    Ok(pick)
}

/// Stage 1: makes sure the point clouds exist; returns the source's key and, for synth
/// sources, the generated folder.
fn clouds_stage(ctx: &mut Ctx<'_>, role: &str, src: &Source) -> Result<(Key, Option<PathBuf>)> {
    match src {
        Source::Synth {
            preset,
            seed,
            scenes,
            test_scenes,
            part,
        } => {
            let key = KeyBuilder::new("clouds", CLOUDS_FORMAT)
                .text("preset", preset)
                .json("seed", seed)
                .json("scenes", scenes)
                .json("test_scenes", test_scenes)
                .text("generator", adapters::SYNTH_VERSION)
                .finish();
            let item = format!("synth {preset} seed {seed}");
            let dir = match ctx.find("clouds", &item, &key) {
                Ok(dir) => {
                    if !ctx
                        .events
                        .iter()
                        .any(|e| e.stage == "clouds" && e.key == key.0)
                    {
                        ctx.event("clouds", &item, &key, CacheStatus::Reused);
                    }
                    dir
                }
                Err(status) => {
                    ctx.progress.stage(
                        "synth",
                        adapters::synth_scenes(preset, *scenes, *test_scenes),
                    );
                    let progress = ctx.progress;
                    let tick = || progress.tick(1);
                    let dir = ctx.cache.store("clouds", &key, |tmp| {
                        adapters::synth_generate(preset, *seed, *scenes, *test_scenes, tmp, &tick)
                            .map_err(|e| PipelineError::stage("clouds", item.clone(), e))
                    })?;
                    ctx.event("clouds", &item, &key, status);
                    dir
                }
            };
            // the part (train or test) is its own source
            let part_key = KeyBuilder::new("clouds-part", CLOUDS_FORMAT)
                .key("clouds", &key)
                .text("part", part)
                .finish();
            Ok((part_key, Some(dir.join(part))))
        }
        Source::Manifest { dir } => {
            let key = hash_folder("clouds", dir)?;
            ctx.event("clouds", role, &key, CacheStatus::Loaded);
            Ok((key, Some(dir.clone())))
        }
        Source::Folders {
            positive,
            negative,
            camera,
        } => {
            let kp = hash_folder("clouds", positive)?;
            let kn = hash_folder("clouds", negative)?;
            let key = KeyBuilder::new("clouds", CLOUDS_FORMAT)
                .key("positive", &kp)
                .key("negative", &kn)
                .json("camera", camera)
                .finish();
            ctx.event("clouds", role, &key, CacheStatus::Loaded);
            Ok((key, None))
        }
        Source::Grids { dir } => {
            let key = hash_folder("grids-input", dir)?;
            Ok((key, Some(dir.clone())))
        }
    }
}

/// A key over the names and contents of every file below `dir` (sorted).
fn hash_folder(stage: &str, dir: &Path) -> Result<Key> {
    let mut files = Vec::new();
    collect(dir, dir, &mut files)
        .map_err(|e| PipelineError::stage("clouds", dir.display().to_string(), e))?;
    files.sort();
    let mut kb = KeyBuilder::new(stage, CLOUDS_FORMAT);
    for rel in &files {
        let p = dir.join(rel);
        let (n, h) = hash_file(&p)
            .map_err(|e| PipelineError::stage("clouds", p.display().to_string(), e))?;
        kb = kb.text("file", rel).json("bytes", &n).text("blake3", &h);
    }
    Ok(kb.finish())
}

fn collect(root: &Path, dir: &Path, out: &mut Vec<String>) -> std::io::Result<()> {
    for e in std::fs::read_dir(dir)? {
        let e = e?;
        let p = e.path();
        if e.file_type()?.is_dir() {
            collect(root, &p, out)?;
        } else {
            let rel = p.strip_prefix(root).expect("below root");
            out.push(rel.to_string_lossy().replace('\\', "/"));
        }
    }
    Ok(())
}

/// Stage 2: the grid dataset of one role.
fn grids_stage(
    ctx: &mut Ctx<'_>,
    role: &str,
    src: &Source,
    src_key: &Key,
    dir: Option<&Path>,
) -> Result<Key> {
    let exp = ctx.exp;
    let key = KeyBuilder::new("grids", GRIDS_FORMAT)
        .key("source", src_key)
        .json("rows", &exp.grid_rows)
        .json("cols", &exp.grid_cols)
        .json("resolution_m", &exp.grid_resolution_m)
        .json("flips", &exp.augment_flips)
        .finish();
    if let Some(p) = match ctx.find("grids", role, &key) {
        Ok(p) => Some(p),
        Err(status) => {
            let items = match src {
                Source::Grids { dir } => {
                    // A saved grid dataset: copied into the cache as it is.
                    let data = adapters::grids_read(dir)
                        .map_err(|e| PipelineError::stage("grids", dir.display().to_string(), e))?;
                    ctx.cache.store("grids", &key, |tmp| {
                        adapters::grids_write(&data, tmp)
                            .map_err(|e| PipelineError::stage("grids", role.to_string(), e))?;
                        write_json(&tmp.join("info.json"), &GridInfo { skipped: vec![] })
                    })?;
                    ctx.event("grids", role, &key, status);
                    return Ok(key);
                }
                _ => adapters::scene_items(src, dir)
                    .map_err(|e| PipelineError::stage("grids", describe_source(src, dir), e))?,
            };
            ctx.progress
                .stage(&format!("grids {role}"), items.len() as u64);
            let tick = |n: u64| ctx.progress.tick(n);
            let (data, skipped) = adapters::build_grids(
                &items,
                exp.grid_rows,
                exp.grid_cols,
                exp.grid_resolution_m,
                exp.augment_flips,
                &tick,
            )
            .map_err(|e| PipelineError::stage("grids", describe_source(src, dir), e))?;
            for (path, err) in &skipped {
                ctx.progress.warn(&format!("skipped {path}: {err}"));
            }
            if adapters::grids_len(&data) == 0 {
                return Err(PipelineError::stage(
                    "grids",
                    describe_source(src, dir),
                    format!("no readable point clouds ({} skipped)", skipped.len()),
                ));
            }
            ctx.cache.store("grids", &key, |tmp| {
                adapters::grids_write(&data, tmp)
                    .map_err(|e| PipelineError::stage("grids", role.to_string(), e))?;
                write_json(&tmp.join("info.json"), &GridInfo { skipped })
            })?;
            ctx.event("grids", role, &key, status);
            None
        }
    } {
        let _ = p;
        ctx.event("grids", role, &key, CacheStatus::Reused);
    }
    Ok(key)
}

fn describe_source(src: &Source, dir: Option<&Path>) -> String {
    match (src, dir) {
        (
            Source::Folders {
                positive, negative, ..
            },
            _,
        ) => {
            format!("{} + {}", positive.display(), negative.display())
        }
        (_, Some(d)) => d.display().to_string(),
        (s, None) => format!("{s:?}"),
    }
}

fn write_json<T: Serialize>(path: &Path, v: &T) -> Result<()> {
    let bytes = serde_json::to_vec_pretty(v).expect("serialises");
    topograsp_io::write_bytes_atomic(path, &bytes).map_err(|e| PipelineError::io(path, e))
}

fn read_json<T: for<'de> Deserialize<'de>>(path: &Path, stage: &'static str) -> Result<T> {
    let bytes = std::fs::read(path).map_err(|e| PipelineError::io(path, e))?;
    serde_json::from_slice(&bytes)
        .map_err(|e| PipelineError::stage(stage, path.display().to_string(), e))
}

/// The definition files a spec names, hashed into the features key so an edited file counts.
fn spec_files_key(spec: &str) -> Result<Key> {
    let mut kb = KeyBuilder::new("feature-spec", FEATURES_FORMAT).text("spec", spec);
    for part in spec.split(',') {
        let p = Path::new(part);
        if p.is_file() {
            let (n, h) =
                hash_file(p).map_err(|e| PipelineError::stage("features", part.to_string(), e))?;
            kb = kb.text("file", part).json("bytes", &n).text("blake3", &h);
        } else if p.is_dir() {
            kb = kb.key("folder", &hash_folder("features", p)?);
        }
    }
    Ok(kb.finish())
}

/// Stage 3: one feature matrix per (role, feature set).
fn features_stage(
    ctx: &mut Ctx<'_>,
    roles: &[&str],
    grid_keys: &BTreeMap<String, Key>,
    out: &mut BTreeMap<String, Key>,
) -> Result<()> {
    let exp = ctx.exp;
    ctx.progress
        .stage("features", (roles.len() * exp.feature_sets.len()) as u64);
    for role in roles {
        let gk = &grid_keys[*role];
        let mut grids: Option<(GridDataset, GridInfo)> = None;
        for set in &exp.feature_sets {
            let item = format!("{role}/{}", set.name);
            let key = KeyBuilder::new("features", FEATURES_FORMAT)
                .key("grids", gk)
                .key("spec", &spec_files_key(&set.spec)?)
                .text("name", &set.name)
                .json("haf_count", &exp.haf_count)
                .json("compat", &exp.haf_grasping_compat)
                .text("features", adapters::FEATURES_VERSION)
                .finish();
            match ctx.find("features", &item, &key) {
                Ok(_) => ctx.event("features", &item, &key, CacheStatus::Reused),
                Err(status) => {
                    if grids.is_none() {
                        let dir = ctx.saved("grids", role, gk, Entry::Pcd)?;
                        let g = adapters::grids_read(&dir).map_err(|e| {
                            PipelineError::stage("features", dir.display().to_string(), e)
                        })?;
                        let info: GridInfo = read_json(&dir.join("info.json"), "features")?;
                        grids = Some((g, info));
                    }
                    let (g, info) = grids.as_ref().expect("loaded above");
                    let t = Instant::now();
                    let ds =
                        adapters::extract(&set.spec, exp.haf_count, exp.haf_grasping_compat, g)
                            .map_err(|e| {
                                PipelineError::stage(
                                    "features",
                                    format!("{item} ({})", set.spec),
                                    e,
                                )
                            })?;
                    let extract_seconds = t.elapsed().as_secs_f64();
                    let meta = FeatureMeta {
                        feature_set: set.name.clone(),
                        spec: set.spec.clone(),
                        names: ds.feature_names.clone(),
                        labels: ds.labels().to_vec(),
                        groups: ds.groups.clone(),
                        sources: adapters::grids_sources(g),
                        chunks: ds.chunks.clone(),
                        skipped: info.skipped.len(),
                        extract_seconds: Some(extract_seconds),
                    };
                    ctx.cache.store("features", &key, |tmp| {
                        let xp = tmp.join("x.npy");
                        topograsp_io::npy::write(
                            &xp,
                            &[ds.n_rows(), ds.n_features()],
                            ds.features().data,
                        )
                        .map_err(|e| PipelineError::stage("features", item.clone(), e))?;
                        write_json(&tmp.join("meta.json"), &meta)
                    })?;
                    ctx.event("features", &item, &key, status);
                }
            }
            out.insert(item, key);
            ctx.progress.tick(1);
        }
    }
    Ok(())
}

fn read_meta(cache: &Cache, key: &Key) -> Result<FeatureMeta> {
    read_json(&cache.dir("features", key).join("meta.json"), "features")
}

fn read_features(cache: &Cache, key: &Key, item: &str) -> Result<Dataset> {
    let dir = cache.dir("features", key);
    let meta = read_meta(cache, key)?;
    let arr = topograsp_io::npy::read::<f64>(&dir.join("x.npy"))
        .map_err(|e| PipelineError::stage("features", item.to_string(), e))?;
    let d = meta.names.len();
    Dataset::new(arr.data, d, meta.labels)
        .and_then(|ds| ds.with_groups(meta.groups))
        .and_then(|ds| ds.with_chunks(meta.chunks))
        .and_then(|ds| ds.with_feature_names(meta.names))
        .map_err(|e| PipelineError::stage("features", item.to_string(), e))
}

/// One fold: training rows and test rows. For a separate test set: all training rows and
/// all test rows (indices into the test matrix).
type Fold = Split;

fn folds_of(
    exp: &Experiment,
    train: &FeatureMeta,
    test: Option<&FeatureMeta>,
) -> Result<Vec<Fold>> {
    let n = train.labels.len();
    let folds = match &exp.protocol {
        Protocol::Separate => vec![Fold {
            train: (0..n).collect(),
            test: (0..test.map_or(0, |t| t.labels.len())).collect(),
        }],
        p => {
            let chunks = match p {
                Protocol::LeaveOneChunkOut => Some(chunks_of(exp, train)?),
                _ => None,
            };
            let rows = SplitRows {
                labels: &train.labels,
                groups: &train.groups,
                chunks: chunks.as_deref(),
            };
            p.splits(&rows, exp.seed)
                .map_err(|e| PipelineError::stage("models", "split", e))?
        }
    };
    Ok(folds)
}

/// The chunk of every row of the data's feature matrix `meta`, for leave-one-chunk-out: the
/// chunks its grid dataset holds (a synth source's scenes, or a saved grid dataset made from
/// a synth split). Without them the error names the key and what to do.
fn chunks_of(exp: &Experiment, meta: &FeatureMeta) -> Result<Vec<u8>> {
    if let Some(c) = &meta.chunks {
        return Ok(c.clone());
    }
    let message = match &exp.data {
        Source::Grids { dir } => format!(
            "protocol \"leave-one-chunk-out\" in `test.protocol` needs each grid's chunk, but \
             the grid dataset {} in `data.grids` has none (its index.csv has no chunk ids: it \
             was made from folders of clouds, or by a topograsp before grid dataset format 2); \
             make it with `topograsp grids --dataset SYNTH_DIR`, use `data.synth` or \
             `data.dataset`, or protocol \"grouped-kfold\"",
            dir.display()
        ),
        Source::Folders { .. } => crate::config::NO_CHUNKS_IN_FOLDERS.into(),
        _ => "protocol \"leave-one-chunk-out\" in `test.protocol`: the saved feature matrix of \
              [data] records no chunks; run with --from pcd to rebuild it"
            .into(),
    };
    Err(PipelineError::Config {
        path: exp.file.clone(),
        message,
    })
}

/// Stage 4: one model per (feature set, learner, fold).
fn models_stage(
    ctx: &mut Ctx<'_>,
    runs: &[RunSpec],
    feat_keys: &BTreeMap<String, Key>,
    folds: &[Fold],
    fold_key: &Key,
    out: &mut BTreeMap<String, Vec<Key>>,
) -> Result<()> {
    let exp = ctx.exp;
    ctx.progress
        .stage("models", (runs.len() * folds.len()) as u64);
    let mut loaded: Option<(usize, Dataset)> = None;
    for r in runs {
        let set = &exp.feature_sets[r.set];
        let l = &exp.learners[r.learner];
        let fk = &feat_keys[&format!("train/{}", set.name)];
        let mut keys = Vec::new();
        for (f, fold) in folds.iter().enumerate() {
            let item = format!("{} fold {}", r.id, f + 1);
            let key = KeyBuilder::new("models", MODELS_FORMAT)
                .key("features", fk)
                .key("folds", fold_key)
                .json("fold", &f)
                .text("learner", &l.name)
                .json("params", &r.params)
                .text("scale", exp.scale.name())
                .json("seed", &exp.seed)
                .text("learn", adapters::LEARN_VERSION)
                .finish();
            match ctx.find("models", &item, &key) {
                Ok(_) => ctx.event("models", &item, &key, CacheStatus::Reused),
                Err(status) => {
                    if loaded.as_ref().map(|(s, _)| *s) != Some(r.set) {
                        loaded = Some((
                            r.set,
                            read_features(&ctx.cache, fk, &format!("train/{}", set.name))?,
                        ));
                    }
                    let all = &loaded.as_ref().expect("loaded").1;
                    let train = if fold.train.len() == all.n_rows() {
                        all.clone()
                    } else {
                        all.subset(&fold.train)
                    };
                    let t = Instant::now();
                    let model = adapters::fit(&l.name, &r.params, exp.scale, &set.spec, &train)
                        .map_err(|e| PipelineError::stage("models", item.clone(), e))?;
                    let build_seconds = t.elapsed().as_secs_f64();
                    let info = ModelInfo {
                        run: r.id.clone(),
                        fold: f,
                        n_train: train.n_rows(),
                        build_seconds,
                        params: r.params.clone(),
                    };
                    ctx.cache.store("models", &key, |tmp| {
                        adapters::model_save(&model, &tmp.join("model.bin"))
                            .map_err(|e| PipelineError::stage("models", item.clone(), e))?;
                        write_json(&tmp.join("info.json"), &info)
                    })?;
                    ctx.event("models", &item, &key, status);
                }
            }
            keys.push(key);
            ctx.progress.tick(1);
        }
        out.insert(r.id.clone(), keys);
    }
    Ok(())
}

/// Stage 5: the results of one run (predictions of its model(s) on its test rows).
fn results_stage(
    ctx: &mut Ctx<'_>,
    r: &RunSpec,
    feat_keys: &BTreeMap<String, Key>,
    model_keys: &[Key],
    folds: &[Fold],
    fold_key: &Key,
) -> Result<(RunResult, Vec<bool>)> {
    let exp = ctx.exp;
    let set = &exp.feature_sets[r.set];
    let l = &exp.learners[r.learner];
    let separate = exp.separate_test().is_some();
    let test_role = if separate { "test" } else { "train" };
    let tk = &feat_keys[&format!("{test_role}/{}", set.name)];
    let mut kb = KeyBuilder::new("results", RESULTS_FORMAT)
        .key("test", tk)
        .key("folds", fold_key)
        .text("id", &r.id);
    for k in model_keys {
        kb = kb.key("model", k);
    }
    let key = kb.finish();
    // Taken from the feature artifact in every case, so a reused result reports the time
    // stored with the matrix it was computed from.
    let feature_per_instance_seconds = read_meta(&ctx.cache, tk)?.per_instance_seconds();
    match ctx.find("results", &r.id, &key) {
        Ok(dir) => {
            let mut a: ResultArtifact = read_json(&dir.join("result.json"), "results")?;
            ctx.event("results", &r.id, &key, CacheStatus::Reused);
            a.run.feature_per_instance_seconds = feature_per_instance_seconds;
            Ok((a.run, a.correct))
        }
        Err(status) => {
            let test_all = read_features(&ctx.cache, tk, &format!("{test_role}/{}", set.name))?;
            let n_total = test_all.n_rows();
            // pooled over folds, in test-row order
            let mut scores = vec![f64::NAN; n_total];
            let mut scored = vec![false; n_total];
            let mut per_fold = Vec::new();
            let mut build_seconds = 0.0;
            let mut predict_seconds = 0.0;
            let mut n_train = 0;
            for (f, (fold, mk)) in folds.iter().zip(model_keys).enumerate() {
                let mdir = ctx.saved(
                    "models",
                    &format!("{} fold {}", r.id, f + 1),
                    mk,
                    Entry::Model,
                )?;
                let info: ModelInfo = read_json(&mdir.join("info.json"), "results")?;
                build_seconds += info.build_seconds;
                n_train = n_train.max(info.n_train);
                let model = adapters::model_load(&mdir.join("model.bin"))
                    .map_err(|e| PipelineError::stage("results", r.id.clone(), e))?;
                let test = if fold.test.len() == n_total {
                    test_all.clone()
                } else {
                    test_all.subset(&fold.test)
                };
                let t = Instant::now();
                let s = adapters::scores(&model, &test)
                    .map_err(|e| PipelineError::stage("results", r.id.clone(), e))?;
                predict_seconds += t.elapsed().as_secs_f64();
                let truth = test.labels();
                let pred: Vec<i8> = s.iter().map(|&v| if v > 0.0 { 1 } else { -1 }).collect();
                let fs = adapters::metrics(truth, &pred, &s)
                    .map_err(|e| PipelineError::stage("results", r.id.clone(), e))?;
                per_fold.push(fs);
                for (i, &row) in fold.test.iter().enumerate() {
                    scores[row] = s[i];
                    scored[row] = true;
                }
            }
            // rows never in a test fold (hold-out's training rows) are not scored
            let rows: Vec<usize> = (0..n_total).filter(|&i| scored[i]).collect();
            let truth: Vec<i8> = rows.iter().map(|&i| test_all.labels()[i]).collect();
            let s: Vec<f64> = rows.iter().map(|&i| scores[i]).collect();
            let pred: Vec<i8> = s.iter().map(|&v| if v > 0.0 { 1 } else { -1 }).collect();
            let pooled = adapters::metrics(&truth, &pred, &s)
                .map_err(|e| PipelineError::stage("results", r.id.clone(), e))?;
            let scores_all = Scores::of(&pooled);
            let roc = pooled.roc;
            let correct: Vec<bool> = truth.iter().zip(&pred).map(|(a, b)| a == b).collect();
            let fold_summary = match folds.len() {
                1 => None,
                _ => Some(
                    FoldSummary::of(&per_fold)
                        .map_err(|e| PipelineError::stage("results", r.id.clone(), e))?,
                ),
            };
            let per_fold: Vec<Scores> = match fold_summary {
                Some(_) => per_fold.iter().map(Scores::of).collect(),
                None => Vec::new(),
            };
            let n_test = rows.len();
            let run = RunResult {
                id: r.id.clone(),
                feature_set: set.name.clone(),
                feature_spec: set.spec.clone(),
                n_features: test_all.n_features(),
                learner: l.name.clone(),
                label: l.label.clone(),
                params: r.params.clone(),
                scale: exp.scale.name().into(),
                protocol: exp.protocol.describe(),
                n_train,
                n_test,
                scores: scores_all,
                roc: thin_roc(roc),
                folds: fold_summary,
                per_fold,
                build_seconds,
                predict_seconds,
                predict_per_instance_seconds: if n_test > 0 {
                    predict_seconds / n_test as f64
                } else {
                    0.0
                },
                feature_per_instance_seconds,
                model_keys: model_keys.iter().map(|k| k.0.clone()).collect(),
                result_key: key.0.clone(),
            };
            let a = ResultArtifact { run, correct };
            ctx.cache.store("results", &key, |tmp| {
                write_json(&tmp.join("result.json"), &a)
            })?;
            ctx.event("results", &r.id, &key, status);
            Ok((a.run, a.correct))
        }
    }
}

/// Keeps the ROC curve's corners only (drops collinear points), so the report stays small.
fn thin_roc(roc: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = Vec::with_capacity(roc.len());
    for p in roc {
        if out.len() >= 2 {
            let a = out[out.len() - 2];
            let b = out[out.len() - 1];
            let cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
            if cross.abs() < 1e-12 {
                out.pop();
            }
        }
        out.push(p);
    }
    out
}

/// The best run: highest accuracy, then F1, then AUROC, then first.
fn best_index(runs: &[RunResult]) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (i, r) in runs.iter().enumerate() {
        let better = match best {
            None => true,
            Some(b) => {
                let (x, y) = (&r.scores, &runs[b].scores);
                (x.accuracy, x.f1, x.auroc.unwrap_or(-1.0))
                    > (y.accuracy, y.f1, y.auroc.unwrap_or(-1.0))
            }
        };
        if better {
            best = Some(i);
        }
    }
    best
}

fn mcnemar_table(runs: &[RunResult], correct: &[Vec<bool>]) -> Option<McNemarTable> {
    let b = best_index(runs)?;
    let mut rows = Vec::new();
    for (i, r) in runs.iter().enumerate() {
        if i == b || correct[i].len() != correct[b].len() {
            continue;
        }
        let (mut only_best, mut only_other) = (0u64, 0u64);
        for (x, y) in correct[b].iter().zip(&correct[i]) {
            match (x, y) {
                (true, false) => only_best += 1,
                (false, true) => only_other += 1,
                _ => {}
            }
        }
        rows.push(McNemarRow {
            other: r.id.clone(),
            best_only_right: only_best,
            other_only_right: only_other,
            p_value: adapters::mcnemar(only_best, only_other),
        });
    }
    Some(McNemarTable {
        best: runs[b].id.clone(),
        rows,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synth folder's manifest with `n` scenes: scene `i` has label +1 for even `i` and
    /// chunk `i % 5 + 1`, like `topograsp synth`'s round robin.
    fn write_manifest(dir: &Path, n: u64) {
        let scenes = (0..n)
            .map(|i| topograsp_synth::SceneRecord {
                index: i,
                file: format!("positive/scene_{i:05}.pcd"),
                label: if i % 2 == 0 { 1 } else { -1 },
                chunk: (i % 5 + 1) as u8,
                camera: topograsp_cloud::frames::CameraPose {
                    translation_m: [0.0; 3],
                    roll_rad: 0.0,
                    pitch_rad: 0.0,
                    yaw_rad: 0.0,
                },
                cause: "graspable".into(),
                centre_object: None,
                width_m: None,
                depth_m: None,
                points: 0,
                objects: vec![],
            })
            .collect();
        topograsp_synth::Manifest::new(3, "train", Default::default(), scenes)
            .write(dir)
            .unwrap();
    }

    fn meta(groups: Vec<u64>, sources: Vec<String>, chunks: Option<Vec<u8>>) -> FeatureMeta {
        let sources = if sources.is_empty() {
            vec![String::new(); groups.len()]
        } else {
            sources
        };
        FeatureMeta {
            feature_set: "CF".into(),
            spec: "cf".into(),
            names: vec![],
            labels: groups
                .iter()
                .map(|g| if g % 2 == 0 { 1 } else { -1 })
                .collect(),
            groups,
            sources,
            chunks,
            skipped: 0,
            extract_seconds: None,
        }
    }

    fn experiment(dir: &Path, data: &str) -> Experiment {
        let text = format!(
            "[data]\n{data}\n[test]\nprotocol = \"leave-one-chunk-out\"\n\
             [features]\nsets = [\"cf\"]\n[[learner]]\nname = \"tree\"\n"
        );
        Experiment::parse(&text, &dir.join("exp.toml")).unwrap()
    }

    #[test]
    fn leave_one_chunk_out_tests_each_chunk_once_with_its_scenes_and_their_flips() {
        let dir = tempfile::tempdir().unwrap();
        let n_scenes = 12;
        write_manifest(dir.path(), n_scenes);
        // the scenes as the grids stage takes them: group = scene, chunk = the manifest's
        let items = crate::scenes::synth_items(dir.path()).unwrap();
        assert_eq!(items.len(), 12);
        // four grids per scene (the original and its flips), in scene order
        let mut groups = Vec::new();
        let mut chunks = Vec::new();
        for it in &items {
            for _ in 0..4 {
                groups.push(it.group);
                chunks.push(it.chunk.unwrap());
            }
        }
        let expected: Vec<u8> = groups.iter().map(|&g| (g % 5 + 1) as u8).collect();
        assert_eq!(chunks, expected);
        let exp = experiment(dir.path(), &format!("dataset = {:?}", dir.path()));
        let folds = folds_of(&exp, &meta(groups.clone(), vec![], Some(chunks)), None).unwrap();
        // one fold per chunk 1..=5, testing exactly that chunk's rows
        assert_eq!(folds.len(), 5);
        for (f, fold) in folds.iter().enumerate() {
            let chunk = f as u64 + 1;
            let rows: Vec<usize> = (0..groups.len())
                .filter(|&r| groups[r] % 5 + 1 == chunk)
                .collect();
            assert_eq!(fold.test, rows, "fold {}", f + 1);
            let train: Vec<usize> = (0..groups.len()).filter(|r| !rows.contains(r)).collect();
            assert_eq!(fold.train, train);
            for &r in &fold.test {
                assert!(fold.train.iter().all(|&t| groups[t] != groups[r]));
            }
        }
        // scenes 0, 5 and 10 are chunk 1
        assert_eq!(folds[0].test, [0, 1, 2, 3, 20, 21, 22, 23, 40, 41, 42, 43]);
    }

    #[test]
    fn leave_one_chunk_out_needs_chunks_and_says_where_to_get_them() {
        let dir = tempfile::tempdir().unwrap();
        // a grid dataset without chunks (folders of clouds, or format 1): the key and the fix
        let exp = experiment(dir.path(), &format!("grids = {:?}", dir.path()));
        let m = meta(vec![0, 0, 1, 1, 2, 2], vec![], None);
        let e = folds_of(&exp, &m, None).unwrap_err().to_string();
        assert_eq!(
            e,
            format!(
                "{}: protocol \"leave-one-chunk-out\" in `test.protocol` needs each grid's \
                 chunk, but the grid dataset {} in `data.grids` has none (its index.csv has no \
                 chunk ids: it was made from folders of clouds, or by a topograsp before grid \
                 dataset format 2); make it with `topograsp grids --dataset SYNTH_DIR`, use \
                 `data.synth` or `data.dataset`, or protocol \"grouped-kfold\"",
                dir.path().join("exp.toml").display(),
                dir.path().display()
            )
        );
        // with chunks (a format 2 dataset made from a synth split): one fold per chunk
        let m = meta(vec![0, 0, 1, 1, 2, 2], vec![], Some(vec![1, 1, 2, 2, 1, 1]));
        let folds = folds_of(&exp, &m, None).unwrap();
        assert_eq!(folds[0].test, [0, 1, 4, 5]);
        assert_eq!(folds[1].test, [2, 3]);
    }

    #[test]
    fn thin_roc_keeps_corners() {
        let roc = vec![[0.0, 0.0], [0.0, 0.5], [0.0, 1.0], [0.5, 1.0], [1.0, 1.0]];
        assert_eq!(thin_roc(roc), vec![[0.0, 0.0], [0.0, 1.0], [1.0, 1.0]]);
        let roc = vec![[0.0, 0.0], [0.25, 0.5], [1.0, 1.0]];
        assert_eq!(thin_roc(roc.clone()), roc);
    }
}
