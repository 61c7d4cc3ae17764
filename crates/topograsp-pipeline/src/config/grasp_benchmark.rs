//! The optional `[grasp_benchmark]` table: which simulated tables the runs' models plan on
//! (the `bench` preset generated in memory, or a folder from `topograsp synth --preset bench`),
//! the judge's gripper, top-k, the planner's fingertip depth and roll step, and which runs take
//! part. Checked here, in metres and radians, each error naming its key.

use std::path::{Path, PathBuf};

use serde::Serialize;
use topograsp_judge::Gripper;
use topograsp_synth::TableConfig;

use super::check::{resolve, Checker};
use super::raw::{RawGraspBenchmark, RawGripper};
use super::Protocol;
use crate::error::Result;

/// Table presets known to `grasp_benchmark.preset`.
pub const TABLE_PRESETS: &[&str] = &["bench"];

/// The benchmark's default fingertip depth below the local top, metres (`bench grasps`'s
/// `--finger-depth 2.5`): the judge wants 1.5 cm of overlap, and 2.5 cm leaves room for the
/// cloud's noise.
pub const DEFAULT_FINGER_DEPTH_M: f64 = 0.025;

/// Where the benchmark's tables come from.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum GraspTables {
    /// A preset generated in memory (never written), with its count and seed.
    Generated {
        /// The preset (`bench`).
        preset: String,
        /// Its generator parameters, tables and seed set.
        config: Box<TableConfig>,
    },
    /// A folder written by `topograsp synth --preset bench` (its `manifest.json`).
    Folder {
        /// The folder.
        dir: PathBuf,
    },
}

/// A checked `[grasp_benchmark]` table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GraspBenchmark {
    /// The tables.
    pub tables: GraspTables,
    /// Grasps judged per table (success@k).
    pub top_k: usize,
    /// The planner's fingertips this far below the local top, metres.
    pub finger_depth_m: f64,
    /// The planner's roll step, radians.
    pub roll_step_rad: f64,
    /// The judge's gripper (its stroke also bounds the planner's openings).
    pub gripper: Gripper,
    /// Run patterns in order (`*` matches any text; `!` in front excludes); a run takes part
    /// when the last pattern it matches does not start with `!`.
    pub runs: Vec<String>,
}

/// `*` matches any text (also none), everything else itself. Hand-written: this one
/// wildcard is all run patterns need, and a glob crate would bring a regex engine.
pub fn wildcard_match(pattern: &str, text: &str) -> bool {
    let parts: Vec<&str> = pattern.split('*').collect();
    if parts.len() == 1 {
        return pattern == text;
    }
    let (first, last) = (parts[0], parts[parts.len() - 1]);
    if !text.starts_with(first) || !text.ends_with(last) || text.len() < first.len() + last.len() {
        return false;
    }
    let mut rest = &text[first.len()..text.len() - last.len()];
    for mid in &parts[1..parts.len() - 1] {
        match rest.find(mid) {
            Some(i) => rest = &rest[i + mid.len()..],
            None => return false,
        }
    }
    true
}

impl GraspBenchmark {
    /// Whether the run `id` (`feature set/learner label`) takes part.
    pub fn selects(&self, id: &str) -> bool {
        let mut selected = false;
        for p in &self.runs {
            match p.strip_prefix('!') {
                Some(neg) if wildcard_match(neg, id) => selected = false,
                None if wildcard_match(p, id) => selected = true,
                _ => {}
            }
        }
        selected
    }
}

fn positive_m(ck: &Checker<'_>, key: &str, v: f64, what: &str) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ck.err(
            key,
            format!("bad value {v} for key `{key}`; expected {what}"),
        ))
    }
}

