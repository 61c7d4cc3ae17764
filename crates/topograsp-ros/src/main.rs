//! `topograsp-ros`: the ROS front ends of topograsp's planner (docs/ros.md). Its own binary so
//! the default `topograsp` binary does not carry a ROS client and an async runtime.

mod model;

use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use topograsp_ros::haf::HafServer;
use topograsp_ros::plan_grasps::GraspService;
use topograsp_ros::ros1::{self, Ros1Options};
use topograsp_ros::ros2::{self, Rmw, Ros2Options};
use topograsp_ros::ros2_msgs::{PlanGraspsRequest, Point};

#[derive(Debug, Parser)]
#[command(
    version,
    about = "ROS front ends of topograsp's grasp planner (see docs/ros.md)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// A drop-in for haf_grasping's ROS 1 action server: offers the action
    /// calc_grasppoints_svm_action_server (haf_grasping/CalcGraspPointsServerAction) and the
    /// /haf_grasping/set_* services, answering with topograsp's planner (or, with
    /// --haf-grasping-compat and haf_grasping's libsvm model, with haf_grasping's own search).
    /// Runs until Ctrl-C.
    Ros1(Ros1Args),
    /// A ROS 2 node over DDS: the service plan_grasps (topograsp_msgs/srv/PlanGrasps: a
    /// sensor_msgs/PointCloud2 and the planner's parameters in, a topograsp_msgs/GraspArray
    /// out) and, with --cloud-topic, the topic mode (each cloud on that topic answered with a
    /// GraspArray on --grasps-topic and RViz markers on --markers-topic). The interface
    /// package is ros/topograsp_msgs. Runs until Ctrl-C.
    Ros2(Ros2Args),
}

#[derive(Debug, clap::Args)]
struct Ros2Args {
    /// The DDS domain (default: $ROS_DOMAIN_ID, else 0).
    #[arg(long, value_name = "ID")]
    domain_id: Option<u16>,
    /// The node's name.
    #[arg(long, default_value = "topograsp")]
    node_name: String,
    /// The node's namespace.
    #[arg(long, default_value = "/")]
    namespace: String,
    /// The service's name (relative to the namespace unless it starts with /).
    #[arg(long, default_value = ros2::SERVICE_NAME)]
    service: String,
    /// The service wire format of your ROS 2 system's middleware: cyclonedds
    /// (rmw_cyclonedds_cpp) or fastrtps (rmw_fastrtps_cpp, ROS 2's default). Default: from
    /// $RMW_IMPLEMENTATION (rmw_cyclonedds_cpp: cyclonedds), else fastrtps. Topics are the
    /// same for both.
    #[arg(long, value_enum, value_name = "RMW")]
    rmw: Option<Rmw>,
    /// Topic mode: subscribe to this sensor_msgs/PointCloud2 topic (best effort, newest cloud
    /// only) and answer each cloud on --grasps-topic and --markers-topic.
    #[arg(long, value_name = "TOPIC")]
    cloud_topic: Option<String>,
    /// Topic mode: where the topograsp_msgs/GraspArray of each cloud goes.
    #[arg(long, default_value = ros2::GRASPS_TOPIC, value_name = "TOPIC")]
    grasps_topic: String,
    /// Topic mode: where the visualization_msgs/MarkerArray of each cloud goes (finger points
    /// and closing lines, the best grasp green).
    #[arg(long, default_value = ros2::MARKERS_TOPIC, value_name = "TOPIC")]
    markers_topic: String,
    /// Topic mode: the search centre X,Y,Z in the cloud's frame, metres (default: the middle
    /// of each cloud's x-y extent, z = 0).
    #[arg(long, value_parser = vec3, value_name = "X,Y,Z", allow_hyphen_values = true)]
    center: Option<[f64; 3]>,
    /// Topic mode: the search area XxY, centimetres.
    #[arg(long, default_value = "18x30", value_name = "XxY")]
    area: String,
    /// Topic mode: how many grasps a cloud gets at most.
    #[arg(long, default_value_t = 5, value_name = "N")]
    top: u32,
    /// Topic mode: grasps must score above this.
    #[arg(
        long,
        default_value_t = 0.0,
        value_name = "T",
        allow_hyphen_values = true
    )]
    threshold: f64,
    /// Advertise the node on every network interface (default: loopback only, so other
    /// machines do not discover it). Plain DDS has no authentication, as ROS 2 itself.
    #[arg(long)]
    all_interfaces: bool,
    #[command(flatten)]
    model: model::ModelArgs,
}

fn vec3(text: &str) -> Result<[f64; 3], String> {
    let v: Vec<f64> = text
        .split(',')
        .map(|p| p.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("{text:?}: expected X,Y,Z (three numbers)"))?;
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok([x, y, z]),
        _ => Err(format!("{text:?}: expected X,Y,Z (three finite numbers)")),
    }
}

