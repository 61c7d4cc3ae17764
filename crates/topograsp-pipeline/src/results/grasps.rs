//! A run's grasp success (`[grasp_benchmark]`): its model planning on simulated tables, every
//! top-k grasp judged on the exact geometry; as stored in `results.json` and the CSV columns.

use serde::{Deserialize, Serialize};
pub use topograsp_benchmark::stats::Rate;
use topograsp_benchmark::summary::{MethodSummary, Summary};
pub use topograsp_benchmark::summary::{Rates, ReasonCount};

/// One method's success on the benchmark's tables (rates over the tables where the judge's
/// oracle finds a grasp).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GraspSuccess {
    /// Tables judged.
    pub tables: usize,
    /// Of which the oracle finds a grasp on (the trials of every rate).
    pub graspable: usize,
    /// Grasps judged per table.
    pub top_k: usize,
    /// All graspable tables: success@1 and success@k with 95 % Wilson intervals.
    pub all: Rates,
    /// Graspable single-object tables.
    pub singles: Rates,
    /// Graspable tables of every other layout.
    pub clutter: Rates,
    /// Top-1 outcomes on graspable tables (the judge's reasons, then `no_grasp`).
    pub reasons: Vec<ReasonCount>,
    /// Median planning time per table (wall clock).
    pub plan_median_seconds: f64,
    /// 90th percentile of the planning time per table.
    pub plan_p90_seconds: f64,
    /// Cache key of the benchmark artifact.
    pub key: String,
}

impl GraspSuccess {
    /// Method `m` of a benchmark summary; `key` names its artifact.
    pub fn of(summary: &Summary, m: usize, key: &str) -> GraspSuccess {
        let s: &MethodSummary = &summary.methods[m];
        GraspSuccess {
            tables: summary.tables,
            graspable: summary.graspable,
            top_k: summary.top_k,
            all: s.all.clone(),
            singles: s.singles.clone(),
            clutter: s.clutter.clone(),
            reasons: s.reasons.iter().filter(|r| r.tables > 0).cloned().collect(),
            plan_median_seconds: s.time.median_ms / 1e3,
            plan_p90_seconds: s.time.p90_ms / 1e3,
            key: key.to_string(),
        }
    }

    /// `62.5 % (40.9-80.0)`: success@1 with its interval, for tables.
    pub fn at_1_text(&self) -> String {
        pct_interval(&self.all.at_1)
    }
}

/// `62.5 % (40.9-80.0)`, or `-` without trials.
pub fn pct_interval(r: &Rate) -> String {
    if r.trials == 0 {
        "-".into()
    } else {
        format!(
            "{:.1} % ({:.1}-{:.1})",
            100.0 * r.rate,
            100.0 * r.low,
            100.0 * r.high
        )
    }
}

/// The CSV columns a run's grasp success adds (empty cells for runs without).
pub const CSV_COLUMNS: &str = "grasp_tables,grasp_graspable,success_at_1,success_at_1_low,\
    success_at_1_high,success_at_k,success_at_k_low,success_at_k_high,top_k,\
    plan_median_seconds";

/// The CSV cells of [`CSV_COLUMNS`].
pub fn csv_cells(g: Option<&GraspSuccess>) -> Vec<String> {
    match g {
        None => vec![String::new(); CSV_COLUMNS.split(',').count()],
        Some(g) => vec![
            g.tables.to_string(),
            g.graspable.to_string(),
            g.all.at_1.rate.to_string(),
            g.all.at_1.low.to_string(),
            g.all.at_1.high.to_string(),
            g.all.at_k.rate.to_string(),
            g.all.at_k.low.to_string(),
            g.all.at_k.high.to_string(),
            g.top_k.to_string(),
            g.plan_median_seconds.to_string(),
        ],
    }
}
