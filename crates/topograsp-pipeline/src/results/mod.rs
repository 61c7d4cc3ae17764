//! The results of an experiment: one [`RunResult`] per (feature set, learner), written as
//! `results.json` (everything), `results.csv` (one row per run) and a terminal summary.
//!
//! Timing fields all end in `_seconds`; everything else is deterministic (same inputs and seed
//! give the same values), which is how tests compare runs.

use std::io::Write;
use std::path::Path;

use serde::{Deserialize, Serialize};

use topograsp_learn::metrics::Metrics;
pub use topograsp_learn::protocol::FoldSummary;

mod grasps;
mod past;
mod pick;

pub use grasps::{csv_cells, pct_interval, GraspSuccess, Rate, Rates, ReasonCount, CSV_COLUMNS};
pub use past::{find_past_runs, PastRun};

pub use pick::{
    planner_pick_index, window_cost_seconds, PlannerPick, PICK_AUROC_TOLERANCE, PICK_F1_TOLERANCE,
    PICK_RULE,
};

use crate::error::{PipelineError, Result};

/// Metrics of one model on one test set (or of pooled out-of-fold predictions).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scores {
    /// TP / (TP + FP); 0 when nothing was predicted positive.
    pub precision: f64,
    /// TP / (TP + FN); 0 when there are no positives.
    pub recall: f64,
    /// Harmonic mean of precision and recall; 0 when both are 0.
    pub f1: f64,
    /// (TP + TN) / n.
    pub accuracy: f64,
    /// Area under the ROC curve (ties counted half); `None` when the test rows hold one
    /// class only.
    pub auroc: Option<f64>,
    /// `[[TN, FP], [FN, TP]]`: rows = truth, negatives first.
    pub confusion_matrix: [[u64; 2]; 2],
}

impl Scores {
    /// The scores part of every metric of one test.
    pub fn of(m: &Metrics) -> Scores {
        Scores {
            precision: m.precision,
            recall: m.recall,
            f1: m.f1,
            accuracy: m.accuracy,
            auroc: m.auroc,
            confusion_matrix: m.confusion_matrix,
        }
    }
}

/// One (feature set, learner) run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// `<feature set>/<learner label>`, unique in an experiment.
    pub id: String,
    /// Feature set display name (FD in the thesis's tables).
    pub feature_set: String,
    /// Feature set spec (`haf,shaf`).
    pub feature_spec: String,
    /// Number of attributes (#At).
    pub n_features: usize,
    /// Learner name (CLS).
    pub learner: String,
    /// Learner label in tables.
    pub label: String,
    /// Every parameter's effective value.
    pub params: Vec<(String, String)>,
    /// Scaling.
    pub scale: String,
    /// Protocol, e.g. `separate`, `holdout p=0.5`, `kfold k=2`.
    pub protocol: String,
    /// Training instances (per model; for k-fold, of the whole data).
    pub n_train: usize,
    /// Test instances scored.
    pub n_test: usize,
    /// Metrics on the test instances (pooled over folds for k-fold).
    pub scores: Scores,
    /// ROC curve points `[fpr, tpr]`, from (0, 0) to (1, 1).
    pub roc: Vec<[f64; 2]>,
    /// Mean and population standard deviation of each metric over the folds (`None` for
    /// protocols of one fold): `topograsp cv`'s summary.
    pub folds: Option<FoldSummary>,
    /// Each fold's metrics, in fold order (empty for protocols of one fold).
    #[serde(default)]
    pub per_fold: Vec<Scores>,
    /// Training time, summed over folds.
    pub build_seconds: f64,
    /// Prediction time of all test instances.
    pub predict_seconds: f64,
    /// Prediction time per instance.
    pub predict_per_instance_seconds: f64,
    /// Feature extraction time per instance of this run's feature set, measured when its
    /// matrix was computed (on the test part when there is one, else on the training part)
    /// and kept with the cached matrix; `None` in results written before it was recorded.
    #[serde(default)]
    pub feature_per_instance_seconds: Option<f64>,
    /// Cache keys of the model(s) and of this result.
    pub model_keys: Vec<String>,
    /// Cache key of the results artifact.
    pub result_key: String,
    /// The grasp-success benchmark of the run's model (`[grasp_benchmark]`); `None` when the
    /// experiment has none or leaves the run out.
    #[serde(default)]
    pub grasps: Option<GraspSuccess>,
    /// For one parameter set of a learner's grid run without `inner_cv`: the learner's label
    /// (the report gathers the grid's runs in one table).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grid_of: Option<String>,
    /// Under `inner_cv`, for a learner with a grid: every set's inner scores and the choice.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inner_cv: Option<InnerCvScores>,
}

