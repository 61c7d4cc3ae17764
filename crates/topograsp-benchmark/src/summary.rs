//! The numbers of a run: success@1 and success@k with Wilson intervals, per layout, per object
//! kind, the failure reasons, times; as a serialisable summary and as a text table.
//!
//! Rates are over the tables where the oracle finds a grasp ("graspable"): on a table where
//! nothing can be grasped the right answer is no grasp, counted apart ("abstained"). The
//! reasons are the top-1 grasp's outcomes on graspable tables, `no_grasp` when a method
//! returned none. Clutter is every layout but `single`.

use std::fmt::Write;

use serde::{Deserialize, Serialize};
use topograsp_judge::{Gripper, Outcome};
use topograsp_synth::scene::ObjectKind;
use topograsp_synth::tables::Layout;

use crate::methods::MethodInfo;
use crate::run::{BenchRun, TableResult};
use crate::stats::{quantile, Rate};

/// Success@1 and success@k of one group of tables.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Rates {
    /// The top-1 grasp holds.
    pub at_1: Rate,
    /// One of the top-k grasps holds.
    pub at_k: Rate,
}

/// Tables of one layout.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LayoutRates {
    /// The layout.
    pub layout: Layout,
    /// Its rates.
    #[serde(flatten)]
    pub rates: Rates,
}

/// Single-object tables of one kind.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KindRates {
    /// The object's kind.
    pub kind: ObjectKind,
    /// Its rates.
    #[serde(flatten)]
    pub rates: Rates,
}

/// How often a top-1 outcome occurred.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReasonCount {
    /// An [`Outcome`] name, or `no_grasp`.
    pub reason: String,
    /// Graspable tables with that top-1 outcome.
    pub tables: usize,
}

/// What a method did on tables without a grasp the oracle finds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Ungraspable {
    /// Such tables.
    pub tables: usize,
    /// ... where the method returned no grasp (the right answer).
    pub abstained: usize,
    /// ... where its top-1 grasp held all the same (one the oracle does not try).
    pub succeeded: usize,
}

/// Wall time per table, milliseconds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Times {
    /// Median.
    pub median_ms: f64,
    /// 90th percentile.
    pub p90_ms: f64,
    /// Largest.
    pub max_ms: f64,
}

/// One method's numbers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MethodSummary {
    /// Name and description.
    #[serde(flatten)]
    pub method: MethodInfo,
    /// All graspable tables.
    pub all: Rates,
    /// Graspable single-object tables.
    pub singles: Rates,
    /// Graspable tables of every other layout.
    pub clutter: Rates,
    /// Per layout.
    pub by_layout: Vec<LayoutRates>,
    /// Per kind of the only object, single-object tables.
    pub by_kind: Vec<KindRates>,
    /// Top-1 outcomes on graspable tables, in the judge's order, then `no_grasp`.
    pub reasons: Vec<ReasonCount>,
    /// Tables without a grasp the oracle finds.
    pub ungraspable: Ungraspable,
    /// Time per table.
    pub time: Times,
}

/// Tables per layout.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LayoutCount {
    /// The layout.
    pub layout: Layout,
    /// Tables.
    pub tables: usize,
    /// Of which the oracle finds a grasp on.
    pub graspable: usize,
}

/// A whole run's numbers.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Tables judged.
    pub tables: usize,
    /// Tables that could not be read.
    pub skipped: usize,
    /// Tables with a grasp the oracle finds.
    pub graspable: usize,
    /// Grasps judged per method and table.
    pub top_k: usize,
    /// The judge's gripper.
    pub gripper: Gripper,
    /// Tables per layout.
    pub layouts: Vec<LayoutCount>,
    /// Per method, in the run's order.
    pub methods: Vec<MethodSummary>,
}

fn rates<'a>(tables: impl Iterator<Item = &'a TableResult>, m: usize) -> Rates {
    let (mut n, mut one, mut k) = (0, 0, 0);
    for t in tables.filter(|t| t.graspable) {
        n += 1;
        one += usize::from(t.attempts[m].top1() == Some(Outcome::Success));
        k += usize::from(t.attempts[m].any_success());
    }
    Rates {
        at_1: Rate::new(one, n),
        at_k: Rate::new(k, n),
    }
}

