//! haf_grasping's roll loop, window test and finger height, by hand.

use std::sync::atomic::{AtomicUsize, Ordering};

use super::*;
use crate::config::HAF_GRASPVAL_TOP;
use crate::Planner;

/// A roll of 9 x 9 windows, all voting +1 except those listed (-1): the centre window (4, 4)
/// is the only one with all 29 kernel neighbours inside, so it has the roll's best value.
fn roll(no: &[(usize, usize)]) -> RollScores {
    let n_win = 9;
    let mut scores = vec![1.0; n_win * n_win];
    for &(t, l) in no {
        scores[t * n_win + l] = -0.5;
    }
    RollScores {
        grid: HeightGrid::zeros(0, 0, 0.01),
        n_win,
        scores,
        scored: n_win * n_win,
    }
}

fn haf_cfg(show_only_best: bool) -> PlannerConfig {
    PlannerConfig {
        haf_show_only_best_grasp: show_only_best,
        ..PlannerConfig::haf_grasping()
    }
}

#[test]
fn the_early_stop_stops_where_haf_grasping_stops() {
    // The windows (2..=6, 4) have all 29 neighbours inside a 9 x 9 roll: with every window
    // voting +1 their value is 123. One window voting -1 at (4, 4) takes 2 x 3 (the weight
    // of (+-2, 0)) from the best of them, (2, 4) and (6, 4): 117; at (4, 3) it takes 2 x 2
    // (the weight of (+-2, -1)): 119. Best values per roll: 117, 119, 123, 123.
    let tops = [vec![(4, 4)], vec![(4, 3)], vec![], vec![]];
    let calls = AtomicUsize::new(0);
    let score = |k: usize| {
        calls.fetch_add(1, Ordering::SeqCst);
        Ok(roll(&tops[k]))
    };
    let best = |evals: &[Vec<f64>]| -> Vec<f64> { evals.iter().map(|e| best_value(e)).collect() };
    // show_only_best_grasp false: all four rolls; the best is the first 123 (roll 2).
    let (rs, evals) = roll_loop(4, 1, &haf_cfg(false), score).unwrap();
    assert_eq!(rs.len(), 4);
    assert_eq!(best(&evals), [117.0, 119.0, 123.0, 123.0]);
    assert_eq!(calls.swap(0, Ordering::SeqCst), 4);
    // true: haf_grasping checks "best so far >= 119" before each roll: after roll 1 it stops.
    assert_eq!(HAF_GRASPVAL_TOP, 119.0);
    for wave in [1, 2] {
        let (rs, evals) = roll_loop(4, wave, &haf_cfg(true), score).unwrap();
        assert_eq!(rs.len(), 2, "wave {wave}");
        assert_eq!(best(&evals), [117.0, 119.0]);
        // Nothing beyond the stop's wave is computed.
        assert_eq!(calls.swap(0, Ordering::SeqCst), 2);
    }
    // A wave of 3 scores roll 2 as well, but the loop still ends at roll 1.
    let (rs, _) = roll_loop(4, 3, &haf_cfg(true), score).unwrap();
    assert_eq!(rs.len(), 2);
    assert_eq!(calls.swap(0, Ordering::SeqCst), 3);
    // A first roll at 123 stops at once; no roll reaching 119 searches them all.
    let (rs, _) = roll_loop(4, 1, &haf_cfg(true), |_| Ok(roll(&[]))).unwrap();
    assert_eq!(rs.len(), 1);
    let (rs, _) = roll_loop(4, 2, &haf_cfg(true), |_| Ok(roll(&[(4, 4)]))).unwrap();
    assert_eq!(rs.len(), 4);
}

