//! What both searches share once every window is scored: the grasp types, the evaluation grid
//! (the kernel over neighbouring windows), the ranking with haf_grasping's tie-break and the
//! non-maximum suppression that picks the distinct grasps. The default search
//! ([`crate::search`]) and haf_grasping's ([`crate::compat`]) each score their rolls their own
//! way and hand the scores here.

use serde::Serialize;
use topograsp_features::WINDOW;
use topograsp_grid::HeightGrid;

use crate::{Evaluation, PlannerConfig};

/// One grasp, in the input frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Grasp {
    /// The two finger contact points, metres (first on the -x side of the grasp frame).
    pub finger_points: [[f64; 3]; 2],
    /// Their midpoint, the grasp point, metres.
    pub center: [f64; 3],
    /// The approach vector (unit length).
    pub approach: [f64; 3],
    /// The gripper roll, degrees (0..180).
    pub roll_deg: f64,
    /// Distance between the finger points, metres.
    pub opening_m: f64,
    /// The evaluation value (see [`Evaluation`]).
    pub score: f64,
    /// Where it came from in the search: roll index and the window's top-left cell.
    #[serde(skip)]
    pub cell: GraspCell,
}

/// A position in the search: roll index, window top-left row and column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct GraspCell {
    /// Index into [`PlannerConfig::rolls_rad`].
    pub roll: usize,
    /// Window top row.
    pub top: usize,
    /// Window left column.
    pub left: usize,
}

/// The result of one search.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspSearch {
    /// Grasps, best first (at most `top_n`, all above `min_score`).
    pub grasps: Vec<Grasp>,
    /// Windows scored by the model, over all rolls.
    pub windows_scored: usize,
    /// Rolls searched.
    pub rolls: usize,
    /// Cells per side of each roll's grid.
    pub grid_side: usize,
}

/// Per-roll answers: the decision value of every window (`NaN` = not scored).
pub(crate) struct RollScores {
    pub(crate) grid: HeightGrid,
    pub(crate) n_win: usize,
    pub(crate) scores: Vec<f64>,
    pub(crate) scored: usize,
}

/// The best position (haf_grasping's tie-break) and the next distinct ones: `evals` of
/// the rolls `rolls_rad` (their windows), `grasp` the grasp of a position (`None`: passed
/// over).
pub(crate) fn select(
    cfg: &PlannerConfig,
    rs: &[RollScores],
    evals: &[Vec<f64>],
    rolls_rad: &[f64],
    mut grasp: impl FnMut(GraspCell, f64) -> Option<Grasp>,
) -> Vec<Grasp> {
    let n_win = rs.first().map_or(0, |r| r.n_win);
    let ranked = rank(evals, n_win, cfg);
    // Non-maximum suppression, best first: a candidate is kept when both its window centre
    // and its fitted grasp's centre are at least `nms_distance_m` from those of every grasp
    // kept (two windows a few cells apart along the closing line can fit the same fingers).
    // The window test comes first, so only a bounded number of grasps is fitted.
    let mut grasps: Vec<Grasp> = Vec::new();
    let mut kept_windows: Vec<(f64, f64)> = Vec::new();
    let d = cfg.nms_distance_m - 1e-12;
    for (cell, score) in ranked {
        if grasps.len() >= cfg.top_n {
            break;
        }
        let w = window_centre_xy(&cell, n_win, cfg.resolution_m, rolls_rad[cell.roll]);
        if kept_windows
            .iter()
            .any(|q| (w.0 - q.0).hypot(w.1 - q.1) < d)
        {
            continue;
        }
        let Some(g) = grasp(cell, score) else {
            continue;
        };
        if grasps.iter().any(|o| dist3(o.center, g.center) < d) {
            continue;
        }
        kept_windows.push(w);
        grasps.push(g);
    }
    grasps
}

/// The value an unscored neighbour counts with: -1 for votes; for scores the lowest decision
/// value of the search (at most 0), or -1 when nothing was scored.
pub(crate) fn missing_value(rs: &[RollScores], cfg: &PlannerConfig) -> f64 {
    match cfg.evaluation {
        Evaluation::Votes => -1.0,
        Evaluation::Scores => {
            let lowest = rs
                .iter()
                .flat_map(|r| r.scores.iter().copied().filter(|v| !v.is_nan()))
                .fold(f64::INFINITY, f64::min);
            if lowest.is_finite() {
                lowest.min(0.0)
            } else {
                -1.0
            }
        }
    }
}

