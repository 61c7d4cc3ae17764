//! The search: every roll's grid, every non-empty window scored, the evaluation grid, the
//! choice of the best grasp and the top-N distinct ones.
//!
//! # Geometry
//! For roll `θ` the cloud is moved into the grasp frame of `topograsp_cloud::GraspFrame`
//! (minus the centre, the approach rotation, `z_offset_m`, then the roll) and binned into a
//! square `n x n` grid of `resolution_m` cells centred on the search centre. The 14 x 14
//! window whose top-left cell is `(t, l)` is centred on the cell corner between rows
//! `t + 6` / `t + 7` and columns `l + 6` / `l + 7`, at `x = (t + 7 - n/2) res`,
//! `y = (l + 7 - n/2) res` in the grasp frame: that is the point the training grids are
//! centred on, and the grasp centre reported. The gripper closes along the grasp frame's x.
//!
//! A window is scored when its centre, turned back by `-θ`, lies in the search rectangle
//! (`|x| <= area_x/2`, `|y| <= area_y/2`) and the heights of the `2r x 2r` cells around its
//! centre (`r = empty_radius_cells`) sum to more than `empty_min_sum_m`.

use rayon::prelude::*;
use serde::Serialize;
use topograsp_cloud::frames::GraspFrame;
use topograsp_cloud::RigidTransform;
use topograsp_features::WINDOW;
use topograsp_grid::{build_grid_turned_into, GridConfig, HeightGrid, IntegralImage};
use topograsp_learn::{MatRef, Model};

use crate::compat::HafSearch;
use crate::{Evaluation, GraspModel, PlannerConfig, PlannerError, Result};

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

/// The planner: a model and a configuration, checked once; [`Planner::plan`] is the one call.
/// It is `Send + Sync`, does no file I/O and keeps no state between calls.
#[derive(Debug, Clone)]
pub struct Planner {
    model: GraspModel,
    config: PlannerConfig,
    /// haf_grasping's exact search, when `config.haf_grasping_quirks`.
    compat: Option<HafSearch>,
}

