//! Issue 8's tests: a graspable box at a known place, rotation, nothing graspable, bad clouds.
//! The model is the built-in default (trained on the synth `thesis` preset).

use topograsp_planner::{GraspModel, Planner, PlannerConfig, PlannerError};

/// A table (z = 0) sampled every 4 mm over +-0.25 m around (cx, cy), with axis-aligned boxes
/// (centre x, centre y, half size x, half size y, height) standing on it.
fn scene(cx: f32, cy: f32, boxes: &[(f32, f32, f32, f32, f32)]) -> Vec<[f32; 3]> {
    let mut pts = Vec::new();
    for a in -62..=62 {
        for b in -62..=62 {
            let (x, y) = (cx + a as f32 * 0.004, cy + b as f32 * 0.004);
            let mut z = 0.0f32;
            for &(bx, by, hx, hy, h) in boxes {
                if (x - bx).abs() <= hx && (y - by).abs() <= hy {
                    z = z.max(h);
                }
            }
            pts.push([x, y, z]);
        }
    }
    pts
}

fn planner(centre: [f64; 3]) -> Planner {
    let cfg = PlannerConfig {
        centre_m: centre,
        ..PlannerConfig::default()
    };
    Planner::new(GraspModel::builtin().unwrap(), cfg).unwrap()
}

/// Distance from `p` (x, y) to the rectangle of centre (x0, y0), half sizes (hx, hy); 0 inside.
fn dist_to_box(p: [f64; 3], x0: f64, y0: f64, hx: f64, hy: f64) -> f64 {
    let dx = ((p[0] - x0).abs() - hx).max(0.0);
    let dy = ((p[1] - y0).abs() - hy).max(0.0);
    (dx * dx + dy * dy).sqrt()
}

/// Checks that the grasp sits on the box (x0, y0) of half sizes (hx, hy): its centre on the
/// box, both fingers outside it, on opposite sides (the segment between them crosses the
/// box), each within 1 cm of the box.
fn check_box_grasp(g: &topograsp_planner::Grasp, x0: f64, y0: f64, hx: f64, hy: f64) {
    let c = g.center;
    assert!(
        (c[0] - x0).abs() <= hx && (c[1] - y0).abs() <= hy,
        "centre {c:?} is not on the box at ({x0}, {y0})"
    );
    let [f1, f2] = g.finger_points;
    let (dx, dy) = (f2[0] - f1[0], f2[1] - f1[1]);
    let len = (dx * dx + dy * dy).sqrt();
    assert!((len - g.opening_m).abs() < 1e-9);
    for f in [f1, f2] {
        let d = dist_to_box(f, x0, y0, hx, hy);
        assert!(
            d > 0.0 && d <= 0.01 + 1e-9,
            "finger {f:?} is {d} m from the box (expected outside, within 1 cm); grasp {g:?}"
        );
    }
    // Opposite sides: the centre (on the box) lies between them on the closing line.
    let t = ((c[0] - f1[0]) * dx + (c[1] - f1[1]) * dy) / (len * len);
    assert!(t > 0.0 && t < 1.0);
}

#[test]
fn issue8_best_grasp_lies_on_the_box_with_fingers_on_both_sides() {
    // A 4 cm (x) by 6 cm (y), 6 cm high box 5 cm off the search centre.
    let (x0, y0) = (0.35f32, -0.15f32);
    let pts = scene(0.3, -0.1, &[(x0, y0, 0.02, 0.03, 0.06)]);
    let r = planner([0.3, -0.1, 0.0]).plan(&pts).unwrap();
    assert!(!r.grasps.is_empty(), "no grasp found on a graspable box");
    let g = &r.grasps[0];
    check_box_grasp(g, x0 as f64, y0 as f64, 0.02, 0.03);
    // The fingers sit below the top of the box (6 cm), above the table.
    assert!(g.center[2] > 0.0 && g.center[2] < 0.06, "{:?}", g.center);
    assert_eq!(g.approach, [0.0, 0.0, 1.0]);
    // Ranked, distinct, above the threshold.
    for w in r.grasps.windows(2) {
        assert!(w[0].score >= w[1].score);
    }
    assert!(r.grasps.iter().all(|g| g.score > 0.0));
}