/// How `inner_cv` chose a run's parameter set in each outer fold.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InnerCvScores {
    /// The metric maximised (`accuracy`, `f1`, `auroc`, `precision`, `recall`).
    pub metric: String,
    /// Inner folds.
    pub folds: usize,
    /// The parameter sets' names, in grid order.
    pub sets: Vec<String>,
    /// Per outer fold, each set's mean metric over the inner folds (in `sets` order).
    pub scores: Vec<Vec<f64>>,
    /// Per outer fold, the index into `sets` of the chosen set.
    pub chosen: Vec<usize>,
}

/// McNemar's exact test between the best run and another run on the same test instances.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct McNemarRow {
    /// The other run.
    pub other: String,
    /// Instances the best run got right and the other wrong.
    pub best_only_right: u64,
    /// Instances the other run got right and the best wrong.
    pub other_only_right: u64,
    /// Two-sided exact p-value.
    pub p_value: f64,
}

/// McNemar tests of the best run against every other.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct McNemarTable {
    /// The best run (highest accuracy, then F1, then AUROC, then first in the matrix).
    pub best: String,
    /// One row per other run.
    pub rows: Vec<McNemarRow>,
}

/// The file name, in the output folder, of the planner pick's model.
pub const PLANNER_MODEL_FILE: &str = "planner-model.tgm";

/// `1.3 us`, `12 us`, `2.5 ms`: a short duration for the summary.
pub(crate) fn fmt_duration(seconds: f64) -> String {
    let us = seconds * 1e6;
    if us < 10.0 {
        format!("{us:.1} us")
    } else if us < 1000.0 {
        format!("{us:.0} us")
    } else {
        format!("{:.1} ms", us / 1000.0)
    }
}

/// How a stage's artifact was obtained in this run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CacheStatus {
    /// Found valid in the cache.
    Reused,
    /// Not in the cache: computed.
    Computed,
    /// Found damaged: computed again (a warning was printed).
    Recomputed,
    /// Taken from outside the cache (a saved grid dataset, an earlier run's state).
    Loaded,
}

impl CacheStatus {
    /// The word used in logs.
    pub fn as_str(self) -> &'static str {
        match self {
            CacheStatus::Reused => "reused",
            CacheStatus::Computed => "computed",
            CacheStatus::Recomputed => "recomputed",
            CacheStatus::Loaded => "loaded",
        }
    }
}

/// One artifact's fate in this run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct CacheEvent {
    /// Stage (`clouds`, `grids`, `features`, `models`, `results`).
    pub stage: String,
    /// What the artifact is (`train`, `test/HAF`, `HAF/knn fold 1`...).
    pub item: String,
    /// Its key.
    pub key: String,
    /// What happened.
    pub status: CacheStatus,
}

/// Size of one data set.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct DataSize {
    /// Instances (grids, with flipped copies).
    pub instances: usize,
    /// Instances labelled +1.
    pub positives: usize,
    /// Instances labelled -1.
    pub negatives: usize,
    /// Distinct groups (scenes, or chunks for synth data).
    pub groups: usize,
    /// Input files skipped because they could not be read.
    pub skipped: usize,
}

