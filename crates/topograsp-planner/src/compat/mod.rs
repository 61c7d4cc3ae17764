//! `--haf-grasping-compat`: the search exactly as haf_grasping's action server
//! (`calc_grasppoints_action_server.cpp`) does it, in its own arithmetic, so that the answer is
//! the same grasp, not a nearby one.
//!
//! Per roll `k` (angle `(k * step * PI / 180) as f32`, `PI` = 3.141592653, for
//! `k < 190 / step`):
//!
//! 1. **Grid**: every point through haf_grasping's `f32` transform
//!    ([`HafGraspTransform`]) and `f32` binning into its 56 x 56 grid
//!    ([`topograsp_grid::haf`]: start -1, highest z, below -0.99 becomes 0).
//! 2. **Which windows** (its `pnt_in_box`): cell (i, j), the centre of the window with top-left
//!    cell (i - 7, j - 7), is scored when `6 < i, j < 49`, the `f32` integral-image sum of rows
//!    `i-5..=i+3`, columns `j-5..=j+3` exceeds 0.03 (its "8 x 8" test is 9 x 9, off-centre),
//!    and it passes the rotated-rectangle test in `f32` with its `1e-5` tolerance, the
//!    rectangle's half sides being `(area_cm + 14) / 2 - 7` cells (integer division: its box
//!    is the area plus a 7 cm border a side).
//! 3. **Features** in `f32` from the whole grid's `float` integral image
//!    ([`topograsp_features::haf_float`]), written as text with 4 significant digits, read
//!    back, scaled by the range file as `svm-scale` does, written with `%g` (6 digits), read
//!    back ([`text::printf_g_value`]), then scored by the model. A window votes +1 when the
//!    decision is > 0.
//! 4. **Evaluation and choice**: votes with its kernel, its tie-break (the middle of the
//!    longest run), a later roll only with a strictly higher value (the planner's shared
//!    code); with `show_only_best_grasp` the roll loop stops after the first roll whose best
//!    value is at least 119.
//! 5. **Grasp**: the cell (r, c) = (top + 7, left + 7) gives `x = -(float)(28 - r) / 100`
//!    (likewise y), the fingers at x -/+ `opening / 2` (its `x_gp_dis`, 0.03), their height
//!    the highest cell of rows `r-4..=r+4`, columns `c-4..=c+3` minus the finger depth (as its
//!    `h -= 0.01` on a float), mapped back by the inverse transform; the grasp point is the
//!    fingers' midpoint.
//!
//! What is not reproduced bit for bit: Eigen's `f32` matrix inverse for the grasp points (an
//! `f64` inverse of the same matrix: the points agree to the `f32` rounding of their
//! coordinates), libsvm's sum over support vectors (topograsp sums a linear model's support
//! vectors into one weight vector; a decision could only differ within ~1e-12 of 0), and
//! `svm-scale`'s own min/max for features missing from the range file (topograsp skips them).

mod text;

use text::printf_g_round_in_place;

use rayon::prelude::*;
use topograsp_cloud::frames::HafGraspTransform;
use topograsp_features::haf_float::HafFloatProgram;
use topograsp_features::WINDOW;
use topograsp_grid::haf::{build_haf_grid_into, HafIntegralImage, HAF_GRID_SIDE};
use topograsp_grid::HeightGrid;
use topograsp_learn::learners::AnyModel;
use topograsp_learn::{MatRef, Model, Scaler};

use crate::choice::{evaluate, missing_value, select, Grasp, GraspCell, GraspSearch, RollScores};
use crate::config::{HAF_GRASPVAL_TOP, HAF_ROLL_MAX_DEG};
use crate::{Evaluation, GraspModel, PlannerConfig, PlannerError, Result};

