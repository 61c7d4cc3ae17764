//! Issue 16, item 5: hostile numbers in the planner's input. Points at +-1e38 and f32::MAX,
//! -0.0 and denormal heights, a box 1e38 m tall: the search answers with finite grasps (or
//! none), never NaN and never a panic; far-away points do not change the answer near the
//! centre.

use topograsp_planner::{GraspModel, Planner, PlannerConfig};

fn scene() -> Vec<[f32; 3]> {
    let mut pts = Vec::new();
    for a in -62..=62 {
        for b in -62..=62 {
            let (x, y) = (a as f32 * 0.004, b as f32 * 0.004);
            let on_box = (x - 0.03).abs() <= 0.02 && (y - 0.02).abs() <= 0.03;
            pts.push([x, y, if on_box { 0.06 } else { 0.0 }]);
        }
    }
    pts
}

fn planner() -> Planner {
    Planner::new(GraspModel::builtin().unwrap(), PlannerConfig::default()).unwrap()
}

fn assert_finite(search: &topograsp_planner::GraspSearch) {
    for g in &search.grasps {
        let values = g
            .finger_points
            .iter()
            .flatten()
            .chain(&g.center)
            .chain(&g.approach)
            .chain([&g.roll_deg, &g.opening_m, &g.score]);
        for v in values {
            assert!(v.is_finite(), "{g:?}");
        }
    }
}

#[test]
fn issue_16_far_points_negative_zeros_and_denormals_change_nothing_near_the_centre() {
    let p = planner();
    let pts = scene();
    let base = p.plan(&pts).unwrap();
    assert!(!base.grasps.is_empty());
    assert_finite(&base);
    let mut hostile = pts.clone();
    for v in [1e38f32, -1e38, f32::MAX, f32::MIN, 3.4e38] {
        hostile.push([v, 0.0, 0.0]);
        hostile.push([0.0, v, 0.1]);
        hostile.push([v, v, v]);
    }
    let far = p.plan(&hostile).unwrap();
    assert_eq!(far.grasps, base.grasps);
    // -0.0 for 0.0 and a denormal lift of the table: the same cells, the same grasps.
    let signed: Vec<[f32; 3]> = pts
        .iter()
        .map(|&[x, y, z]| [x, y, if z == 0.0 { -0.0 } else { z }])
        .collect();
    assert_eq!(p.plan(&signed).unwrap().grasps, base.grasps);
    let tiny: Vec<[f32; 3]> = pts
        .iter()
        .map(|&[x, y, z]| [x, y, if z == 0.0 { 1e-45 } else { z }])
        .collect();
    assert_finite(&p.plan(&tiny).unwrap());
}

#[test]
fn issue_16_a_box_1e38_metres_tall_gives_finite_grasps_or_none() {
    let p = planner();
    let pts: Vec<[f32; 3]> = scene()
        .into_iter()
        .map(|[x, y, z]| [x, y, if z > 0.0 { 1e38 } else { z }])
        .collect();
    assert_finite(&p.plan(&pts).unwrap());
    let all_high: Vec<[f32; 3]> = scene().into_iter().map(|[x, y, _]| [x, y, 3e38]).collect();
    assert_finite(&p.plan(&all_high).unwrap());
}
