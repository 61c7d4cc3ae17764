//! `report.html`: one self-contained page (inline CSS and SVG, no scripts, no links out), so it
//! opens offline and can be mailed as one file.
//!
//! Sections: the thesis-style results table (FD, #At, CLS, P, R, F1, A, AUROC, build and
//! prediction time, cost per window, confusion matrix; the best value of each metric column
//! underlined, as the thesis marks them), the best run and the planner pick with its rule and
//! model file, one ROC chart per learner with a curve per feature set and its AUROC in
//! the legend (thesis Figures A.1-A.6), accuracy and F1 bar charts across feature sets and
//! learners (Figures 4.12, 4.13), a heat-map table per learner with a parameter grid
//! (`grid`), with `[grasp_benchmark]` the grasp success of each run
//! (`grasps`: its table, a bar chart and patch AUROC against success@1), and McNemar p-values
//! of the best run against every other.

use std::fmt::Write as _;

use crate::results::{Results, RunResult};

mod grasps;
mod grid;
pub use grasps::spearman;

/// A categorical palette (colour-blind-friendly, Okabe-Ito, plus two greys).
const PALETTE: &[&str] = &[
    "#0072B2", "#E69F00", "#009E73", "#D55E00", "#CC79A7", "#56B4E9", "#F0E442", "#000000",
    "#999999", "#666666",
];

/// Escapes text for HTML and SVG.
pub fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&#39;"),
            c => o.push(c),
        }
    }
    o
}

fn colour(i: usize) -> &'static str {
    PALETTE[i % PALETTE.len()]
}

/// Distinct values in first-seen order.
fn distinct<'a>(it: impl Iterator<Item = &'a str>) -> Vec<&'a str> {
    let mut out: Vec<&str> = Vec::new();
    for s in it {
        if !out.contains(&s) {
            out.push(s);
        }
    }
    out
}

/// Renders the whole page.
pub fn render(results: &Results) -> String {
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    h.push_str("<title>topograsp experiment report</title>\n<style>\n");
    h.push_str(CSS);
    h.push_str("</style>\n</head>\n<body>\n");
    let _ = writeln!(h, "<h1>topograsp experiment report</h1>");
    let _ = writeln!(
        h,
        "<p class=\"meta\">{} {} &middot; entry point: {} &middot; {} runs &middot; training data: {} instances ({} positive, {} negative){}</p>",
        esc(&results.tool),
        esc(&results.version),
        esc(&results.from),
        results.runs.len(),
        results.train.instances,
        results.train.positives,
        results.train.negatives,
        match &results.test {
            Some(t) => format!(
                " &middot; test data: {} instances ({} positive, {} negative)",
                t.instances, t.positives, t.negatives
            ),
            None => String::new(),
        }
    );
    if let Some(r) = results.runs.first() {
        let _ = writeln!(
            h,
            "<p class=\"meta\">protocol: {} &middot; scaling: {}</p>",
            esc(&r.protocol),
            esc(&r.scale)
        );
    }
    h.push_str("<h2>Results</h2>\n");
    h.push_str(&table(&results.runs));
    h.push_str(&picks(results));
    h.push_str("<h2>ROC curves</h2>\n<div class=\"charts\">\n");
    let learners = distinct(results.runs.iter().map(|r| r.label.as_str()));
    for l in &learners {
        let runs: Vec<&RunResult> = results.runs.iter().filter(|r| r.label == *l).collect();
        h.push_str(&roc_chart(l, &runs));
    }
    h.push_str("</div>\n<h2>Accuracy and F1</h2>\n<div class=\"charts\">\n");
    h.push_str(&bar_chart("Accuracy", &results.runs, |r| r.scores.accuracy));
    h.push_str(&bar_chart("F1", &results.runs, |r| r.scores.f1));
    h.push_str("</div>\n");
    h.push_str(&grid::section(results));
    h.push_str(&grasps::section(results));
    h.push_str("<h2>McNemar's test against the best run</h2>\n");
    match &results.mcnemar {
        Some(m) if !m.rows.is_empty() => {
            let _ = writeln!(
                h,
                "<p>Best run: <b>{}</b> (highest accuracy). Exact two-sided McNemar test on the same test instances; \
                 b = right only by the best run, c = right only by the other; p &lt; 0.05 marked.</p>",
                esc(&m.best)
            );
            h.push_str("<table class=\"mcnemar\">\n<thead><tr><th class=\"l\">run</th><th>b</th><th>c</th><th>p-value</th></tr></thead>\n<tbody>\n");
            for row in &m.rows {
                let sig = if row.p_value < 0.05 {
                    " class=\"sig\""
                } else {
                    ""
                };
                let _ = writeln!(
                    h,
                    "<tr><td class=\"l\">{}</td><td>{}</td><td>{}</td><td{sig}>{}</td></tr>",
                    esc(&row.other),
                    row.best_only_right,
                    row.other_only_right,
                    fmt_p(row.p_value)
                );
            }
            h.push_str("</tbody>\n</table>\n");
        }
        _ => h.push_str("<p>Only one run: nothing to compare.</p>\n"),
    }
    let _ = writeln!(
        h,
        "<p class=\"meta\">Total time {:.1} s. Positive class: the grasp succeeds. Confusion matrix [[TN, FP], [FN, TP]] (rows = truth, negatives first).</p>",
        results.total_seconds
    );
    h.push_str("</body>\n</html>\n");
    h
}

