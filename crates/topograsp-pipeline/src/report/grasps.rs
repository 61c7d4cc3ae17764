//! The report's grasp-success section (`[grasp_benchmark]`): does the best patch classifier
//! make the best planner? A table of each benchmarked run's success@1 / success@k with Wilson
//! intervals beside its patch AUROC and F1, a bar chart of success@1 per run, and a scatter
//! plot of patch AUROC against success@1 across the runs with Spearman's rank correlation.

use std::fmt::Write as _;

use super::{bar_chart, colour, distinct, esc, MT, PH};
use crate::results::{pct_interval, Results, RunResult};

/// Spearman's rank correlation of paired values (ties get their average rank); `None` for
/// fewer than 3 pairs or when either side is constant. Hand-written: ranks and a Pearson
/// coefficient are a dozen lines, no statistics crate is in the tree.
pub fn spearman(pairs: &[(f64, f64)]) -> Option<f64> {
    if pairs.len() < 3 {
        return None;
    }
    let ranks = |v: Vec<f64>| -> Vec<f64> {
        let mut idx: Vec<usize> = (0..v.len()).collect();
        idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
        let mut r = vec![0.0; v.len()];
        let mut i = 0;
        while i < idx.len() {
            let mut j = i;
            while j + 1 < idx.len() && v[idx[j + 1]] == v[idx[i]] {
                j += 1;
            }
            let avg = (i + j) as f64 / 2.0 + 1.0;
            for &k in &idx[i..=j] {
                r[k] = avg;
            }
            i = j + 1;
        }
        r
    };
    let x = ranks(pairs.iter().map(|p| p.0).collect());
    let y = ranks(pairs.iter().map(|p| p.1).collect());
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(&y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    (sxx > 0.0 && syy > 0.0).then(|| sxy / (sxx * syy).sqrt())
}

/// (AUROC, success@1) of the benchmarked runs with an AUROC.
fn auroc_pairs(runs: &[&RunResult]) -> Vec<(f64, f64)> {
    runs.iter()
        .filter_map(|r| Some((r.scores.auroc?, r.grasps.as_ref()?.all.at_1.rate)))
        .collect()
}

fn rho_text(rho: Option<f64>) -> String {
    rho.map_or_else(|| "-".to_string(), |r| format!("{r:.2}"))
}

/// The section, or an empty string when no run was benchmarked.
pub(super) fn section(results: &Results) -> String {
    let runs: Vec<&RunResult> = results.runs.iter().filter(|r| r.grasps.is_some()).collect();
    let Some(first) = runs.first().and_then(|r| r.grasps.as_ref()) else {
        return String::new();
    };
    let mut h = String::from("<h2>Grasp success on simulated tables</h2>\n");
    let rho_auroc = spearman(&auroc_pairs(&runs));
    let f1_pairs: Vec<(f64, f64)> = runs
        .iter()
        .filter_map(|r| Some((r.scores.f1, r.grasps.as_ref()?.all.at_1.rate)))
        .collect();
    let rho_f1 = spearman(&f1_pairs);
    let _ = writeln!(
        h,
        "<p>Each run's model plans on {} simulated tables ({} of them hold a grasp the judge's \
         oracle finds; the rates are over those), and the judge decides its top-1 and top-{} \
         grasps on the exact geometry (docs/benchmark.md). Spearman's rank correlation across \
         the {} runs: patch AUROC vs success@1 <b>{}</b>, patch F1 vs success@1 <b>{}</b>.{}</p>",
        first.tables,
        first.graspable,
        first.top_k,
        runs.len(),
        rho_text(rho_auroc),
        rho_text(rho_f1),
        match &results.grasp_heuristic {
            Some(g) => format!(
                " The model-free geometric heuristic on the same tables: success@1 {}.",
                esc(&g.at_1_text())
            ),
            None => String::new(),
        }
    );
    h.push_str(
        "<table class=\"grasps\" style=\"white-space:nowrap\">\n<thead><tr><th class=\"l\">run</th><th>AUROC</th><th>F1</th>\
         <th>success@1 (95 % CI)</th><th>success@k</th><th>singles@1</th><th>clutter@1</th>\
         <th class=\"l\">top-1 failures</th><th>plan ms</th></tr></thead>\n<tbody>\n",
    );
    for r in &runs {
        let g = r.grasps.as_ref().expect("filtered");
        let mut fails: Vec<_> = g.reasons.iter().filter(|x| x.reason != "success").collect();
        fails.sort_by_key(|x| std::cmp::Reverse(x.tables));
        let fails: Vec<String> = fails
            .iter()
            .take(3)
            .map(|x| format!("{} {}", x.reason, x.tables))
            .collect();
        let _ = writeln!(
            h,
            "<tr><td class=\"l\">{}</td><td>{}</td><td>{:.3}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"l\">{}</td><td>{:.0}</td></tr>",
            esc(&r.id),
            r.scores.auroc.map_or_else(|| "-".into(), |a| format!("{a:.3}")),
            r.scores.f1,
            esc(&pct_interval(&g.all.at_1)),
            esc(&pct_interval(&g.all.at_k)),
            esc(&pct_interval(&g.singles.at_1)),
            esc(&pct_interval(&g.clutter.at_1)),
            esc(&fails.join(", ")),
            1e3 * g.plan_median_seconds
        );
    }
    h.push_str("</tbody>\n</table>\n<div class=\"charts\">\n");
    let owned: Vec<RunResult> = runs.iter().map(|r| (*r).clone()).collect();
    h.push_str(&bar_chart("Grasp success@1", &owned, |r| {
        r.grasps.as_ref().map_or(0.0, |g| g.all.at_1.rate)
    }));
    h.push_str(&scatter(&runs, rho_auroc));
    h.push_str("</div>\n");
    h
}

/// Patch AUROC (x) against success@1 (y), one dot per run coloured by learner.
fn scatter(runs: &[&RunResult], rho: Option<f64>) -> String {
    const ML: f64 = super::ML;
    const PW: f64 = 300.0;
    let pairs = auroc_pairs(runs);
    let (lo, hi) = pairs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.0), b.max(p.0))
        });
    // x from the tenth below the lowest AUROC to the tenth above the highest
    let (x0, x1) = if lo.is_finite() {
        let x0 = (lo * 10.0).floor() / 10.0;
        let x1 = ((hi * 10.0).ceil() / 10.0).max(x0 + 0.1);
        (x0, x1)
    } else {
        (0.0, 1.0)
    };
    let learners = distinct(runs.iter().map(|r| r.label.as_str()));
    let w = ML + PW + 140.0;
    let h = MT + PH + 50.0;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"scatter\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" role=\"img\">"
    );
    let _ = writeln!(
        s,
        "<title>Patch AUROC vs grasp success@1</title>\n<text x=\"{}\" y=\"18\" font-size=\"14\" text-anchor=\"middle\">Patch AUROC vs success@1 (Spearman {})</text>",
        ML + PW / 2.0,
        rho_text(rho)
    );
    let _ = writeln!(
        s,
        "<rect x=\"{ML}\" y=\"{MT}\" width=\"{PW}\" height=\"{PH}\" fill=\"none\" stroke=\"#444\"/>"
    );
    for k in 0..=5 {
        let f = k as f64 / 5.0;
        let y = MT + PH - f * PH;
        let _ = writeln!(
            s,
            "<line x1=\"{ML}\" y1=\"{y:.1}\" x2=\"{}\" y2=\"{y:.1}\" stroke=\"#eee\"/><text x=\"{}\" y=\"{:.1}\" font-size=\"10\" text-anchor=\"end\">{f:.1}</text>",
            ML + PW,
            ML - 6.0,
            y + 3.0
        );
    }
    let _ = writeln!(
        s,
        "<text x=\"{}\" y=\"{}\" font-size=\"11\" text-anchor=\"middle\">patch AUROC</text>\n<text x=\"14\" y=\"{}\" font-size=\"11\" text-anchor=\"middle\" transform=\"rotate(-90 14 {})\">success@1</text>",
        ML + PW / 2.0,
        MT + PH + 32.0,
        MT + PH / 2.0,
        MT + PH / 2.0
    );
    let steps = ((x1 - x0) * 10.0).round() as usize;
    for k in 0..=steps {
        let v = x0 + k as f64 / 10.0;
        let x = ML + (v - x0) / (x1 - x0) * PW;
        let _ = writeln!(
            s,
            "<line x1=\"{x:.1}\" y1=\"{}\" x2=\"{x:.1}\" y2=\"{}\" stroke=\"#444\"/><text x=\"{x:.1}\" y=\"{}\" font-size=\"10\" text-anchor=\"middle\">{v:.1}</text>",
            MT + PH,
            MT + PH + 4.0,
            MT + PH + 15.0
        );
    }
    for r in runs {
        let (Some(a), Some(g)) = (r.scores.auroc, r.grasps.as_ref()) else {
            continue;
        };
        let li = learners.iter().position(|l| *l == r.label).unwrap_or(0);
        let x = ML + (a - x0) / (x1 - x0) * PW;
        let y = MT + PH - g.all.at_1.rate.clamp(0.0, 1.0) * PH;
        let _ = writeln!(
            s,
            "<circle class=\"dot\" cx=\"{x:.1}\" cy=\"{y:.1}\" r=\"4\" fill=\"{}\"><title>{}: AUROC {a:.3}, success@1 {:.3}</title></circle>",
            colour(li),
            esc(&r.id),
            g.all.at_1.rate
        );
    }
    for (li, l) in learners.iter().enumerate() {
        let lx = ML + PW + 12.0;
        let ly = MT + 10.0 + 18.0 * li as f64;
        let _ = writeln!(
            s,
            "<circle cx=\"{}\" cy=\"{}\" r=\"4\" fill=\"{}\"/><text class=\"legend\" x=\"{}\" y=\"{ly}\" font-size=\"11\">{}</text>",
            lx + 5.0,
            ly - 4.0,
            colour(li),
            lx + 14.0,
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
    use crate::results::{GraspSuccess, Rate, Rates};

    #[test]
    fn spearman_by_hand() {
        // perfectly monotone, increasing and decreasing
        let up = [(1.0, 10.0), (2.0, 20.0), (3.0, 25.0), (4.0, 90.0)];
        assert_eq!(spearman(&up), Some(1.0));
        let down: Vec<(f64, f64)> = up.iter().map(|p| (p.0, -p.1)).collect();
        assert_eq!(spearman(&down), Some(-1.0));
        // x ranks 1 2 3, y ranks 1 3 2: rho = 1 - 6 * 2 / (3 * 8) = 0.5
        let r = spearman(&[(0.1, 0.1), (0.2, 0.9), (0.3, 0.5)]).unwrap();
        assert!((r - 0.5).abs() < 1e-12, "{r}");
        // ties: x ranks 1.5 1.5 3, y ranks 1 2 3: Pearson of those = sqrt(3)/2
        let r = spearman(&[(0.5, 1.0), (0.5, 2.0), (0.9, 3.0)]).unwrap();
        assert!((r - 3f64.sqrt() / 2.0).abs() < 1e-12, "{r}");
        assert_eq!(spearman(&[(1.0, 1.0), (2.0, 2.0)]), None);
        assert_eq!(spearman(&[(1.0, 1.0), (1.0, 2.0), (1.0, 3.0)]), None);
    }

    fn success(rate_of_8: usize) -> GraspSuccess {
        let r = Rates {
            at_1: Rate::new(rate_of_8, 8),
            at_k: Rate::new(8, 8),
        };
        GraspSuccess {
            tables: 10,
            graspable: 8,
            top_k: 5,
            all: r.clone(),
            singles: r.clone(),
            clutter: r,
            reasons: vec![],
            plan_median_seconds: 0.02,
            plan_p90_seconds: 0.03,
            key: "g".into(),
        }
    }

    #[test]
    fn the_section_shows_each_benchmarked_run_and_the_correlation() {
        let mut r = sample();
        assert_eq!(section(&r), "");
        r.runs[0].scores.auroc = Some(0.7);
        r.runs[1].scores.auroc = Some(0.9);
        r.runs[0].grasps = Some(success(2));
        r.runs[1].grasps = Some(success(6));
        let mut third = r.runs[0].clone();
        third.id = "BCF/forest".into();
        third.feature_set = "BCF".into();
        third.scores.auroc = Some(0.8);
        third.grasps = Some(success(4));
        r.runs.push(third);
        let h = section(&r);
        // AUROC 0.7 0.9 0.8 against 2/8 6/8 4/8: the same order, rho = 1
        assert!(h.contains("patch AUROC vs success@1 <b>1.00</b>"), "{h}");
        assert!(h.contains("Patch AUROC vs success@1 (Spearman 1.00)"));
        assert_eq!(h.matches("class=\"dot\"").count(), 3);
        assert_eq!(h.matches("class=\"bar\"").count(), 3);
        // 6 of 8: 75.0 %, Wilson 40.9-92.9
        assert!(h.contains("<td>75.0 % (40.9-92.9)</td>"), "{h}");
        // the x axis spans the tenths around the AUROCs: 0.7 .. 0.9
        let x_tick = |v: &str| format!("text-anchor=\"middle\">{v}</text>");
        assert!(h.contains(&x_tick("0.7")) && h.contains(&x_tick("0.9")));
        assert!(!h.contains(&x_tick("0.6")) && !h.contains(&x_tick("1.0")));
    }
}
