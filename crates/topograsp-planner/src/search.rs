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
//! scene for every grasp. Each roll bins only the points within reach of a window it scores
//! ([`Near::for_search`]); the grid of every point, which the refit of `centre_on_object`
//! reads beyond the chosen window, is built only for the rolls of the grasps it refits. All of
//! it gives the same numbers as the roll-by-roll search did (tests/bit_identical.rs).

use rayon::prelude::*;
use topograsp_features::WINDOW;
use topograsp_grid::{
    build_grid_turned_columns_into, build_grid_turned_into, GridConfig, HeightGrid, IntegralImage,
};
use topograsp_learn::{MatRef, Model};

use crate::choice::{evaluate, missing_value, select, Grasp, GraspCell, GraspSearch, RollScores};
use crate::fingers::{chosen_grasp, grasp_at};
use crate::near::Near;
use crate::{GraspModel, PlannerConfig, Result};

/// The grid configuration of every roll.
pub(crate) fn grid_config(cfg: &PlannerConfig) -> GridConfig {
    GridConfig::square(cfg.grid_side(), cfg.resolution_m)
}

/// The height grid of roll `roll_rad` of the points `near`.
pub(crate) fn roll_grid(cfg: &PlannerConfig, near: &Near, roll_rad: f64) -> HeightGrid {
    let mut g = HeightGrid::zeros(0, 0, cfg.resolution_m);
    build_grid_turned_into(&near.points, roll_rad, &grid_config(cfg), &mut g);
    g
}

/// One roll's grid with the windows to score.
struct RollWindows {
    grid: HeightGrid,
    n_win: usize,
    windows: Vec<usize>,
}

/// The largest matrix (values) a thread keeps for its next search: 32 MB, twice the
/// default search's on `table2` with the HAF+SHAF features (5,906 x 323).
const MATRIX_KEPT_VALUES: usize = 1 << 22;

thread_local! {
    /// The feature matrix of the last search on this thread (at most [`MATRIX_KEPT_VALUES`]),
    /// so that the next one does not allocate and zero it again (on `table2` with the SVM the
    /// zeroing was about 8 % of the search).
    static MATRIX: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Rows per parallel task of the feature extraction and scaling (a task's rows stay in the
/// core's cache between the two).
const ROWS_PER_TASK: usize = 64;

/// The search of [`crate::Planner::plan`] in the default mode; `points` holds a finite point.
pub(crate) fn plan(
    model: &GraspModel,
    cfg: &PlannerConfig,
    points: &[[f32; 3]],
) -> Result<GraspSearch> {
    Ok(search_near(model, cfg, &Near::for_search(cfg, points))?.0)
}

/// [`plan`] on the scene's near points, and how many rolls' grids of every point the refit
/// built.
fn search_near(
    model: &GraspModel,
    cfg: &PlannerConfig,
    near: &Near,
) -> Result<(GraspSearch, usize)> {
    let rolls = cfg.rolls_rad();
    let gcfg = grid_config(cfg);
    let n = gcfg.rows;
    let rs = score_rolls(model, cfg, near, &rolls, &gcfg)?;
    let windows_scored = rs.iter().map(|r| r.scored).sum();
    let missing = missing_value(&rs, cfg);
    let evals: Vec<Vec<f64>> = rs.par_iter().map(|r| evaluate(r, cfg, missing)).collect();
    // The grid of every point of a roll, for the refit, which may read beyond the scored
    // windows: built the first time it reads a cell there (the scored grid is that grid when the
    // search bins every point).
    let mut whole: Vec<Option<HeightGrid>> = rolls.iter().map(|_| None).collect();
    let grasps = select(cfg, &rs, &evals, &rolls, |cell, score| {
        let roll = rolls[cell.roll];
        let scored = &rs[cell.roll].grid;
        let slot = &mut whole[cell.roll];
        let every_point = move || {
            // Moved out of the closure (which is then `FnOnce`), so the grid may outlive it.
            let kept = slot;
            whole_grid(cfg, near, roll, scored, kept)
        };
        chosen_grasp(cfg, near, scored, every_point, cell, roll, score)
    });
    let wholes = whole.iter().filter(|g| g.is_some()).count();
    let search = GraspSearch {
        grasps,
        windows_scored,
        rolls: rolls.len(),
        grid_side: n,
    };
    Ok((search, wholes))
}

/// The grid of every point of roll `roll`: `scored` (the grid the search scored) when the
/// search binned every point, else built once and kept in `slot` (a roll whose emptiness test
/// was in doubt is binned again, though its scored grid is that grid: rare, and still right).
fn whole_grid<'a>(
    cfg: &PlannerConfig,
    near: &Near,
    roll: f64,
    scored: &'a HeightGrid,
    slot: &'a mut Option<HeightGrid>,
) -> &'a HeightGrid {
    if near.inner.is_none() {
        return scored;
    }
    slot.get_or_insert_with(|| roll_grid(cfg, near, roll))
}

