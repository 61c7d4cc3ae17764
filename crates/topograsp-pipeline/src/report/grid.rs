//! The report's parameter-grid section: one heat-map table per learner with a grid, feature
//! sets down, parameter sets across. Without `inner_cv` a cell is that set's run (accuracy,
//! F1 below); under `inner_cv` it is the set's mean inner-fold metric (averaged over the
//! outer folds), the set chosen in an outer fold marked with how often it was chosen.

use std::fmt::Write as _;

use super::{distinct, esc};
use crate::results::{Results, RunResult};

/// A cell's background: white for the table's lowest value to blue for its highest.
fn shade(v: f64, lo: f64, hi: f64) -> String {
    let t = if hi > lo { (v - lo) / (hi - lo) } else { 1.0 };
    let mix = |a: f64, b: f64| (a + (b - a) * t).round() as u8;
    format!(
        "#{:02x}{:02x}{:02x}",
        mix(255.0, 86.0),
        mix(255.0, 180.0),
        mix(255.0, 233.0)
    )
}

/// `[C=1,gamma=0.1]` of `svm-rbf[C=1,gamma=0.1]`.
fn values_of<'a>(set: &'a str, learner: &str) -> &'a str {
    set.strip_prefix(learner).unwrap_or(set)
}

fn heat_table(
    h: &mut String,
    columns: &[String],
    rows: &[(String, Vec<(f64, String)>)],
    corner: &str,
) {
    let values: Vec<f64> = rows
        .iter()
        .flat_map(|(_, c)| c.iter().map(|x| x.0))
        .filter(|v| v.is_finite())
        .collect();
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    h.push_str("<table class=\"grid\">\n<thead><tr>");
    let _ = write!(h, "<th class=\"l\">{}</th>", esc(corner));
    for c in columns {
        let _ = write!(h, "<th>{}</th>", esc(c));
    }
    h.push_str("</tr></thead>\n<tbody>\n");
    for (name, cells) in rows {
        let _ = write!(h, "<tr><td class=\"l\">{}</td>", esc(name));
        for (v, text) in cells {
            let _ = write!(
                h,
                "<td style=\"background:{}\">{text}</td>",
                shade(*v, lo, hi)
            );
        }
        h.push_str("</tr>\n");
    }
    h.push_str("</tbody>\n</table>\n");
}

/// The section (empty when no learner has a grid).
pub(super) fn section(results: &Results) -> String {
    let mut h = String::new();
    let grid_runs: Vec<&RunResult> = results
        .runs
        .iter()
        .filter(|r| r.grid_of.is_some())
        .collect();
    let cv_runs: Vec<&RunResult> = results
        .runs
        .iter()
        .filter(|r| r.inner_cv.is_some())
        .collect();
    if grid_runs.is_empty() && cv_runs.is_empty() {
        return h;
    }
    h.push_str("<h2>Parameter grids</h2>\n");
    for learner in distinct(grid_runs.iter().filter_map(|r| r.grid_of.as_deref())) {
        let runs: Vec<&&RunResult> = grid_runs
            .iter()
            .filter(|r| r.grid_of.as_deref() == Some(learner))
            .collect();
        let sets = distinct(runs.iter().map(|r| r.label.as_str()));
        let columns: Vec<String> = sets
            .iter()
            .map(|s| values_of(s, learner).to_string())
            .collect();
        let rows: Vec<(String, Vec<(f64, String)>)> =
            distinct(runs.iter().map(|r| r.feature_set.as_str()))
                .into_iter()
                .map(|fs| {
                    let cells = sets
                        .iter()
                        .map(
                            |s| match runs.iter().find(|r| r.feature_set == fs && r.label == *s) {
                                Some(r) => (
                                    r.scores.accuracy,
                                    format!(
                                        "{:.3}<br><small>F1 {:.3}</small>",
                                        r.scores.accuracy, r.scores.f1
                                    ),
                                ),
                                None => (f64::NAN, String::new()),
                            },
                        )
                        .collect();
                    (fs.to_string(), cells)
                })
                .collect();
        let _ = writeln!(
            h,
            "<h3>Parameter grid: {}</h3>\n<p>Each parameter set is a run of its own: accuracy on the test instances (F1 below); darker = higher.</p>",
            esc(learner)
        );
        heat_table(&mut h, &columns, &rows, "feature set");
    }
    for learner in distinct(cv_runs.iter().map(|r| r.label.as_str())) {
        let runs: Vec<&&RunResult> = cv_runs.iter().filter(|r| r.label == learner).collect();
        let icv = runs[0].inner_cv.as_ref().expect("filtered on inner_cv");
        let columns: Vec<String> = icv
            .sets
            .iter()
            .map(|s| values_of(s, learner).to_string())
            .collect();
        let rows: Vec<(String, Vec<(f64, String)>)> = runs
            .iter()
            .map(|r| {
                let c = r.inner_cv.as_ref().expect("filtered on inner_cv");
                let outer = c.scores.len().max(1) as f64;
                let cells = (0..c.sets.len())
                    .map(|i| {
                        let mean = c.scores.iter().map(|s| s[i]).sum::<f64>() / outer;
                        let times = c.chosen.iter().filter(|&&k| k == i).count();
                        let mark = if times > 0 {
                            format!("<br><b>chosen {times} / {}</b>", c.chosen.len())
                        } else {
                            String::new()
                        };
                        (mean, format!("{mean:.3}{mark}"))
                    })
                    .collect();
                (r.feature_set.clone(), cells)
            })
            .collect();
        let _ = writeln!(
            h,
            "<h3>Parameter grid: {}</h3>\n<p>Inner cross-validation ({} grouped folds of each outer fold's training rows): mean {} of each parameter set, averaged over the outer folds; the set chosen per outer fold is marked, and its model is the run's.</p>",
            esc(learner),
            icv.folds,
            esc(&icv.metric)
        );
        heat_table(&mut h, &columns, &rows, "feature set");
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shades_run_from_white_to_blue() {
        assert_eq!(shade(0.5, 0.5, 1.0), "#ffffff");
        assert_eq!(shade(1.0, 0.5, 1.0), "#56b4e9");
        assert_eq!(shade(0.7, 0.7, 0.7), "#56b4e9");
        assert_eq!(values_of("svm-rbf[C=1]", "svm-rbf"), "[C=1]");
    }
}