fn gripper(ck: &Checker<'_>, raw: Option<&RawGripper>) -> Result<Gripper> {
    let d = Gripper::default();
    let Some(r) = raw else {
        return Ok(d);
    };
    let g = Gripper {
        finger_thickness_m: r.finger_thickness_m.unwrap_or(d.finger_thickness_m),
        finger_width_m: r.finger_width_m.unwrap_or(d.finger_width_m),
        finger_length_m: r.finger_length_m.unwrap_or(d.finger_length_m),
        palm_width_m: r.palm_width_m.unwrap_or(d.palm_width_m),
        palm_length_m: r.palm_length_m.or(d.palm_length_m),
        stroke_m: r.stroke_m.unwrap_or(d.stroke_m),
        min_depth_m: r.min_depth_m.unwrap_or(d.min_depth_m),
        friction: r.friction.unwrap_or(d.friction),
        com_tolerance_m: r.com_tolerance_m.unwrap_or(d.com_tolerance_m),
        ..d
    };
    g.validate().map_err(|e| match e {
        topograsp_judge::JudgeError::Gripper { name, message } => {
            let key = format!("grasp_benchmark.gripper.{name}");
            ck.err(&key, format!("bad value for key `{key}`: {message}"))
        }
        other => ck.err("grasp_benchmark.gripper", other.to_string()),
    })?;
    Ok(g)
}