/// Every roll's grid and the decision value of each window it scores. The features of all
/// rolls are written straight into one matrix (in tasks of [`ROWS_PER_TASK`] rows, each scaled
/// while it is in cache) and scored in one call.
fn score_rolls(
    model: &GraspModel,
    cfg: &PlannerConfig,
    near: &Near,
    rolls: &[f64],
    gcfg: &GridConfig,
) -> Result<Vec<RollScores>> {
    let nf = model.features().len();
    let per_roll: Vec<RollWindows> = rolls
        .par_iter()
        .map(|&roll| roll_windows(cfg, near, roll, gcfg))
        .collect();
    let total: usize = per_roll.iter().map(|r| r.windows.len()).sum();
    // The matrix of the last search on this thread, replaced only when too small (by a
    // zeroed allocation, which the allocator gets as fresh pages instead of writing zeros):
    // every row is written by its task before anything reads it.
    let mut matrix = MATRIX.with(|m| std::mem::take(&mut *m.borrow_mut()));
    if matrix.len() < total * nf {
        matrix = vec![0.0; total * nf];
    }
    let x = &mut matrix[..total * nf];
    let mut tasks = Vec::with_capacity(total / ROWS_PER_TASK + rolls.len());
    let mut rest = &mut x[..];
    for r in &per_roll {
        let (mine, tail) = rest.split_at_mut(r.windows.len() * nf);
        rest = tail;
        for (ws, out) in r
            .windows
            .chunks(ROWS_PER_TASK)
            .zip(mine.chunks_mut(ROWS_PER_TASK * nf))
        {
            tasks.push((&r.grid, ws, out));
        }
    }
    let scaler = model.scaler();
    tasks
        .into_par_iter()
        .try_for_each(|(grid, ws, out)| -> Result<()> {
            model.features().extract_windows_into(grid, ws, out)?;
            scaler.transform_in_place(out, nf);
            Ok(())
        })?;
    let scores = if total > 0 {
        model.model().decision_function(MatRef::new(x, nf)?)?
    } else {
        Vec::new()
    };
    if matrix.len() <= MATRIX_KEPT_VALUES {
        MATRIX.with(|m| *m.borrow_mut() = matrix);
    }
    let mut rs = Vec::with_capacity(per_roll.len());
    let mut at = 0;
    for r in per_roll {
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
    Ok(rs)
}

/// The grid of one roll and the windows that pass the area and emptiness tests. With only
/// the points within reach of the scored windows binned ([`Near::for_search`]), an emptiness
/// sum within the rounding bound of the threshold sends the roll back to the grid of every
/// point, so the windows are always those of that grid.
fn roll_windows(cfg: &PlannerConfig, near: &Near, roll: f64, gcfg: &GridConfig) -> RollWindows {
    let n = gcfg.rows;
    let n_win = n + 1 - WINDOW;
    let mut grid = HeightGrid::zeros(0, 0, gcfg.resolution_m);
    build_grid_turned_columns_into(&near.columns, roll, gcfg, &mut grid);
    let margin_m = near.inner.as_ref().map_or(0.0, |i| 2.0 * i.sum_error_m);
    let keep = match window_mask(cfg, &IntegralImage::new(&grid), roll, n, margin_m) {
        Some(keep) => keep,
        None => {
            build_grid_turned_into(&near.points, roll, gcfg, &mut grid);
            window_mask(cfg, &IntegralImage::new(&grid), roll, n, 0.0).expect("no margin, no doubt")
        }
    };
    let windows = (0..keep.len()).filter(|&k| keep[k]).collect();
    RollWindows {
        grid,
        n_win,
        windows,
    }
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
        let keep = window_mask(cfg, &IntegralImage::new(&grid), angle, n, 0.0)
            .expect("no margin, no doubt");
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
/// neighbourhood. `None` when an emptiness sum lies within `margin_m` of the threshold (the
/// caller's doubt about its last bits).
fn window_mask(
    cfg: &PlannerConfig,
    ii: &IntegralImage,
    roll: f64,
    n: usize,
    margin_m: f64,
) -> Option<Vec<bool>> {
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
            if margin_m > 0.0 && (sum - cfg.empty_min_sum_m).abs() <= margin_m {
                return None;
            }
            if sum > cfg.empty_min_sum_m {
                keep[t * n_win + l] = true;
            }
        }
    }
    Some(keep)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fingers::{fitted_fingers, strip_box};
    use topograsp_cloud::RigidTransform;

    /// The search as it was before issue 21, window by window: every point binned into every
    /// roll's grid, the mask from that grid, each window's features through the one-window
    /// path, each roll scaled and scored on its own.
    fn reference_scores(
        model: &GraspModel,
        cfg: &PlannerConfig,
        points: &[[f32; 3]],
    ) -> Vec<Vec<f64>> {
        let near = Near::new(cfg, points);
        let n = cfg.grid_side();
        let n_win = n + 1 - WINDOW;
        let nf = model.features().len();
        cfg.rolls_rad()
            .iter()
            .map(|&roll| {
                let grid = roll_grid(cfg, &near, roll);
                let keep = window_mask(cfg, &IntegralImage::new(&grid), roll, n, 0.0).unwrap();
                let kept: Vec<usize> = (0..keep.len()).filter(|&k| keep[k]).collect();
                let mut x = vec![0.0; kept.len() * nf];
                for (row, &w) in x.chunks_exact_mut(nf).zip(&kept) {
                    model
                        .features()
                        .extract_grid_window(&grid, w / n_win, w % n_win, row)
                        .unwrap();
                }
                model.scaler().transform_in_place(&mut x, nf);
                let mut s = vec![f64::NAN; n_win * n_win];
                if !kept.is_empty() {
                    let d = model
                        .model()
                        .decision_function(MatRef::new(&x, nf).unwrap())
                        .unwrap();
                    for (&w, &d) in kept.iter().zip(&d) {
                        s[w] = if d.is_nan() { f64::NEG_INFINITY } else { d };
                    }
                }
                s
            })
            .collect()
    }

    fn assert_same_scores(
        model: &GraspModel,
        cfg: &PlannerConfig,
        points: &[[f32; 3]],
        what: &str,
    ) {
        let want = reference_scores(model, cfg, points);
        let near = Near::for_search(cfg, points);
        let got = score_rolls(model, cfg, &near, &cfg.rolls_rad(), &grid_config(cfg)).unwrap();
        assert_eq!(got.len(), want.len());
        for (r, (g, w)) in got.iter().zip(&want).enumerate() {
            let gb: Vec<u64> = g.scores.iter().map(|v| v.to_bits()).collect();
            let wb: Vec<u64> = w.iter().map(|v| v.to_bits()).collect();
            assert_eq!(gb, wb, "{what}: roll {r}");
        }
    }

    fn table2() -> (Vec<[f32; 3]>, PlannerConfig) {
        let haf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/haf");
        let file = haf.join("table2_mult_obj_rcs_1428580941635676.pcd");
        assert!(
            file.exists(),
            "../shared/haf is needed (CI lays it beside the clone)"
        );
        let cloud = topograsp_cloud::read_cloud(&file).unwrap().cloud;
        let (lo, hi) = cloud.bounds().unwrap();
        let cfg = PlannerConfig {
            centre_m: [
                (lo[0] as f64 + hi[0] as f64) / 2.0,
                (lo[1] as f64 + hi[1] as f64) / 2.0,
                0.0,
            ],
            // The scores do not depend on the refit (the `issue21_...` tests test it).
            centre_on_object: false,
            ..PlannerConfig::default()
        };
        (cloud.points, cfg)
    }

    #[test]
    fn every_window_scores_as_the_window_by_window_search_did() {
        let (points, cfg) = table2();
        // The search really bins only the inner points on this scene (about four fifths).
        let near = Near::for_search(&cfg, &points);
        let inner = near
            .inner
            .as_ref()
            .expect("the inner points are used on table2");
        assert!(
            near.columns.len() * 10 < near.points.len() * 9,
            "{} of {}",
            near.columns.len(),
            near.points.len()
        );
        assert!(
            inner.sum_error_m > 0.0 && inner.sum_error_m < 1e-9,
            "{}",
            inner.sum_error_m
        );
        let forest = GraspModel::builtin().unwrap();
        assert_same_scores(&forest, &cfg, &points, "forest");
        let svm = GraspModel::builtin_haf_shaf_svm().unwrap();
        let small = PlannerConfig {
            area_m: [0.08, 0.1],
            ..cfg.clone()
        };
        assert_same_scores(&svm, &small, &points, "svm, 8 x 10 cm");
        // Other rolls, and the refit on (the search still bins the inner points only).
        let other = PlannerConfig {
            roll_step_rad: 25f64.to_radians(),
            centre_on_object: true,
            ..cfg.clone()
        };
        assert!(Near::for_search(&other, &points).inner.is_some());
        assert_same_scores(&forest, &other, &points, "forest, 25 degree rolls, refit");
    }

    #[test]
    fn an_emptiness_sum_at_the_threshold_bins_every_point() {
        let (points, cfg) = table2();
        // The threshold set to one window's own emptiness sum: that roll's mask is in doubt on
        // the inner points' grid and is taken from the grid of every point.
        let near = Near::new(&cfg, &points);
        let n = cfg.grid_side();
        let roll = cfg.rolls_rad()[3];
        let grid = roll_grid(&cfg, &near, roll);
        let ii = IntegralImage::new(&grid);
        let sum = ii.rect_sum(20, 27, 25, 32);
        assert!(sum > 0.1, "{sum}");
        let at = PlannerConfig {
            empty_min_sum_m: sum,
            ..cfg.clone()
        };
        assert!(window_mask(&at, &ii, roll, n, 1e-12).is_none());
        assert!(window_mask(&cfg, &ii, roll, n, 1e-12).is_some());
        assert_same_scores(
            &GraspModel::builtin().unwrap(),
            &at,
            &points,
            "threshold at a sum",
        );
    }

    #[test]
    fn heights_of_both_zeros_give_the_reference_scores() {
        // A 4 x 4 x 5 cm box on a table whose heights alternate between 0 and -0 (where `max`
        // may keep either zero): the search bins every point then, and scores as before.
        let mut points = Vec::new();
        for a in -90..=90 {
            for b in -90..=90 {
                let (x, y) = (a as f32 * 0.003, b as f32 * 0.003);
                let on_box = x.abs() < 0.02 && (y - 0.05).abs() < 0.02;
                let z = if on_box {
                    0.05
                } else if (a + b) % 2 == 0 {
                    0.0
                } else {
                    -0.0
                };
                points.push([x, y, z]);
            }
        }
        let cfg = PlannerConfig {
            centre_on_object: false,
            ..PlannerConfig::default()
        };
        let near = Near::for_search(&cfg, &points);
        let minus_zero = near
            .points
            .iter()
            .any(|p| p[2].to_bits() == (-0.0f32).to_bits());
        assert_eq!(near.inner.is_none(), minus_zero);
        assert_same_scores(&GraspModel::builtin().unwrap(), &cfg, &points, "both zeros");
        let svm = GraspModel::builtin_haf_shaf_svm().unwrap();
        assert_same_scores(&svm, &cfg, &points, "both zeros, svm");
    }

    /// Every field of every grasp as its exact bits, and the search's counts.
    fn assert_same_search(got: &GraspSearch, want: &GraspSearch, what: &str) {
        let counts = |s: &GraspSearch| (s.windows_scored, s.rolls, s.grid_side, s.grasps.len());
        assert_eq!(counts(got), counts(want), "{what}");
        let bits = |g: &Grasp| -> Vec<u64> {
            g.finger_points
                .iter()
                .flatten()
                .chain(&g.center)
                .chain(&g.approach)
                .chain([&g.roll_deg, &g.opening_m, &g.score])
                .map(|v| v.to_bits())
                .collect()
        };
        for (k, (g, w)) in got.grasps.iter().zip(&want.grasps).enumerate() {
            assert_eq!(bits(g), bits(w), "{what}: grasp {k}");
            assert_eq!(g.cell, w.cell, "{what}: grasp {k}");
        }
    }

    #[test]
    fn issue21_the_refit_on_the_inner_points_answers_as_binning_every_point() {
        let haf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/haf");
        let (table2_points, table2_cfg) = table2();
        let pcd3 = topograsp_cloud::read_cloud(&haf.join("pcd3.pcd"))
            .unwrap()
            .cloud
            .points;
        let scenes = [
            ("table2", table2_points.clone(), table2_cfg.centre_m),
            // the other centres of tests/bit_identical.rs
            ("table2b", table2_points, [0.134, 0.18, 0.0]),
            ("pcd3", pcd3, [-0.001, 0.021, 0.0]),
        ];
        let models = [
            ("forest", GraspModel::builtin().unwrap()),
            ("svm", GraspModel::builtin_haf_shaf_svm().unwrap()),
        ];
        for (scene, points, centre_m) in &scenes {
            for (name, model) in &models {
                for (area_m, top_n) in [([0.18, 0.30], 5), ([0.18, 0.30], 12), ([0.1, 0.1], 12)] {
                    let cfg = PlannerConfig {
                        centre_m: *centre_m,
                        area_m,
                        top_n,
                        ..PlannerConfig::default()
                    };
                    assert!(cfg.centre_on_object, "the refit is the default");
                    let what = format!("{scene}, {name}, area {area_m:?}, top {top_n}");
                    let near = Near::for_search(&cfg, points);
                    let got = plan(model, &cfg, points).unwrap();
                    let (again, wholes) = search_near(model, &cfg, &near).unwrap();
                    assert_same_search(&again, &got, &what);
                    let all = Near::for_search_binning_all(&cfg, points);
                    assert!(all.inner.is_none());
                    let (want, _) = search_near(model, &cfg, &all).unwrap();
                    assert_same_search(&got, &want, &what);
                    // The inner points (about four fifths of table2's near points; all of
                    // pcd3's, a small scene) were binned, and no grasp's refit read a cell
                    // beyond them: no grid of every point was built.
                    assert!(near.inner.is_some(), "{what}");
                    if scene.starts_with("table2") {
                        assert!(near.columns.len() * 10 < near.points.len() * 9, "{what}");
                    }
                    assert_eq!(wholes, 0, "{what}");
                    if area_m[0] > 0.1 {
                        assert!(got.grasps.len() >= 5, "{what}");
                    }
                }
            }
        }
    }

    #[test]
    fn a_kept_matrix_of_garbage_gives_the_same_search() {
        // The thread's kept matrix full of NaN (as a larger earlier search could leave it,
        // with other values): every row is written before it is scored, so the search equals
        // one on a fresh thread, and the matrix is kept for the next search.
        let (points, cfg) = table2();
        let model = GraspModel::builtin_haf_shaf_svm().unwrap();
        let fresh = {
            let (points, cfg, model) = (points.clone(), cfg.clone(), model.clone());
            std::thread::spawn(move || plan(&model, &cfg, &points).unwrap())
                .join()
                .unwrap()
        };
        MATRIX.with(|m| *m.borrow_mut() = vec![f64::NAN; 3_000_000]);
        let got = plan(&model, &cfg, &points).unwrap();
        assert_same_search(&got, &fresh, "kept NaN matrix");
        assert_eq!(MATRIX.with(|m| m.borrow().len()), 3_000_000);
        assert_eq!(got.windows_scored * model.features().len(), 5906 * 323);
    }

    /// A 6 x 50 cm box, 5 cm high, long along y from y = -0.13 m, on a table of points every
    /// 5 mm over 70 x 70 cm: its run across the closing line goes past the inner points.
    fn long_box_past_the_inner_points() -> Vec<[f32; 3]> {
        let mut points = Vec::new();
        for a in -70..=70 {
            for b in -70..=70 {
                let (x, y) = (a as f32 * 0.005, b as f32 * 0.005);
                let on = x.abs() < 0.03 && (y - 0.12).abs() < 0.25;
                points.push([x, y, if on { 0.05 } else { 0.0 }]);
            }
        }
        points
    }

    #[test]
    fn issue21_a_run_past_the_inner_points_is_read_on_the_grid_of_every_point() {
        let points = long_box_past_the_inner_points();
        // A 4 x 4 cm search area in the default 56 x 56 grid: the inner points reach 13.7 cm
        // from its centre, the box and the grid 28 cm.
        let cfg = PlannerConfig {
            area_m: [0.04, 0.04],
            grid_side: Some(56),
            ..PlannerConfig::default()
        };
        let model = GraspModel::builtin().unwrap();
        let near = Near::for_search(&cfg, &points);
        let inner = near.inner.as_ref().expect("the inner points are binned");
        // The area's half-diagonal and a window's (2 + 7 cells times sqrt 2), half a cell.
        let same_m = 0.09 * 2f64.sqrt() + 0.005;
        assert!(
            (inner.same_within_m - same_m).abs() < 1e-15,
            "{}",
            inner.same_within_m
        );
        let got = plan(&model, &cfg, &points).unwrap();
        let (again, wholes) = search_near(&model, &cfg, &near).unwrap();
        assert_same_search(&again, &got, "again");
        let (want, _) =
            search_near(&model, &cfg, &Near::for_search_binning_all(&cfg, &points)).unwrap();
        assert_same_search(&got, &want, "long box");
        // The best grasp closes across the box at y = 0 (window centre column 28), where the
        // box's run across the closing line spans columns 15..=55 (y = -0.13 m to the grid's
        // edge): it moves to the run's middle, corner 35 (y = 0.07 m), reading beyond the
        // inner points; four rolls' grids of every point were built.
        assert_eq!(wholes, 4);
        assert_eq!(got.grasps.len(), 3);
        let best = &got.grasps[0];
        assert_eq!((best.cell.roll, best.cell.top, best.cell.left), (0, 22, 28));
        assert_eq!(best.center, [0.0, 0.07, 0.05f32 as f64 - 0.01]);
        // Trusting the inner points' grid everywhere, the run ends with them (column 41) and
        // the grasp stays at y = 0: the grid of every point is what gave the answer.
        let mut trusting = Near::for_search(&cfg, &points);
        trusting.inner.as_mut().unwrap().same_within_m = f64::INFINITY;
        let (wrong, none) = search_near(&model, &cfg, &trusting).unwrap();
        assert_eq!(none, 0);
        let first = &wrong.grasps[0];
        assert_eq!(
            (first.cell.roll, first.cell.top, first.cell.left),
            (0, 22, 21)
        );
        assert_eq!(first.center, [0.0, 0.0, 0.05f32 as f64 - 0.01]);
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