/// What a haf_grasping search needs beyond the configuration: the compiled features and the
/// settings in haf_grasping's units.
#[derive(Debug, Clone)]
pub(crate) struct HafSearch {
    program: HafFloatProgram,
    /// `ROLL_STEPS_DEGREE`.
    step_deg: u32,
    /// Rolls searched: `190 / step`.
    n_rolls: usize,
    /// The half sides of the search rectangle in cells, `(box / 2) - 7` as `f32`.
    half_cells: [f32; 2],
    /// For a linear SVM with min-max scaling: how far the text round trips can move a
    /// decision, so that rows they cannot change skip them (see [`HafSearch::decisions`]);
    /// `None` in the test that checks this changes nothing.
    text_bound: Option<TextBound>,
}

impl HafSearch {
    /// Checks that `model`'s features can be computed haf_grasping's way (HAF and SHAF read in
    /// compatibility mode); `config` is already validated.
    pub(crate) fn new(model: &GraspModel, config: &PlannerConfig) -> Result<Self> {
        let program = HafFloatProgram::compile(model.features(), HAF_GRID_SIDE + 1)?;
        let step_deg = config.haf_roll_step_deg().ok_or_else(|| {
            PlannerError::Config("haf_grasping compatibility: roll step not whole degrees".into())
        })?;
        let area = config.haf_area_cm().ok_or_else(|| {
            PlannerError::Config("haf_grasping compatibility: area not whole centimetres".into())
        })?;
        // `float height_r = grasp_search_area_size_x_dir / 2 - boarder`: integer division of
        // the box (area + 2 x 7 cm), then minus 7.0f.
        let half_cells = area.map(|a| ((a + 14) / 2) as f32 - 7.0);
        Ok(HafSearch {
            program,
            step_deg,
            n_rolls: (HAF_ROLL_MAX_DEG / step_deg) as usize,
            half_cells,
            text_bound: TextBound::new(model, model.features().len()),
        })
    }

    fn transform(&self, cfg: &PlannerConfig, roll_rad: f32) -> HafGraspTransform {
        HafGraspTransform::new(cfg.centre_m, cfg.approach, cfg.z_offset_m as f32, roll_rad)
    }

    /// haf_grasping's grid of `points` at roll `roll_rad` (for pictures).
    pub(crate) fn roll_grid(
        &self,
        cfg: &PlannerConfig,
        points: &[[f32; 3]],
        roll_rad: f32,
    ) -> HeightGrid {
        let near = near_points(cfg, points);
        let mut g = HeightGrid::zeros(0, 0, 0.01);
        build_haf_grid_into(&near, &self.transform(cfg, roll_rad), &mut g);
        g
    }

