//! `PlanGrasps` requests answered in-process: a shared/haf scene gets exactly the planner's
//! grasps (as `topograsp grasp` on the file), the request's parameters reach the planner, bad
//! requests get `success` false and a message naming the field, and the markers are exact.

use super::*;
use crate::ros2_msgs::{Header, PointCloud2, PointField, Time};
use std::path::PathBuf;
use topograsp_cloud::read_cloud;

fn shared(name: &str) -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/haf")).join(name)
}

fn header() -> Header {
    Header {
        stamp: Time {
            sec: 1_428_580_941,
            nanosec: 635_676_000,
        },
        frame_id: "base_link".into(),
    }
}

fn request(points: &[[f32; 3]]) -> PlanGraspsRequest {
    PlanGraspsRequest {
        cloud: PointCloud2::xyz32(points, header()),
        ..PlanGraspsRequest::default()
    }
}

fn service() -> GraspService {
    GraspService::new(GraspModel::builtin().unwrap())
}

fn msg_grasp(g: &topograsp_planner::Grasp) -> Grasp {
    let p = |v: [f64; 3]| Point {
        x: v[0],
        y: v[1],
        z: v[2],
    };
    Grasp {
        finger1: p(g.finger_points[0]),
        finger2: p(g.finger_points[1]),
        centre: p(g.center),
        approach: Vector3 {
            x: g.approach[0],
            y: g.approach[1],
            z: g.approach[2],
        },
        roll_rad: g.roll_deg.to_radians(),
        opening_m: g.opening_m,
        score: g.score,
    }
}

fn planner_grasps(points: &[[f32; 3]], cfg: PlannerConfig) -> Vec<Grasp> {
    Planner::new(GraspModel::builtin().unwrap(), cfg)
        .unwrap()
        .plan(points)
        .unwrap()
        .grasps
        .iter()
        .map(msg_grasp)
        .collect()
}

#[test]
fn a_default_request_gets_topograsp_grasps_answer() {
    let points = read_cloud(&shared("pcd3.pcd")).unwrap().cloud.points;
    let (response, planned) = service().respond(&request(&points));
    let planned = planned.unwrap();
    // `topograsp grasp pcd3.pcd`: the default centre is the middle of the x-y extent, z = 0.
    let want = planner_grasps(
        &points,
        PlannerConfig {
            centre_m: default_centre_m(&points),
            ..PlannerConfig::default()
        },
    );
    assert_eq!(want.len(), 5);
    assert!(response.success, "{}", response.message);
    assert_eq!(response.message, "");
    assert_eq!(response.grasps.grasps, want);
    assert_eq!(response.grasps.header, header());
    assert_eq!(response.points as usize, points.len());
    assert_eq!(planned.points, points.len());
    assert_eq!(planned.dropped_non_finite, 0);
    assert_eq!(response.planner_time_s, planned.planner_seconds);
}

#[test]
fn the_requests_parameters_reach_the_planner() {
    let points = read_cloud(&shared("pcd3.pcd")).unwrap().cloud.points;
    let req = PlanGraspsRequest {
        use_search_centre: true,
        search_centre: Point {
            x: 0.01,
            y: -0.005,
            z: 0.0,
        },
        search_area_x_m: 0.12,
        search_area_y_m: 0.2,
        approach: Vector3 {
            x: 0.0,
            y: 0.0,
            z: 2.0,
        },
        roll_step_rad: 30f64.to_radians(),
        max_grasps: 2,
        min_score: -0.5,
        opening_m: 0.0,
        max_opening_m: 0.08,
        ..request(&points)
    };
    let cfg = PlannerConfig {
        centre_m: [0.01, -0.005, 0.0],
        area_m: [0.12, 0.2],
        approach: [0.0, 0.0, 2.0],
        roll_step_rad: 30f64.to_radians(),
        top_n: 2,
        min_score: -0.5,
        max_opening_m: Some(0.08),
        ..PlannerConfig::default()
    };
    let s = service();
    assert_eq!(s.config_for(&req, &points).unwrap(), cfg);
    let (response, _) = s.respond(&req);
    assert_eq!(response.grasps.grasps, planner_grasps(&points, cfg));
    assert_eq!(response.grasps.grasps.len(), 2);
    // A fixed opening.
    let req = PlanGraspsRequest {
        opening_m: 0.06,
        ..req
    };
    assert_eq!(s.config_for(&req, &points).unwrap().opening_m, Some(0.06));
}

#[test]
fn nothing_above_min_score_is_a_success_with_no_grasp() {
    let points = read_cloud(&shared("pcd3.pcd")).unwrap().cloud.points;
    let req = PlanGraspsRequest {
        min_score: 1e9,
        ..request(&points)
    };
    let (response, _) = service().respond(&req);
    assert!(response.success);
    assert!(response.grasps.grasps.is_empty());
    assert_eq!(
        response.message,
        format!(
            "no grasp scored above min_score 1000000000 in {} points",
            points.len()
        )
    );
}

