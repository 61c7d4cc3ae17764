//! The methods on a hand-built table: what each returns, judged on the exact geometry; the
//! random baseline's seeding.

use topograsp_benchmark::heuristic::HeuristicConfig;
use topograsp_benchmark::methods::Method;
use topograsp_judge::{judge, Gripper, Outcome};
use topograsp_planner::{GraspModel, PlannerConfig};
use topograsp_synth::scene::{ObjectKind, Scene, SceneObject, Shape};

/// A 4 x 6 cm box, 8 cm high, at (0.1, 0.05) on a 60 x 40 cm table, and its top surface
/// sampled every 3 mm (table frame).
fn table() -> (Scene, Vec<[f32; 3]>) {
    let scene = Scene {
        objects: vec![SceneObject {
            kind: ObjectKind::Box,
            shape: Shape::Box {
                centre_m: [0.1, 0.05, 0.04],
                size_m: [0.04, 0.06, 0.08],
                yaw_rad: 0.0,
            },
            resting_on: None,
        }],
    };
    let mut pts = Vec::new();
    for a in -100..=100 {
        for b in -66..=66 {
            let (x, y) = (a as f64 * 0.003, b as f64 * 0.003);
            pts.push([x as f32, y as f32, scene.height_at(x, y).0 as f32]);
        }
    }
    (scene, pts)
}

fn config() -> PlannerConfig {
    PlannerConfig {
        area_m: [0.6, 0.4],
        max_opening_m: Some(0.10),
        finger_depth_m: 0.025,
        top_n: 3,
        ..PlannerConfig::default()
    }
}

#[test]
fn every_method_grasps_the_box_and_the_heuristic_holds_it() {
    let (scene, pts) = table();
    let g = Gripper::default();
    let heuristic = Method::heuristic(HeuristicConfig::default());
    let grasps = heuristic.grasps(&pts, 0, 3).unwrap();
    assert_eq!(grasps.len(), 1, "one blob");
    let v = judge(&scene, &g, &grasps[0]).unwrap();
    assert_eq!(v.outcome, Outcome::Success, "{v:?}");
    assert!(
        (v.width_m.unwrap() - 0.04).abs() < 1e-9,
        "across the 4 cm side: {v:?}"
    );
    let model = Method::planner("model", GraspModel::builtin().unwrap(), config()).unwrap();
    let grasps = model.grasps(&pts, 0, 3).unwrap();
    assert!(!grasps.is_empty() && grasps.len() <= 3);
    for gr in &grasps {
        assert!(gr.opening_m() <= 0.10 + 1e-9);
        // on the box, whatever the verdict
        let v = judge(&scene, &g, gr).unwrap();
        assert_eq!(v.object, Some(0), "{v:?}");
    }
    let haf = Method::haf_votes(&config()).unwrap();
    assert!(
        haf.description.contains("votes evaluation"),
        "{}",
        haf.description
    );
    // no finite point: no grasp, no error
    assert!(model.grasps(&[[f32::NAN; 3]], 0, 3).unwrap().is_empty());
}

#[test]
fn the_random_baseline_is_seeded_per_table() {
    let (_, pts) = table();
    let random = Method::random(&config(), 7).unwrap();
    let a = random.grasps(&pts, 3, 4).unwrap();
    assert_eq!(a, random.grasps(&pts, 3, 4).unwrap());
    assert!(!a.is_empty() && a.len() <= 4);
    let other_table = random.grasps(&pts, 4, 4).unwrap();
    let other_seed = Method::random(&config(), 8)
        .unwrap()
        .grasps(&pts, 3, 4)
        .unwrap();
    assert!(a != other_table || a != other_seed);
}
