//! The planner pick: which run's model `topograsp grasp` should use, by a rule on AUROC, F1
//! and the cost per window ([`PICK_RULE`]), and its record in `results.json`.

use serde::{Deserialize, Serialize};

use super::{fmt_duration, RunResult};

/// AUROC tolerance of the planner pick: a run is a candidate when its AUROC is at most this
/// far below the best run's.
pub const PICK_AUROC_TOLERANCE: f64 = 0.01;

/// F1 tolerance of the planner pick: a run is a candidate when its F1 is at most this far
/// below the best F1.
pub const PICK_F1_TOLERANCE: f64 = 0.03;

/// The planner pick's rule, as written into `results.json` and the report.
pub const PICK_RULE: &str = "among the runs whose AUROC is within 0.01 of the best AUROC and \
    whose F1 is within 0.03 of the best F1 (or, when no run is within both, within 0.03 of the \
    best F1 among the runs within the AUROC tolerance), the one with the lowest cost per \
    window (feature extraction + one model evaluation, per instance); ties go to fewer \
    features, then higher AUROC, then the earlier run";

/// The run whose model the grasp planner should use, by [`PICK_RULE`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlannerPick {
    /// The run's id (`BCF/forest`).
    pub run: String,
    /// The rule that chose it ([`PICK_RULE`]).
    pub rule: String,
    /// The run's AUROC.
    pub auroc: f64,
    /// The run's F1.
    pub f1: f64,
    /// Feature extraction + prediction time per window (instance).
    pub cost_per_window_seconds: f64,
    /// The model file, relative to the output folder ([`PLANNER_MODEL_FILE`]); `None` when
    /// the protocol trains one model per fold, so there is no single model to save.
    pub model_file: Option<String>,
    /// `true` when no run was within both tolerances of the best AUROC and the best F1, so
    /// the F1 reference was the best F1 among the runs within the AUROC tolerance.
    #[serde(default)]
    pub f1_relaxed: bool,
}

impl PlannerPick {
    /// The pick among `runs` (see [`planner_pick_index`]) with its model file name.
    pub fn of(runs: &[RunResult], model_file: Option<String>) -> Option<PlannerPick> {
        let (i, f1_relaxed) = pick(runs)?;
        let r = &runs[i];
        Some(PlannerPick {
            run: r.id.clone(),
            rule: PICK_RULE.to_string(),
            auroc: r.scores.auroc.expect("candidates have an AUROC"),
            f1: r.scores.f1,
            cost_per_window_seconds: window_cost_seconds(r).expect("candidates have a cost"),
            model_file,
            f1_relaxed,
        })
    }

    /// The summary line: `planner pick: BCF/forest (AUROC 0.910, F1 0.762, 1.3 us per
    /// window) -> planner-model.tgm`.
    pub fn summary_line(&self, protocol: &str) -> String {
        let head = format!(
            "planner pick: {} (AUROC {:.3}, F1 {:.3}, {} per window)",
            self.run,
            self.auroc,
            self.f1,
            fmt_duration(self.cost_per_window_seconds)
        );
        match &self.model_file {
            Some(f) => format!("{head} -> {f}"),
            None => format!(
                "{head}; no model file saved: {protocol} trains one model per fold (train one \
                 on all the data with `topograsp train`)"
            ),
        }
    }
}

/// A run's cost per window: feature extraction + prediction time per instance; `None` when
/// either is unknown or not finite.
pub fn window_cost_seconds(r: &RunResult) -> Option<f64> {
    let c = r.feature_per_instance_seconds? + r.predict_per_instance_seconds;
    c.is_finite().then_some(c)
}

/// The index of the run the grasp planner should use, by [`PICK_RULE`].
///
/// The planner ranks about 6,000 windows per scene (one per cell of the 18 x 30 cm search
/// area at each of 12 rolls, minus the empty ones) by the model's decision value, so both the
/// ranking quality (AUROC) and the graspable/not threshold (F1) matter; and each window costs
/// its feature extraction plus one model evaluation. So among the runs whose AUROC is within
/// [`PICK_AUROC_TOLERANCE`] of the best AUROC and whose F1 is within [`PICK_F1_TOLERANCE`] of
/// the best F1, this takes the one with the lowest [`window_cost_seconds`]. Equal costs go to
/// fewer features, then higher AUROC, then the earlier run.
///
/// The most accurate ranker and the best thresholded classifier can be different runs far
/// apart (on the `small` preset the best-AUROC run's F1 is 0.04 below the best F1), so no
/// run may be within both tolerances. Ranking comes first for the planner, so then the F1
/// reference is the best F1 among the runs within the AUROC tolerance; there is always one.
///
/// The scores are the ones the best run is chosen by ([`RunResult::scores`]: on the test set
/// for `separate` and `holdout`, on the pooled out-of-fold predictions for k-fold protocols).
/// Only runs with a finite AUROC, a finite F1 and a known cost take part (as the best or as a
/// candidate); `None` when there is none. The tolerances allow 1e-9 for rounding, so 0.91 and
/// 0.90 are 0.01 apart.
pub fn planner_pick_index(runs: &[RunResult]) -> Option<usize> {
    pick(runs).map(|p| p.0)
}

/// [`planner_pick_index`] and whether the F1 reference had to be relaxed.
fn pick(runs: &[RunResult]) -> Option<(usize, bool)> {
    const SLACK: f64 = 1e-9;
    // (index, auroc, f1, cost)
    let scored: Vec<(usize, f64, f64, f64)> = runs
        .iter()
        .enumerate()
        .filter_map(|(i, r)| {
            let a = r.scores.auroc?;
            let f = r.scores.f1;
            let c = window_cost_seconds(r)?;
            (a.is_finite() && f.is_finite()).then_some((i, a, f, c))
        })
        .collect();
    let max = |it: &mut dyn Iterator<Item = f64>| it.fold(f64::NEG_INFINITY, f64::max);
    let best_auroc = max(&mut scored.iter().map(|s| s.1));
    let near_auroc: Vec<_> = scored
        .iter()
        .filter(|s| best_auroc - s.1 <= PICK_AUROC_TOLERANCE + SLACK)
        .collect();
    let within = |f1_reference: f64| -> Vec<_> {
        near_auroc
            .iter()
            .filter(|s| f1_reference - s.2 <= PICK_F1_TOLERANCE + SLACK)
            .collect()
    };
    let mut relaxed = false;
    let mut candidates = within(max(&mut scored.iter().map(|s| s.2)));
    if candidates.is_empty() {
        relaxed = true;
        candidates = within(max(&mut near_auroc.iter().map(|s| s.2)));
    }
    let best = candidates.into_iter().min_by(|x, y| {
        x.3.total_cmp(&y.3)
            .then(runs[x.0].n_features.cmp(&runs[y.0].n_features))
            .then(y.1.total_cmp(&x.1))
            .then(x.0.cmp(&y.0))
    })?;
    Some((best.0, relaxed))
}
