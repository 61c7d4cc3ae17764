//! The staged experiment (thesis Table 4.1): point clouds -> grid datasets -> one feature
//! matrix per feature set -> one model per (feature set, learner, fold) -> results -> report.
//!
//! Every stage's output is an artifact of the [`Cache`] whose key hashes its inputs' keys, its
//! parameters and the stage's format version. `state.json` in the output folder records the
//! keys of the latest run, so a later run can start from saved grids, saved feature matrices or
//! saved models (the thesis's four modes) without reading anything upstream.
//!
//! One room per stage: [`ctx`](self) holds the run's context, then `clouds`, `grids`,
//! `features`, `models`, `results` and (with `[grasp_benchmark]`) `grasps` one stage each;
//! this file holds the entry points, the progress observer and `state.json`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};
use topograsp_learn::Dataset;

use crate::adapters::{self, GridDataset};
use crate::cache::{hash_file, Cache, Key, KeyBuilder, Lookup};
use crate::config::{Experiment, Source};
use crate::error::{PipelineError, Result};
use crate::lock::{LockWait, RunLock};
mod clouds;
mod ctx;
mod features;
mod grasps;
mod grids;
mod models;
mod plan;
mod results;
mod sharded;

use self::clouds::{clouds_stage, hash_folder};
use self::ctx::{read_json, write_json, Ctx};
use self::features::{features_stage, read_features, read_meta, FeatureMeta};
use self::grasps::grasps_stage;
use self::grids::{grids_stage, GridInfo};
use self::models::{folds_of, models_stage, Fold, ModelInfo};
use self::plan::{MissingUnit, Plan};
use self::results::{mcnemar_table, results_stage, save_planner_model};
pub use self::sharded::{merge, merge_holding, run_stage_shard, ShardReport, UnitReport};
use crate::results::{
    CacheEvent, CacheStatus, DataSize, McNemarRow, McNemarTable, PlannerPick, Results, RunResult,
    Scores, PLANNER_MODEL_FILE,
};
use crate::shard::Stage;
use topograsp_learn::protocol::{FoldSummary, Protocol, SplitRows};
use topograsp_learn::split::Split;

/// Format versions of each stage's artifacts: bump one to invalidate that stage's cache.
pub(super) const CLOUDS_FORMAT: u32 = 1;
// 2: `info.json` records each grid's chunk (synth sources).
// 3: the grid dataset (format 2) holds each grid's chunk itself; `info.json` only the skipped.
pub(super) const GRIDS_FORMAT: u32 = 3;
// 2: `meta.json` records the extraction time.
// 3: `chunks` come from the grid dataset, for every source that has them.
pub(super) const FEATURES_FORMAT: u32 = 3;
pub(super) const MODELS_FORMAT: u32 = 1;
// 3: `folds` is the protocol module's FoldSummary (population std), `per_fold` beside it.
pub(super) const RESULTS_FORMAT: u32 = 3;
pub(super) const STATE_FORMAT: u32 = 1;
pub(super) const GRASPS_FORMAT: u32 = 1;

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

/// The observer of a run: the CLI draws bars, a web page streams events, tests use
/// [`NoProgress`] or record what they get.
///
/// The engine calls `stage` when a stage starts, `tick` per unit of work, `item` with a line
/// saying what it is on (`grids train: 1,204 / 2,869 clouds`, `models: CF/knn fold 2 (3 / 10)`),
/// `warn` for every warning (a damaged artifact, a skipped file) and `stage_done`. Between work
/// units (a feature matrix, a model, a run's results; before and after a batch of clouds) it
/// asks [`Progress::cancelled`]: on `true` the run stops with [`PipelineError::Cancelled`].
/// Every artifact finished until then is in the cache, valid, and nothing half-written is
/// left, so the next run resumes where this one stopped.
pub trait Progress: Sync {
    /// A stage starts with `total` units of work.
    fn stage(&self, name: &str, total: u64);
    /// `n` units are done.
    fn tick(&self, n: u64);
    /// What the run is working on now, as a line for people.
    fn item(&self, text: &str) {
        let _ = text;
    }
    /// The current stage is done.
    fn stage_done(&self);
    /// A warning (a corrupt artifact, a skipped file).
    fn warn(&self, message: &str);
    /// Whether the run should stop before its next unit of work (cooperative cancellation).
    fn cancelled(&self) -> bool {
        false
    }
}

