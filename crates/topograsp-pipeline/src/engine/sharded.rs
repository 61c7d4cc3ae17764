//! The sharded run: [`run_stage_shard`] computes one shard's units of one stage into the
//! output folder's cache, exactly as the single-process run would (same keys, same bytes), and
//! [`merge`] is the normal run with every unit already cached, so its `results.json`,
//! `results.csv` and `report.html` are those of one `topograsp run` (timings aside).
//!
//! Shard runs of one stage may run at once, on any machines that see the output folder: they
//! take no lock (each artifact is built under a temporary name and renamed into place), and a
//! shard that is killed and run again reuses every artifact it had finished. Each finished shard
//! leaves its report in `<out>/shards/<stage>-<K>of<N>.json`, which the merge uses to name the
//! shard that did not finish when units are missing.

use super::*;
use crate::shard::Shard;

/// One unit of a shard run: what it is, its cache key and whether it was computed or reused.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct UnitReport {
    /// What the unit is, as in the cache log (`train`, `train/CF`, `CF/knn fold 2`).
    pub item: String,
    /// Its cache key (the folder `<out>/cache/<stage>/<key>`).
    pub key: String,
    /// Computed, recomputed (it was damaged) or reused.
    pub status: CacheStatus,
}

/// What a shard run did (also written to `<out>/shards/<stage>-<K>of<N>.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardReport {
    /// The stage.
    pub stage: Stage,
    /// Which shard.
    pub shard: Shard,
    /// The experiment file.
    pub experiment: PathBuf,
    /// The units of the stage this shard owns, in the stage's unit order.
    pub units: Vec<UnitReport>,
}

impl ShardReport {
    /// How many units were computed (or recomputed) rather than reused.
    pub fn computed(&self) -> usize {
        self.units
            .iter()
            .filter(|u| u.status != CacheStatus::Reused)
            .count()
    }

    /// How many units were found valid in the cache.
    pub fn reused(&self) -> usize {
        self.units.len() - self.computed()
    }
}

/// Computes the units of `stage` that `shard` owns (round robin over the stage's unit order,
/// see [`crate::shard`]) into `out`'s cache, as `topograsp run` would. The stages before
/// `stage` must be complete in that cache (their shards all run, or a whole run): otherwise
/// [`PipelineError::Missing`] names what is missing. Takes no lock, so the shards of a stage
/// can run at once in one folder; writes no `state.json` and no results.
///
/// Units of the models stage are (feature set, learner, parameter set, fold); of features,
/// (role, feature set); of grids, the roles; of data, blocks of 32 scenes of each split of a
/// synth source; of grasps (with `[grasp_benchmark]`), the heuristic and each selected run.
pub fn run_stage_shard(
    exp: &Experiment,
    out: &Path,
    stage: Stage,
    shard: Shard,
    progress: &dyn Progress,
) -> Result<ShardReport> {
    if stage == Stage::Grasps && exp.grasp_benchmark.is_none() {
        return Err(PipelineError::Config {
            path: exp.file.clone(),
            message: "--stage grasps: the experiment has no [grasp_benchmark] table, so no \
                      grasps stage"
                .into(),
        });
    }
    let mut exp = exp.clone();
    exp.output = out.to_path_buf();
    let events = match execute(&exp, Entry::Pcd, progress, Plan::Shard { stage, shard })? {
        Executed::Shard(events) => events,
        Executed::Results(_) => unreachable!("a shard run ends after its stage"),
    };
    let units = events
        .into_iter()
        .filter(|e| e.status != CacheStatus::Loaded)
        .map(|e| UnitReport {
            item: e.item,
            key: e.key,
            status: e.status,
        })
        .collect();
    let report = ShardReport {
        stage,
        shard,
        experiment: exp.file.clone(),
        units,
    };
    let marker = plan::marker_path(out, stage, shard);
    if let Some(dir) = marker.parent() {
        std::fs::create_dir_all(dir).map_err(|e| PipelineError::io(dir, e))?;
    }
    write_json(&marker, &report)?;
    Ok(report)
}

/// The merge of shard runs: the normal run of `exp` in `out` with every artifact already in
/// the cache, writing `results.json`, `results.csv`, `report.html`, `state.json` and the
/// planner model as one `topograsp run` does. A unit that is not cached is an error
/// ([`PipelineError::Missing`]) naming it and the shard that did not finish. Holds `out`'s run
/// lock (refusing while another run holds it).
pub fn merge(exp: &Experiment, out: &Path, progress: &dyn Progress) -> Result<Results> {
    let lock = RunLock::acquire(out, LockWait::Refuse, &|line| progress.warn(line), &|| {
        progress.cancelled()
    })?;
    merge_holding(exp, out, progress, &lock)
}

/// [`merge`] with `out`'s run lock already held by the caller.
pub fn merge_holding(
    exp: &Experiment,
    out: &Path,
    progress: &dyn Progress,
    lock: &RunLock,
) -> Result<Results> {
    let mut exp = exp.clone();
    exp.output = out.to_path_buf();
    check_lock(out, lock)?;
    match execute(&exp, Entry::Pcd, progress, Plan::Merge)? {
        Executed::Results(r) => Ok(*r),
        Executed::Shard(_) => unreachable!("a merge runs every stage"),
    }
}
