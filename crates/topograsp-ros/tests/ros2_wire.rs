//! The ROS 2 node against a real DDS peer on the wire: Eclipse Cyclone DDS from PyPI
//! (`cyclonedds`, in the test virtualenv python/.venv) speaking ROS 2's DDS naming and
//! rmw_cyclonedds' service format (tests/ros2/dds_peer.py). A shared/haf scene sent to the
//! service `plan_grasps` and to the topic mode's cloud topic gets exactly `topograsp grasp`'s
//! grasps; bad clouds get an error answer and the node carries on. Not tested against a ROS 2
//! installation (rclcpp/rclpy with rmw_cyclonedds_cpp or rmw_fastrtps_cpp): none can be
//! installed here. Without the virtualenv this test FAILS, naming how to make it.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

mod common;
use common::{crate_dir, node_log, shared, v3, Proc};

use topograsp_cloud::read_cloud;
use topograsp_planner::{default_centre_m, GraspModel, Planner, PlannerConfig};

/// The test virtualenv's python (scripts/install-test-deps.sh makes it), or $TOPOGRASP_PYTHON.
fn python() -> PathBuf {
    if let Some(p) = std::env::var_os("TOPOGRASP_PYTHON") {
        return PathBuf::from(p);
    }
    crate_dir().join("../../python/.venv/bin/python")
}