impl Summary {
    /// The numbers of `run` for `methods` (in the order they ran).
    pub fn of(run: &BenchRun, methods: &[MethodInfo], top_k: usize, gripper: Gripper) -> Self {
        let t = &run.tables;
        let layouts = Layout::ALL
            .iter()
            .map(|&l| LayoutCount {
                layout: l,
                tables: t.iter().filter(|r| r.layout == l).count(),
                graspable: t.iter().filter(|r| r.layout == l && r.graspable).count(),
            })
            .collect();
        let mut kinds: Vec<ObjectKind> = t.iter().filter_map(|r| r.single_kind).collect();
        kinds.sort_unstable();
        kinds.dedup();
        let methods = methods
            .iter()
            .enumerate()
            .map(|(m, info)| {
                let mut reasons: Vec<ReasonCount> = Outcome::ALL
                    .iter()
                    .map(|o| ReasonCount {
                        reason: o.as_str().to_string(),
                        tables: t
                            .iter()
                            .filter(|r| r.graspable && r.attempts[m].top1() == Some(*o))
                            .count(),
                    })
                    .collect();
                reasons.push(ReasonCount {
                    reason: "no_grasp".into(),
                    tables: t
                        .iter()
                        .filter(|r| r.graspable && r.attempts[m].top1().is_none())
                        .count(),
                });
                let ungraspable: Vec<&TableResult> = t.iter().filter(|r| !r.graspable).collect();
                let secs: Vec<f64> = t.iter().map(|r| 1e3 * r.attempts[m].seconds).collect();
                MethodSummary {
                    method: info.clone(),
                    all: rates(t.iter(), m),
                    singles: rates(t.iter().filter(|r| r.layout == Layout::Single), m),
                    clutter: rates(t.iter().filter(|r| r.layout != Layout::Single), m),
                    by_layout: Layout::ALL
                        .iter()
                        .map(|&l| LayoutRates {
                            layout: l,
                            rates: rates(t.iter().filter(|r| r.layout == l), m),
                        })
                        .collect(),
                    by_kind: kinds
                        .iter()
                        .map(|&k| KindRates {
                            kind: k,
                            rates: rates(t.iter().filter(|r| r.single_kind == Some(k)), m),
                        })
                        .collect(),
                    reasons,
                    ungraspable: Ungraspable {
                        tables: ungraspable.len(),
                        abstained: ungraspable
                            .iter()
                            .filter(|r| r.attempts[m].top1().is_none())
                            .count(),
                        succeeded: ungraspable
                            .iter()
                            .filter(|r| r.attempts[m].top1() == Some(Outcome::Success))
                            .count(),
                    },
                    time: Times {
                        median_ms: quantile(&secs, 0.5).unwrap_or(0.0),
                        p90_ms: quantile(&secs, 0.9).unwrap_or(0.0),
                        max_ms: secs.iter().copied().fold(0.0, f64::max),
                    },
                }
            })
            .collect();
        Summary {
            tables: t.len(),
            skipped: run.skipped.len(),
            graspable: t.iter().filter(|r| r.graspable).count(),
            top_k,
            gripper,
            layouts,
            methods,
        }
    }
}

/// The name of a kind as manifests write it.
pub fn kind_name(k: ObjectKind) -> &'static str {
    match k {
        ObjectKind::Box => "box",
        ObjectKind::Book => "book",
        ObjectKind::Plate => "plate",
        ObjectKind::Can => "can",
        ObjectKind::Roll => "roll",
        ObjectKind::Ball => "ball",
        ObjectKind::Cup => "cup",
        ObjectKind::Bowl => "bowl",
    }
}

fn pct(r: &crate::stats::Rate) -> String {
    if r.trials == 0 {
        "-".into()
    } else {
        format!("{:.1}", 100.0 * r.rate)
    }
}