/// The evaluation grid of one roll (`NaN` where there is no candidate): positions whose own
/// window says graspable, valued by the kernel over their neighbours.
pub(crate) fn evaluate(r: &RollScores, cfg: &PlannerConfig, missing: f64) -> Vec<f64> {
    let nw = r.n_win as i64;
    let wsum = cfg.kernel.weight_sum();
    let value = |s: f64| -> f64 {
        match cfg.evaluation {
            Evaluation::Votes => {
                if s > 0.0 {
                    1.0
                } else {
                    -1.0
                }
            }
            Evaluation::Scores => s,
        }
    };
    let mut out = vec![f64::NAN; r.scores.len()];
    for t in 0..nw {
        for l in 0..nw {
            let s = r.scores[(t * nw + l) as usize];
            if s.is_nan() || s <= 0.0 {
                continue;
            }
            let mut e = 0.0;
            for &(dr, dc, w) in &cfg.kernel.taps {
                let (a, b) = (t + dr as i64, l + dc as i64);
                let v = if a >= 0 && b >= 0 && a < nw && b < nw {
                    let v = r.scores[(a * nw + b) as usize];
                    if v.is_nan() {
                        missing
                    } else {
                        value(v)
                    }
                } else {
                    missing
                };
                e += w * v;
            }
            out[(t * nw + l) as usize] = match cfg.evaluation {
                Evaluation::Votes => e,
                Evaluation::Scores => e / wsum,
            };
        }
    }
    out
}

/// Every candidate above `min_score`, best first: the best position (haf_grasping's
/// tie-break) then all others, highest value first, equal values in search order (roll, row,
/// column). Empty when no value is above `min_score`.
fn rank(evals: &[Vec<f64>], n_win: usize, cfg: &PlannerConfig) -> Vec<(GraspCell, f64)> {
    let mut best: Option<(GraspCell, f64)> = None;
    for (roll, ev) in evals.iter().enumerate() {
        let top = ev
            .iter()
            .copied()
            .filter(|v| !v.is_nan())
            .fold(f64::NEG_INFINITY, f64::max);
        if !(top.is_finite() && top > cfg.min_score) {
            continue;
        }
        // A later roll wins only with a strictly higher value.
        if best.is_some_and(|(_, b)| top <= b) {
            continue;
        }
        // The middle of the longest run of equal best values along a row (first one wins).
        let (mut longest, mut at) = (0usize, (0usize, 0usize));
        for t in 0..n_win {
            let mut run = 0usize;
            for l in 0..n_win {
                if ev[t * n_win + l] == top {
                    run += 1;
                    if run > longest {
                        longest = run;
                        at = (t, l - run / 2);
                    }
                } else {
                    run = 0;
                }
            }
        }
        best = Some((
            GraspCell {
                roll,
                top: at.0,
                left: at.1,
            },
            top,
        ));
    }
    let Some(first) = best else {
        return Vec::new();
    };
    let mut all: Vec<(GraspCell, f64)> = vec![first];
    for (roll, ev) in evals.iter().enumerate() {
        for (k, &v) in ev.iter().enumerate() {
            let cell = GraspCell {
                roll,
                top: k / n_win,
                left: k % n_win,
            };
            if !v.is_nan() && v > cfg.min_score && cell != first.0 {
                all.push((cell, v));
            }
        }
    }
    // Stable: equal values stay in search order, and the first stays first.
    all[1..].sort_by(|a, b| b.1.total_cmp(&a.1));
    all
}

/// A window's centre in the roll-0 frame (every roll's grid is centred on the search centre),
/// for the window `c` of a roll `roll_rad` grid of `n_win` windows per side.
fn window_centre_xy(c: &GraspCell, n_win: usize, resolution_m: f64, roll_rad: f64) -> (f64, f64) {
    let half = (WINDOW / 2) as f64;
    let n = n_win as f64 + WINDOW as f64 - 1.0;
    let x = (c.top as f64 + half - n / 2.0) * resolution_m;
    let y = (c.left as f64 + half - n / 2.0) * resolution_m;
    let (co, si) = (roll_rad.cos(), roll_rad.sin());
    (co * x + si * y, -si * x + co * y)
}