#[test]
fn the_grasp_height_takes_rows_r_minus_4_to_r_plus_4_and_columns_c_minus_4_to_c_plus_3() {
    let (r, c) = (30usize, 25usize);
    let base = || {
        let mut g = HeightGrid::zeros(56, 56, 0.01);
        g.cells.fill(0.15);
        g
    };
    // (h as f64 - 0.01) as f32, as `float h; h -= 0.01;` gives.
    let expect = |h: f32| (h as f64 - 0.01) as f32;
    assert_eq!(haf_grasp_height(&base(), r, c, 0.01), expect(0.15));
    for (a, b, counts) in [
        (r + 4, c, true), // row r+4: in haf_grasping's window (topograsp's default stops at r+3)
        (r - 4, c, true),
        (r + 5, c, false),
        (r - 5, c, false),
        (r, c + 3, true),
        (r, c - 4, true),
        (r, c + 4, false),
        (r, c - 5, false),
        (r + 4, c - 4, true),
    ] {
        let mut g = base();
        g.set(a, b, 0.31);
        let want = if counts { expect(0.31) } else { expect(0.15) };
        assert_eq!(haf_grasp_height(&g, r, c, 0.01), want, "cell ({a}, {b})");
    }
}

#[test]
fn the_window_test_is_haf_grasping_s_box_and_off_centre_square() {
    // A flat grid of 0.15 (the lifted table): every window's square holds 81 x 0.15 > 0.03,
    // so only the rectangle decides: rows 28 -/+ 9, columns 28 -/+ 15 at roll 0 (the box
    // 32 x 44 minus 7 cm a side).
    let mut g = HeightGrid::zeros(56, 56, 0.01);
    g.cells.fill(0.15);
    let ii = HafIntegralImage::new(&g);
    let kept = |mask: &[bool]| -> Vec<(usize, usize)> {
        (0..mask.len())
            .filter(|&k| mask[k])
            .map(|k| (k / 43 + 7, k % 43 + 7))
            .collect()
    };
    let m0 = kept(&haf_window_mask(&ii, 0, 15, [9.0, 15.0], 4, 0.03));
    assert_eq!(m0.len(), 19 * 31);
    assert!(m0
        .iter()
        .all(|&(i, j)| (19..=37).contains(&i) && (13..=43).contains(&j)));
    // Roll 6 (90 degrees): the rectangle turned, rows 28 -/+ 15, columns 28 -/+ 9; the float
    // cosine (-4.4e-8) moves no cell across.
    let m6 = kept(&haf_window_mask(&ii, 6, 15, [9.0, 15.0], 4, 0.03));
    assert_eq!(m6.len(), 31 * 19);
    assert!(m6
        .iter()
        .all(|&(i, j)| (13..=43).contains(&i) && (19..=37).contains(&j)));
    // The emptiness square: one 5 cm cell at (30, 30) on an empty grid is seen by the cells
    // (i, j) whose rows i-5..=i+3 and columns j-5..=j+3 hold it: i, j in 27..=35 (9 x 9, one
    // cell off-centre), not the symmetric 8 x 8 around the window's centre.
    let mut g = HeightGrid::zeros(56, 56, 0.01);
    g.set(30, 30, 0.05);
    let ii = HafIntegralImage::new(&g);
    let m = kept(&haf_window_mask(&ii, 0, 15, [9.0, 15.0], 4, 0.03));
    let want: Vec<(usize, usize)> = (27..=35)
        .flat_map(|i| (27..=35).map(move |j| (i, j)))
        .collect();
    assert_eq!(m, want);
    // 0.03 itself is not enough (strictly greater).
    let mut g = HeightGrid::zeros(56, 56, 0.01);
    g.set(30, 30, 0.03);
    let ii = HafIntegralImage::new(&g);
    assert!(kept(&haf_window_mask(&ii, 0, 15, [9.0, 15.0], 4, 0.03)).is_empty());
}