/// `1,204`: a count with thousands separators, for [`Progress::item`] lines.
pub fn fmt_count(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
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

/// One (feature set, learner) cell of the matrix.
#[derive(Debug, Clone)]
struct RunSpec {
    pub(super) id: String,
    pub(super) set: usize,
    pub(super) learner: usize,
    pub(super) params: Vec<(String, String)>,
}

/// Runs the experiment from entry point `from` (with `[grasp_benchmark]`, each selected run's
/// model also plans on simulated tables, judged); writes `results.json`, `results.csv`,
/// `report.html`, `state.json` and (for protocols with one model per run) the planner pick's
/// model `planner-model.tgm` into the output folder and returns the results.
///
/// The run holds the output folder's lock ([`RunLock`], `<out>/run.lock`) from start to end:
/// while another run holds it, this one fails at once with [`PipelineError::Locked`] (see
/// [`run_with_lock`] to wait instead).
pub fn run(exp: &Experiment, from: Entry, progress: &dyn Progress) -> Result<Results> {
    run_with_lock(exp, from, progress, LockWait::Refuse)
}

/// [`run`], choosing what to do when another run holds the output folder's lock: refuse
/// ([`LockWait::Refuse`], as `run` does) or wait for it ([`LockWait::Wait`]; the wait is
/// reported through [`Progress::warn`] and ends early when [`Progress::cancelled`] says so).
pub fn run_with_lock(
    exp: &Experiment,
    from: Entry,
    progress: &dyn Progress,
    wait: LockWait,
) -> Result<Results> {
    let lock = RunLock::acquire(&exp.output, wait, &|line| progress.warn(line), &|| {
        progress.cancelled()
    })?;
    run_holding(exp, from, progress, &lock)
}

/// [`run`] with the output folder's lock already held by the caller (a front end that queues
/// runs per folder takes it with [`RunLock::acquire`] first). Do not call [`run`] while
/// holding it: the lock is per open file, so that run would find it taken and refuse.
pub fn run_holding(
    exp: &Experiment,
    from: Entry,
    progress: &dyn Progress,
    lock: &RunLock,
) -> Result<Results> {
    check_lock(&exp.output, lock)?;
    match execute(exp, from, progress, Plan::Full)? {
        Executed::Results(r) => Ok(*r),
        Executed::Shard(_) => unreachable!("a full run runs every stage"),
    }
}

/// What [`execute`] ended with: the results of a whole run (or a merge), or the cache log of a
/// shard run.
enum Executed {
    Results(Box<Results>),
    Shard(Vec<CacheEvent>),
}

/// Checks that `lock` is `out`'s run lock.
fn check_lock(out: &Path, lock: &RunLock) -> Result<()> {
    let own = RunLock::path_in(out);
    // the same file, however the two paths are spelled (relative, absolute, through links)
    let same = match (
        std::fs::canonicalize(lock.path()),
        std::fs::canonicalize(&own),
    ) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if !same {
        return Err(PipelineError::stage(
            "lock",
            out.display().to_string(),
            format!(
                "the lock held is {}, not this output folder's {}",
                lock.path().display(),
                own.display()
            ),
        ));
    }
    Ok(())
}

/// The stages of a run, doing what `plan` allows: everything, one shard's units of one stage
/// (then it returns after that stage), or (a merge) nothing but the results.
fn execute(exp: &Experiment, from: Entry, progress: &dyn Progress, plan: Plan) -> Result<Executed> {
    let out = exp.output.clone();
    let sharded = match plan {
        Plan::Shard { stage, .. } => Some(stage),
        _ => None,
    };
    let started = Instant::now();
    let cache = Cache::new(out.join("cache"));
    if sharded.is_none() {
        // shard runs share the folder with other shards: their folders under construction stay
        cache.clean_temporaries();
        crate::cache::remove_temporary_files(&out);
    }
    let old_state = State::read(&out);
    let mut ctx = Ctx {
        exp,
        cache,
        progress,
        events: Vec::new(),
        stage_seconds: Vec::new(),
        plan,
        missing: Vec::new(),
        data_keys: Vec::new(),
        data_last_len: 0,
    };
    // a shard run ends after its stage, with the log of that stage's artifacts
    let done_with = |ctx: &mut Ctx<'_>, stage: Stage| -> Result<Option<Executed>> {
        ctx.check_missing(stage)?;
        Ok((sharded == Some(stage)).then(|| {
            Executed::Shard(
                ctx.events
                    .iter()
                    .filter(|e| e.stage == stage.cache_stage())
                    .cloned()
                    .collect(),
            )
        }))
    };
    let write_state = |state: &State| -> Result<()> {
        match sharded {
            Some(_) => Ok(()),
            None => state.write(&out),
        }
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
            if let Some(e) = done_with(&mut ctx, Stage::Data)? {
                return Ok(e);
            }
            ctx.timed("grids", |ctx| {
                for (position, ((role, src), (src_key, dir))) in
                    sources.iter().zip(&cloud_dirs).enumerate()
                {
                    let k = grids_stage(ctx, position, role, src, src_key, dir.as_deref())?;
                    keys.insert(role.to_string(), k);
                }
                Ok(())
            })?;
            if let Some(e) = done_with(&mut ctx, Stage::Grids)? {
                return Ok(e);
            }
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
    write_state(&state)?;

    // Stage 3: features.
    let mut feat_keys: BTreeMap<String, Key> = BTreeMap::new();
    match from {
        Entry::Pcd | Entry::Grids => {
            ctx.timed("features", |ctx| {
                features_stage(ctx, &roles, &grid_keys, &mut feat_keys)
            })?;
            if let Some(e) = done_with(&mut ctx, Stage::Features)? {
                return Ok(e);
            }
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
    write_state(&state)?;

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
            if let Some(e) = done_with(&mut ctx, Stage::Models)? {
                return Ok(e);
            }
        }
    }
    state.models = model_keys.clone();
    write_state(&state)?;
    if sharded == Some(Stage::Grasps) {
        // the grasps stage runs before the results, which a shard run never computes
        let Some(gb) = &exp.grasp_benchmark else {
            return Err(PipelineError::Config {
                path: exp.file.clone(),
                message: "--stage grasps: the experiment has no [grasp_benchmark] table".into(),
            });
        };
        ctx.timed("grasps", |ctx| grasps_stage(ctx, gb, &runs, &model_keys))?;
        return Ok(done_with(&mut ctx, Stage::Grasps)?.expect("a grasps shard ends here"));
    }

    // Stage 5: results.
    let mut run_results = Vec::new();
    let mut correct = Vec::new();
    ctx.timed("results", |ctx| {
        ctx.progress.stage("results", runs.len() as u64);
        for (i, r) in runs.iter().enumerate() {
            ctx.check_cancelled()?;
            ctx.progress
                .item(&format!("results: {} ({} / {})", r.id, i + 1, runs.len()));
            let (rr, c) = results_stage(ctx, r, &feat_keys, &model_keys[&r.id], &folds, &fold_key)?;
            run_results.push(rr);
            correct.push(c);
            ctx.progress.tick(1);
        }
        Ok(())
    })?;

    // Stage 6: grasp success on simulated tables.
    let mut grasp_heuristic = None;
    if let Some(gb) = &exp.grasp_benchmark {
        let (per_run, heuristic) =
            ctx.timed("grasps", |ctx| grasps_stage(ctx, gb, &runs, &model_keys))?;
        ctx.check_missing(Stage::Grasps)?;
        let heuristic = heuristic.ok_or_else(|| {
            PipelineError::stage(
                "grasps",
                "heuristic",
                "the heuristic's benchmark is missing",
            )
        })?;
        for rr in &mut run_results {
            rr.grasps = per_run.get(&rr.id).cloned();
        }
        grasp_heuristic = Some(heuristic);
    }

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
        grasp_heuristic,
    };
    results.write_json(&out.join("results.json"))?;
    results.write_csv(&out.join("results.csv"))?;
    let html = crate::report::render(&results);
    let rp = out.join("report.html");
    topograsp_io::write_bytes_atomic(&rp, html.as_bytes())
        .map_err(|e| PipelineError::io(&rp, e))?;
    Ok(Executed::Results(Box::new(results)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_get_thousands_separators() {
        assert_eq!(fmt_count(0), "0");
        assert_eq!(fmt_count(999), "999");
        assert_eq!(fmt_count(1204), "1,204");
        assert_eq!(fmt_count(2_869_000), "2,869,000");
    }
}
