//! The goal -> planner -> result mapping with an in-process backend: a shared/haf scene as a
//! PointCloud2 goal answered exactly as `topograsp grasp` (the planner on the file's points)
//! and, in compat mode, exactly as haf_grasping itself answered (compat/haf-results.json);
//! bad goals answered with an aborted result naming the problem.

use super::*;
use crate::msgs::{CalcGraspPointsServerGoal, GoalId, PointCloud2};
use crate::pointcloud::encode_xyz;
use std::path::PathBuf;
use topograsp_cloud::read_cloud;

fn shared(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/haf")).join(name)
}

fn cloud_msg(points: &[[f32; 3]]) -> PointCloud2 {
    encode_xyz(
        points,
        Header {
            seq: 7,
            stamp: Time {
                secs: 1_428_580_941,
                nsecs: 635_676_000,
            },
            frame_id: "base_link".into(),
        },
    )
}

/// A goal as haf_grasping's client fills it: 32 x 44 box (18 x 30 cm), approach (0, 0, 1).
fn goal(points: &[[f32; 3]], centre: [f64; 3]) -> GraspInput {
    GraspInput {
        input_pc: cloud_msg(points),
        goal_frame_id: "base_link".into(),
        grasp_area_center: Point {
            x: centre[0],
            y: centre[1],
            z: centre[2],
        },
        grasp_area_length_x: 32.0,
        grasp_area_length_y: 44.0,
        max_calculation_time: crate::msgs::Duration { secs: 40, nsecs: 0 },
        show_only_best_grasp: false,
        threshold_grasp_evaluation: -1000,
        approach_vector: Vector3 {
            x: 0.0,
            y: 0.0,
            z: 1.0,
        },
        gripper_opening_width: 1,
    }
}

/// `topograsp grasp`'s default search centre: the middle of the cloud's x, y bounds, z = 0.
fn cli_centre(points: &[[f32; 3]]) -> [f64; 3] {
    let cloud = topograsp_cloud::Cloud::from_points(points.to_vec());
    let (lo, hi) = cloud.bounds().unwrap();
    [
        (lo[0] as f64 + hi[0] as f64) / 2.0,
        (lo[1] as f64 + hi[1] as f64) / 2.0,
        0.0,
    ]
}

#[test]
fn a_scene_goal_gets_the_planners_grasp() {
    let points = read_cloud(&shared("pcd3.pcd")).unwrap().cloud.points;
    let centre = cli_centre(&points);
    let server = HafServer::new(GraspModel::builtin().unwrap(), false, false);
    let answer = server.answer(&goal(&points, centre)).unwrap();

    // What `topograsp grasp pcd3.pcd` computes: the default config, the default centre.
    let cfg = PlannerConfig {
        centre_m: centre,
        ..PlannerConfig::default()
    };
    let planner = Planner::new(GraspModel::builtin().unwrap(), cfg).unwrap();
    let want = planner.plan(&points).unwrap().grasps[0].clone();
    let o = &answer.output;
    assert_eq!(answer.points, points.len());
    assert_eq!(
        [o.graspPoint1.x, o.graspPoint1.y, o.graspPoint1.z],
        want.finger_points[0]
    );
    assert_eq!(
        [o.graspPoint2.x, o.graspPoint2.y, o.graspPoint2.z],
        want.finger_points[1]
    );
    assert_eq!(
        [
            o.averagedGraspPoint.x,
            o.averagedGraspPoint.y,
            o.averagedGraspPoint.z
        ],
        want.center
    );
    assert_eq!(
        [o.approachVector.x, o.approachVector.y, o.approachVector.z],
        want.approach
    );
    assert_eq!(o.roll, want.roll_deg.to_radians() as f32);
    assert_eq!(o.eval, (want.score * 100.0).round() as i32);
    assert_eq!(o.header.frame_id, "base_link");
    assert_eq!(o.header.stamp.secs, 1_428_580_941);
}