/// A planner in haf_grasping mode whose model (a linear SVM on the built-in HAF+SHAF read in
/// compatibility mode) says yes everywhere.
fn compat_planner(cfg: PlannerConfig) -> Planner {
    use topograsp_features::{parse_spec, SpecOptions};
    use topograsp_learn::learners::AnyModel;
    use topograsp_learn::svm_linear::SvmLinearModel;
    let opts = SpecOptions {
        haf_grasping_compat: true,
        ..SpecOptions::default()
    };
    let fs = parse_spec("haf,shaf", &opts).unwrap();
    let svm = SvmLinearModel {
        w: vec![0.0; fs.len()],
        intercept: 1.0,
        prob_ab: None,
        passes: 0,
        converged: true,
    };
    let model = GraspModel::new(fs, Scaler::None, AnyModel::SvmLinear(svm), "yes").unwrap();
    Planner::new(model, cfg).unwrap()
}

#[test]
fn in_compat_mode_the_border_point_x_minus_0_2_lands_in_haf_grasping_s_row_8() {
    // A point at x = -0.2 (search centre 0, lift 0.15 m).
    let pts = [[-0.2f32, 0.0, 0.05], [0.0, 0.0, 0.02]];
    let cfg = PlannerConfig::haf_grasping();
    let g = compat_planner(cfg.clone()).roll_grid(&pts, 0.0);
    // -0.2f + 0.28f = 0.08f, times 100 = 8.0f: row 8; the centre point in row 28.
    assert_eq!(g.get(8, 28), 0.05f32 + 0.15f32);
    assert_eq!(g.get(28, 28), 0.02f32 + 0.15f32);
    assert_eq!(g.get(7, 28), 0.0);
    // topograsp's own f64 search puts it in row 7.
    let own = Planner::new(
        compat_planner(cfg.clone()).model().clone(),
        PlannerConfig {
            haf_grasping_quirks: false,
            opening_m: None,
            ..cfg
        },
    )
    .unwrap();
    let g = own.roll_grid(&pts, 0.0);
    assert!((g.get(7, 28) - 0.2).abs() < 1e-6, "{}", g.get(7, 28));
    assert_eq!(g.get(8, 28), 0.0);
}

#[test]
fn a_compat_search_reports_haf_grasping_s_grasp_by_hand() {
    // A 3 x 3 cm block of 4 cm on a table sampled every 5 mm, centred on the search centre
    // (0.1, -0.2). The model says yes to every window, so every scored window votes +1 and
    // the best value is 123 at the first roll; haf_grasping's tie-break takes the middle of
    // the longest run of 123s in the first row that has one.
    let mut pts = Vec::new();
    for a in -60i32..=60 {
        for b in -60i32..=60 {
            let (x, y) = (0.1 + a as f32 * 0.005, -0.2 + b as f32 * 0.005);
            let on = a.abs() <= 3 && b.abs() <= 3;
            pts.push([x, y, if on { 0.04 } else { 0.0 }]);
        }
    }
    let cfg = PlannerConfig {
        centre_m: [0.1, -0.2, 0.0],
        top_n: 1,
        ..PlannerConfig::haf_grasping()
    };
    let p = compat_planner(cfg.clone());
    let r = p.plan(&pts).unwrap();
    let g = &r.grasps[0];
    assert_eq!(g.score, 123.0);
    assert_eq!(g.roll_deg, 0.0);
    assert_eq!(r.grid_side, 56);
    // Rows 19..=37 of cells are scored: the first row with a run of 123s is 21 (two rows of
    // scored windows above it), whose run spans columns 17..=39 (4 columns in from the
    // rectangle's 13..=43): 23 long, middle 39 - 23 / 2 = 28.
    let (r_cell, c_cell) = (g.cell.top + 7, g.cell.left + 7);
    assert_eq!((r_cell, c_cell), (21, 28));
    // x = -(28 - 21) / 100 in f32, fingers 3 cm either side, in the input frame.
    let x = -(7.0f32) / 100.0;
    // The block (rows 26..=29) is outside the finger-height window (rows 17..=25): the
    // lifted table's 0.15, minus 1 cm.
    let z = (0.15f32 as f64 - 0.01) as f32;
    let t = HafGraspTransform::new(cfg.centre_m, cfg.approach, 0.15, 0.0);
    assert_eq!(
        g.finger_points[0],
        t.input_from_grasp([x - 0.03, 0.0, z]).map(f64::from)
    );
    assert_eq!(
        g.finger_points[1],
        t.input_from_grasp([x + 0.03, 0.0, z]).map(f64::from)
    );
    assert!((g.center[0] - (0.1 - 0.07)).abs() < 1e-6);
    assert!((g.center[1] + 0.2).abs() < 1e-6);
    assert!((g.center[2] + 0.01).abs() < 1e-6);
    // With show_only_best_grasp the loop stops after roll 0 (123 >= 119): same grasp.
    let best_only = compat_planner(PlannerConfig {
        haf_show_only_best_grasp: true,
        ..cfg
    });
    // The public per-window calls agree with the search in compat mode too.
    let windows = p.candidate_windows(&pts).unwrap();
    assert_eq!(windows.len(), r.windows_scored);
    assert!(windows.contains(&g.cell));
    assert_eq!(p.grasp_at_window(&pts, g.cell, g.score).as_ref(), Some(g));
    let off = GraspCell {
        roll: 12,
        top: 0,
        left: 0,
    };
    assert_eq!(p.grasp_at_window(&pts, off, 0.0), None);
    let r1 = best_only.plan(&pts).unwrap();
    assert_eq!(r1.rolls, 1);
    // Every window of roll 0's rectangle (19 x 31) is scored: the lifted table is never
    // "empty".
    assert_eq!(r1.windows_scored, 19 * 31);
    assert_eq!(r1.grasps[0], *g);
}