/// Checks `[grasp_benchmark]` against the experiment's protocol and run ids.
pub(super) fn grasp_benchmark(
    ck: &Checker<'_>,
    base: &Path,
    raw: &RawGraspBenchmark,
    protocol: &Protocol,
    run_ids: &[String],
) -> Result<GraspBenchmark> {
    if !matches!(
        protocol,
        Protocol::Separate | Protocol::Holdout { .. } | Protocol::GroupedHoldout { .. }
    ) {
        return Err(ck.err(
            "grasp_benchmark",
            format!(
                "[grasp_benchmark] plans with each run's one model, but protocol {:?} trains \
                 one model per fold; use protocol \"separate\", \"holdout\" or \
                 \"grouped-holdout\", or remove [grasp_benchmark]",
                protocol.describe()
            ),
        ));
    }
    let tables = match &raw.scenes {
        Some(dir) => {
            for (key, set) in [
                ("preset", raw.preset.is_some()),
                ("tables", raw.tables.is_some()),
                ("seed", raw.seed.is_some()),
            ] {
                if set {
                    let full = format!("grasp_benchmark.{key}");
                    return Err(ck.err(
                        &full,
                        format!(
                            "key `{full}` is for generated tables; `grasp_benchmark.scenes` \
                             reads its tables as they are: remove one of them"
                        ),
                    ));
                }
            }
            let full = resolve(base, dir);
            if !full.join("manifest.json").is_file() {
                return Err(ck.err(
                    "grasp_benchmark.scenes",
                    format!(
                        "key `grasp_benchmark.scenes`: {} has no manifest.json (expected a \
                         folder written by `topograsp synth --preset bench`)",
                        full.display()
                    ),
                ));
            }
            GraspTables::Folder { dir: full }
        }
        None => {
            let preset = match &raw.preset {
                Some(p) => ck.choice("grasp_benchmark.preset", p, TABLE_PRESETS)?,
                None => "bench",
            };
            let mut config = TableConfig::bench();
            if let Some(n) = raw.tables {
                if n == 0 {
                    return Err(ck.err(
                        "grasp_benchmark.tables",
                        "bad value 0 for key `grasp_benchmark.tables`; expected a positive \
                         number of tables (the preset has 500)"
                            .into(),
                    ));
                }
                config.tables = n;
            }
            config.seed = raw.seed.unwrap_or(0);
            config.validate().map_err(|e| {
                ck.err(
                    "grasp_benchmark.tables",
                    format!("bad value for key `grasp_benchmark.tables`: {e}"),
                )
            })?;
            GraspTables::Generated {
                preset: preset.to_string(),
                config: Box::new(config),
            }
        }
    };
    let top_k = raw.top_k.unwrap_or(5);
    if !(1..=100).contains(&top_k) {
        return Err(ck.err(
            "grasp_benchmark.top_k",
            format!("bad value {top_k} for key `grasp_benchmark.top_k`; expected 1..=100"),
        ));
    }
    let finger_depth_m = raw.finger_depth_m.unwrap_or(DEFAULT_FINGER_DEPTH_M);
    if !(finger_depth_m.is_finite() && (0.0..=0.2).contains(&finger_depth_m)) {
        return Err(ck.err(
            "grasp_benchmark.finger_depth_m",
            format!(
                "bad value {finger_depth_m} for key `grasp_benchmark.finger_depth_m`; expected \
                 metres in 0..=0.2 (default {DEFAULT_FINGER_DEPTH_M})"
            ),
        ));
    }
    let roll_step_deg = raw.roll_step_deg.unwrap_or(15.0);
    positive_m(
        ck,
        "grasp_benchmark.roll_step_deg",
        roll_step_deg,
        "degrees in (0, 180]",
    )?;
    if roll_step_deg > 180.0 {
        return Err(ck.err(
            "grasp_benchmark.roll_step_deg",
            format!(
                "bad value {roll_step_deg} for key `grasp_benchmark.roll_step_deg`; expected \
                 degrees in (0, 180]"
            ),
        ));
    }
    let gripper = gripper(ck, raw.gripper.as_ref())?;
    let runs = raw.runs.clone().unwrap_or_else(|| vec!["*".to_string()]);
    for p in &runs {
        let bare = p.strip_prefix('!').unwrap_or(p);
        if !run_ids.iter().any(|id| wildcard_match(bare, id)) {
            return Err(ck.err(
                "grasp_benchmark.runs",
                format!(
                    "pattern {p:?} in `grasp_benchmark.runs` matches no run; runs are named \
                     FEATURE_SET/LEARNER_LABEL: {}",
                    run_ids.join(", ")
                ),
            ));
        }
    }
    let out = GraspBenchmark {
        tables,
        top_k,
        finger_depth_m,
        roll_step_rad: roll_step_deg.to_radians(),
        gripper,
        runs,
    };
    if !run_ids.iter().any(|id| out.selects(id)) {
        return Err(ck.err(
            "grasp_benchmark.runs",
            "`grasp_benchmark.runs` leaves out every run; select at least one".into(),
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wildcards_match_any_text() {
        assert!(wildcard_match("*", ""));
        assert!(wildcard_match("*", "HAF/knn"));
        assert!(wildcard_match("HAF/*", "HAF/knn"));
        assert!(!wildcard_match("HAF/*", "HAF-SHAF/knn"));
        assert!(wildcard_match("HAF*/knn", "HAF-SHAF/knn"));
        assert!(wildcard_match("*/svm-*", "CF/svm-rbf"));
        assert!(!wildcard_match("*/svm-*", "CF/sgd"));
        assert!(wildcard_match("a*b*c", "abc"));
        assert!(wildcard_match("a*b*c", "axxbyyc"));
        assert!(!wildcard_match("a*b*c", "acb"));
        // the prefix and suffix may not overlap
        assert!(!wildcard_match("ab*ba", "aba"));
        assert!(wildcard_match("CF/knn", "CF/knn"));
        assert!(!wildcard_match("CF/knn", "BCF/knn"));
    }

    #[test]
    fn the_last_matching_pattern_decides() {
        let g = |runs: &[&str]| GraspBenchmark {
            tables: GraspTables::Folder { dir: ".".into() },
            top_k: 1,
            finger_depth_m: 0.0,
            roll_step_rad: 1.0,
            gripper: Gripper::default(),
            runs: runs.iter().map(|s| s.to_string()).collect(),
        };
        let b = g(&["*", "!*/svm-rbf", "!HAF*/knn", "HAF-SHAF/knn"]);
        assert!(b.selects("CF/knn"));
        assert!(!b.selects("CF/svm-rbf"));
        assert!(!b.selects("HAF/knn"));
        assert!(b.selects("HAF-SHAF/knn"));
        assert!(!g(&["BCF/*"]).selects("CF/tree"));
        assert!(!g(&[]).selects("CF/tree"));
    }
}