#[test]
fn issue8_rotating_the_scene_by_90_degrees_rotates_the_answer() {
    let (x0, y0) = (0.03f32, 0.02f32);
    let pts = scene(0.0, 0.0, &[(x0, y0, 0.02, 0.03, 0.06)]);
    let p = planner([0.0; 3]);
    let a = p.plan(&pts).unwrap();
    // (x, y) -> (-y, x), exact in floating point.
    let rotated: Vec<[f32; 3]> = pts.iter().map(|q| [-q[1], q[0], q[2]]).collect();
    let b = p.plan(&rotated).unwrap();
    let (ga, gb) = (&a.grasps[0], &b.grasps[0]);
    let expect = [-ga.center[1], ga.center[0]];
    assert!(
        (gb.center[0] - expect[0]).abs() <= 0.0101 && (gb.center[1] - expect[1]).abs() <= 0.0101,
        "rotated answer {:?}, expected about {expect:?}",
        gb.center
    );
    let droll = (gb.roll_deg - ga.roll_deg).rem_euclid(180.0);
    assert!(
        (droll - 90.0).abs() <= 15.0 + 1e-9,
        "rolls {} and {}",
        ga.roll_deg,
        gb.roll_deg
    );
    check_box_grasp(gb, -(y0 as f64), x0 as f64, 0.03, 0.02);
}

#[test]
fn issue8_nothing_graspable_gives_no_grasp() {
    let p = planner([0.0; 3]);
    // An empty table: no window is even scored.
    let flat = scene(0.0, 0.0, &[]);
    let r = p.plan(&flat).unwrap();
    assert_eq!(r.windows_scored, 0);
    assert!(r.grasps.is_empty());
    // A block far wider than the gripper under the whole search area.
    let wide = scene(0.0, 0.0, &[(0.0, 0.0, 0.25, 0.25, 0.08)]);
    let r = p.plan(&wide).unwrap();
    assert!(r.windows_scored > 0);
    assert!(
        r.grasps.is_empty(),
        "a 50 cm block gave grasps {:?}",
        r.grasps.first()
    );
}

#[test]
fn issue8_bad_clouds_give_errors_or_nothing_never_a_panic() {
    let p = planner([0.0; 3]);
    assert!(matches!(p.plan(&[]), Err(PlannerError::EmptyCloud)));
    let e = p.plan(&[[f32::NAN, 0.0, 0.0]; 10]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "none of the cloud's 10 points has three finite coordinates"
    );
    // One low point: its neighbourhood is "empty" (heights sum to 1 cm < 3 cm), nothing scored.
    let one = p.plan(&[[0.0, 0.0, 0.01]]).unwrap();
    assert_eq!(one.windows_scored, 0);
    assert!(one.grasps.is_empty());
    // A lone 5 cm spike is scored (whatever the model thinks of it), without a panic.
    assert!(p.plan(&[[0.0, 0.0, 0.05]]).unwrap().windows_scored > 0);
    assert!(p
        .plan(&[
            [f32::INFINITY, 0.0, 0.0],
            [1e30, -1e30, 1e30],
            [0.0, 0.0, 0.0]
        ])
        .unwrap()
        .grasps
        .is_empty());
    // NaN points mixed into a good scene change nothing.
    let pts = scene(0.0, 0.0, &[(0.03, 0.02, 0.02, 0.03, 0.06)]);
    let mut noisy = pts.clone();
    for k in 0..pts.len() / 10 {
        noisy.insert(k * 10, [f32::NAN, 0.1, f32::NAN]);
    }
    assert_eq!(p.plan(&pts).unwrap(), p.plan(&noisy).unwrap());
}