/// Everything `results.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Results {
    /// `topograsp`.
    pub tool: String,
    /// The tool's version.
    pub version: String,
    /// The experiment as checked (paths resolved).
    pub experiment: serde_json::Value,
    /// The entry point (`pcd`, `grids`, `features`, `model`).
    pub from: String,
    /// Training data size (for k-fold protocols: the whole data).
    pub train: DataSize,
    /// Test data size (`None` for split protocols).
    pub test: Option<DataSize>,
    /// One entry per (feature set, learner), in matrix order.
    pub runs: Vec<RunResult>,
    /// McNemar's test of the best run against each other run.
    pub mcnemar: Option<McNemarTable>,
    /// The run whose model the grasp planner should use (see [`planner_pick_index`]).
    #[serde(default)]
    pub planner_pick: Option<PlannerPick>,
    /// Wall-clock time of each stage in this run, in stage order.
    pub stage_seconds: Vec<(String, f64)>,
    /// Wall-clock time of the whole run.
    pub total_seconds: f64,
    /// Every artifact: reused, computed or recomputed.
    pub cache: Vec<CacheEvent>,
    /// The geometric heuristic on the grasp benchmark's tables, the reference the runs'
    /// success is read against (`None` without `[grasp_benchmark]`).
    #[serde(default)]
    pub grasp_heuristic: Option<GraspSuccess>,
}

impl Results {
    /// Writes `results.json` atomically.
    pub fn write_json(&self, path: &Path) -> Result<()> {
        let bytes = serde_json::to_vec_pretty(self).expect("results serialise");
        topograsp_io::write_atomic(path, |w| {
            w.write_all(&bytes)?;
            w.write_all(b"\n")
        })
        .map_err(|e| PipelineError::io(path, e))
    }

    /// Reads a `results.json`.
    pub fn read_json(path: &Path) -> Result<Results> {
        let bytes = std::fs::read(path).map_err(|e| PipelineError::io(path, e))?;
        serde_json::from_slice(&bytes).map_err(|e| {
            PipelineError::stage(
                "report",
                format!("{} (not a results.json)", path.display()),
                e,
            )
        })
    }

    /// Writes `results.csv` atomically: a header, then one row per run.
    pub fn write_csv(&self, path: &Path) -> Result<()> {
        let text = self.csv();
        topograsp_io::write_bytes_atomic(path, text.as_bytes())
            .map_err(|e| PipelineError::io(path, e))
    }

    /// The CSV text.
    pub fn csv(&self) -> String {
        let mut out = String::from(
            "id,feature_set,feature_spec,n_features,learner,label,params,scale,protocol,\
             n_train,n_test,precision,recall,f1,accuracy,auroc,tn,fp,fn,tp,\
             build_seconds,predict_seconds,predict_per_instance_seconds,\
             feature_per_instance_seconds,",
        );
        out.push_str(CSV_COLUMNS);
        out.push('\n');
        for r in &self.runs {
            let params: Vec<String> = r.params.iter().map(|(k, v)| format!("{k}={v}")).collect();
            let c = r.scores.confusion_matrix;
            let fields = [
                csv_field(&r.id),
                csv_field(&r.feature_set),
                csv_field(&r.feature_spec),
                r.n_features.to_string(),
                csv_field(&r.learner),
                csv_field(&r.label),
                csv_field(&params.join(";")),
                csv_field(&r.scale),
                csv_field(&r.protocol),
                r.n_train.to_string(),
                r.n_test.to_string(),
                r.scores.precision.to_string(),
                r.scores.recall.to_string(),
                r.scores.f1.to_string(),
                r.scores.accuracy.to_string(),
                r.scores.auroc.map(|a| a.to_string()).unwrap_or_default(),
                c[0][0].to_string(),
                c[0][1].to_string(),
                c[1][0].to_string(),
                c[1][1].to_string(),
                r.build_seconds.to_string(),
                r.predict_seconds.to_string(),
                r.predict_per_instance_seconds.to_string(),
                r.feature_per_instance_seconds
                    .map(|s| s.to_string())
                    .unwrap_or_default(),
            ];
            out.push_str(&fields.join(","));
            out.push(',');
            out.push_str(&csv_cells(r.grasps.as_ref()).join(","));
            out.push('\n');
        }
        out
    }