/// The report's plots as standalone SVG, for other front ends (the web page's result board).
///
/// `roc:LEARNER` (that learner's curves across feature sets), `roc-run:RUN ID` (one run's
/// curve), `accuracy` or `f1` (bars by feature set and learner); `None` for an unknown plot or
/// a learner or run that is not in `results`.
pub fn plot_svg(results: &Results, plot: &str) -> Option<String> {
    if let Some(learner) = plot.strip_prefix("roc:") {
        let runs: Vec<&RunResult> = results.runs.iter().filter(|r| r.label == learner).collect();
        return (!runs.is_empty()).then(|| roc_chart(learner, &runs));
    }
    if let Some(id) = plot.strip_prefix("roc-run:") {
        let run = results.runs.iter().find(|r| r.id == id)?;
        return Some(roc_chart(&run.id, &[run]));
    }
    match plot {
        "accuracy" => Some(bar_chart("Accuracy", &results.runs, |r| r.scores.accuracy)),
        "f1" => Some(bar_chart("F1", &results.runs, |r| r.scores.f1)),
        _ => None,
    }
}

/// The names [`plot_svg`] draws for `results`: `accuracy`, `f1`, then `roc:LEARNER` per
/// learner label in matrix order.
pub fn plot_names(results: &Results) -> Vec<String> {
    let mut names = vec!["accuracy".to_string(), "f1".to_string()];
    for l in distinct(results.runs.iter().map(|r| r.label.as_str())) {
        names.push(format!("roc:{l}"));
    }
    names
}

/// The best run and the planner pick, with the pick's rule.
fn picks(results: &Results) -> String {
    let mut h = String::from("<p class=\"pick\">");
    if let Some(m) = &results.mcnemar {
        let _ = write!(
            h,
            "Best run: <b>{}</b> (highest accuracy, then F1, then AUROC). ",
            esc(&m.best)
        );
    }
    match &results.planner_pick {
        Some(p) => {
            let _ = write!(
                h,
                "Planner pick: <b>{}</b> (AUROC {:.3}, F1 {:.3}, {} per window)",
                esc(&p.run),
                p.auroc,
                p.f1,
                crate::results::fmt_duration(p.cost_per_window_seconds)
            );
            match &p.model_file {
                Some(f) => {
                    let _ = write!(
                        h,
                        ", its model saved as <code>{}</code> for <code>topograsp grasp --model</code>.",
                        esc(f)
                    );
                }
                None => h.push_str(
                    "; no model file saved, since this protocol trains one model per fold.",
                ),
            }
            let _ = write!(h, " The rule: {}.", esc(&p.rule));
            if p.f1_relaxed {
                h.push_str(
                    " No run was within both tolerances here, so the F1 reference is the best F1 \
                     among the runs within the AUROC tolerance.",
                );
            }
        }
        None => h.push_str(
            "Planner pick: none (no run has a finite AUROC and F1 and a known cost per window).",
        ),
    }
    h.push_str("</p>\n");
    h
}

fn fmt_p(p: f64) -> String {
    if p < 1e-4 {
        format!("{p:.2e}")
    } else {
        format!("{p:.4}")
    }
}