fn ros2(a: Ros2Args) -> Result<ExitCode> {
    if a.model.haf_grasping_compat {
        anyhow::bail!(
            "--haf-grasping-compat is for the ROS 1 drop-in (topograsp-ros ros1); the ROS 2 node \
             answers with topograsp's planner and any topograsp or libsvm model"
        );
    }
    let domain_id = match a.domain_id {
        Some(d) => d,
        None => match std::env::var("ROS_DOMAIN_ID") {
            Ok(v) if !v.trim().is_empty() => v.trim().parse().with_context(|| {
                format!("$ROS_DOMAIN_ID {v:?}: expected a domain number (0..=232)")
            })?,
            _ => 0,
        },
    };
    // DDS's port mapping (7400 + 250 x domain + ...) leaves the UDP port range above 232
    // (RustDDS panics on an overflow there).
    if domain_id > 232 {
        anyhow::bail!("domain {domain_id}: expected a ROS 2 domain id in 0..=232");
    }
    let rmw = a
        .rmw
        .unwrap_or_else(|| match std::env::var("RMW_IMPLEMENTATION").as_deref() {
            Ok("rmw_cyclonedds_cpp") => Rmw::CycloneDds,
            _ => Rmw::FastRtps,
        });
    let area = topograsp_planner::parse_area_cm("--area", &a.area)?;
    let mut opts = Ros2Options::new(rmw);
    opts.domain_id = domain_id;
    opts.node_name = a.node_name;
    opts.namespace = a.namespace;
    opts.service_name = a.service;
    opts.cloud_topic = a.cloud_topic;
    opts.grasps_topic = a.grasps_topic;
    opts.markers_topic = a.markers_topic;
    opts.loopback_only = !a.all_interfaces;
    opts.topic_request = PlanGraspsRequest {
        use_search_centre: a.center.is_some(),
        search_centre: a
            .center
            .map(|c| Point {
                x: c[0],
                y: c[1],
                z: c[2],
            })
            .unwrap_or_default(),
        search_area_x_m: area[0],
        search_area_y_m: area[1],
        max_grasps: a.top,
        min_score: a.threshold,
        ..PlanGraspsRequest::default()
    };
    let service = GraspService::new(a.model.load()?);
    let rt = tokio::runtime::Runtime::new().context("starting the async runtime")?;
    rt.block_on(ros2::run(service, opts, async {
        let _ = tokio::signal::ctrl_c().await;
    }))?;
    Ok(ExitCode::SUCCESS)
}

#[derive(Debug, clap::Args)]
struct Ros1Args {
    /// The ROS master (default: $ROS_MASTER_URI, else http://127.0.0.1:11311).
    #[arg(long, value_name = "URI")]
    master_uri: Option<String>,
    /// The node's name.
    #[arg(long, default_value = "/topograsp_haf_server")]
    node_name: String,
    /// The action's name (haf_grasping's by default).
    #[arg(long, default_value = ros1::ACTION_NAME)]
    action_name: String,
    /// Answer goals whose goal_frame_id differs from the cloud's frame, in the cloud's frame
    /// (this node has no tf; by default such goals are aborted with an explanation).
    #[arg(long)]
    ignore_goal_frame: bool,
    #[command(flatten)]
    model: model::ModelArgs,
}

fn ros1(a: Ros1Args) -> Result<ExitCode> {
    let master = a
        .master_uri
        .or_else(|| std::env::var("ROS_MASTER_URI").ok())
        .unwrap_or_else(|| "http://127.0.0.1:11311".into());
    // Advertise a loopback address unless the user chose one (ROS_IP / ROS_HOSTNAME), so peers
    // on other machines are not offered this node by default.
    if std::env::var_os("ROS_IP").is_none() && std::env::var_os("ROS_HOSTNAME").is_none() {
        std::env::set_var("ROS_IP", "127.0.0.1");
    }
    let model = a.model.load()?;
    let server = HafServer::new(model, a.model.haf_grasping_compat, a.ignore_goal_frame);
    let opts = Ros1Options {
        master_uri: master,
        node_name: a.node_name,
        action_name: a.action_name,
        service_namespace: ros1::SERVICE_NAMESPACE.into(),
    };
    let rt = tokio::runtime::Runtime::new().context("starting the async runtime")?;
    rt.block_on(ros1::run(server, opts, async {
        let _ = tokio::signal::ctrl_c().await;
    }))?;
    Ok(ExitCode::SUCCESS)
}

/// The node name and namespace a launcher gave on the command line.
#[derive(Debug, Default, PartialEq)]
struct LaunchNames {
    name: Option<String>,
    namespace: Option<String>,
}

