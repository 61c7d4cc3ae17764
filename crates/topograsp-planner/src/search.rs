//! The default search: every roll's grid, the windows worth scoring, their features, one
//! scoring call for the whole search, and the grasp of a window (fingers fitted on the points).
//! What happens once the windows are scored is [`crate::choice`], shared with haf_grasping's
//! search.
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
//!
//! # Work shared across rolls and windows (issue 21)
//! The cloud is moved into the roll-0 grasp frame once per search ([`Near`]); each roll only
//! turns it about the approach axis. The rows of all rolls are scaled and scored in one call,
//! so the model's own parallel split and fixed costs are paid once, not twelve times. The
//! finger fitting of a grasp reads only the points near its closing line, found through a
//! bucket index of the roll-0 frame built once per search, instead of every point of the
//! scene for every grasp. All of it gives the same numbers as the roll-by-roll search did
//! (tests/bit_identical.rs).

use rayon::prelude::*;
use topograsp_cloud::RigidTransform;
use topograsp_features::WINDOW;
use topograsp_grid::{build_grid_turned_into, GridConfig, HeightGrid, IntegralImage};
use topograsp_learn::{MatRef, Model};

use crate::choice::{evaluate, missing_value, select, Grasp, GraspCell, GraspSearch, RollScores};
use crate::{GraspModel, PlannerConfig, Result};

/// The grid configuration of every roll.
pub(crate) fn grid_config(cfg: &PlannerConfig) -> GridConfig {
    GridConfig::square(cfg.grid_side(), cfg.resolution_m)
}

/// The points of a scene in the roll-0 grasp frame that can land in some roll's grid, and a
/// bucket index of them for the finger fitting.
pub(crate) struct Near {
    /// The points, in the order of the input cloud.
    pub(crate) points: Vec<[f32; 3]>,
    /// `order[starts[b]..starts[b + 1]]`: the points (indices into `points`) of bucket `b`,
    /// buckets row-major over `side x side` squares of `bucket_m` from `origin_m` in x and y.
    order: Vec<u32>,
    starts: Vec<u32>,
    side: usize,
    bucket_m: f64,
    origin_m: f64,
}

impl Near {
    /// The points of `points` (input frame) that can land in some roll's grid: within the
    /// grid's half-diagonal of the approach axis, and finite, in the roll-0 grasp frame. The
    /// grid of roll `θ` is then that of these points turned by `θ` about the approach axis,
    /// because the roll is the grasp frame's last rotation
    /// (`topograsp_cloud::frames::GraspFrame::grasp_from_input`). Transforming the cloud once
    /// instead of per roll, and dropping the far points (most of a table scene), make the
    /// per-roll grids several times cheaper.
    pub(crate) fn new(cfg: &PlannerConfig, points: &[[f32; 3]]) -> Near {
        let t = cfg.grasp_frame(0.0).grasp_from_input();
        let half = cfg.grid_side() as f64 * cfg.resolution_m / 2.0;
        // A grid cell is strictly inside |x|, |y| < half; the margin only keeps points a
        // rounding away from a corner.
        let r2 = 2.0 * half * half * (1.0 + 1e-6);
        let near: Vec<[f32; 3]> = points
            .par_iter()
            .with_min_len(4096)
            .filter_map(|p| {
                let q = t.apply_f32(*p);
                let (x, y) = (q[0] as f64, q[1] as f64);
                (q[2].is_finite() && x * x + y * y <= r2).then_some(q)
            })
            .collect();
        Near::index(near, r2.sqrt(), cfg.resolution_m)
    }

    /// Sorts `points` (all within `radius_m` of the origin in x, y) into buckets of
    /// `bucket_m` (a counting sort: one pass to count, one to place).
    fn index(points: Vec<[f32; 3]>, radius_m: f64, bucket_m: f64) -> Near {
        let origin_m = -radius_m - bucket_m;
        let side = ((2.0 * (radius_m + bucket_m) / bucket_m).ceil() as usize).clamp(1, 4096);
        let bucket = |p: &[f32; 3]| -> usize {
            let b = |v: f32| (((v as f64 - origin_m) / bucket_m) as usize).min(side - 1);
            b(p[0]) * side + b(p[1])
        };
        let mut starts = vec![0u32; side * side + 1];
        for p in &points {
            starts[bucket(p) + 1] += 1;
        }
        for b in 0..side * side {
            starts[b + 1] += starts[b];
        }
        let mut fill = starts.clone();
        let mut order = vec![0u32; points.len()];
        for (i, p) in points.iter().enumerate() {
            let b = bucket(p);
            order[fill[b] as usize] = i as u32;
            fill[b] += 1;
        }
        Near {
            points,
            order,
            starts,
            side,
            bucket_m,
            origin_m,
        }
    }