impl Planner {
    /// Checks the configuration (and, for haf_grasping's exact search, that the model's
    /// features are haf_grasping's kind).
    pub fn new(model: GraspModel, config: PlannerConfig) -> Result<Self> {
        config.validate()?;
        let compat = if config.haf_grasping_quirks {
            Some(HafSearch::new(&model, &config)?)
        } else {
            None
        };
        Ok(Planner {
            model,
            config,
            compat,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &PlannerConfig {
        &self.config
    }

    /// The model.
    pub fn model(&self) -> &GraspModel {
        &self.model
    }

    /// The grasp frame of roll `roll_rad`.
    pub fn frame(&self, roll_rad: f64) -> GraspFrame {
        GraspFrame {
            centre_m: self.config.centre_m,
            approach: self.config.approach,
            z_offset_m: self.config.z_offset_m,
            roll_rad,
        }
    }

    /// The grid configuration of every roll.
    pub fn grid_config(&self) -> GridConfig {
        GridConfig::square(self.config.grid_side(), self.config.resolution_m)
    }

    /// The height grid of roll `roll_rad` (for pictures and inspection): the grid the search
    /// scores at that roll.
    pub fn roll_grid(&self, points: &[[f32; 3]], roll_rad: f64) -> HeightGrid {
        if let Some(c) = &self.compat {
            return c.roll_grid(self, points, roll_rad as f32);
        }
        let near = self.prepare(points);
        let mut g = HeightGrid::zeros(0, 0, self.config.resolution_m);
        build_grid_turned_into(&near, roll_rad, &self.grid_config(), &mut g);
        g
    }

    /// The points in the roll-0 grasp frame, only those that can land in some roll's grid:
    /// within the grid's half-diagonal of the approach axis, and finite. The grid of roll `θ`
    /// is then that of these points turned by `θ` about the approach axis, because the roll is
    /// the grasp frame's last rotation ([`GraspFrame::grasp_from_input`]). Transforming the
    /// cloud once instead of per roll, and dropping the far points (most of a table scene),
    /// make the per-roll grids several times cheaper.
    fn prepare(&self, points: &[[f32; 3]]) -> Vec<[f32; 3]> {
        let t = self.frame(0.0).grasp_from_input();
        let half = self.config.grid_side() as f64 * self.config.resolution_m / 2.0;
        // A grid cell is strictly inside |x|, |y| < half; the margin only keeps points a
        // rounding away from a corner.
        let r2 = 2.0 * half * half * (1.0 + 1e-6);
        points
            .par_iter()
            .with_min_len(4096)
            .filter_map(|p| {
                let q = t.apply_f32(*p);
                let (x, y) = (q[0] as f64, q[1] as f64);
                (q[2].is_finite() && x * x + y * y <= r2).then_some(q)
            })
            .collect()
    }

    /// Searches `points` (input frame, e.g. the robot's, z up) for grasps.
    ///
    /// Errors: an empty cloud, a cloud without a single finite point, or a model failure. A
    /// cloud with nothing graspable gives `Ok` with no grasps.
    pub fn plan(&self, points: &[[f32; 3]]) -> Result<GraspSearch> {
        if points.is_empty() {
            return Err(PlannerError::EmptyCloud);
        }
        if !points.iter().any(|p| p.iter().all(|v| v.is_finite())) {
            return Err(PlannerError::NoFinitePoints { n: points.len() });
        }
        if let Some(c) = &self.compat {
            return c.plan(self, points);
        }
        let cfg = &self.config;
        let rolls = cfg.rolls_rad();
        let gcfg = self.grid_config();
        let n = gcfg.rows;
        let near = self.prepare(points);
        let per_roll: Vec<Result<RollScores>> = rolls
            .par_iter()
            .map(|&roll| self.score_roll(&near, roll, &gcfg))
            .collect();
        let mut rs = Vec::with_capacity(rolls.len());
        for r in per_roll {
            rs.push(r?);
        }
        let windows_scored = rs.iter().map(|r| r.scored).sum();
        let missing = missing_value(&rs, cfg);
        let evals: Vec<Vec<f64>> = rs.par_iter().map(|r| evaluate(r, cfg, missing)).collect();
        let grasps = self.select(&rs, &evals, &rolls, |cell, score| {
            self.grasp_at(&near, &rs[cell.roll].grid, cell, rolls[cell.roll], score)
        });
        Ok(GraspSearch {
            grasps,
            windows_scored,
            rolls: rolls.len(),
            grid_side: n,
        })
    }

    /// The best position (haf_grasping's tie-break) and the next distinct ones: `evals` of
    /// the rolls `rolls_rad` (their windows), `grasp` the grasp of a position (`None`: passed
    /// over).
    pub(crate) fn select(
        &self,
        rs: &[RollScores],
        evals: &[Vec<f64>],
        rolls_rad: &[f64],
        mut grasp: impl FnMut(GraspCell, f64) -> Option<Grasp>,
    ) -> Vec<Grasp> {
        let cfg = &self.config;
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

    /// Every window the search would score (centre in the search rectangle, non-empty
    /// neighbourhood), over all rolls, in search order (roll, row, column): what a random
    /// baseline draws from. Errors as [`Planner::plan`].
    pub fn candidate_windows(&self, points: &[[f32; 3]]) -> Result<Vec<GraspCell>> {
        if points.is_empty() {
            return Err(PlannerError::EmptyCloud);
        }
        if let Some(c) = &self.compat {
            return Ok(c.candidate_windows(self, points));
        }
        let gcfg = self.grid_config();
        let n = gcfg.rows;
        let n_win = n + 1 - WINDOW;
        let near = self.prepare(points);
        let mut out = Vec::new();
        let mut grid = HeightGrid::zeros(0, 0, gcfg.resolution_m);
        for (roll, &angle) in self.config.rolls_rad().iter().enumerate() {
            build_grid_turned_into(&near, angle, &gcfg, &mut grid);
            let keep = self.window_mask(&IntegralImage::new(&grid), angle, n);
            for (k, _) in keep.iter().enumerate().filter(|(_, &k)| k) {
                out.push(GraspCell {
                    roll,
                    top: k / n_win,
                    left: k % n_win,
                });
            }
        }
        Ok(out)
    }

    /// The grasp the search would return for the window `cell` with `score`: its fingers
    /// fitted as for a searched window, or `None` when they cannot be (see [`Planner::plan`]).
    pub fn grasp_at_window(
        &self,
        points: &[[f32; 3]],
        cell: GraspCell,
        score: f64,
    ) -> Option<Grasp> {
        if let Some(c) = &self.compat {
            return c.grasp_at_window(self, points, cell, score);
        }
        let rolls = self.config.rolls_rad();
        let roll = *rolls.get(cell.roll)?;
        let gcfg = self.grid_config();
        if cell.top + WINDOW > gcfg.rows || cell.left + WINDOW > gcfg.cols {
            return None;
        }
        let near = self.prepare(points);
        let mut grid = HeightGrid::zeros(0, 0, gcfg.resolution_m);
        build_grid_turned_into(&near, roll, &gcfg, &mut grid);
        self.grasp_at(&near, &grid, cell, roll, score)
    }

    /// Scores every window of one roll that passes the area and emptiness tests (`near`: the
    /// points of [`Planner::prepare`]).
    fn score_roll(&self, near: &[[f32; 3]], roll: f64, gcfg: &GridConfig) -> Result<RollScores> {
        let n = gcfg.rows;
        let mut grid = HeightGrid::zeros(0, 0, gcfg.resolution_m);
        build_grid_turned_into(near, roll, gcfg, &mut grid);
        let n_win = n + 1 - WINDOW;
        let ii = IntegralImage::new(&grid);
        let keep = self.window_mask(&ii, roll, n);
        let scored = keep.iter().filter(|&&k| k).count();
        let mut scores = vec![f64::NAN; n_win * n_win];
        if scored > 0 {
            let fs = self.model.features();
            let mut feats = fs.extract_windows_masked(&grid, &keep)?;
            let nf = feats.n_features;
            self.model.scaler().transform_in_place(&mut feats.data, nf);
            let d = self
                .model
                .model()
                .decision_function(MatRef::new(&feats.data, nf)?)?;
            for (&w, &s) in feats.windows.iter().zip(&d) {
                scores[w] = if s.is_nan() { f64::NEG_INFINITY } else { s };
            }
        }
        Ok(RollScores {
            grid,
            n_win,
            scores,
            scored,
        })
    }

    /// Which windows to score: centre inside the search rectangle and a non-empty
    /// neighbourhood.
    fn window_mask(&self, ii: &IntegralImage, roll: f64, n: usize) -> Vec<bool> {
        let cfg = &self.config;
        let res = cfg.resolution_m;
        let n_win = n + 1 - WINDOW;
        let half = WINDOW / 2;
        let (c, s) = (roll.cos(), roll.sin());
        let (hx, hy) = (cfg.area_m[0] / 2.0 + 1e-9, cfg.area_m[1] / 2.0 + 1e-9);
        let r = cfg.empty_radius_cells;
        // (haf_grasping's own window range and off-centre square are in crate::compat.)
        let (lo_off, hi_off) = (r, r);
        let mut keep = vec![false; n_win * n_win];
        for t in 0..n_win {
            for l in 0..n_win {
                let (i, j) = (t + half, l + half);
                let x = (i as f64 - n as f64 / 2.0) * res;
                let y = (j as f64 - n as f64 / 2.0) * res;
                // Back to the roll-0 frame: rotate by -roll.
                let (x0, y0) = (c * x + s * y, -s * x + c * y);
                if x0.abs() > hx || y0.abs() > hy {
                    continue;
                }
                if i < lo_off || j < lo_off || i + hi_off > n || j + hi_off > n {
                    continue;
                }
                let sum = ii.rect_sum(i - lo_off, i + hi_off - 1, j - lo_off, j + hi_off - 1);
                if sum > cfg.empty_min_sum_m {
                    keep[t * n_win + l] = true;
                }
            }
        }
        keep
    }

    /// The grasp of the window at `cell` of roll grid `g` (`near`: the points of
    /// [`Planner::prepare`]). With a fitted opening, `None` when the closing line crosses no
    /// object within a cell of the centre (the fingers would close on nothing), when the
    /// object runs past the window's edge along the closing line, or when the grasp is wider
    /// than `max_opening_m`.
    fn grasp_at(
        &self,
        near: &[[f32; 3]],
        g: &HeightGrid,
        cell: GraspCell,
        roll: f64,
        score: f64,
    ) -> Option<Grasp> {
        let cfg = &self.config;
        let n = g.rows;
        let res = cfg.resolution_m;
        let half = WINDOW / 2;
        let (i, j) = (cell.top + half, cell.left + half);
        let x = (i as f64 - n as f64 / 2.0) * res;
        let y = (j as f64 - n as f64 / 2.0) * res;
        // The highest cell of the 8 x 8 cells around the centre, minus the finger depth.
        let mut top = f32::NEG_INFINITY;
        for a in i.saturating_sub(4)..(i + 4).min(n) {
            for b in j.saturating_sub(4)..(j + 4).min(n) {
                top = top.max(g.get(a, b));
            }
        }
        let z = if top.is_finite() { top as f64 } else { 0.0 } - cfg.finger_depth_m;
        let back = self.frame(roll).input_from_grasp();
        let (x1, x2) = match cfg.opening_m {
            Some(o) => (x - o / 2.0, x + o / 2.0),
            None => {
                let (lo, hi, base) = fitted_fingers(g, i, j, cfg.object_min_height_m)?;
                let cell_x = |r: f64| (r - n as f64 / 2.0) * res;
                // Refined on the points: the object's points on the closing line (within a
                // cell of it, in the object's rows) give its exact extent; each finger goes
                // half a cell beyond it.
                let to_grasp = RigidTransform::rot_z(roll);
                let (edge_lo, edge_hi) = (cell_x(lo as f64 + 1.0), cell_x(hi as f64));
                let min_z = base as f64 + cfg.object_min_height_m;
                let (mut xmin, mut xmax) = (f64::INFINITY, f64::NEG_INFINITY);
                for p in near {
                    let q = to_grasp.apply_f32(*p);
                    let (qx, qy, qz) = (q[0] as f64, q[1] as f64, q[2] as f64);
                    if (qy - y).abs() <= res && qx >= edge_lo && qx < edge_hi && qz > min_z {
                        xmin = xmin.min(qx);
                        xmax = xmax.max(qx);
                    }
                }
                if xmin <= xmax {
                    (xmin - res / 2.0, xmax + res / 2.0)
                } else {
                    (cell_x(lo as f64 + 0.5), cell_x(hi as f64 + 0.5))
                }
            }
        };
        let f1 = back.apply([x1, y, z]);
        let f2 = back.apply([x2, y, z]);
        let centre = back.apply([(x1 + x2) / 2.0, y, z]);
        let a = cfg.approach;
        let norm = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        if cfg.opening_m.is_none() && cfg.max_opening_m.is_some_and(|m| x2 - x1 > m + 1e-12) {
            return None;
        }
        Some(Grasp {
            finger_points: [f1, f2],
            center: centre,
            approach: [a[0] / norm, a[1] / norm, a[2] / norm],
            roll_deg: roll.to_degrees(),
            opening_m: x2 - x1,
            score,
            cell,
        })
    }
}

/// The rows of the two fingers for the window centred on corner (`i`, `j`), or `None` when
/// the closing line crosses no object near the centre. Along the closing direction (rows),
/// over the two centre columns `j - 1`, `j`, a row is object when either cell is more than
/// `min_height_m` above the window's lowest cell. The object is the run of object rows
/// through the row nearest the centre among `i - 1`, `i` (half a cell away), then `i - 2`,
/// `i + 1` (a cell and a half): a thin rim one cell off the centre still counts. Each finger
/// goes into the first row beyond the run, at most 7 rows from the centre (the window's edge);
/// `None` too when the run reaches the window's edge on a side (the object is not bounded
/// inside the window along the closing line). Also returns the window's lowest height.
fn fitted_fingers(
    g: &HeightGrid,
    i: usize,
    j: usize,
    min_height_m: f64,
) -> Option<(usize, usize, f32)> {
    let half = WINDOW / 2;
    let mut base = f32::INFINITY;
    for a in i - half..i + half {
        for b in j - half..j + half {
            base = base.min(g.get(a, b));
        }
    }
    let object = |a: usize| -> bool {
        [j - 1, j]
            .iter()
            .any(|&b| (g.get(a, b) as f64) > base as f64 + min_height_m)
    };
    let start = [i - 1, i, i - 2, i + 1].into_iter().find(|&a| object(a))?;
    // The first free row on each side; none means the object runs past the window's edge, so
    // its far side is unseen and a finger there would stand on it (issue 15).
    let lo = (i - half..start).rev().find(|&a| !object(a))?;
    let hi = (start + 1..i + half).find(|&a| !object(a))?;
    Some((lo, hi, base))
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
    fn fitted_fingers_find_the_object_run_near_the_centre() {
        // A 14 x 14 window centred on corner (7, 7); heights in metres.
        let mut g = HeightGrid::zeros(14, 14, 0.01);
        // Nothing on the closing line: no grasp.
        assert_eq!(fitted_fingers(&g, 7, 7, 0.01), None);
        // Off the two centre columns only: still none.
        g.set(7, 9, 0.05);
        assert_eq!(fitted_fingers(&g, 7, 7, 0.01), None);
        // A thin rim one row off the centre (row 8 = i + 1), in column j - 1: found; the
        // fingers go into rows 7 and 9.
        g.set(8, 6, 0.05);
        assert_eq!(fitted_fingers(&g, 7, 7, 0.01), Some((7, 9, 0.0)));
        // Two cells off (row 9): too far.
        let mut far = HeightGrid::zeros(14, 14, 0.01);
        far.set(9, 7, 0.05);
        assert_eq!(fitted_fingers(&far, 7, 7, 0.01), None);
        // An object over rows 4..=8 through the centre: fingers in rows 3 and 9; a cell only
        // 1 cm above the lowest one is not object.
        let mut wide = HeightGrid::zeros(14, 14, 0.01);
        for a in 4..=8 {
            wide.set(a, 7, 0.04);
        }
        wide.set(3, 7, 0.01);
        assert_eq!(fitted_fingers(&wide, 7, 7, 0.01), Some((3, 9, 0.0)));
        // Object up to the window's first row, then beyond it (issue 15): not bounded, none.
        wide.set(3, 7, 0.0);
        for a in 1..4 {
            wide.set(a, 6, 0.04);
        }
        assert_eq!(fitted_fingers(&wide, 7, 7, 0.01), Some((0, 9, 0.0)));
        wide.set(0, 6, 0.04);
        assert_eq!(fitted_fingers(&wide, 7, 7, 0.01), None);
        // The same on the far side.
        let mut far_side = HeightGrid::zeros(14, 14, 0.01);
        for a in 6..14 {
            far_side.set(a, 7, 0.04);
        }
        assert_eq!(fitted_fingers(&far_side, 7, 7, 0.01), None);
        far_side.set(13, 7, 0.0);
        assert_eq!(fitted_fingers(&far_side, 7, 7, 0.01), Some((5, 13, 0.0)));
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