/// Launchers' special arguments, taken out of the command line: roslaunch's `__name:=N` (the
/// node's name) and `__log:=F` (ignored: the node logs on stderr); ros2 launch's trailing
/// `--ros-args -r __node:=N -r __ns:=NS`. Topic remappings (`a:=b`, `-r a:=b`) and other
/// `--ros-args` are refused.
fn ros_args(args: Vec<String>) -> Result<(Vec<String>, LaunchNames)> {
    let mut names = LaunchNames::default();
    let mut rest = Vec::new();
    let mut it = args.into_iter();
    while let Some(a) = it.next() {
        if a == "--ros-args" {
            while let Some(r) = it.next() {
                match r.as_str() {
                    "--" => break,
                    "-r" | "--remap" => {
                        let m = it.next().unwrap_or_default();
                        match m.split_once(":=") {
                            Some(("__node" | "__name", n)) => names.name = Some(n.to_string()),
                            Some(("__ns", n)) => names.namespace = Some(n.to_string()),
                            _ => anyhow::bail!(
                                "--ros-args {r} {m}: topic remapping is not supported by \
                                 topograsp-ros (use --service / --cloud-topic / --grasps-topic)"
                            ),
                        }
                    }
                    other => anyhow::bail!(
                        "--ros-args {other}: only -r __node:=NAME and -r __ns:=NAMESPACE are \
                         supported (parameters are command-line options, see --help)"
                    ),
                }
            }
            continue;
        }
        match a.split_once(":=") {
            Some(("__name", n)) => names.name = Some(n.to_string()),
            Some((k, _)) if k.starts_with("__") => {}
            Some(_) => anyhow::bail!("{a}: topic remapping is not supported by topograsp-ros"),
            None => rest.push(a),
        }
    }
    Ok((rest, names))
}

/// Prints `e` as the topograsp CLI does: the message, then each cause not already in it.
fn print_error(e: &anyhow::Error) {
    eprintln!("error: {e}");
    for cause in topograsp_io::causes::causes(e.as_ref()) {
        eprintln!("  caused by: {cause}");
    }
}

fn main() -> ExitCode {
    let (args, names) = match ros_args(std::env::args().collect()) {
        Ok(v) => v,
        Err(e) => {
            print_error(&e);
            return ExitCode::from(2);
        }
    };
    let mut cli = Cli::parse_from(args);
    match &mut cli.command {
        Command::Ros1(a) => {
            if let Some(n) = names.name {
                a.node_name = if n.starts_with('/') {
                    n
                } else {
                    format!("/{n}")
                };
            }
        }
        Command::Ros2(a) => {
            if let Some(n) = names.name {
                a.node_name = n;
            }
            if let Some(ns) = names.namespace {
                a.namespace = ns;
            }
        }
    }
    let out = match cli.command {
        Command::Ros1(a) => ros1(a),
        Command::Ros2(a) => ros2(a),
    };
    match out {
        Ok(code) => code,
        Err(e) => {
            print_error(&e);
            ExitCode::from(2)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(a: &[&str]) -> Vec<String> {
        a.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn roslaunch_arguments_are_taken_out() {
        let (rest, names) = ros_args(v(&[
            "topograsp-ros",
            "ros1",
            "--ignore-goal-frame",
            "__name:=grasper",
            "__log:=/tmp/x.log",
        ]))
        .unwrap();
        assert_eq!(rest, v(&["topograsp-ros", "ros1", "--ignore-goal-frame"]));
        assert_eq!(names.name.as_deref(), Some("grasper"));
        let err = ros_args(v(&["topograsp-ros", "ros1", "cloud:=/camera/points"])).unwrap_err();
        assert_eq!(
            err.to_string(),
            "cloud:=/camera/points: topic remapping is not supported by topograsp-ros"
        );
    }

    #[test]
    fn ros2_launch_arguments_are_taken_out() {
        let (rest, names) = ros_args(v(&[
            "topograsp-ros",
            "ros2",
            "--top",
            "3",
            "--ros-args",
            "-r",
            "__node:=grasper",
            "-r",
            "__ns:=/arm",
        ]))
        .unwrap();
        assert_eq!(rest, v(&["topograsp-ros", "ros2", "--top", "3"]));
        assert_eq!(
            names,
            LaunchNames {
                name: Some("grasper".into()),
                namespace: Some("/arm".into())
            }
        );
        let err = ros_args(v(&["x", "ros2", "--ros-args", "-r", "cloud:=/camera"])).unwrap_err();
        assert_eq!(
            err.to_string(),
            "--ros-args -r cloud:=/camera: topic remapping is not supported by topograsp-ros \
             (use --service / --cloud-topic / --grasps-topic)"
        );
        let err = ros_args(v(&["x", "ros2", "--ros-args", "-p", "a:=1"])).unwrap_err();
        assert_eq!(
            err.to_string(),
            "--ros-args -p: only -r __node:=NAME and -r __ns:=NAMESPACE are supported \
             (parameters are command-line options, see --help)"
        );
    }

    #[test]
    fn cli_values_are_checked() {
        // (--area is the planner's parse_area_cm, tested there and in tests/ros2_cli.rs.)
        assert_eq!(vec3("0.1,-0.2,0").unwrap(), [0.1, -0.2, 0.0]);
        assert_eq!(
            vec3("1,2").unwrap_err(),
            "\"1,2\": expected X,Y,Z (three finite numbers)"
        );
        assert_eq!(
            vec3("a,2,3").unwrap_err(),
            "\"a,2,3\": expected X,Y,Z (three numbers)"
        );
    }
}