fn refused(req: &PlanGraspsRequest) -> String {
    let (response, planned) = service().respond(req);
    assert!(planned.is_err());
    assert!(!response.success);
    assert!(response.grasps.grasps.is_empty());
    assert_eq!(response.grasps.header, req.cloud.header);
    assert_eq!(response.points, 0);
    response.message
}

#[test]
fn bad_requests_are_refused_with_the_reason() {
    let points = vec![[0.0f32, 0.0, 0.0], [0.01, 0.0, 0.02], [0.0, 0.01, 0.03]];
    let good = request(&points);

    let mut no_z = good.clone();
    no_z.cloud.fields.truncate(2);
    assert_eq!(
        refused(&no_z),
        "cloud: PointCloud2.fields has no \"z\" field (fields: x, y): expected x, y and z"
    );
    let mut truncated = good.clone();
    truncated.cloud.data.truncate(20);
    assert_eq!(
        refused(&truncated),
        "cloud: PointCloud2.data: 20 bytes, but row_step 36 x height 1 = 36 are claimed \
         (truncated cloud)"
    );
    let empty = request(&[]);
    assert_eq!(
        refused(&empty),
        "cloud: PointCloud2 has no usable point: width 0 x height 1 = 0 points"
    );
    let mut wrong_type = good.clone();
    wrong_type.cloud.fields[1].datatype = 9;
    assert_eq!(
        refused(&wrong_type),
        "cloud: PointCloud2.fields[1] (\"y\"): datatype 9: expected 1..=8 (INT8, UINT8, INT16, \
         UINT16, INT32, UINT32, FLOAT32, FLOAT64)"
    );
    let nan = request(&[[f32::NAN, 0.0, 0.0]]);
    assert_eq!(
        refused(&nan),
        "cloud: PointCloud2 has no usable point: all 1 points have a NaN or infinite coordinate"
    );
    let cases: Vec<(PlanGraspsRequest, &str)> = vec![
        (
            PlanGraspsRequest {
                search_area_x_m: -0.1,
                ..good.clone()
            },
            "search_area_x_m: -0.1: expected metres > 0 (or 0 for the default)",
        ),
        (
            PlanGraspsRequest {
                search_area_y_m: f64::INFINITY,
                ..good.clone()
            },
            "search_area_y_m: inf: expected metres > 0 (or 0 for the default)",
        ),
        (
            PlanGraspsRequest {
                use_search_centre: true,
                search_centre: Point {
                    x: f64::NAN,
                    y: 0.0,
                    z: 0.0,
                },
                ..good.clone()
            },
            "search_centre: (NaN, 0, 0): expected finite metres",
        ),
        (
            PlanGraspsRequest {
                roll_step_rad: 4.0,
                ..good.clone()
            },
            "roll_step_rad: 4: expected radians in [0.017453, pi] (1 to 180 degrees; 0 for 15 \
             degrees)",
        ),
        (
            // Not passed on: the planner would allocate pi / 1e-9 rolls.
            PlanGraspsRequest {
                roll_step_rad: 1e-9,
                ..good.clone()
            },
            "roll_step_rad: 0.000000001: expected radians in [0.017453, pi] (1 to 180 degrees; 0 \
             for 15 degrees)",
        ),
        (
            // Huge numbers print in exponent form, not as 301 digits.
            PlanGraspsRequest {
                roll_step_rad: 1e300,
                ..good.clone()
            },
            "roll_step_rad: 1e300: expected radians in [0.017453, pi] (1 to 180 degrees; 0 for \
             15 degrees)",
        ),
        (
            PlanGraspsRequest {
                opening_m: -0.02,
                ..good.clone()
            },
            "opening_m: -0.02: expected metres > 0 (or 0 for the default)",
        ),
        (
            PlanGraspsRequest {
                min_score: f64::NAN,
                ..good.clone()
            },
            "min_score: NaN: expected a finite score",
        ),
        (
            PlanGraspsRequest {
                approach: Vector3 {
                    x: 0.0,
                    y: f64::NEG_INFINITY,
                    z: 1.0,
                },
                ..good.clone()
            },
            "approach: (0, -inf, 1): expected a finite vector",
        ),
    ];
    for (req, want) in cases {
        assert_eq!(refused(&req), want);
    }
    // What the planner itself refuses is passed on with the planner's message.
    let huge = PlanGraspsRequest {
        search_area_x_m: 3.0,
        ..good
    };
    assert_eq!(
        refused(&huge),
        "planner: bad planner configuration: area_m = [3.0, 0.3]: expected two sizes in (0, 2] \
         metres"
    );
}