fn haf_results() -> serde_json::Value {
    let text = std::fs::read_to_string(shared("compat/haf-results.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn haf_model() -> GraspModel {
    topograsp_planner::ModelSource::Libsvm {
        model: shared("compat/model_lin.model"),
        features: shared("Features.txt").display().to_string(),
        range: Some(shared("range21062012_allfeatures")),
    }
    .load(true)
    .unwrap()
}

/// haf_grasping's own answer for pcd1 (compat/haf-results.json), both show_only_best_grasp
/// settings, through the goal message.
#[test]
fn compat_mode_answers_as_haf_grasping_did() {
    let results = haf_results();
    let scene = &results["scenes"]["pcd1"];
    let c: Vec<f64> = serde_json::from_value(scene["center"].clone()).unwrap();
    let points = read_cloud(&shared("pcd1.pcd")).unwrap().cloud.points;
    let server = HafServer::new(haf_model(), true, false);
    for (flag, key) in [
        (false, "show_only_best_grasp_false"),
        (true, "show_only_best_grasp_true"),
    ] {
        let mut g = goal(&points, [c[0], c[1], c[2]]);
        g.show_only_best_grasp = flag;
        let o = server.answer(&g).unwrap().output;
        let want = &scene[key];
        let p = |v: &serde_json::Value| -> [f64; 3] { serde_json::from_value(v.clone()).unwrap() };
        assert_eq!(o.eval as i64, want["eval"].as_i64().unwrap(), "{key}");
        assert_eq!(o.roll as f64, want["roll_rad"].as_f64().unwrap(), "{key}");
        assert_eq!(
            [o.graspPoint1.x, o.graspPoint1.y, o.graspPoint1.z],
            p(&want["graspPoint1"]),
            "{key}"
        );
        assert_eq!(
            [o.graspPoint2.x, o.graspPoint2.y, o.graspPoint2.z],
            p(&want["graspPoint2"]),
            "{key}"
        );
        assert_eq!(
            [
                o.averagedGraspPoint.x,
                o.averagedGraspPoint.y,
                o.averagedGraspPoint.z
            ],
            p(&want["averagedGraspPoint"]),
            "{key}"
        );
    }
}

/// A small box scene the built-in model finds a grasp in (as the planner's doc example).
fn box_scene() -> Vec<[f32; 3]> {
    let mut points = Vec::new();
    for a in -40..=40 {
        for b in -40..=40 {
            let (x, y) = (a as f32 * 0.005, b as f32 * 0.005);
            let on_box = (x - 0.03).abs() < 0.02 && (y + 0.02).abs() < 0.02;
            points.push([x, y, if on_box { 0.05 } else { 0.0 }]);
        }
    }
    points
}

fn action_goal(input: GraspInput) -> CalcGraspPointsServerActionGoal {
    CalcGraspPointsServerActionGoal {
        header: Header::default(),
        goal_id: GoalId {
            stamp: Time { secs: 5, nsecs: 6 },
            id: "/client-1-5.6".into(),
        },
        goal: CalcGraspPointsServerGoal { graspinput: input },
    }
}

fn aborted_text(server: &HafServer, input: GraspInput) -> String {
    let (result, answer) = server.execute(&action_goal(input));
    assert!(answer.is_err());
    assert_eq!(result.status.status, GoalStatus::ABORTED);
    assert_eq!(result.status.goal_id.id, "/client-1-5.6");
    assert_eq!(result.result.graspOutput.eval, EVAL_NONE);
    result.status.text
}

#[test]
fn bad_goals_are_aborted_with_the_reason() {
    let server = HafServer::new(GraspModel::builtin().unwrap(), false, false);
    let pts = box_scene();

    let mut g = goal(&pts, [0.0; 3]);
    g.input_pc.fields.truncate(2);
    assert_eq!(
        aborted_text(&server, g),
        "graspinput.input_pc: PointCloud2.fields has no \"z\" field (fields: x, y): expected x, y and z"
    );

    let mut g = goal(&pts, [0.0; 3]);
    g.input_pc.data.truncate(100);
    assert_eq!(
        aborted_text(&server, g),
        format!(
            "graspinput.input_pc: PointCloud2.data: 100 bytes, but row_step {} x height 1 = {} \
             are claimed (truncated cloud)",
            pts.len() * 12,
            pts.len() * 12
        )
    );

    let g = goal(&[], [0.0; 3]);
    assert_eq!(
        aborted_text(&server, g),
        "graspinput.input_pc: PointCloud2 has no usable point: width 0 x height 1 = 0 points"
    );

    let mut g = goal(&pts, [0.0; 3]);
    g.grasp_area_length_x = 10.0;
    assert!(aborted_text(&server, g)
        .starts_with("graspinput.grasp_area_length_x: 10: expected the search box in centimetres"));

    let mut g = goal(&pts, [0.0; 3]);
    g.gripper_opening_width = 2;
    assert_eq!(
        aborted_text(&server, g),
        "graspinput.gripper_opening_width: 2: only 1 is supported (haf_grasping's default, no \
         scaling)"
    );

    let mut g = goal(&pts, [0.0; 3]);
    g.goal_frame_id = "world".into();
    assert!(aborted_text(&server, g).starts_with(
        "graspinput.goal_frame_id: \"world\" differs from the cloud's frame \"base_link\": this \
         node does not use tf"
    ));

    let mut g = goal(&pts, [f64::NAN, 0.0, 0.0]);
    g.grasp_area_center.x = f64::NAN;
    assert_eq!(
        aborted_text(&server, g),
        "graspinput.grasp_area_center: (NaN, 0, 0): expected finite metres"
    );
    // a huge or tiny value is quoted short, not as hundreds of digits
    let mut g = goal(&pts, [0.0; 3]);
    g.grasp_area_center.y = f64::INFINITY;
    g.grasp_area_center.z = 1e300;
    assert_eq!(
        aborted_text(&server, g),
        "graspinput.grasp_area_center: (0, inf, 1e300): expected finite metres"
    );
    let mut g = goal(&pts, [0.0; 3]);
    g.grasp_area_length_y = -1e30;
    assert!(aborted_text(&server, g).starts_with(
        "graspinput.grasp_area_length_y: -1e30: expected the search box in centimetres"
    ));

    let mut g = goal(&pts, [0.0; 3]);
    g.threshold_grasp_evaluation = 10_000;
    assert!(aborted_text(&server, g).contains("is below threshold_grasp_evaluation 10000"));

    // A flat table: nothing to grasp.
    let flat: Vec<[f32; 3]> = pts.iter().map(|p| [p[0], p[1], 0.0]).collect();
    assert_eq!(
        aborted_text(&server, goal(&flat, [0.0; 3])),
        format!(
            "no grasp: no grasp above the threshold 0 in {} points",
            flat.len()
        )
    );
}

#[test]
fn a_good_goal_succeeds_and_the_ignore_flag_answers_in_the_clouds_frame() {
    let pts = box_scene();
    let server = HafServer::new(GraspModel::builtin().unwrap(), false, true);
    let mut g = goal(&pts, [0.0; 3]);
    g.goal_frame_id = "world".into();
    let (result, answer) = server.execute(&action_goal(g));
    let answer = answer.unwrap();
    assert_eq!(result.status.status, GoalStatus::SUCCEEDED);
    assert_eq!(result.result.graspOutput, answer.output);
    assert_eq!(answer.output.header.frame_id, "base_link");
    let c = answer.output.averagedGraspPoint;
    assert!(
        (c.x - 0.03).abs() <= 0.011 && (c.y + 0.02).abs() <= 0.011,
        "{c:?}"
    );
}

#[test]
fn set_services_fill_a_goal_left_at_zero() {
    let pts = box_scene();
    let server = HafServer::new(GraspModel::builtin().unwrap(), false, false);
    {
        let d = server.defaults();
        let mut d = d.lock().unwrap();
        d.centre_m = [0.01, -0.02, 0.0];
        d.area_cm = [10.0, 12.0];
        d.approach = [0.0, 0.0, 2.0];
    }
    let mut g = goal(&pts, [0.5, 0.5, 0.0]);
    g.grasp_area_length_x = 0.0;
    g.grasp_area_length_y = 0.0;
    g.approach_vector = Vector3::default();
    let cfg = server.config_for(&g).unwrap();
    assert_eq!(cfg.centre_m, [0.01, -0.02, 0.0]);
    assert_eq!(cfg.area_m, [0.1, 0.12]);
    assert_eq!(cfg.approach, [0.0, 0.0, 2.0]);
    // The goal's own values win when given.
    let cfg = server.config_for(&goal(&pts, [0.5, 0.5, 0.0])).unwrap();
    assert_eq!(cfg.centre_m, [0.5, 0.5, 0.0]);
    assert_eq!(cfg.area_m, [0.18, 0.3]);
    assert_eq!(cfg.approach, [0.0, 0.0, 1.0]);
}

#[test]
fn evals() {
    assert_eq!(eval_of(123.0, true), 103);
    assert_eq!(eval_of(-1000.0, true), -1020);
    assert_eq!(eval_of(0.8765, false), 88);
}

#[test]
fn max_calculation_time_is_enforced() {
    let points = read_cloud(&shared("pcd3.pcd")).unwrap().cloud.points;
    let centre = cli_centre(&points);
    let server = HafServer::new(GraspModel::builtin().unwrap(), false, false);
    let timed_out = format!(
        "graspinput.max_calculation_time: the search took longer than 0.000000001 s ({} points); \
         topograsp's search has no best-so-far answer (its rolls are searched together), so the \
         goal is aborted: raise max_calculation_time (0: the node's setting, \
         set_grasp_calculation_time_max, default 50 s)",
        points.len()
    );
    // 1 ns: no search finishes in time (starting its thread alone takes microseconds).
    let mut g = goal(&points, centre);
    g.max_calculation_time = crate::msgs::Duration { secs: 0, nsecs: 1 };
    assert_eq!(aborted_text(&server, g.clone()), timed_out);
    // 0: the node's setting, 50 s by default: answered.
    g.max_calculation_time = crate::msgs::Duration::default();
    assert_eq!(server.calculation_limit_s(&g).unwrap(), 50.0);
    assert!(server.answer(&g).is_ok());
    // ... and as set_grasp_calculation_time_max sets it.
    server.defaults().lock().unwrap().max_calculation_s = 1e-9;
    assert_eq!(aborted_text(&server, g.clone()), timed_out);
    // The goal's own limit wins over the node's.
    g.max_calculation_time = crate::msgs::Duration { secs: 40, nsecs: 0 };
    assert!(server.answer(&g).is_ok());
    // A negative duration is a bad field.
    g.max_calculation_time = crate::msgs::Duration { secs: -1, nsecs: 0 };
    assert_eq!(
        aborted_text(&server, g),
        "graspinput.max_calculation_time: -1 s 0 ns: expected a positive duration (or 0 for the \
         node's setting)"
    );
}
