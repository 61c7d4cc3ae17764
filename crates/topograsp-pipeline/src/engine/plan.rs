//! What a run may compute: everything (the normal run), one shard's units of one stage (a
//! shard run, whose earlier stages must be cached), or nothing but the results (the merge of
//! shard runs). The stage functions ask [`Ctx::handles`] before looking a unit up and
//! [`Ctx::may_compute`] before computing one; units that may not be computed are collected and
//! reported together when their stage ends ([`Ctx::check_missing`]).

use super::*;
use crate::shard::{Shard, Stage};

/// What a run may compute.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Plan {
    /// Compute whatever is missing (`topograsp run`).
    Full,
    /// Compute `shard`'s units of `stage` only; earlier stages must be in the cache; stop
    /// after `stage`.
    Shard { stage: Stage, shard: Shard },
    /// Every stage but the results must be in the cache (`topograsp run --merge`).
    Merge,
}

/// A unit that was needed and not in the cache.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct MissingUnit {
    pub(super) stage: Stage,
    pub(super) position: usize,
    pub(super) item: String,
}

/// Where shard runs leave their reports: `<out>/shards/<stage>-<K>of<N>.json`.
pub(super) fn marker_path(out: &Path, stage: Stage, shard: Shard) -> PathBuf {
    out.join("shards")
        .join(format!("{}-{}.json", stage.as_str(), shard.file_part()))
}

/// The shard counts N that shard runs of `stage` recorded in `out/shards/`, and which K of
/// each finished.
fn finished_shards(out: &Path, stage: Stage) -> BTreeMap<usize, Vec<usize>> {
    let mut found: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    let Ok(entries) = std::fs::read_dir(out.join("shards")) else {
        return found;
    };
    let prefix = format!("{}-", stage.as_str());
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(rest) = name
            .strip_prefix(&prefix)
            .and_then(|r| r.strip_suffix(".json"))
        else {
            continue;
        };
        let Some((k, n)) = rest.split_once("of") else {
            continue;
        };
        if let Ok(s) = Shard::new(k.parse().unwrap_or(0), n.parse().unwrap_or(0)) {
            found.entry(s.count).or_default().push(s.index);
        }
    }
    for ks in found.values_mut() {
        ks.sort_unstable();
    }
    found
}

/// At most this many missing units are named in an error (then "and N more").
const NAMED: usize = 8;

impl Ctx<'_> {
    /// Whether this run handles unit `position` of `stage` at all: `false` for the units of
    /// the sharded stage that another shard owns (they are not even looked up).
    pub(super) fn handles(&self, stage: Stage, position: usize) -> bool {
        match self.plan {
            Plan::Shard { stage: s, shard } if s == stage => shard.owns(position),
            _ => true,
        }
    }

    /// How many of the `total` units of `stage` this run handles (for progress totals).
    pub(super) fn owned_count(&self, stage: Stage, total: usize) -> usize {
        match self.plan {
            Plan::Shard { stage: s, shard } if s == stage => shard.len_of(total),
            _ => total,
        }
    }

    /// Whether a unit of `stage` that is not in the cache may be computed by this run; when
    /// not, it is recorded as missing (and [`Ctx::check_missing`] fails at the stage's end).
    pub(super) fn may_compute(&mut self, stage: Stage, position: usize, item: &str) -> bool {
        let ok = match self.plan {
            Plan::Full => true,
            Plan::Shard { stage: s, .. } => s == stage,
            Plan::Merge => false,
        };
        if !ok {
            self.missing.push(MissingUnit {
                stage,
                position,
                item: item.to_string(),
            });
        }
        ok
    }

    /// After `stage`: an error naming the units it needed and could not compute, and what to
    /// run to get them.
    pub(super) fn check_missing(&mut self, stage: Stage) -> Result<()> {
        let missing: Vec<MissingUnit> = self.missing.drain(..).collect();
        if missing.is_empty() {
            return Ok(());
        }
        let n = missing.len();
        let mut names: Vec<String> = missing.iter().take(NAMED).map(|m| m.item.clone()).collect();
        if n > NAMED {
            names.push(format!("and {} more", n - NAMED));
        }
        let units = if n == 1 { "unit" } else { "units" };
        let what = format!(
            "{n} {units} of stage {stage} not in the cache {}: {}",
            self.cache
                .root()
                .join(match stage {
                    // the data stage's units are blocks of scenes
                    Stage::Data => "clouds-blocks",
                    s => s.cache_stage(),
                })
                .display(),
            names.join(", ")
        );
        let exp_file = self.exp.file.display();
        let message = match self.plan {
            Plan::Shard { stage: wanted, shard } => format!(
                "shard {shard} of stage {wanted} needs every artifact of stage {stage}, and {what}; \
                 run `topograsp run {exp_file} --stage {stage} --shard K/N` for every K first (or \
                 a whole `topograsp run`)"
            ),
            _ => {
                let finished = finished_shards(&self.exp.output, stage);
                let hint = if finished.is_empty() {
                    format!(
                        "no shard of stage {stage} has finished in {} (run `topograsp run \
                         {exp_file} --stage {stage} --shard K/N` for every K)",
                        self.exp.output.display()
                    )
                } else {
                    let mut parts = Vec::new();
                    for (&count, done) in &finished {
                        let mut owners: Vec<usize> = missing
                            .iter()
                            .map(|m| Shard::owner_of(m.position, count).index)
                            .collect();
                        owners.sort_unstable();
                        owners.dedup();
                        let not_done: Vec<usize> =
                            owners.into_iter().filter(|k| !done.contains(k)).collect();
                        let text = |ks: &[usize]| {
                            ks.iter()
                                .map(|k| format!("{k}/{count}"))
                                .collect::<Vec<_>>()
                                .join(", ")
                        };
                        parts.push(match not_done.first() {
                            None => format!(
                                "shards {} of stage {stage} finished, yet these units are \
                                 missing (removed since?): run their shards again",
                                text(done)
                            ),
                            Some(&k) => {
                                let first = Shard { index: k, count };
                                format!(
                                    "shard {} of stage {stage} did not finish (there is no {}); \
                                     run `topograsp run {exp_file} --stage {stage} --shard {first}`",
                                    text(&not_done),
                                    marker_path(&self.exp.output, stage, first).display(),
                                )
                            }
                        });
                    }
                    parts.join("; ")
                };
                format!("cannot merge: {what}; {hint}")
            }
        };
        Err(PipelineError::Missing { message })
    }
}