fn dist3(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::EvalKernel;

    fn cfg_votes() -> PlannerConfig {
        PlannerConfig {
            evaluation: Evaluation::Votes,
            kernel: EvalKernel::single(),
            top_n: 3,
            nms_distance_m: 0.0,
            ..PlannerConfig::default()
        }
    }

    #[test]
    fn tie_break_takes_the_middle_of_the_longest_run() {
        // 5 x 5 windows; row 1 has a run of 2 best values, row 3 a run of 4 at columns 1..=4.
        let n = 5;
        let mut ev = vec![f64::NAN; n * n];
        ev[n + 2] = 7.0;
        ev[n + 3] = 7.0;
        for l in 1..5 {
            ev[3 * n + l] = 7.0;
        }
        ev[0] = 3.0;
        let got = rank(&[ev], n, &cfg_votes());
        // The run ends at column 4 with length 4: 4 - 4/2 = 2.
        assert_eq!(
            got[0].0,
            GraspCell {
                roll: 0,
                top: 3,
                left: 2
            }
        );
        assert_eq!(got[0].1, 7.0);
        // Then the other candidates, highest first, in search order.
        assert_eq!(got.len(), 7);
        let cells: Vec<(usize, usize)> = got.iter().map(|(c, _)| (c.top, c.left)).collect();
        assert_eq!(
            cells,
            [(3, 2), (1, 2), (1, 3), (3, 1), (3, 3), (3, 4), (0, 0)]
        );
        assert_eq!(got[5].1, 7.0);
        assert_eq!(got[6].1, 3.0);
    }

    #[test]
    fn a_later_roll_needs_a_strictly_higher_value() {
        let n = 2;
        let a = vec![5.0, f64::NAN, f64::NAN, f64::NAN];
        let b = vec![f64::NAN, 5.0, f64::NAN, f64::NAN];
        let c = vec![f64::NAN, f64::NAN, 6.0, f64::NAN];
        let cfg = cfg_votes();
        assert_eq!(rank(&[a.clone(), b.clone()], n, &cfg)[0].0.roll, 0);
        assert_eq!(rank(&[a, b, c], n, &cfg)[0].0.roll, 2);
        // Nothing above min_score: nothing.
        let z = vec![0.0, f64::NAN, f64::NAN, f64::NAN];
        assert!(rank(&[z], n, &cfg).is_empty());
    }

    #[test]
    fn votes_follow_haf_grasping_weights() {
        // 9 x 9 windows, all scored positive except one direct neighbour (-) and one
        // unscored window at a diagonal: 123 - 2*4 - 2*3.
        let n_win = 9;
        let mut scores = vec![1.0; n_win * n_win];
        scores[4 * n_win + 5] = -0.5;
        scores[3 * n_win + 3] = f64::NAN;
        let r = RollScores {
            grid: HeightGrid::zeros(0, 0, 0.01),
            n_win,
            scores,
            scored: 80,
        };
        let cfg = PlannerConfig::haf_grasping();
        let ev = evaluate(&r, &cfg, -1.0);
        assert_eq!(ev[4 * n_win + 4], 123.0 - 8.0 - 6.0);
        // Not a candidate: its own window says no.
        assert!(ev[4 * n_win + 5].is_nan());
        // Scores mode: the weighted mean.
        let cfg = PlannerConfig {
            kernel: EvalKernel::parse("0:0:3,0:1:1").unwrap(),
            ..PlannerConfig::default()
        };
        let ev = evaluate(&r, &cfg, -2.0);
        assert_eq!(ev[4 * n_win + 4], (3.0 * 1.0 + 1.0 * -0.5) / 4.0);
        // The last column's right neighbour is outside: it counts as missing.
        assert_eq!(ev[4 * n_win + 8], (3.0 - 2.0) / 4.0);
    }
}