#[test]
fn a_cloud_in_another_layout_gets_the_same_grasps() {
    // float64 z, y, x around an intensity, big-endian, organised 2 rows with row padding.
    let points = read_cloud(&shared("pcd3.pcd")).unwrap().cloud.points;
    let xyz = request(&points);
    let n = points.len() - points.len() % 2;
    let (width, point_step, row_step) = (n / 2, 28u32, 28 * (n / 2) as u32 + 5);
    let mut data = Vec::new();
    for row in points[..n].chunks(width) {
        for p in row {
            data.extend_from_slice(&(p[2] as f64).to_be_bytes());
            data.extend_from_slice(&7u32.to_be_bytes());
            data.extend_from_slice(&(p[1] as f64).to_be_bytes());
            data.extend_from_slice(&(p[0] as f64).to_be_bytes());
        }
        data.extend_from_slice(&[0xAB; 5]);
    }
    let field = |name: &str, offset, datatype| PointField {
        name: name.into(),
        offset,
        datatype,
        count: 1,
    };
    let other = PlanGraspsRequest {
        cloud: PointCloud2 {
            header: header(),
            height: 2,
            width: width as u32,
            fields: vec![
                field("z", 0, PointField::FLOAT64),
                field("intensity", 8, PointField::UINT32),
                field("y", 12, PointField::FLOAT64),
                field("x", 20, PointField::FLOAT64),
            ],
            is_bigendian: true,
            point_step,
            row_step,
            data,
            is_dense: true,
        },
        ..PlanGraspsRequest::default()
    };
    let even = PlanGraspsRequest {
        cloud: PointCloud2::xyz32(&points[..n], header()),
        ..xyz
    };
    let s = service();
    let (a, b) = (s.respond(&other).0, s.respond(&even).0);
    assert!(a.success, "{}", a.message);
    assert_eq!(a.grasps, b.grasps);
    assert_eq!(a.points, n as u32);
    assert_eq!(b.points, n as u32);
}

#[test]
fn markers_draw_each_grasps_fingers_and_closing_line() {
    let p = |x: f64, y: f64, z: f64| Point { x, y, z };
    let g = |k: f64| Grasp {
        finger1: p(k, 0.0, 0.02),
        finger2: p(k, 0.05, 0.02),
        centre: p(k, 0.025, 0.02),
        approach: Vector3 {
            x: 0.0,
            y: 0.0,
            z: 1.0,
        },
        roll_rad: 0.0,
        opening_m: 0.05,
        score: 1.0 - k,
    };
    let grasps = GraspArray {
        header: header(),
        grasps: vec![g(0.0), g(0.1), g(0.2)],
    };
    let m = grasp_markers(&grasps).markers;
    assert_eq!(m.len(), 7);
    assert_eq!(m[0].action, Marker::DELETEALL);
    assert_eq!(m[0].header, header());
    for k in 0..3 {
        let (spheres, line) = (&m[1 + 2 * k], &m[2 + 2 * k]);
        for mk in [spheres, line] {
            assert_eq!(mk.id, k as i32);
            assert_eq!(mk.action, Marker::ADD);
            assert_eq!(mk.header, header());
            assert_eq!(
                mk.points,
                [grasps.grasps[k].finger1, grasps.grasps[k].finger2]
            );
            assert_eq!(mk.pose.orientation.w, 1.0);
        }
        assert_eq!(spheres.ns, "topograsp_fingers");
        assert_eq!(spheres.marker_type, Marker::SPHERE_LIST);
        assert_eq!(
            (spheres.scale.x, spheres.scale.y, spheres.scale.z),
            (0.012, 0.012, 0.012)
        );
        assert_eq!(line.ns, "topograsp_closing_lines");
        assert_eq!(line.marker_type, Marker::LINE_LIST);
        assert_eq!(line.scale.x, 0.003);
    }
    let c = |k: usize| {
        let c = m[1 + 2 * k].color;
        (c.r, c.g, c.b, c.a)
    };
    assert_eq!(c(0), (0.1, 0.9, 0.1, 1.0));
    assert_eq!(c(1), (1.0, 0.9 * (1.0 - 1.0 / 3.0), 0.0, 0.8));
    assert_eq!(c(2), (1.0, 0.9 * (1.0 - 2.0 / 3.0), 0.0, 0.8));
    // No grasp: only the DELETEALL, so the last cloud's markers vanish.
    let none = grasp_markers(&GraspArray {
        header: header(),
        grasps: vec![],
    });
    assert_eq!(none.markers.len(), 1);
    assert_eq!(none.markers[0].action, Marker::DELETEALL);
}
