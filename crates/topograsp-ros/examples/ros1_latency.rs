//! Per-goal latency of the ROS 1 node (cloud in -> grasp out, as a client sees it) next to the
//! planner's own search time on the same points, in one run. Needs a roscore and a running
//! `topograsp-ros ros1` (bench/ros1-latency.sh starts both):
//!
//! `cargo run -p topograsp-ros --example ros1_latency -- SCENE.pcd [GOALS]`
//!
//! It reads SCENE with topograsp's reader, sends it GOALS times (default 20) as a haf_grasping
//! goal over TCPROS and waits for each result; then it runs `Planner::plan` GOALS times on the
//! same points with the node's settings. Prints min / median / max of both in milliseconds.

use std::time::{Duration, Instant};

use topograsp_planner::{GraspModel, Planner, PlannerConfig};
use topograsp_ros::msgs::{
    CalcGraspPointsServerActionGoal, CalcGraspPointsServerActionResult, CalcGraspPointsServerGoal,
    GoalId, GraspInput, Header, Point, Time, Vector3,
};
use topograsp_ros::pointcloud::encode_xyz;

fn stats(mut ms: Vec<f64>) -> String {
    ms.sort_by(f64::total_cmp);
    format!(
        "min {:.1} / median {:.1} / max {:.1} ms",
        ms[0],
        ms[ms.len() / 2],
        ms[ms.len() - 1]
    )
}

#[tokio::main]
async fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let scene = args.get(1).ok_or("usage: ros1_latency SCENE.pcd [GOALS]")?;
    let goals: usize = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(20);
    let master =
        std::env::var("ROS_MASTER_URI").unwrap_or_else(|_| "http://127.0.0.1:11311".into());
    let points = topograsp_cloud::read_cloud(std::path::Path::new(scene))?
        .cloud
        .points;
    let cloud = topograsp_cloud::Cloud::from_points(points.clone());
    let (lo, hi) = cloud.bounds().ok_or("empty cloud")?;
    let centre = [
        (lo[0] as f64 + hi[0] as f64) / 2.0,
        (lo[1] as f64 + hi[1] as f64) / 2.0,
        0.0,
    ];
    let input = GraspInput {
        input_pc: encode_xyz(
            &points,
            Header {
                frame_id: "base_link".into(),
                ..Header::default()
            },
        ),
        grasp_area_center: Point {
            x: centre[0],
            y: centre[1],
            z: centre[2],
        },
        grasp_area_length_x: 32.0,
        grasp_area_length_y: 44.0,
        threshold_grasp_evaluation: -1000,
        approach_vector: Vector3 {
            x: 0.0,
            y: 0.0,
            z: 1.0,
        },
        gripper_opening_width: 1,
        ..GraspInput::default()
    };

    let nh = roslibrust_ros1::NodeHandle::new(&master, "/topograsp_latency_client").await?;
    let a = topograsp_ros::ros1::ACTION_NAME;
    let goal_pub = nh
        .advertise::<CalcGraspPointsServerActionGoal>(&format!("{a}/goal"), 1, false)
        .await?;
    let mut results = nh
        .subscribe::<CalcGraspPointsServerActionResult>(&format!("{a}/result"), 4)
        .await?;
    let start = Instant::now();
    while !goal_pub.has_connected_clients() {
        if start.elapsed() > Duration::from_secs(30) {
            return Err(format!("no action server on {a} after 30 s").into());
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    tokio::time::sleep(Duration::from_millis(500)).await;
    let mut round_trip = Vec::new();
    for k in 0..goals {
        let id = format!("latency-{k}");
        let goal = CalcGraspPointsServerActionGoal {
            header: Header::default(),
            goal_id: GoalId {
                stamp: Time::now(),
                id: id.clone(),
            },
            goal: CalcGraspPointsServerGoal {
                graspinput: input.clone(),
            },
        };
        let t = Instant::now();
        goal_pub.publish(&goal).await?;
        loop {
            let r = results.next().await.ok_or("result topic closed")??;
            if r.status.goal_id.id == id {
                if k == 0 {
                    eprintln!("first answer: {:?}", r.status.text);
                }
                break;
            }
        }
        round_trip.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let planner = Planner::new(
        GraspModel::builtin()?,
        PlannerConfig {
            centre_m: centre,
            ..PlannerConfig::default()
        },
    )?;
    let mut plan = Vec::new();
    for _ in 0..goals {
        let t = Instant::now();
        let found = planner.plan(&points)?;
        plan.push(t.elapsed().as_secs_f64() * 1e3);
        assert!(!found.grasps.is_empty());
    }
    println!("{scene}: {} points, {goals} goals", points.len());
    println!(
        "  ROS 1 goal -> result (client side): {}",
        stats(round_trip)
    );
    println!("  Planner::plan alone:                {}", stats(plan));
    Ok(())
}