    /// Calls `f` with every point whose x, y lie in `[x0, x1] x [y0, y1]` (roll-0 frame), and
    /// with others of the buckets that box touches (`f` tests each point itself).
    fn for_each_in(&self, [x0, x1, y0, y1]: [f64; 4], mut f: impl FnMut(&[f32; 3])) {
        let b = |v: f64| {
            let k = ((v - self.origin_m) / self.bucket_m).floor();
            k.clamp(0.0, (self.side - 1) as f64) as usize
        };
        let (bx0, bx1, by0, by1) = (b(x0), b(x1), b(y0), b(y1));
        for bx in bx0..=bx1 {
            let row = bx * self.side;
            let (lo, hi) = (
                self.starts[row + by0] as usize,
                self.starts[row + by1 + 1] as usize,
            );
            for &i in &self.order[lo..hi] {
                f(&self.points[i as usize]);
            }
        }
    }
}

/// The height grid of roll `roll_rad` of the points `near`.
pub(crate) fn roll_grid(cfg: &PlannerConfig, near: &Near, roll_rad: f64) -> HeightGrid {
    let mut g = HeightGrid::zeros(0, 0, cfg.resolution_m);
    build_grid_turned_into(&near.points, roll_rad, &grid_config(cfg), &mut g);
    g
}

/// One roll's grid with the windows to score and their features (unscaled).
struct RollRows {
    grid: HeightGrid,
    n_win: usize,
    windows: Vec<usize>,
    features: Vec<f64>,
}

/// The search of [`crate::Planner::plan`] in the default mode; `points` holds a finite point.
pub(crate) fn plan(
    model: &GraspModel,
    cfg: &PlannerConfig,
    points: &[[f32; 3]],
) -> Result<GraspSearch> {
    let rolls = cfg.rolls_rad();
    let gcfg = grid_config(cfg);
    let n = gcfg.rows;
    let near = Near::new(cfg, points);
    let nf = model.features().len();
    let per_roll: Vec<Result<RollRows>> = rolls
        .par_iter()
        .map(|&roll| roll_rows(model, cfg, &near, roll, &gcfg))
        .collect();
    let mut rows = Vec::with_capacity(rolls.len());
    for r in per_roll {
        rows.push(r?);
    }
    // Every roll's rows in one matrix, scaled and scored in one call.
    let total: usize = rows.iter().map(|r| r.windows.len()).sum();
    let mut x = Vec::with_capacity(total * nf);
    for r in &mut rows {
        x.append(&mut r.features);
    }
    let scores = if total > 0 {
        let scaler = model.scaler();
        x.par_chunks_mut(256 * nf)
            .for_each(|c| scaler.transform_in_place(c, nf));
        model.model().decision_function(MatRef::new(&x, nf)?)?
    } else {
        Vec::new()
    };
    let mut rs = Vec::with_capacity(rows.len());
    let mut at = 0;
    for r in rows {
        let mut s = vec![f64::NAN; r.n_win * r.n_win];
        for (&w, &d) in r.windows.iter().zip(&scores[at..at + r.windows.len()]) {
            s[w] = if d.is_nan() { f64::NEG_INFINITY } else { d };
        }
        at += r.windows.len();
        rs.push(RollScores {
            grid: r.grid,
            n_win: r.n_win,
            scored: r.windows.len(),
            scores: s,
        });
    }
    let windows_scored = rs.iter().map(|r| r.scored).sum();
    let missing = missing_value(&rs, cfg);
    let evals: Vec<Vec<f64>> = rs.par_iter().map(|r| evaluate(r, cfg, missing)).collect();
    let grasps = select(cfg, &rs, &evals, &rolls, |cell, score| {
        chosen_grasp(
            cfg,
            &near,
            &rs[cell.roll].grid,
            cell,
            rolls[cell.roll],
            score,
        )
    });
    Ok(GraspSearch {
        grasps,
        windows_scored,
        rolls: rolls.len(),
        grid_side: n,
    })
}