const CSS: &str = "body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;margin:2em;color:#222;max-width:1400px}
h1{font-size:1.6em}h2{font-size:1.25em;margin-top:1.6em;border-bottom:1px solid #ccc}
table{border-collapse:collapse;font-size:0.9em}th,td{padding:0.25em 0.6em;border-bottom:1px solid #e4e4e4;text-align:right}
th{background:#f3f3f3}td.l,th.l{text-align:left}.best{text-decoration:underline;font-weight:bold}
td.cm{font-family:monospace;white-space:pre;text-align:left}.sig{color:#b00;font-weight:bold}
.meta{color:#555;font-size:0.9em}.charts{display:flex;flex-wrap:wrap;gap:1em}
svg{background:#fff;border:1px solid #ddd}svg text{font-family:system-ui,sans-serif}
";

fn table(runs: &[RunResult]) -> String {
    let metric = |r: &RunResult, k: usize| match k {
        0 => r.scores.precision,
        1 => r.scores.recall,
        2 => r.scores.f1,
        3 => r.scores.accuracy,
        _ => r.scores.auroc.unwrap_or(f64::NAN),
    };
    let best: Vec<f64> = (0..5)
        .map(|k| {
            runs.iter()
                .map(|r| metric(r, k))
                .fold(f64::NEG_INFINITY, f64::max)
        })
        .collect();
    let mut h = String::from(
        "<table class=\"results\">\n<thead><tr><th class=\"l\">FD</th><th>#At</th><th class=\"l\">CLS</th>\
         <th>P</th><th>R</th><th>F1</th><th>A</th><th>AUROC</th><th>build (s)</th><th>prediction (s)</th><th>per window (&micro;s)</th>\
         <th class=\"l\">confusion [[TN, FP], [FN, TP]]</th></tr></thead>\n<tbody>\n",
    );
    for r in runs {
        let _ = write!(
            h,
            "<tr><td class=\"l\">{}</td><td>{}</td><td class=\"l\">{}</td>",
            esc(&r.feature_set),
            r.n_features,
            esc(&r.label)
        );
        for k in 0..5 {
            let v = metric(r, k);
            let cls = if v == best[k] { " class=\"best\"" } else { "" };
            if v.is_nan() {
                let _ = write!(h, "<td>n/a</td>");
            } else {
                let _ = write!(h, "<td{cls}>{v:.3}</td>");
            }
        }
        let c = r.scores.confusion_matrix;
        let cost = crate::results::window_cost_seconds(r)
            .map_or_else(|| "n/a".to_string(), |s| format!("{:.2}", s * 1e6));
        let _ = writeln!(
            h,
            "<td>{:.3}</td><td>{:.3}</td><td>{cost}</td><td class=\"cm\">[[{}, {}], [{}, {}]]</td></tr>",
            r.build_seconds, r.predict_seconds, c[0][0], c[0][1], c[1][0], c[1][1]
        );
    }
    h.push_str("</tbody>\n</table>\n");
    h
}

const W: f64 = 480.0;
const H: f64 = 380.0;
const ML: f64 = 50.0;
const MT: f64 = 30.0;
const PW: f64 = 230.0;
const PH: f64 = 300.0;

fn roc_chart(learner: &str, runs: &[&RunResult]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"roc\" width=\"{W}\" height=\"{H}\" viewBox=\"0 0 {W} {H}\" role=\"img\">"
    );
    let _ = writeln!(
        s,
        "<title>ROC curves of {}</title>\n<text x=\"{}\" y=\"18\" font-size=\"14\" text-anchor=\"middle\">ROC: {}</text>",
        esc(learner),
        ML + PW / 2.0,
        esc(learner)
    );
    s.push_str(&axes(
        1.0,
        "false positive rate",
        "true positive rate",
        true,
    ));
    // chance diagonal
    let _ = writeln!(
        s,
        "<line x1=\"{ML}\" y1=\"{}\" x2=\"{}\" y2=\"{MT}\" stroke=\"#bbb\" stroke-dasharray=\"4 3\"/>",
        MT + PH,
        ML + PW
    );
    for (i, r) in runs.iter().enumerate() {
        let mut pts = String::new();
        for p in &r.roc {
            let x = ML + p[0].clamp(0.0, 1.0) * PW;
            let y = MT + PH - p[1].clamp(0.0, 1.0) * PH;
            let _ = write!(pts, "{x:.1},{y:.1} ");
        }
        let _ = writeln!(
            s,
            "<polyline class=\"curve\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.6\" points=\"{}\"><title>{}</title></polyline>",
            colour(i),
            pts.trim_end(),
            esc(&r.feature_set)
        );
        let ly = MT + 8.0 + 18.0 * i as f64;
        let lx = ML + PW + 12.0;
        let _ = writeln!(
            s,
            "<rect x=\"{lx}\" y=\"{}\" width=\"12\" height=\"4\" fill=\"{}\"/><text class=\"legend\" x=\"{}\" y=\"{}\" font-size=\"11\">{} (AUROC {})</text>",
            ly - 4.0,
            colour(i),
            lx + 16.0,
            ly,
            esc(&r.feature_set),
            r.scores
                .auroc
                .map_or_else(|| "n/a".to_string(), |a| format!("{a:.3}"))
        );
    }
    s.push_str("</svg>\n");
    s
}

/// Axes of the plot area with ticks 0, 0.2, ..., `max`.
fn axes(max: f64, xlabel: &str, ylabel: &str, xticks: bool) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<rect x=\"{ML}\" y=\"{MT}\" width=\"{PW}\" height=\"{PH}\" fill=\"none\" stroke=\"#444\"/>"
    );
    for k in 0..=5 {
        let f = k as f64 / 5.0;
        let y = MT + PH - f * PH;
        let _ = writeln!(
            s,
            "<line x1=\"{}\" y1=\"{y:.1}\" x2=\"{ML}\" y2=\"{y:.1}\" stroke=\"#444\"/><text x=\"{}\" y=\"{:.1}\" font-size=\"10\" text-anchor=\"end\">{:.1}</text>",
            ML - 4.0,
            ML - 6.0,
            y + 3.0,
            f * max
        );
        if xticks {
            let x = ML + f * PW;
            let _ = writeln!(
                s,
                "<line x1=\"{x:.1}\" y1=\"{}\" x2=\"{x:.1}\" y2=\"{}\" stroke=\"#444\"/><text x=\"{x:.1}\" y=\"{}\" font-size=\"10\" text-anchor=\"middle\">{f:.1}</text>",
                MT + PH,
                MT + PH + 4.0,
                MT + PH + 15.0
            );
        }
    }
    let _ = writeln!(
        s,
        "<text x=\"{}\" y=\"{}\" font-size=\"11\" text-anchor=\"middle\">{}</text>",
        ML + PW / 2.0,
        MT + PH + 32.0,
        esc(xlabel)
    );
    let _ = writeln!(
        s,
        "<text x=\"14\" y=\"{}\" font-size=\"11\" text-anchor=\"middle\" transform=\"rotate(-90 14 {})\">{}</text>",
        MT + PH / 2.0,
        MT + PH / 2.0,
        esc(ylabel)
    );
    s
}

fn bar_chart(title: &str, runs: &[RunResult], value: impl Fn(&RunResult) -> f64) -> String {
    let sets = distinct(runs.iter().map(|r| r.feature_set.as_str()));
    let learners = distinct(runs.iter().map(|r| r.label.as_str()));
    let group_w = (60.0f64).max(14.0 * learners.len() as f64 + 16.0);
    let pw = group_w * sets.len() as f64;
    let legend_w = 130.0;
    let w = ML + pw + legend_w + 10.0;
    let h = MT + PH + 50.0;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"bars\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" role=\"img\">"
    );
    let _ = writeln!(
        s,
        "<title>{} by feature set and learner</title>\n<text x=\"{}\" y=\"18\" font-size=\"14\" text-anchor=\"middle\">{} by feature set and learner</text>",
        esc(title),
        ML + pw / 2.0,
        esc(title)
    );
    let _ = writeln!(
        s,
        "<rect x=\"{ML}\" y=\"{MT}\" width=\"{pw}\" height=\"{PH}\" fill=\"none\" stroke=\"#444\"/>"
    );
    for k in 0..=5 {
        let f = k as f64 / 5.0;
        let y = MT + PH - f * PH;
        let _ = writeln!(
            s,
            "<line x1=\"{ML}\" y1=\"{y:.1}\" x2=\"{}\" y2=\"{y:.1}\" stroke=\"#eee\"/><text x=\"{}\" y=\"{:.1}\" font-size=\"10\" text-anchor=\"end\">{f:.1}</text>",
            ML + pw,
            ML - 6.0,
            y + 3.0
        );
    }
    let bw = (group_w - 16.0) / learners.len().max(1) as f64;
    for (g, set) in sets.iter().enumerate() {
        let gx = ML + g as f64 * group_w + 8.0;
        for (li, l) in learners.iter().enumerate() {
            let Some(r) = runs.iter().find(|r| r.feature_set == *set && r.label == *l) else {
                continue;
            };
            let v = value(r).clamp(0.0, 1.0);
            let bh = v * PH;
            let _ = writeln!(
                s,
                "<rect class=\"bar\" x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{bh:.1}\" fill=\"{}\"><title>{} / {}: {v:.3}</title></rect>",
                gx + li as f64 * bw,
                MT + PH - bh,
                (bw - 1.0).max(1.0),
                colour(li),
                esc(set),
                esc(l)
            );
        }
        let _ = writeln!(
            s,
            "<text x=\"{:.1}\" y=\"{}\" font-size=\"11\" text-anchor=\"middle\">{}</text>",
            ML + (g as f64 + 0.5) * group_w,
            MT + PH + 16.0,
            esc(set)
        );
    }
    for (li, l) in learners.iter().enumerate() {
        let lx = ML + pw + 12.0;
        let ly = MT + 10.0 + 18.0 * li as f64;
        let _ = writeln!(
            s,
            "<rect x=\"{lx}\" y=\"{}\" width=\"10\" height=\"10\" fill=\"{}\"/><text class=\"legend\" x=\"{}\" y=\"{}\" font-size=\"11\">{}</text>",
            ly - 9.0,
            colour(li),
            lx + 14.0,
            ly,
            esc(l)
        );
    }
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::results::tests::sample;

    #[test]
    fn escapes_markup() {
        assert_eq!(esc("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
    }

    #[test]
    fn page_is_self_contained_and_has_every_section() {
        let html = render(&sample());
        assert!(html.starts_with("<!DOCTYPE html>"));
        assert!(html.trim_end().ends_with("</html>"));
        // nothing fetched from outside
        for bad in ["<script", "src=", "href=", "@import", "url("] {
            assert!(!html.contains(bad), "found {bad}");
        }
        // one ROC chart per learner, two bar charts
        assert_eq!(html.matches("<svg").count(), 2 + 2);
        assert_eq!(html.matches("</svg>").count(), 4);
        assert_eq!(html.matches("class=\"roc\"").count(), 2);
        assert_eq!(html.matches("class=\"bars\"").count(), 2);
        assert!(html.contains("HAF (AUROC 0.750)"));
        // a bar per run per chart
        assert_eq!(html.matches("class=\"bar\"").count(), 4);
        // the table: the best accuracy underlined once, confusion matrix shown, names escaped
        assert!(html.contains("<td class=\"best\">0.700</td>"));
        assert!(html.contains("[[20, 4], [12, 4]]"));
        assert!(html.contains("CF, &quot;x&quot;"));
        assert!(!html.contains("CF, \"x\""));
        assert!(html.contains("<td>5</td><td>1</td><td>0.2188</td>"));
        // the best run and the planner pick with its rule and model file;
        // cost per window = (0.125 + 0.25) / 40 s = 9.375 ms
        assert!(html.contains("Best run: <b>CF/tree</b>"));
        assert!(html.contains(
            "Planner pick: <b>HAF/knn</b> (AUROC 0.750, F1 0.333, 9.4 ms per window), \
             its model saved as <code>planner-model.tgm</code>"
        ));
        assert!(html.contains("The rule: among the runs whose AUROC is within 0.01"));
        assert_eq!(html.matches("<td>9375.00</td>").count(), 2);
    }

    #[test]
    fn tags_balance() {
        let html = render(&sample());
        for tag in [
            "table", "tr", "svg", "text", "title", "polyline", "thead", "tbody", "p", "h2",
        ] {
            let open = html.matches(&format!("<{tag}>")).count()
                + html.matches(&format!("<{tag} ")).count();
            let close = html.matches(&format!("</{tag}>")).count();
            assert_eq!(open, close, "<{tag}>");
        }
    }

    #[test]
    fn roc_points_map_into_the_plot_area() {
        let html = render(&sample());
        // (0,0) -> bottom-left corner, (1,1) -> top-right corner
        assert!(html.contains(&format!("points=\"{:.1},{:.1} ", ML, MT + PH)));
        assert!(html.contains(&format!(" {:.1},{:.1}\"", ML + PW, MT)));
    }

    #[test]
    fn plots_by_name_for_other_front_ends() {
        let r = sample();
        assert_eq!(plot_names(&r), ["accuracy", "f1", "roc:knn", "roc:tree"]);
        for name in plot_names(&r) {
            let svg = plot_svg(&r, &name).unwrap();
            assert!(
                svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
                "{name}"
            );
        }
        let one = plot_svg(&r, "roc-run:HAF/knn").unwrap();
        assert_eq!(one.matches("<polyline").count(), 1);
        assert_eq!(plot_svg(&r, "roc:forest"), None);
        assert_eq!(plot_svg(&r, "roc-run:nope"), None);
        assert_eq!(plot_svg(&r, "pie"), None);
    }
}
