//! The inner cross-validation of `inner_cv`: on one outer fold's training rows, every
//! parameter set of a run's grid is fitted and scored on grouped k-fold inner splits (a scene
//! and its flips on one side, the experiment's seed), and the set with the best mean metric is
//! the one the fold's model is trained with (ties: the first in grid order).
//!
//! Each selection is a cache artifact of stage `select` (`selection.json`), keyed by the
//! features, the outer fold, the candidates, the inner folds and metric, the scaling and seed,
//! so a re-run reuses it.

use super::*;
use crate::config::{GridMetric, InnerCv};

pub(super) const SELECT_FORMAT: u32 = 1;

/// The outcome of one outer fold's selection.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(super) struct Selection {
    /// The mean inner-fold metric of each candidate, in grid order.
    pub(super) scores: Vec<f64>,
    /// Index of the chosen candidate.
    pub(super) chosen: usize,
}

/// The value of `metric` in `m`; an inner fold of one class has no AUROC and counts 0.5.
fn metric_of(metric: GridMetric, m: &topograsp_learn::metrics::Metrics) -> f64 {
    match metric {
        GridMetric::Accuracy => m.accuracy,
        GridMetric::F1 => m.f1,
        GridMetric::Auroc => m.auroc.unwrap_or(0.5),
        GridMetric::Precision => m.precision,
        GridMetric::Recall => m.recall,
    }
}

/// The index of the highest score, the first one on ties.
pub(super) fn best_index(scores: &[f64]) -> usize {
    let mut best = 0;
    for (i, &s) in scores.iter().enumerate() {
        if s > scores[best] {
            best = i;
        }
    }
    best
}

/// Chooses the parameter set of run `r` for outer fold `f` (its training rows `train`, with
/// their groups), from the cache when it was chosen before.
#[allow(clippy::too_many_arguments)]
pub(super) fn select(
    ctx: &mut Ctx<'_>,
    r: &RunSpec,
    cv: &InnerCv,
    fk: &Key,
    fold_key: &Key,
    f: usize,
    train: &Dataset,
) -> Result<Selection> {
    let exp = ctx.exp;
    let l = &exp.learners[r.learner];
    let set = &exp.feature_sets[r.set];
    let item = format!("{} fold {}", r.id, f + 1);
    let key = KeyBuilder::new("select", SELECT_FORMAT)
        .key("features", fk)
        .key("folds", fold_key)
        .json("fold", &f)
        .text("learner", &l.name)
        .json("candidates", &r.candidates)
        .json("inner_folds", &cv.folds)
        .text("metric", cv.metric.name())
        .text("scale", exp.scale.name())
        .json("seed", &exp.seed)
        .text("learn", adapters::LEARN_VERSION)
        .finish();
    match ctx.find("select", &item, &key) {
        Ok(dir) => {
            let s: Selection = read_json(&dir.join("selection.json"), "select")?;
            ctx.event("select", &item, &key, CacheStatus::Reused);
            Ok(s)
        }
        Err(status) => {
            let err = |e: String| PipelineError::stage("select", item.clone(), e);
            let inner = topograsp_learn::split::grouped_kfold(
                train.labels(),
                &train.groups,
                cv.folds,
                exp.seed,
            )
            .map_err(|e| err(format!("inner_cv: {e}")))?;
            let mut scores = Vec::with_capacity(r.candidates.len());
            for (name, params) in &r.candidates {
                ctx.check_cancelled()?;
                let mut sum = 0.0;
                for split in &inner {
                    let fit_rows = train.subset(&split.train);
                    let test_rows = train.subset(&split.test);
                    let model = adapters::fit(&l.name, params, exp.scale, &set.spec, &fit_rows)
                        .map_err(|e| err(format!("{name}: {e}")))?;
                    let s = adapters::scores(&model, &test_rows)
                        .map_err(|e| err(format!("{name}: {e}")))?;
                    let pred: Vec<i8> = s.iter().map(|&v| if v > 0.0 { 1 } else { -1 }).collect();
                    let m = adapters::metrics(test_rows.labels(), &pred, &s)
                        .map_err(|e| err(format!("{name}: {e}")))?;
                    sum += metric_of(cv.metric, &m);
                }
                scores.push(sum / inner.len() as f64);
            }
            let chosen = best_index(&scores);
            let s = Selection { scores, chosen };
            ctx.cache.store("select", &key, |tmp| {
                write_json(&tmp.join("selection.json"), &s)
            })?;
            ctx.event("select", &item, &key, status);
            Ok(s)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::best_index;

    #[test]
    fn the_best_is_the_highest_and_ties_go_to_the_first() {
        assert_eq!(best_index(&[0.5, 0.75, 0.75, 0.25]), 1);
        assert_eq!(best_index(&[0.5]), 0);
        assert_eq!(best_index(&[0.5, 0.5]), 0);
    }
}