/// The grid, the windows that pass the area and emptiness tests, and their features, of one
/// roll.
fn roll_rows(
    model: &GraspModel,
    cfg: &PlannerConfig,
    near: &Near,
    roll: f64,
    gcfg: &GridConfig,
) -> Result<RollRows> {
    let n = gcfg.rows;
    let mut grid = HeightGrid::zeros(0, 0, gcfg.resolution_m);
    build_grid_turned_into(&near.points, roll, gcfg, &mut grid);
    let n_win = n + 1 - WINDOW;
    let keep = window_mask(cfg, &IntegralImage::new(&grid), roll, n);
    let (windows, features) = if keep.iter().any(|&k| k) {
        let f = model.features().extract_windows_masked(&grid, &keep)?;
        (f.windows, f.data)
    } else {
        (Vec::new(), Vec::new())
    };
    Ok(RollRows {
        grid,
        n_win,
        windows,
        features,
    })
}

/// Every window the search would score, over all rolls, in search order (roll, row, column).
pub(crate) fn candidate_windows(cfg: &PlannerConfig, points: &[[f32; 3]]) -> Vec<GraspCell> {
    let gcfg = grid_config(cfg);
    let n = gcfg.rows;
    let n_win = n + 1 - WINDOW;
    let near = Near::new(cfg, points);
    let mut out = Vec::new();
    let mut grid = HeightGrid::zeros(0, 0, gcfg.resolution_m);
    for (roll, &angle) in cfg.rolls_rad().iter().enumerate() {
        build_grid_turned_into(&near.points, angle, &gcfg, &mut grid);
        let keep = window_mask(cfg, &IntegralImage::new(&grid), angle, n);
        for (k, _) in keep.iter().enumerate().filter(|(_, &k)| k) {
            out.push(GraspCell {
                roll,
                top: k / n_win,
                left: k % n_win,
            });
        }
    }
    out
}

/// The grasp the search would return for the window `cell` with `score`.
pub(crate) fn grasp_at_window(
    cfg: &PlannerConfig,
    points: &[[f32; 3]],
    cell: GraspCell,
    score: f64,
) -> Option<Grasp> {
    let rolls = cfg.rolls_rad();
    let roll = *rolls.get(cell.roll)?;
    let gcfg = grid_config(cfg);
    if cell.top + WINDOW > gcfg.rows || cell.left + WINDOW > gcfg.cols {
        return None;
    }
    let near = Near::new(cfg, points);
    let grid = roll_grid(cfg, &near, roll);
    grasp_at(cfg, &near, &grid, cell, roll, score)
}