    /// Every window the search scores, over all rolls (every roll, whatever
    /// `show_only_best_grasp`), in search order: [`crate::Planner::candidate_windows`].
    pub(crate) fn candidate_windows(
        &self,
        cfg: &PlannerConfig,
        points: &[[f32; 3]],
    ) -> Vec<GraspCell> {
        let near = near_points(cfg, points);
        let n_win = HAF_GRID_SIDE + 1 - WINDOW;
        let mut grid = HeightGrid::zeros(0, 0, 0.01);
        let mut out = Vec::new();
        for roll in 0..self.n_rolls {
            let angle = HafGraspTransform::roll_angle_rad(roll, self.step_deg);
            build_haf_grid_into(&near, &self.transform(cfg, angle), &mut grid);
            let keep = self.window_mask(&HafIntegralImage::new(&grid), roll, cfg);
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

    /// The grasp of window `cell` with `score`, as the search reports it:
    /// [`crate::Planner::grasp_at_window`] (`None` for a roll or window outside the search).
    pub(crate) fn grasp_at_window(
        &self,
        cfg: &PlannerConfig,
        points: &[[f32; 3]],
        cell: GraspCell,
        score: f64,
    ) -> Option<Grasp> {
        let n_win = HAF_GRID_SIDE + 1 - WINDOW;
        if cell.roll >= self.n_rolls || cell.top >= n_win || cell.left >= n_win {
            return None;
        }
        let near = near_points(cfg, points);
        let angle = HafGraspTransform::roll_angle_rad(cell.roll, self.step_deg);
        let mut grid = HeightGrid::zeros(0, 0, 0.01);
        build_haf_grid_into(&near, &self.transform(cfg, angle), &mut grid);
        Some(self.grasp_at(cfg, &grid, cell, score))
    }

    fn window_mask(&self, ii: &HafIntegralImage, roll: usize, cfg: &PlannerConfig) -> Vec<bool> {
        haf_window_mask(
            ii,
            roll,
            self.step_deg,
            self.half_cells,
            cfg.empty_radius_cells,
            cfg.empty_min_sum_m as f32,
        )
    }

    /// The search (see the module docs). `points` holds at least one finite point.
    pub(crate) fn plan(
        &self,
        model: &GraspModel,
        cfg: &PlannerConfig,
        points: &[[f32; 3]],
    ) -> Result<GraspSearch> {
        let near = near_points(cfg, points);
        let score = |k: usize| self.score_roll(model, cfg, &near, k);
        let wave = rayon::current_num_threads().max(1);
        let (rs, evals) = roll_loop(self.n_rolls, wave, cfg, score)?;
        let rolls_rad: Vec<f64> = (0..rs.len())
            .map(|k| ((k as u32 * self.step_deg) as f64).to_radians())
            .collect();
        let grasps = select(cfg, &rs, &evals, &rolls_rad, |cell, score| {
            Some(self.grasp_at(cfg, &rs[cell.roll].grid, cell, score))
        });
        Ok(GraspSearch {
            grasps,
            windows_scored: rs.iter().map(|r| r.scored).sum(),
            rolls: rs.len(),
            grid_side: HAF_GRID_SIDE,
        })
    }

    /// Grid, windows, features, text round trips, scaling and the model's decisions of roll
    /// number `k`.
    fn score_roll(
        &self,
        model: &GraspModel,
        cfg: &PlannerConfig,
        near: &[[f32; 3]],
        k: usize,
    ) -> Result<RollScores> {
        let roll = HafGraspTransform::roll_angle_rad(k, self.step_deg);
        let mut grid = HeightGrid::zeros(0, 0, 0.01);
        build_haf_grid_into(near, &self.transform(cfg, roll), &mut grid);
        let ii = HafIntegralImage::new(&grid);
        let keep = self.window_mask(&ii, k, cfg);
        let n_win = HAF_GRID_SIDE + 1 - WINDOW;
        let scored = keep.iter().filter(|&&k| k).count();
        let mut scores = vec![f64::NAN; n_win * n_win];
        if scored > 0 {
            let feats = self.program.extract_masked(&ii, &keep)?;
            let d = self.decisions(model, cfg, &feats.data, feats.n_features)?;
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

    /// The model's decisions for `f32` feature rows `data` (`nf` per row), after the text
    /// round trips haf_grasping's files put them through: the feature file's 4 digits, then
    /// svm-scale's arithmetic and its `%g`.
    ///
    /// With the votes evaluation only each decision's sign matters, and for a linear SVM with
    /// min-max scaling the round trips can move a decision by at most a bound computed from
    /// the weights (see [`TextBound`]); a row whose decision without them is farther from 0
    /// than that keeps it, and only the others (a few percent) take the round trips. The
    /// votes are the same as with every row rounded (a test checks it on the shared scenes).
    fn decisions(
        &self,
        model: &GraspModel,
        cfg: &PlannerConfig,
        data: &[f32],
        nf: usize,
    ) -> Result<Vec<f64>> {
        let rounded = |rows: &[f32]| -> Result<Vec<f64>> {
            // The feature file: `setprecision(4)`.
            let mut x: Vec<f64> = rows.iter().map(|&f| f as f64).collect();
            printf_g_round_in_place(&mut x, 4);
            // svm-scale: its arithmetic, then `%g`.
            model.scaler().transform_in_place(&mut x, nf);
            if !matches!(model.scaler(), Scaler::None) {
                printf_g_round_in_place(&mut x, 6);
            }
            Ok(model.model().decision_function(MatRef::new(&x, nf)?)?)
        };
        let shortcut = self
            .text_bound
            .as_ref()
            .filter(|_| cfg.evaluation == Evaluation::Votes);
        let Some(bound) = shortcut else {
            return rounded(data);
        };
        let mut x: Vec<f64> = data.iter().map(|&f| f as f64).collect();
        model.scaler().transform_in_place(&mut x, nf);
        let mut d = model.model().decision_function(MatRef::new(&x, nf)?)?;
        let undecided: Vec<usize> = (0..d.len())
            .filter(|&i| {
                let row = i * nf..(i + 1) * nf;
                // A NaN decision is not decided either.
                let decided = d[i].abs() > bound.of(&data[row.clone()], &x[row]);
                !decided
            })
            .collect();
        if !undecided.is_empty() {
            let rows: Vec<f32> = undecided
                .iter()
                .flat_map(|&i| data[i * nf..(i + 1) * nf].iter().copied())
                .collect();
            for (&i, v) in undecided.iter().zip(rounded(&rows)?) {
                d[i] = v;
            }
        }
        Ok(d)
    }

    /// haf_grasping's grasp of the window at `cell` (see the module docs, step 5).
    fn grasp_at(&self, cfg: &PlannerConfig, g: &HeightGrid, cell: GraspCell, score: f64) -> Grasp {
        let half = (HAF_GRID_SIDE / 2) as i64;
        let (r, c) = (cell.top + WINDOW / 2, cell.left + WINDOW / 2);
        // `x_gp_roll = -((float)(HEIGHT/2 - id_row)) / 100`
        let x = -((half - r as i64) as f32) / 100.0;
        let y = -((half - c as i64) as f32) / 100.0;
        let z = haf_grasp_height(g, r, c, cfg.finger_depth_m);
        let d = (cfg.opening_m.unwrap_or(0.06) / 2.0) as f32;
        let roll = HafGraspTransform::roll_angle_rad(cell.roll, self.step_deg);
        let t = self.transform(cfg, roll);
        let f1 = t.input_from_grasp([x - d, y, z]);
        let f2 = t.input_from_grasp([x + d, y, z]);
        // `(gp1_wcs[0] + gp2_wcs[0]) / 2.0`: a float sum, halved in double.
        let centre = [0, 1, 2].map(|k| (f1[k] + f2[k]) as f64 / 2.0);
        let a = cfg.approach;
        let norm = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        Grasp {
            finger_points: [f1.map(f64::from), f2.map(f64::from)],
            center: centre,
            approach: [a[0] / norm, a[1] / norm, a[2] / norm],
            roll_deg: (cell.roll as u32 * self.step_deg) as f64,
            opening_m: cfg.opening_m.unwrap_or(0.06),
            score,
            cell,
        }
    }
}

/// An upper bound on how far the text round trips can move the decision of a linear SVM on
/// one row, `a . |f| + b . |x| + c`, with `f` the row's `f32` features and `x` their min-max
/// scaled values without rounding.
///
/// Per feature: the 4-digit text moves `f` by at most 5e-4 |f| (half a unit of the 4th
/// significant digit), which scaling multiplies by `s = |upper - lower| / (max - min)`; the
/// 6-digit `%g` moves the scaled value by at most 5e-6 of it; the floating-point error of
/// scaling is a few ulps of `|lower| + |upper| + |x| + s (|f| + |min|)`. Each is weighted by
/// the feature's `|w|`, the constants are rounded up, and the decision's own summation error
/// (both decisions, at most 1e-13 of the size of the sum for some hundred features) is
/// added. A constant (skipped) feature scales to 0 with or without the text, and adds
/// nothing.
#[derive(Debug, Clone)]
struct TextBound {
    a: Vec<f64>,
    b: Vec<f64>,
    c: f64,
}

impl TextBound {
    /// The bound for `model` when it is a linear SVM with min-max scaling of `nf` features.
    fn new(model: &GraspModel, nf: usize) -> Option<Self> {
        let (
            AnyModel::SvmLinear(m),
            Scaler::MinMax {
                lower,
                upper,
                mins,
                maxs,
            },
        ) = (model.model(), model.scaler())
        else {
            return None;
        };
        if mins.len() < nf || maxs.len() < nf || m.w.len() != nf {
            return None;
        }
        let (ends, span) = (lower.abs() + upper.abs(), (upper - lower).abs());
        let (text4, text6, ulps) = (5.001e-4, 5.001e-6, 1e-12);
        let (mut a, mut b) = (vec![0.0; nf], vec![0.0; nf]);
        let mut c = ulps * (m.intercept.abs() + 1.0);
        for k in 0..nf {
            let (lo, hi) = (mins[k], maxs[k]);
            if lo == hi {
                continue;
            }
            let s = span / (hi - lo).abs();
            let w = m.w[k].abs();
            a[k] = 1.01 * w * s * text4 * (1.0 + text6) + ulps * w * s;
            b[k] = 1.01 * w * text6 + ulps * w;
            c += ulps * w * (ends + s * lo.abs());
        }
        Some(TextBound { a, b, c })
    }

    /// The bound for one row.
    #[inline]
    fn of(&self, f: &[f32], x: &[f64]) -> f64 {
        let mut sum = self.c;
        for k in 0..f.len() {
            sum += self.a[k] * (f[k] as f64).abs() + self.b[k] * x[k].abs();
        }
        sum
    }
}

/// haf_grasping's roll loop: rolls `0..n_rolls` scored by `score`, and their evaluation grids.
/// With `show_only_best_grasp` the loop stops after the first roll whose best value is at
/// least [`HAF_GRASPVAL_TOP`] (haf_grasping checks the best value so far before each roll);
/// rolls are then scored `wave` at a time in parallel, in order, so that no roll beyond the
/// stop's wave is computed. Without it every roll is scored in parallel.
pub(crate) fn roll_loop<F>(
    n_rolls: usize,
    wave: usize,
    cfg: &PlannerConfig,
    score: F,
) -> Result<(Vec<RollScores>, Vec<Vec<f64>>)>
where
    F: Fn(usize) -> Result<RollScores> + Sync,
{
    if cfg.haf_show_only_best_grasp {
        let (mut rs, mut evals) = (Vec::new(), Vec::new());
        let mut next = 0;
        while next < n_rolls {
            let end = (next + wave.max(1)).min(n_rolls);
            let batch: Vec<Result<RollScores>> = (next..end).into_par_iter().map(&score).collect();
            for r in batch {
                let r = r?;
                // Votes (checked by the configuration): an unscored neighbour votes -1.
                let ev = evaluate(&r, cfg, -1.0);
                let top = best_value(&ev);
                rs.push(r);
                evals.push(ev);
                if top >= HAF_GRASPVAL_TOP {
                    return Ok((rs, evals));
                }
            }
            next = end;
        }
        return Ok((rs, evals));
    }
    let per_roll: Vec<Result<RollScores>> = (0..n_rolls).into_par_iter().map(&score).collect();
    let mut rs = Vec::with_capacity(n_rolls);
    for r in per_roll {
        rs.push(r?);
    }
    let missing = missing_value(&rs, cfg);
    let evals: Vec<Vec<f64>> = rs.par_iter().map(|r| evaluate(r, cfg, missing)).collect();
    Ok((rs, evals))
}

/// The points that can land in some roll's grid (haf_grasping's grid covers |x|, |y| < 0.28 m
/// at every roll, so within 0.28 sqrt(2) m of the approach axis, plus a millimetre for the
/// `f32` rounding), unchanged: each roll transforms them from the input frame in `f32`.
fn near_points(cfg: &PlannerConfig, points: &[[f32; 3]]) -> Vec<[f32; 3]> {
    let t = cfg.grasp_frame(0.0).grasp_from_input();
    let r = 0.28 * std::f64::consts::SQRT_2 + 1e-3;
    points
        .par_iter()
        .with_min_len(4096)
        .filter(|p| {
            let q = t.apply_f32(**p);
            let (x, y) = (q[0] as f64, q[1] as f64);
            p.iter().all(|v| v.is_finite()) && x * x + y * y <= r * r
        })
        .copied()
        .collect()
}

/// The best value of an evaluation grid (`-inf` when it has no candidate).
fn best_value(ev: &[f64]) -> f64 {
    ev.iter()
        .copied()
        .filter(|v| !v.is_nan())
        .fold(f64::NEG_INFINITY, f64::max)
}

/// haf_grasping's finger height at cell (r, c): the highest cell of rows `r-4..=r+4`, columns
/// `c-4..=c+3` (starting from -10), minus `depth_m` as its `h_locmax_roll -= 0.01` does (the
/// float promoted to double, the difference rounded to float).
pub(crate) fn haf_grasp_height(g: &HeightGrid, r: usize, c: usize, depth_m: f64) -> f32 {
    let mut h = -10f32;
    for a in r as i64 - 4..r as i64 + 5 {
        for b in c as i64 - 4..c as i64 + 4 {
            if a >= 0 && b >= 0 && (a as usize) < g.rows && (b as usize) < g.cols {
                let v = g.get(a as usize, b as usize);
                if h < v {
                    h = v;
                }
            }
        }
    }
    (h as f64 - depth_m) as f32
}

/// haf_grasping's `pnt_in_box` for roll number `k`: which windows (`top * 43 + left`) of its
/// 56 x 56 grid are scored. `half_cells` are the rectangle's half sides (rows, columns),
/// `radius` and `min_sum` the emptiness test (4 and 0.03 in haf_grasping).
pub(crate) fn haf_window_mask(
    ii: &HafIntegralImage,
    k: usize,
    step_deg: u32,
    half_cells: [f32; 2],
    radius: usize,
    min_sum: f32,
) -> Vec<bool> {
    use topograsp_cloud::frames::HAF_PI;
    let n = HAF_GRID_SIDE;
    let n_win = n + 1 - WINDOW;
    // `float alpha_deg = -nr_roll*ROLL_STEPS_DEGREE - boxrot_angle_init*180/PI` (the box
    // rotation is 0), `float alpha = alpha_deg*PI/180`.
    let alpha_deg = (-(k as i64 * step_deg as i64)) as f64 as f32;
    let alpha = std::hint::black_box((alpha_deg as f64 * HAF_PI / 180.0) as f32);
    let (sa, ca) = (alpha.sin(), alpha.cos());
    let cx = (n / 2) as f32;
    let cy = cx;
    let [height_r, width_r] = half_cells;
    let cx1 = cx - sa * height_r;
    let cy1 = cy + ca * height_r;
    let cx2 = cx + sa * height_r;
    let cy2 = cy - ca * height_r;
    // `sin(alpha + PI/2)`: a double angle, double sine and cosine.
    let ap = alpha as f64 + HAF_PI / 2.0;
    let (sp, cp) = (ap.sin(), ap.cos());
    let (w, cxd, cyd) = (width_r as f64, cx as f64, cy as f64);
    let cx3 = (cxd - sp * w) as f32;
    let cy3 = (cyd + cp * w) as f32;
    let cx4 = (cxd + sp * w) as f32;
    let cy4 = (cyd - cp * w) as f32;
    let mut keep = vec![false; n_win * n_win];
    for i in 7..n - 7 {
        for j in 7..n - 7 {
            if i < radius + 1 || j < radius + 1 || i + radius > n || j + radius > n {
                continue;
            }
            let sum = ii.rect_sum(
                i - radius - 1,
                i + radius - 1,
                j - radius - 1,
                j + radius - 1,
            );
            let not_empty = sum > min_sum;
            if !not_empty {
                continue;
            }
            let (fi, fj) = (i as f32, j as f32);
            let t1 = (-sa * (-cx1 + fj) + ca * (-cy1 + fi)) as f64;
            let t2 = (-sa * (-cx2 + fj) + ca * (-cy2 + fi)) as f64;
            let t3 = (ca * (-cx3 + fj) + sa * (-cy3 + fi)) as f64;
            let t4 = (ca * (-cx4 + fj) + sa * (-cy4 + fi)) as f64;
            if t1 < 0.00001 && t2 > -0.00001 && t3 > -0.00001 && t4 < 0.00001 {
                keep[(i - 7) * n_win + (j - 7)] = true;
            }
        }
    }
    keep
}

#[cfg(test)]
mod tests;