impl std::fmt::Display for Summary {
    /// The text report: the main table, then per layout, per kind, reasons, ungraspable.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let g = &self.gripper;
        writeln!(
            f,
            "grasp success on {} tables ({} with a grasp the oracle finds{}); top-k = {}",
            self.tables,
            self.graspable,
            if self.skipped > 0 {
                format!(", {} skipped", self.skipped)
            } else {
                String::new()
            },
            self.top_k
        )?;
        writeln!(
            f,
            "gripper: stroke {:.1} cm, fingers {:.1} x {:.1} x {:.1} cm, min depth {:.1} cm, mu {}, centre of mass within {:.1} cm",
            g.stroke_m * 100.0,
            g.finger_thickness_m * 100.0,
            g.finger_width_m * 100.0,
            g.finger_length_m * 100.0,
            g.min_depth_m * 100.0,
            g.friction,
            g.com_tolerance_m * 100.0
        )?;
        writeln!(f)?;
        let k = self.top_k;
        writeln!(
            f,
            "{:<10} {:<26} {:<26} {:>10} {:>10} {:>14}",
            "method",
            "success@1 (95 % CI)",
            format!("success@{k} (95 % CI)"),
            "singles@1",
            "clutter@1",
            "ms median/p90"
        )?;
        for m in &self.methods {
            writeln!(
                f,
                "{:<10} {:<26} {:<26} {:>10} {:>10} {:>14}",
                m.method.name,
                m.all.at_1.to_string(),
                m.all.at_k.to_string(),
                pct(&m.singles.at_1),
                pct(&m.clutter.at_1),
                format!("{:.1}/{:.1}", m.time.median_ms, m.time.p90_ms)
            )?;
        }
        let head = |f: &mut std::fmt::Formatter<'_>, first: &str| -> std::fmt::Result {
            let mut line = format!("{first:<20}");
            for m in &self.methods {
                let _ = write!(line, " {:>10}", m.method.name);
            }
            writeln!(f, "{line}")
        };
        writeln!(f)?;
        writeln!(
            f,
            "success@1 / success@{k} per layout, % of graspable tables (tables, graspable)"
        )?;
        head(f, "layout")?;
        for (i, l) in self.layouts.iter().enumerate() {
            let mut line = format!(
                "{:<20}",
                format!("{} ({}, {})", l.layout, l.tables, l.graspable)
            );
            for m in &self.methods {
                let r = &m.by_layout[i].rates;
                let _ = write!(
                    line,
                    " {:>10}",
                    format!("{}/{}", pct(&r.at_1), pct(&r.at_k))
                );
            }
            writeln!(f, "{line}")?;
        }
        writeln!(f)?;
        writeln!(
            f,
            "success@1 per object kind, single-object tables, % (graspable tables)"
        )?;
        head(f, "kind")?;
        if let Some(first) = self.methods.first() {
            for (i, kr) in first.by_kind.iter().enumerate() {
                let mut line = format!(
                    "{:<20}",
                    format!("{} ({})", kind_name(kr.kind), kr.rates.at_1.trials)
                );
                for m in &self.methods {
                    let _ = write!(line, " {:>10}", pct(&m.by_kind[i].rates.at_1));
                }
                writeln!(f, "{line}")?;
            }
        }
        writeln!(f)?;
        writeln!(f, "top-1 outcome on graspable tables (tables)")?;
        head(f, "outcome")?;
        if let Some(first) = self.methods.first() {
            for (i, r) in first.reasons.iter().enumerate() {
                if self.methods.iter().all(|m| m.reasons[i].tables == 0) {
                    continue;
                }
                let mut line = format!("{:<20}", r.reason);
                for m in &self.methods {
                    let _ = write!(line, " {:>10}", m.reasons[i].tables);
                }
                writeln!(f, "{line}")?;
            }
        }
        if let Some(first) = self.methods.first() {
            writeln!(f)?;
            writeln!(
                f,
                "{} tables without a grasp the oracle finds: no grasp returned (the right answer) / a top-1 grasp that held",
                first.ungraspable.tables
            )?;
            head(f, "")?;
            let mut line = format!("{:<20}", "abstained/held");
            for m in &self.methods {
                let _ = write!(
                    line,
                    " {:>10}",
                    format!("{}/{}", m.ungraspable.abstained, m.ungraspable.succeeded)
                );
            }
            writeln!(f, "{line}")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::Attempt;
    use topograsp_judge::{ParallelGrasp, Verdict};

    fn attempt(outcomes: &[Outcome], seconds: f64) -> Attempt {
        let grasp = ParallelGrasp::from_above([0.0, 0.0], 0.0, 0.05, 0.02);
        Attempt {
            grasps: vec![grasp; outcomes.len()],
            verdicts: outcomes
                .iter()
                .map(|&outcome| Verdict {
                    outcome,
                    object: Some(0),
                    other_object: None,
                    part: None,
                    contacts: None,
                    width_m: None,
                    depth_m: None,
                    com_offset_m: None,
                })
                .collect(),
            seconds,
        }
    }

    fn table(
        index: u64,
        layout: Layout,
        kind: Option<ObjectKind>,
        graspable: bool,
        a: Attempt,
    ) -> TableResult {
        TableResult {
            position: index as usize,
            index,
            layout,
            objects: if kind.is_some() { 1 } else { 3 },
            single_kind: kind,
            graspable,
            top1_kind: vec![kind],
            attempts: vec![a],
        }
    }

    #[test]
    fn rates_reasons_and_times_of_a_hand_built_run() {
        use Outcome::*;
        let run = BenchRun {
            tables: vec![
                table(
                    0,
                    Layout::Single,
                    Some(ObjectKind::Box),
                    true,
                    attempt(&[Success], 0.01),
                ),
                table(
                    1,
                    Layout::Single,
                    Some(ObjectKind::Can),
                    true,
                    attempt(&[OffCentre, Success], 0.02),
                ),
                table(2, Layout::Spread, None, true, attempt(&[], 0.03)),
                table(3, Layout::Heap, None, false, attempt(&[], 0.04)),
                table(4, Layout::Touching, None, false, attempt(&[Success], 0.05)),
            ],
            skipped: vec![(5, "bad file".into())],
        };
        let info = MethodInfo {
            name: "m".into(),
            description: "d".into(),
        };
        let s = Summary::of(&run, &[info], 2, Gripper::default());
        assert_eq!((s.tables, s.skipped, s.graspable), (5, 1, 3));
        let m = &s.methods[0];
        assert_eq!((m.all.at_1.successes, m.all.at_1.trials), (1, 3));
        assert_eq!((m.all.at_k.successes, m.all.at_k.trials), (2, 3));
        assert_eq!((m.singles.at_1.successes, m.singles.at_1.trials), (1, 2));
        assert_eq!((m.singles.at_k.successes, m.singles.at_k.trials), (2, 2));
        assert_eq!((m.clutter.at_1.successes, m.clutter.at_1.trials), (0, 1));
        let kinds: Vec<(ObjectKind, usize, usize)> = m
            .by_kind
            .iter()
            .map(|k| (k.kind, k.rates.at_1.successes, k.rates.at_1.trials))
            .collect();
        assert_eq!(kinds, [(ObjectKind::Box, 1, 1), (ObjectKind::Can, 0, 1)]);
        let count = |name: &str| m.reasons.iter().find(|r| r.reason == name).unwrap().tables;
        assert_eq!(
            (count("success"), count("off_centre"), count("no_grasp")),
            (1, 1, 1)
        );
        assert_eq!(m.reasons.len(), Outcome::ALL.len() + 1);
        assert_eq!(
            m.ungraspable,
            Ungraspable {
                tables: 2,
                abstained: 1,
                succeeded: 1
            }
        );
        // 10, 20, 30, 40, 50 ms: median 30, p90 46 (linear between order statistics)
        assert!((m.time.median_ms - 30.0).abs() < 1e-9);
        assert!((m.time.p90_ms - 46.0).abs() < 1e-9);
        assert!((m.time.max_ms - 50.0).abs() < 1e-9);
        let layouts: Vec<(Layout, usize, usize)> = s
            .layouts
            .iter()
            .map(|l| (l.layout, l.tables, l.graspable))
            .collect();
        assert_eq!(
            layouts,
            [
                (Layout::Single, 2, 2),
                (Layout::Spread, 1, 1),
                (Layout::Touching, 1, 0),
                (Layout::Heap, 1, 0)
            ]
        );
        let text = s.to_string();
        assert!(
            text.starts_with(
                "grasp success on 5 tables (3 with a grasp the oracle finds, 1 skipped); top-k = 2"
            ),
            "{text}"
        );
        assert!(text.contains("m          33.3 % (6.1-79.2) of 3"), "{text}");
        assert!(text.contains("abstained/held              1/1"), "{text}");
    }
}