#[test]
fn same_answer_from_several_threads() {
    let pts = scene(0.0, 0.0, &[(0.03, 0.02, 0.02, 0.03, 0.06)]);
    let p = std::sync::Arc::new(planner([0.0; 3]));
    let one = p.plan(&pts).unwrap();
    let hs: Vec<_> = (0..3)
        .map(|_| {
            let (p, pts) = (p.clone(), pts.clone());
            std::thread::spawn(move || p.plan(&pts).unwrap())
        })
        .collect();
    for h in hs {
        assert_eq!(h.join().unwrap(), one);
    }
}

#[test]
fn real_scenes_give_distinct_grasps() {
    // Two windows a few cells apart along the closing line can fit the same fingers; the
    // returned grasps must still be distinct: centres at least the NMS distance apart.
    let haf = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/haf");
    let dir = std::fs::read_dir(&haf)
        .unwrap_or_else(|e| panic!("{}: {e}: ../shared not found beside the repository: this test reads haf_grasping's recorded data there, in place", haf.display()));
    let mut files: Vec<_> = dir
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "pcd"))
        .collect();
    files.sort();
    assert!(files.len() >= 7, "{files:?}");
    for f in files {
        let cloud = topograsp_cloud::read_cloud(&f).unwrap().cloud;
        let (lo, hi) = cloud.bounds().unwrap();
        let centre = [
            (lo[0] as f64 + hi[0] as f64) / 2.0,
            (lo[1] as f64 + hi[1] as f64) / 2.0,
            0.0,
        ];
        let p = planner(centre);
        let r = p.plan(&cloud.points).unwrap();
        assert!(!r.grasps.is_empty(), "{}: no grasp", f.display());
        let d = p.config().nms_distance_m;
        for (a, ga) in r.grasps.iter().enumerate() {
            for gb in &r.grasps[a + 1..] {
                let dist = (0..3)
                    .map(|k| (ga.center[k] - gb.center[k]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                assert!(
                    dist >= d - 1e-9,
                    "{}: grasps {:?} and {:?} are {dist} m apart",
                    f.display(),
                    ga.center,
                    gb.center
                );
            }
        }
    }
}

#[test]
fn a_tilted_table_with_the_approach_along_its_normal_gives_the_grasp_on_the_box() {
    // The box scene turned by 25 degrees about x: the table is tilted, and approaching along
    // its normal must find the grasp on the (tilted) box, approach = the normal.
    let (x0, y0) = (0.03f32, 0.02f32);
    let flat = scene(0.0, 0.0, &[(x0, y0, 0.02, 0.03, 0.06)]);
    let t = 25f64.to_radians();
    let (s, c) = t.sin_cos();
    let tilt = |p: [f64; 3]| [p[0], c * p[1] - s * p[2], s * p[1] + c * p[2]];
    let untilt = |p: [f64; 3]| [p[0], c * p[1] + s * p[2], -s * p[1] + c * p[2]];
    let tilted: Vec<[f32; 3]> = flat
        .iter()
        .map(|q| tilt([q[0] as f64, q[1] as f64, q[2] as f64]).map(|v| v as f32))
        .collect();
    let normal = tilt([0.0, 0.0, 1.0]);
    let cfg = PlannerConfig {
        approach: normal,
        ..PlannerConfig::default()
    };
    let p = Planner::new(GraspModel::builtin().unwrap(), cfg).unwrap();
    let r = p.plan(&tilted).unwrap();
    assert!(!r.grasps.is_empty(), "no grasp on the tilted box");
    let g = &r.grasps[0];
    for k in 0..3 {
        assert!(
            (g.approach[k] - normal[k]).abs() < 1e-12,
            "{:?}",
            g.approach
        );
    }
    // Back in the table's own frame the grasp is the flat scene's kind of grasp.
    let back = topograsp_planner::Grasp {
        finger_points: g.finger_points.map(untilt),
        center: untilt(g.center),
        ..g.clone()
    };
    check_box_grasp(&back, x0 as f64, y0 as f64, 0.02, 0.03);
    assert!(
        back.center[2] > 0.0 && back.center[2] < 0.06,
        "{:?}",
        back.center
    );
    // The fingers are level with each other in the table's frame.
    assert!((back.finger_points[0][2] - back.finger_points[1][2]).abs() < 1e-9);
}

/// A table (z = 0, every 4 mm over +-0.3 m) with one box of `size` (x, y, height) at the
/// origin, turned by `yaw_deg` about z.
fn slab_scene(size: [f32; 3], yaw_deg: f32) -> Vec<[f32; 3]> {
    let (s, c) = yaw_deg.to_radians().sin_cos();
    let mut pts = Vec::new();
    for a in -75..=75 {
        for b in -75..=75 {
            let (x, y) = (a as f32 * 0.004, b as f32 * 0.004);
            let (u, v) = (c * x + s * y, -s * x + c * y);
            let on = u.abs() <= size[0] / 2.0 && v.abs() <= size[1] / 2.0;
            pts.push([x, y, if on { size[2] } else { 0.0 }]);
        }
    }
    pts
}

#[test]
fn issue15_an_object_past_the_window_edge_gives_no_clamped_finger() {
    // A 40 x 10 cm slab, 8 cm high, turned by 60 degrees: along most closing lines it runs
    // past the 14 cm window's edge. A finger clamped to the window's edge stood on it (two of
    // the grasps returned with a 10 cm stroke did, before the fix).
    let pts = slab_scene([0.40, 0.10, 0.08], 60.0);
    let on_slab = |p: [f64; 3]| {
        let (s, c) = 60f64.to_radians().sin_cos();
        let (u, v) = (c * p[0] + s * p[1], -s * p[0] + c * p[1]);
        u.abs() <= 0.20 + 1e-9 && v.abs() <= 0.05 + 1e-9
    };
    // Without a stroke limit every grasp returned has both fingers off the slab.
    let cfg = PlannerConfig {
        top_n: 20,
        ..PlannerConfig::default()
    };
    let r = Planner::new(GraspModel::builtin().unwrap(), cfg)
        .unwrap()
        .plan(&pts)
        .unwrap();
    for g in &r.grasps {
        for f in g.finger_points {
            assert!(!on_slab(f), "finger {f:?} stands on the slab: {g:?}");
        }
    }
    // With a 10 cm stroke nothing fits around the 10 cm slab (the fitted opening adds half a
    // cell a side): no grasp at all.
    let cfg = PlannerConfig {
        top_n: 20,
        max_opening_m: Some(0.10),
        ..PlannerConfig::default()
    };
    let r = Planner::new(GraspModel::builtin().unwrap(), cfg)
        .unwrap()
        .plan(&pts)
        .unwrap();
    assert!(r.grasps.is_empty(), "{:?}", r.grasps);
}

#[test]
fn candidate_windows_and_their_grasps_match_the_search() {
    // One 4 x 6 cm box: the search's best grasp is the grasp of its own window.
    let pts = scene(0.0, 0.0, &[(0.02, -0.01, 0.02, 0.03, 0.06)]);
    let p = planner([0.0, 0.0, 0.0]);
    let r = p.plan(&pts).unwrap();
    let best = &r.grasps[0];
    let windows = p.candidate_windows(&pts).unwrap();
    assert_eq!(windows.len(), r.windows_scored);
    assert!(windows.contains(&best.cell));
    let again = p.grasp_at_window(&pts, best.cell, best.score).unwrap();
    assert_eq!(&again, best);
    // a window off the grid is none
    let off = topograsp_planner::GraspCell {
        roll: 0,
        top: 1000,
        left: 0,
    };
    assert!(p.grasp_at_window(&pts, off, 0.0).is_none());
    // the HAF+SHAF model is built in too
    let haf = GraspModel::builtin_haf_shaf_svm().unwrap();
    assert_eq!(haf.features().len(), 323);
}
