//! Per-call latency of the ROS 2 node's `plan_grasps` service (cloud in -> grasps out, as a
//! client sees it) next to the planner's own search time on the same points, in one run.
//! Needs a running `topograsp-ros ros2 --rmw cyclonedds` on the same `ROS_DOMAIN_ID`
//! (bench/ros2-latency.sh starts it):
//!
//! `cargo run -p topograsp-ros --example ros2_latency -- SCENE.pcd [CALLS]`
//!
//! It reads SCENE with topograsp's reader, sends it CALLS times (default 20) as a `PlanGrasps`
//! request over DDS on loopback (ros2-client, rmw_cyclonedds' service format) and waits for
//! each response; then it runs `Planner::plan` CALLS times on the same points with the node's
//! settings. Prints min / median / max of both in milliseconds.

use std::time::{Duration, Instant};

use ros2_client::dds::rustdds::DomainParticipantBuilder;
use ros2_client::{
    Context, Name, NodeName, NodeOptions, QosProfile, ServiceMapping, ServiceTypeName,
};
use topograsp_planner::{default_centre_m, GraspModel, Planner, PlannerConfig};
use topograsp_ros::ros2_msgs::{Header, PlanGraspsRequest, PlanGraspsResponse, PointCloud2};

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
    let scene = args.get(1).ok_or("usage: ros2_latency SCENE.pcd [CALLS]")?;
    let calls: usize = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(20);
    let domain: u16 = std::env::var("ROS_DOMAIN_ID")
        .ok()
        .map(|d| d.parse())
        .transpose()?
        .unwrap_or(0);
    let points = topograsp_cloud::read_cloud(std::path::Path::new(scene))?
        .cloud
        .points;
    let request = PlanGraspsRequest {
        cloud: PointCloud2::xyz32(
            &points,
            Header {
                frame_id: "base_link".into(),
                ..Header::default()
            },
        ),
        ..PlanGraspsRequest::default()
    };

    let participant = DomainParticipantBuilder::new(domain)
        .with_only_networks([std::net::Ipv4Addr::LOCALHOST])
        .build()?;
    let context = Context::from_domain_participant(participant)?;
    let mut node = context.new_node(
        NodeName::new("/", "topograsp_latency_client")?,
        NodeOptions::new().enable_rosout(false),
    )?;
    tokio::spawn(node.spinner()?.spin());
    let qos = QosProfile::publisher_default();
    let client = node.create_client::<PlanGraspsRequest, PlanGraspsResponse>(
        ServiceMapping::Cyclone,
        &Name::new("/", "plan_grasps")?,
        &ServiceTypeName::new("topograsp_msgs", "PlanGrasps"),
        qos.clone(),
        qos,
    )?;
    tokio::time::timeout(Duration::from_secs(30), client.wait_for_service(&node))
        .await
        .map_err(|_| "no plan_grasps service after 30 s")?;
    tokio::time::sleep(Duration::from_millis(500)).await;
    let mut round_trip = Vec::new();
    let mut node_planner = Vec::new();
    for k in 0..calls {
        let t = Instant::now();
        let r = client
            .async_call_service(request.clone())
            .await
            .map_err(|e| format!("call {k}: {e:?}"))?;
        round_trip.push(t.elapsed().as_secs_f64() * 1e3);
        node_planner.push(r.planner_time_s * 1e3);
        if k == 0 {
            eprintln!(
                "first answer: success {}, {} grasps from {} points {:?}",
                r.success,
                r.grasps.grasps.len(),
                r.points,
                r.message
            );
        }
    }
    let planner = Planner::new(
        GraspModel::builtin()?,
        PlannerConfig {
            centre_m: default_centre_m(&points),
            ..PlannerConfig::default()
        },
    )?;
    let mut plan = Vec::new();
    for _ in 0..calls {
        let t = Instant::now();
        let found = planner.plan(&points)?;
        plan.push(t.elapsed().as_secs_f64() * 1e3);
        assert!(!found.grasps.is_empty());
    }
    println!("{scene}: {} points, {calls} calls", points.len());
    println!(
        "  ROS 2 request -> response (client side): {}",
        stats(round_trip)
    );
    println!(
        "  the node's planner time (in responses):  {}",
        stats(node_planner)
    );
    println!("  Planner::plan alone, here:               {}", stats(plan));
    Ok(())
}