    /// The terminal summary: the thesis-style table, one line per run.
    pub fn summary_table(&self) -> String {
        let header = [
            "FD",
            "#At",
            "CLS",
            "P",
            "R",
            "F1",
            "A",
            "AUROC",
            "build s",
            "predict s",
        ];
        let grasps = self.runs.iter().any(|r| r.grasps.is_some());
        let mut head: Vec<String> = header.iter().map(|s| s.to_string()).collect();
        if grasps {
            head.push("success@1".into());
        }
        let mut rows: Vec<Vec<String>> = vec![head];
        for r in &self.runs {
            let mut row = vec![
                r.feature_set.clone(),
                r.n_features.to_string(),
                r.label.clone(),
                format!("{:.3}", r.scores.precision),
                format!("{:.3}", r.scores.recall),
                format!("{:.3}", r.scores.f1),
                format!("{:.3}", r.scores.accuracy),
                r.scores
                    .auroc
                    .map_or_else(|| "-".to_string(), |a| format!("{a:.3}")),
                format!("{:.3}", r.build_seconds),
                format!("{:.3}", r.predict_seconds),
            ];
            if grasps {
                row.push(r.grasps.as_ref().map_or_else(
                    || "-".to_string(),
                    |g| format!("{:.1} %", 100.0 * g.all.at_1.rate),
                ));
            }
            rows.push(row);
        }
        let widths: Vec<usize> = (0..rows[0].len())
            .map(|c| rows.iter().map(|r| r[c].chars().count()).max().unwrap_or(0))
            .collect();
        let mut out = String::new();
        for (i, r) in rows.iter().enumerate() {
            let cells: Vec<String> = r
                .iter()
                .enumerate()
                .map(|(c, s)| {
                    if c == 0 || c == 2 {
                        format!("{s:<w$}", w = widths[c])
                    } else {
                        format!("{s:>w$}", w = widths[c])
                    }
                })
                .collect();
            out.push_str(cells.join("  ").trim_end());
            out.push('\n');
            if i == 0 {
                let total: usize = widths.iter().sum::<usize>() + 2 * (widths.len() - 1);
                out.push_str(&"-".repeat(total));
                out.push('\n');
            }
        }
        if let Some(m) = &self.mcnemar {
            out.push_str(&format!("best run: {}\n", m.best));
        }
        if let Some(p) = &self.planner_pick {
            let protocol = self.runs.first().map_or("", |r| r.protocol.as_str());
            out.push_str(&p.summary_line(protocol));
            out.push('\n');
        }
        if let Some(g) = self.runs.iter().find_map(|r| r.grasps.as_ref()) {
            let mut line = format!(
                "grasp success@1 on {} simulated tables ({} graspable, top-k {})",
                g.tables, g.graspable, g.top_k
            );
            if let Some(h) = &self.grasp_heuristic {
                line.push_str(&format!("; geometric heuristic {}", h.at_1_text()));
            }
            out.push_str(&line);
            out.push('\n');
        }
        out
    }
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Removes every timing field (keys ending in `_seconds`), the `planner_pick` (it is chosen by
/// measured costs, so it is timing too), the `cache` section and the entry point from a
/// results JSON value, leaving what must be identical between runs of the same experiment.
pub fn without_timing(mut v: serde_json::Value) -> serde_json::Value {
    fn strip(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(m) => {
                m.retain(|k, _| {
                    !k.ends_with("_seconds") && k != "cache" && k != "from" && k != "planner_pick"
                });
                for x in m.values_mut() {
                    strip(x);
                }
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    strip(&mut v);
    v
}

#[cfg(test)]
pub(crate) mod tests;