/// Which windows to score: centre inside the search rectangle and a non-empty
/// neighbourhood.
fn window_mask(cfg: &PlannerConfig, ii: &IntegralImage, roll: f64, n: usize) -> Vec<bool> {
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

/// The grasp the search returns for a chosen window: [`grasp_at`], moved to the middle of the
/// object across the closing line with `centre_on_object` (see `crate::refit`; the score stays
/// the chosen window's).
fn chosen_grasp(
    cfg: &PlannerConfig,
    near: &Near,
    g: &HeightGrid,
    cell: GraspCell,
    roll: f64,
    score: f64,
) -> Option<Grasp> {
    if cfg.centre_on_object && cfg.opening_m.is_none() {
        let half = WINDOW / 2;
        let (i, j) = (cell.top + half, cell.left + half);
        let min_h = cfg.object_min_height_m;
        let moved = fitted_fingers(g, i, j, min_h)
            .and_then(|fit| crate::refit::centred_column(g, j, fit, min_h));
        if let Some(to) = moved {
            let c = GraspCell {
                left: to - half,
                ..cell
            };
            if let Some(grasp) = grasp_at(cfg, near, g, c, roll, score) {
                return Some(grasp);
            }
        }
    }
    grasp_at(cfg, near, g, cell, roll, score)
}

/// The grasp of the window at `cell` of roll grid `g`. With a fitted opening, `None` when the
/// closing line crosses no object within a cell of the centre (the fingers would close on
/// nothing), when the object runs past the window's edge along the closing line, or when the
/// grasp is wider than `max_opening_m`.
fn grasp_at(
    cfg: &PlannerConfig,
    near: &Near,
    g: &HeightGrid,
    cell: GraspCell,
    roll: f64,
    score: f64,
) -> Option<Grasp> {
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
    let back = cfg.grasp_frame(roll).input_from_grasp();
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
            // Only points in the box around the strip `edge_lo <= x < edge_hi`,
            // `|y' - y| <= res` (grasp frame) can pass the test, so only the buckets of its
            // bounding box in the roll-0 frame are read (with a margin far above the `f32`
            // rounding of the turn); min and max do not depend on the order.
            near.for_each_in(
                strip_box(roll, [edge_lo, edge_hi], [y - res, y + res], 1e-4),
                |p| {
                    let q = to_grasp.apply_f32(*p);
                    let (qx, qy, qz) = (q[0] as f64, q[1] as f64, q[2] as f64);
                    if (qy - y).abs() <= res && qx >= edge_lo && qx < edge_hi && qz > min_z {
                        xmin = xmin.min(qx);
                        xmax = xmax.max(qx);
                    }
                },
            );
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

/// The bounding box `[x0, x1, y0, y1]` in the roll-0 frame of the rectangle `xs x ys` of the
/// frame turned by `roll` (a point `p` of the roll-0 frame is `R(roll) p` there), grown by
/// `margin_m` on every side.
fn strip_box(roll: f64, xs: [f64; 2], ys: [f64; 2], margin_m: f64) -> [f64; 4] {
    // p = R(-roll) q.
    let (c, s) = (roll.cos(), roll.sin());
    let mut b = [
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    for qx in xs {
        for qy in ys {
            let (px, py) = (c * qx + s * qy, -s * qx + c * qy);
            b = [b[0].min(px), b[1].max(px), b[2].min(py), b[3].max(py)];
        }
    }
    [
        b[0] - margin_m,
        b[1] + margin_m,
        b[2] - margin_m,
        b[3] + margin_m,
    ]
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

#[cfg(test)]
mod tests {
    use super::*;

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
    fn the_bucket_index_finds_every_point_of_a_box() {
        // Points on a 3 mm lattice over the disc of radius 0.3 m; every box query returns a
        // superset of the points inside the box, each point once.
        let mut pts = Vec::new();
        for a in -100..=100 {
            for b in -100..=100 {
                let (x, y) = (a as f32 * 0.003, b as f32 * 0.003);
                if (x * x + y * y) as f64 <= 0.09 {
                    pts.push([x, y, (a + b) as f32]);
                }
            }
        }
        let near = Near::index(pts.clone(), 0.3, 0.01);
        assert_eq!(near.order.len(), pts.len());
        for (k, bx) in [
            [-0.05, 0.07, 0.01, 0.03],
            [-0.35, 0.35, -0.35, 0.35],
            [0.29, 0.4, -0.01, 0.01],
            [-0.4, -0.31, 0.0, 0.1],
        ]
        .into_iter()
        .enumerate()
        {
            let mut seen = Vec::new();
            near.for_each_in(bx, |p| seen.push(*p));
            let inside = |p: &[f32; 3]| {
                let (x, y) = (p[0] as f64, p[1] as f64);
                x >= bx[0] && x <= bx[1] && y >= bx[2] && y <= bx[3]
            };
            let want: Vec<_> = pts.iter().filter(|p| inside(p)).collect();
            let got: Vec<_> = seen.iter().filter(|p| inside(p)).collect();
            assert_eq!(got.len(), want.len(), "box {k}");
            let mut dedup = seen.clone();
            dedup.sort_by(|a, b| a.partial_cmp(b).unwrap());
            dedup.dedup();
            assert_eq!(dedup.len(), seen.len(), "box {k}: a point twice");
        }
    }

    #[test]
    fn the_strip_box_holds_the_turned_strip() {
        // A strip of the frame turned by 30 degrees: its corners turned back lie in the box.
        let roll = 30f64.to_radians();
        let b = strip_box(roll, [0.01, 0.05], [-0.02, 0.0], 0.0);
        let to_grasp = RigidTransform::rot_z(roll);
        let back = RigidTransform::rot_z(-roll);
        for q in [[0.01, -0.02, 0.0], [0.05, 0.0, 0.0], [0.03, -0.01, 0.0]] {
            let p = back.apply(q);
            assert!(p[0] >= b[0] - 1e-15 && p[0] <= b[1] + 1e-15, "{p:?} {b:?}");
            assert!(p[1] >= b[2] - 1e-15 && p[1] <= b[3] + 1e-15, "{p:?} {b:?}");
            let again = to_grasp.apply(p);
            assert!((again[0] - q[0]).abs() < 1e-15 && (again[1] - q[1]).abs() < 1e-15);
        }
        // The box of the unturned strip is the strip.
        assert_eq!(
            strip_box(0.0, [0.01, 0.05], [-0.02, 0.0], 0.5),
            [0.01 - 0.5, 0.05 + 0.5, -0.02 - 0.5, 0.0 + 0.5]
        );
    }
}