#[test]
fn a_model_haf_grasping_cannot_compute_is_refused() {
    let e = Planner::new(
        GraspModel::builtin().unwrap(),
        PlannerConfig::haf_grasping(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains(
            "haf_grasping's arithmetic needs the features read in haf_grasping compatibility mode"
        ),
        "{e}"
    );
}

#[test]
fn skipping_the_text_round_trips_of_decided_rows_changes_no_vote_on_the_shared_scenes() {
    let haf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/haf");
    assert!(
        haf.is_dir(),
        "{}: ../shared not found beside the repository: this test reads haf_grasping's recorded data there, in place",
        haf.display()
    );
    let model = crate::ModelSource::Libsvm {
        model: haf.join("compat/model_lin.model"),
        features: haf.join("Features.txt").to_str().unwrap().to_string(),
        range: Some(haf.join("range21062012_allfeatures")),
    }
    .load(true)
    .unwrap();
    let mut rounded_rows = 0;
    let mut rows = 0;
    for (file, centre) in [
        ("pcd3.pcd", [-0.001, 0.021, 0.0]),
        (
            "table2_mult_obj_rcs_1428580941635676.pcd",
            [0.134, 0.18, 0.0],
        ),
    ] {
        let cloud = topograsp_cloud::read_cloud(&haf.join(file)).unwrap().cloud;
        let p = Planner::new(
            model.clone(),
            PlannerConfig {
                centre_m: centre,
                ..PlannerConfig::haf_grasping()
            },
        )
        .unwrap();
        let fast = HafSearch::new(&model, p.config()).unwrap();
        assert!(fast.text_bound.is_some());
        let all = HafSearch {
            text_bound: None,
            ..fast.clone()
        };
        let near = near_points(p.config(), &cloud.points);
        for k in 0..12 {
            let (a, b) = (
                fast.score_roll(p.model(), p.config(), &near, k).unwrap(),
                all.score_roll(p.model(), p.config(), &near, k).unwrap(),
            );
            for (x, y) in a.scores.iter().zip(&b.scores) {
                assert_eq!(x.is_nan(), y.is_nan());
                if !x.is_nan() {
                    rows += 1;
                    assert_eq!(*x > 0.0, *y > 0.0, "{file} roll {k}: {x} vs {y}");
                    rounded_rows += (x == y) as usize;
                }
            }
        }
    }
    // Most rows kept their unrounded decision (it differs from the rounded one in the last
    // bits): the shortcut did skip the round trips.
    assert!(
        rows > 5000 && rounded_rows < rows / 10,
        "{rounded_rows} of {rows}"
    );
}