fn require_cyclonedds() {
    let ok = Command::new(python())
        .args(["-c", "import cyclonedds.domain, cyclonedds.idl"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    assert!(
        ok,
        "{} cannot import cyclonedds: make the test virtualenv with scripts/install-test-deps.sh \
         (it installs python/requirements-test.txt, which lists cyclonedds), or point \
         $TOPOGRASP_PYTHON at a python that has it",
        python().display()
    );
}

/// A DDS domain of this test run, so parallel runs on one machine do not meet.
fn domain(offset: u32) -> String {
    (100 + (std::process::id() * 2 + offset) % 120).to_string()
}

fn start_node(domain: &str, extra: &[&str], log: &Path) -> Proc {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_topograsp-ros"));
    cmd.arg("ros2")
        .args(extra)
        .env("ROS_DOMAIN_ID", domain)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(log).unwrap());
    Proc::spawn(&mut cmd, "topograsp-ros ros2")
}

/// Runs the DDS peer; its JSON answer.
fn peer(domain: &str, args: &[&str], log: &Path) -> serde_json::Value {
    let out = Command::new(python())
        .arg(crate_dir().join("tests/ros2/dds_peer.py"))
        .args(args)
        .env("ROS_DOMAIN_ID", domain)
        .env_remove("CYCLONEDDS_URI")
        .stdin(Stdio::null())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "dds_peer.py {args:?} failed: {}\nnode log:\n{}",
        String::from_utf8_lossy(&out.stderr),
        node_log(log)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let line = text.lines().last().unwrap_or_default();
    serde_json::from_str(line).unwrap_or_else(|e| panic!("{e}: {text}"))
}

fn want_grasps(points: &[[f32; 3]]) -> Vec<topograsp_planner::Grasp> {
    let cfg = PlannerConfig {
        centre_m: default_centre_m(points),
        ..PlannerConfig::default()
    };
    Planner::new(GraspModel::builtin().unwrap(), cfg)
        .unwrap()
        .plan(points)
        .unwrap()
        .grasps
}

fn assert_grasps(got: &serde_json::Value, want: &[topograsp_planner::Grasp]) {
    let got = got.as_array().unwrap();
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(want) {
        assert_eq!(v3(&g["finger1"]), w.finger_points[0], "{g}");
        assert_eq!(v3(&g["finger2"]), w.finger_points[1], "{g}");
        assert_eq!(v3(&g["centre"]), w.center, "{g}");
        assert_eq!(v3(&g["approach"]), w.approach, "{g}");
        assert_eq!(g["roll_rad"].as_f64().unwrap(), w.roll_deg.to_radians());
        assert_eq!(g["opening_m"].as_f64().unwrap(), w.opening_m);
        assert_eq!(g["score"].as_f64().unwrap(), w.score);
    }
}

#[test]
fn a_dds_peer_gets_topograsp_grasps_from_the_service_and_the_topic_mode() {
    require_cyclonedds();
    let tmp = tempfile::tempdir().unwrap();
    let scene = shared("pcd3.pcd");
    let scene_arg = scene.to_str().unwrap();
    let points = read_cloud(&scene).unwrap().cloud.points;
    let want = want_grasps(&points);
    assert_eq!(want.len(), 5);

    // rmw_cyclonedds' wire format, service and topic mode in one node.
    let d = domain(0);
    let log = tmp.path().join("node-cyclonedds.log");
    let _node = start_node(&d, &["--rmw", "cyclonedds", "--cloud-topic", "cloud"], &log);

    let got = peer(&d, &["service", scene_arg], &log);
    assert_eq!(got["success"], true, "{got}");
    assert_eq!(got["message"], "", "{got}");
    assert_eq!(got["points"], points.len());
    // The reply echoes rmw_cyclonedds' request header, so an rclpy client can match it.
    assert_eq!(got["client_guid"], 0x1122334455667788u64);
    assert_eq!(got["sequence_number"], 1);
    assert_eq!(got["header"]["frame_id"], "base_link");
    assert_eq!(got["header"]["sec"], 1428580941);
    assert_eq!(got["header"]["nanosec"], 635676000);
    assert_grasps(&got["grasps"], &want);

    // Bad clouds: an error answer naming the problem; the node carries on.
    for (bad, message) in [
        (
            "no-z",
            "cloud: PointCloud2.fields has no \"z\" field (fields: x, y): expected x, y and z",
        ),
        (
            "truncated",
            &*format!(
                "cloud: PointCloud2.data: {} bytes, but row_step {} x height 1 = {} are \
                 claimed (truncated cloud)",
                points.len() * 6,
                points.len() * 12,
                points.len() * 12
            ),
        ),
        (
            "empty",
            "cloud: PointCloud2 has no usable point: width 0 x height 1 = 0 points",
        ),
    ] {
        let got = peer(&d, &["service", scene_arg, "--bad", bad], &log);
        assert_eq!(got["success"], false, "{bad}: {got}");
        assert_eq!(got["message"], message, "{bad}");
        assert_eq!(got["grasps"].as_array().unwrap().len(), 0);
    }

    // Topic mode: the same grasps on rt/grasps, and markers on rt/grasp_markers.
    let got = peer(&d, &["topic", scene_arg], &log);
    assert_grasps(&got["grasps"], &want);
    assert_eq!(got["header"]["frame_id"], "base_link");
    let markers = got["markers"].as_array().unwrap();
    assert_eq!(markers.len(), 1 + 2 * want.len());
    assert_eq!(markers[0]["action"], 3, "DELETEALL first");
    for (k, w) in want.iter().enumerate() {
        let (fingers, line) = (&markers[1 + 2 * k], &markers[2 + 2 * k]);
        assert_eq!(fingers["ns"], "topograsp_fingers");
        assert_eq!(fingers["type"], 7);
        assert_eq!(line["ns"], "topograsp_closing_lines");
        assert_eq!(line["type"], 5);
        for m in [fingers, line] {
            assert_eq!(m["id"], k);
            assert_eq!(m["frame_id"], "base_link");
            assert_eq!(v3(&m["points"][0]), w.finger_points[0]);
            assert_eq!(v3(&m["points"][1]), w.finger_points[1]);
        }
    }
    let log_text = node_log(&log);
    assert!(
        log_text.contains("refused: cloud: PointCloud2.fields has no \"z\" field"),
        "{log_text}"
    );
    drop(_node);

    // rmw_fastrtps' format (no header in the payload), on another domain.
    let d = domain(1);
    let log = tmp.path().join("node-fastrtps.log");
    let _node = start_node(&d, &["--rmw", "fastrtps"], &log);
    let got = peer(&d, &["service", scene_arg, "--rmw", "fastrtps"], &log);
    assert_eq!(got["success"], true, "{got}");
    assert_grasps(&got["grasps"], &want);
}
